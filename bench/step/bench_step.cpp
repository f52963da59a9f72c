// Whole-step cost on a flowing inclined layer (frictional, theta = 24 deg): particle-steps per
// second and bytes per grain, for bases of growing size (N ~ 1e3 ... 1e5 mobile grains), so the
// growth of the cost with N is visible. The layer is built, settled and sheared at 30 deg once per
// size before timing.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>

#include "rheodem/setup/protocol.hpp"

using namespace rheodem;
using Sim = Simulator<contact::Hertz, presets::FrictionalFriction, boundary::PeriodicXY>;

namespace {
std::unique_ptr<Sim> flowing_layer(double l_d, double h_d) {
  setup::GrainParams g;
  const double dt = setup::checked_time_step(g, 0, 3.0);
  auto base = setup::make_rough_base(g, l_d * g.diameter, l_d * g.diameter, 1, dt);
  auto s = setup::make_layer(g, {l_d, l_d, h_d}, base, 2);
  boundary::PeriodicXY b(Vec3::Zero(), Vec3(l_d * g.diameter, l_d * g.diameter, 0));
  b.set_gravity(Vec3(0, 0, -setup::standard_gravity));
  b.add_wall({0.0, +1, 0});
  auto sim = std::make_unique<Sim>(std::move(s), MaterialTable(g.material(), g.pair()), b,
                                   SimulatorOptions{.dt = dt, .skin = 0.1 * g.diameter});
  setup::settle(*sim, g, 1e-5, 0.5);
  sim->boundary().set_incline(setup::standard_gravity, setup::deg2rad(30));
  sim->run(static_cast<std::size_t>(0.1 / dt));
  sim->boundary().set_incline(setup::standard_gravity, setup::deg2rad(24));
  return sim;
}

std::size_t bytes_per_grain(const Sim& sim) {
  const auto& p = sim.particles();
  const std::size_t n = p.size();
  std::size_t b = n * (5 * sizeof(Vec3) + 4 * sizeof(real) + 2 * sizeof(std::uint32_t) + sizeof(Vec3i));
  const auto& l = sim.neighbor_list();
  b += l.offset.capacity() * 4 + l.partner.capacity() * 4 + l.hist.capacity() * sizeof(real);
  b += n * (sizeof(Vec3) + 3 * sizeof(std::uint32_t));  // x_ref, cell ids, permutation, id table
  return b / n;
}
}  // namespace

static void BM_step_incline(benchmark::State& state) {
  const double l_d = static_cast<double>(state.range(0));
  auto sim = flowing_layer(l_d, 10);
  const std::size_t nm = sim->particles().n_mobile();
  for (auto _ : state) sim->step();
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * nm));
  state.counters["mobile_grains"] = static_cast<double>(nm);
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(static_cast<double>(nm), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["bytes_per_grain"] = static_cast<double>(bytes_per_grain(*sim));
  state.counters["pairs_per_grain"] = static_cast<double>(sim->pair_count()) / nm;
}
// base 10 d, 32 d, 100 d with H_i = 10 d: about 1.1e3, 1.2e4, 1.1e5 mobile grains
BENCHMARK(BM_step_incline)->Arg(10)->Arg(32)->Arg(100)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_MAIN();
