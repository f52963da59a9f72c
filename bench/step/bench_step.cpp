// Whole-step cost on a flowing inclined layer (frictional, theta = 24 deg): particle-steps per
// second and bytes per grain for N ~ 1e3 ... 1e6 mobile grains, so the growth of the cost with N
// is visible (it should be linear).
//
// One 10 d x 10 d, H_i = 10 d layer is built, settled, sheared 0.1 s at 30 deg and run 0.05 s at
// 24 deg; bigger systems are k x k periodic tilings of that flowing state (a valid state of the
// bigger box: the flow is periodic in x and y). Settling 1e6 grains from scratch would take
// hours; the tiling makes every size cost the same to prepare. Contact history starts at zero in
// a tiled copy, so each size first runs 200 untimed steps.
//   build/bench/bench_step [--benchmark_filter=/100]   (argument: tiles per side)
#include <benchmark/benchmark.h>

#include <memory>

#include "rheodem/setup/protocol.hpp"

using namespace rheodem;
using Sim = Simulator<contact::Hertz, presets::FrictionalFriction, boundary::PeriodicXY>;

namespace {
constexpr double kTileD = 10;  // base side of the prepared layer, in d

const setup::GrainParams& grains() {
  static const setup::GrainParams g;
  return g;
}
double time_step() { return setup::checked_time_step(grains(), 0, 3.0); }

SimulatorOptions options(int threads) {
  return SimulatorOptions{.dt = time_step(), .skin = 0.1 * grains().diameter, .threads = threads};
}

// The prepared flowing tile (built once per process).
const Sim& tile() {
  static const std::unique_ptr<Sim> sim = [] {
    const auto& g = grains();
    const double dt = time_step(), l = kTileD * g.diameter;
    auto base = setup::make_rough_base(g, l, l, 1, dt);
    auto s = setup::make_layer(g, {kTileD, kTileD, 10}, base, 2);
    boundary::PeriodicXY b(Vec3::Zero(), Vec3(l, l, 0));
    b.set_gravity(Vec3(0, 0, -setup::standard_gravity));
    b.add_wall({0.0, +1, 0});
    auto p = std::make_unique<Sim>(std::move(s), MaterialTable(g.material(), g.pair()), b, options(1));
    setup::settle(*p, g, 1e-5, 0.5);
    p->boundary().set_incline(setup::standard_gravity, setup::deg2rad(30));
    p->run(static_cast<std::size_t>(0.1 / dt));
    p->boundary().set_incline(setup::standard_gravity, setup::deg2rad(24));
    p->run(static_cast<std::size_t>(0.05 / dt));
    return p;
  }();
  return *sim;
}

// A k x k tiling of the prepared tile: mobile copies first, then the glued copies.
std::unique_ptr<Sim> tiled(int k, int threads) {
  const Sim& t = tile();
  const auto& p = t.particles();
  const double l = kTileD * grains().diameter;
  ParticleStore s;
  for (int pass = 0; pass < 2; ++pass)
    for (int a = 0; a < k; ++a)
      for (int b = 0; b < k; ++b)
        for (std::size_t i = 0; i < p.size(); ++i) {
          if (p.is_frozen(i) != (pass == 1)) continue;
          GrainInit gi{.x = p.x[i] + Vec3(a * l, b * l, 0), .v = p.v[i], .omega = p.omega[i],
                       .radius = p.radius[i], .density = grains().density, .frozen = p.is_frozen(i)};
          s.add(gi);
        }
  boundary::PeriodicXY bnd(Vec3::Zero(), Vec3(k * l, k * l, 0));
  bnd.set_incline(setup::standard_gravity, setup::deg2rad(24));
  bnd.add_wall({0.0, +1, 0});
  auto sim = std::make_unique<Sim>(std::move(s), MaterialTable(grains().material(), grains().pair()), bnd,
                                   options(threads));
  sim->run(200);
  return sim;
}

std::size_t bytes_per_grain(const Sim& sim) { return sim.memory_bytes() / sim.particles().size(); }

void run_step_bench(benchmark::State& state, int threads) {
  auto sim = tiled(static_cast<int>(state.range(0)), threads);
  const std::size_t nm = sim->particles().n_mobile();
  const std::uint64_t r0 = sim->rebuild_count(), s0 = sim->step_count();
  for (auto _ : state) sim->step();
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * nm));
  state.counters["mobile_grains"] = static_cast<double>(nm);
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(static_cast<double>(nm), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["bytes_per_grain"] = static_cast<double>(bytes_per_grain(*sim));
  state.counters["pairs_per_grain"] = static_cast<double>(sim->pair_count()) / sim->particles().size();
  state.counters["steps_per_rebuild"] =
      static_cast<double>(sim->step_count() - s0) / static_cast<double>(std::max<std::uint64_t>(1, sim->rebuild_count() - r0));
}
}  // namespace

static void BM_step_incline(benchmark::State& state) { run_step_bench(state, 1); }
static void BM_step_incline_2threads(benchmark::State& state) { run_step_bench(state, 2); }

// tiles per side 1, 3, 10, 30: about 1.1e3, 1.0e4, 1.1e5, 1.0e6 mobile grains
BENCHMARK(BM_step_incline)->Arg(1)->Arg(3)->Arg(10)->Arg(30)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_step_incline_2threads)->Arg(3)->Arg(10)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_MAIN();
