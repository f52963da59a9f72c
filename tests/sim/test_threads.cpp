// Threaded pair loop: every grain's forces are summed in the order one thread sums them,
// whatever the thread count and the split (which follows the threads' measured speed), so runs
// with 1, 2, 3 and 4 threads, with and without that balancing, are bit-identical.
#include <doctest/doctest.h>

#include <cstring>
#include <random>
#include <string>
#include <vector>
#ifdef RHEODEM_HAVE_OPENMP
#include <omp.h>
#endif

#include "rheodem/rheodem.hpp"
#include "support/same_state.hpp"

using namespace rheodem;

namespace {
// A dense frictional gas of 343 grains in a periodic box, for any composition of the simulator.
template <class Sim>
Sim make_gas(int threads, bool balance, unsigned seed) {
  ParticleStore s;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int a = 0; a < 7; ++a)
    for (int b = 0; b < 7; ++b)
      for (int c = 0; c < 7; ++c)
        s.add({.x = Vec3(a + 0.5, b + 0.5, c + 0.5) * 0.995e-3, .v = Vec3(u(rng), u(rng), u(rng)) * 0.3,
               .omega = Vec3(u(rng), u(rng), u(rng)) * 100});
  return Sim(std::move(s), MaterialTable(Material{}, PairProps{0.5, 0.5, 0.01, 0}),
             boundary::PeriodicXY(Vec3::Zero(), Vec3(7e-3, 7e-3, 7e-3), true),
             SimulatorOptions{.dt = 2e-6, .skin = 0.05e-3, .threads = threads, .balance_threads = balance});
}
presets::FrictionalHertz make(int threads, bool balance) { return make_gas<presets::FrictionalHertz>(threads, balance, 3); }

// Runs make(1, true) and make(T, balance) for T = 2, 3, 4 with and without balancing, `steps`
// steps each; checks every run is bit-identical to the 1-thread run (positions, velocities,
// spins, forces and torques, glued grains' included, and the contact histories).
struct ThreadComparison {
  std::uint64_t rebuilds = 0;
  std::size_t pairs = 0;
  double fmax = 0;
};
template <class Make>
ThreadComparison compare_threads(Make make, std::size_t steps) {
  auto one = make(1, true);
  one.run(steps);
  const auto& a = one.particles();
  for (int threads : {2, 3, 4})
    for (bool balance : {true, false}) {
      CAPTURE(threads);
      CAPTURE(balance);
      auto many = make(threads, balance);
      many.run(steps);
      rheodem_test::check_same_state(one, many);
    }
  ThreadComparison c;
  c.rebuilds = one.rebuild_count();
  c.pairs = one.pair_count();
  for (const auto& f : a.force) c.fmax = std::max(c.fmax, f.norm());
  return c;
}
}  // namespace

TEST_CASE("pair loop: 2, 3 and 4 threads are bit-identical with 1") {
  const auto c = compare_threads(make, 300);
  CHECK(c.pairs > 900);  // 343 grains, ~3 listed pairs each
  CHECK(c.rebuilds >= 2);
}

TEST_CASE("the consistent composition (scalar kernels, lever R) is bit-identical over threads too") {
  auto make_consistent = [](int threads, bool balance) {
    return make_gas<presets::ConsistentHertz>(threads, balance, 5);
  };
  const auto c = compare_threads(make_consistent, 300);
  CHECK(c.pairs > 900);
}

namespace {
// A sheared block under gravity on a floor of glued grains above a flat wall, under a lid: threads
// hand forces on each other's grains and on the glued ones over as records, and split walls and
// integration.
presets::FrictionalHertz make_floor_with(int threads, bool balance, bool timed) {
  ParticleStore s;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int a = 0; a < 8; ++a)
    for (int b = 0; b < 8; ++b) {
      s.add({.x = Vec3(a + 0.5, b + 0.5, 0.5) * 1e-3, .radius = 0.5e-3, .frozen = true});
      for (int c = 1; c < 7; ++c)
        s.add({.x = Vec3(a + 0.5, b + 0.5, c + 0.5) * 0.99e-3,
               .v = Vec3(0.2 * c + 0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng)), .omega = Vec3(u(rng), u(rng), u(rng)) * 50,
               .radius = 0.5e-3 * (1 + 0.03 * u(rng))});
    }
  boundary::PeriodicXY box(Vec3::Zero(), Vec3(8e-3, 8e-3, 0));
  box.set_incline(9.81, 0.5);
  box.add_wall({0.0, +1, 0});
  box.add_wall({6.9e-3, -1, 0});  // a lid pressing on the top layer: wall contacts on mobile grains
  return presets::FrictionalHertz(std::move(s), MaterialTable(Material{}, PairProps{0.5, 0.5, 0.01, 0}), box,
                                  SimulatorOptions{.dt = 2e-6, .skin = 0.05e-3, .threads = threads, .balance_threads = balance,
                                                   .time_phases = timed});
}
presets::FrictionalHertz make_floor(int threads, bool balance) { return make_floor_with(threads, balance, false); }
}  // namespace

TEST_CASE("threads with glued grains, a wall and gravity: bit-identical with 1 thread") {
  const auto c = compare_threads(make_floor, 400);
  CHECK(c.rebuilds >= 2);
  CHECK(c.fmax > 0);
}

#ifdef RHEODEM_HAVE_OPENMP
TEST_CASE("inside a caller's parallel region the simulator runs on one thread, with the same bits") {
  // A parameter sweep that runs one simulator per thread of its own region: OpenMP gives a
  // nested region one thread unless nesting is enabled, and the simulator follows instead of
  // splitting its grains over threads that do not exist.
  auto ref = make(1, true);
  ref.run(100);
  std::vector<presets::FrictionalHertz> sims;
  for (int k = 0; k < 2; ++k) sims.push_back(make(2, true));
#pragma omp parallel for num_threads(2)
  for (int k = 0; k < 2; ++k) sims[static_cast<std::size_t>(k)].run(100);
  for (auto& s : sims) {
    rheodem_test::check_same_state(ref, s);
    CHECK(s.rebuild_count() == ref.rebuild_count());
  }
}

TEST_CASE("per-thread phase times account for each thread's time, and only the threads that ran") {
  // What vs_liggghts prints to show where several threads wait for each other: a thread's pair
  // passes, its wait for the others' pair passes, its per-grain phases and its waits at the
  // check's barrier and at the regions' ends are disjoint stretches of the check and force
  // regions, so they add up to at most the time of those phases. (No lower bound: with more
  // threads than free cores, a thread that starts a region late does not count the delay, and
  // ctest runs tests side by side.)
  for (int threads : {1, 2, 3}) {
    CAPTURE(threads);
    auto sim = make_floor_with(threads, true, true);
    sim.run(200);
    const PhaseTimes& p = sim.phase_times();
    const double regions = p.integrate + p.rebuild_check + p.forces;
    for (std::size_t t = 0; t < PhaseTimes::kMaxThreads; ++t) {
      CAPTURE(t);
      const double own = p.gather[t] + p.contacts[t] + p.pair_wait[t] + p.grains[t] + p.grain_wait[t] + p.check_grains[t] +
                         p.check_wait[t];
      if (t >= static_cast<std::size_t>(threads)) {
        CHECK(own == 0);
        continue;
      }
      CHECK(own <= 1.01 * regions + 1e-4);
      CHECK(p.gather[t] + p.contacts[t] > 0);
      CHECK(p.pair_wait[t] >= 0);
      CHECK(p.grain_wait[t] >= 0);
      CHECK(p.check_wait[t] >= 0);
      if (threads > 1) {
        CHECK(p.grains[t] > 0);
        CHECK(p.check_grains[t] > 0);
      } else {
        CHECK(p.grains[t] + p.pair_wait[t] + p.grain_wait[t] + p.check_grains[t] + p.check_wait[t] == 0);  // one thread waits for nobody
      }
    }
  }
}

TEST_CASE("OMP_DYNAMIC with several threads is refused with a clear error") {
  const int before = omp_get_dynamic();
  omp_set_dynamic(1);
  auto sim = make(2, true);
  std::string what;
  try {
    sim.step();
  } catch (const ParameterError& e) {
    what = e.what();
  }
  omp_set_dynamic(before);
  CHECK(what.find("OMP_DYNAMIC") != std::string::npos);
  CHECK(what.find("threads = 1") != std::string::npos);
  auto one = make(1, true);
  omp_set_dynamic(1);
  CHECK_NOTHROW(one.run(5));  // one thread needs no promise from OpenMP
  omp_set_dynamic(before);
}
#endif

