// Threaded pair loop: two runs with the same thread count are bit-identical; 2 threads agree
// with 1 thread to rounding over a short run (contact dynamics amplify rounding differences
// only slowly over a few hundred steps).
#include <doctest/doctest.h>

#include <cstring>
#include <random>

#include "rheodem/rheodem.hpp"

using namespace rheodem;

namespace {
presets::FrictionalHertz make(int threads) {
  ParticleStore s;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int a = 0; a < 7; ++a)
    for (int b = 0; b < 7; ++b)
      for (int c = 0; c < 7; ++c)
        s.add({.x = Vec3(a + 0.5, b + 0.5, c + 0.5) * 0.995e-3, .v = Vec3(u(rng), u(rng), u(rng)) * 0.3,
               .omega = Vec3(u(rng), u(rng), u(rng)) * 100});
  return presets::FrictionalHertz(std::move(s), MaterialTable(Material{}, PairProps{0.5, 0.5, 0.01, 0}),
                                  boundary::PeriodicXY(Vec3::Zero(), Vec3(7e-3, 7e-3, 7e-3), true),
                                  SimulatorOptions{.dt = 2e-6, .skin = 0.05e-3, .threads = threads});
}
}  // namespace

namespace {
// Runs make(1) and twice make(2) for `steps`; checks the two 2-thread runs are bit-identical
// (positions, velocities, forces) and returns the largest 1-vs-2-thread differences of x, v and
// force, with the largest |v| and |f| for scale.
struct ThreadComparison {
  double dx = 0, dv = 0, df = 0, vmax = 0, fmax = 0;
  std::uint64_t rebuilds = 0;
  std::size_t pairs = 0;
};
template <class Make>
ThreadComparison compare_threads(Make make, std::size_t steps) {
  auto one = make(1);
  auto two_a = make(2);
  auto two_b = make(2);
  one.run(steps);
  two_a.run(steps);
  two_b.run(steps);
  const auto& a = two_a.particles();
  const auto& b = two_b.particles();
  CHECK(std::memcmp(a.x.data(), b.x.data(), a.size() * sizeof(Vec3)) == 0);
  CHECK(std::memcmp(a.v.data(), b.v.data(), a.size() * sizeof(Vec3)) == 0);
  CHECK(std::memcmp(a.force.data(), b.force.data(), a.size() * sizeof(Vec3)) == 0);  // glued grains' too
  ThreadComparison c;
  for (std::uint32_t id = 0; id < a.size(); ++id) {
    const auto i1 = one.index_of(id), i2 = two_a.index_of(id);
    c.dx = std::max(c.dx, (one.particles().x[i1] - a.x[i2]).norm());
    c.dv = std::max(c.dv, (one.particles().v[i1] - a.v[i2]).norm());
    c.df = std::max(c.df, (one.particles().force[i1] - a.force[i2]).norm());
    c.vmax = std::max(c.vmax, a.v[i2].norm());
    c.fmax = std::max(c.fmax, a.force[i2].norm());
  }
  c.rebuilds = one.rebuild_count();
  c.pairs = one.pair_count();
  return c;
}
}  // namespace

TEST_CASE("pair loop: deterministic per thread count, and 2 threads agree with 1 to rounding") {
  const auto c = compare_threads(make, 300);
  CHECK(c.pairs > 900);  // 343 grains, ~3 listed pairs each
  CHECK(c.dv < 1e-9 * c.vmax);
}

namespace {
// A sheared block under gravity on a floor of glued grains above a flat wall: threads hand forces
// on each other's grains and on the glued ones over as records, and split walls and integration.
presets::FrictionalHertz make_floor(int threads) {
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
  return presets::FrictionalHertz(std::move(s), MaterialTable(Material{}, PairProps{0.5, 0.5, 0.01, 0}), box,
                                  SimulatorOptions{.dt = 2e-6, .skin = 0.05e-3, .threads = threads});
}
}  // namespace

TEST_CASE("threads with glued grains, a wall and gravity: deterministic per thread count, 2 agree with 1") {
  const auto c = compare_threads(make_floor, 400);
  CHECK(c.rebuilds >= 2);
  CHECK(c.fmax > 0);
  CHECK(c.dx < 1e-12);
  CHECK(c.df < 1e-6 * c.fmax);
}
