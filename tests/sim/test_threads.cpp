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

TEST_CASE("pair loop: deterministic per thread count, and 2 threads agree with 1 to rounding") {
  auto one = make(1);
  auto two_a = make(2);
  auto two_b = make(2);
  one.run(300);
  two_a.run(300);
  two_b.run(300);
  const auto& a = two_a.particles();
  const auto& b = two_b.particles();
  CHECK(std::memcmp(a.x.data(), b.x.data(), a.size() * sizeof(Vec3)) == 0);
  CHECK(std::memcmp(a.v.data(), b.v.data(), a.size() * sizeof(Vec3)) == 0);
  double dv = 0, vmax = 0;
  for (std::uint32_t id = 0; id < a.size(); ++id) {
    dv = std::max(dv, (one.particles().v[one.index_of(id)] - a.v[two_a.index_of(id)]).norm());
    vmax = std::max(vmax, a.v[two_a.index_of(id)].norm());
  }
  CHECK(one.pair_count() > 900);  // 343 grains, ~3 listed pairs each
  CHECK(dv < 1e-9 * vmax);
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
  auto one = make_floor(1);
  auto two_a = make_floor(2);
  auto two_b = make_floor(2);
  one.run(400);
  two_a.run(400);
  two_b.run(400);
  const auto& a = two_a.particles();
  const auto& b = two_b.particles();
  CHECK(std::memcmp(a.x.data(), b.x.data(), a.size() * sizeof(Vec3)) == 0);
  CHECK(std::memcmp(a.force.data(), b.force.data(), a.size() * sizeof(Vec3)) == 0);  // glued grains' too
  double dx = 0, df = 0, fmax = 0;
  for (std::uint32_t id = 0; id < a.size(); ++id) {
    const auto i1 = one.index_of(id), i2 = two_a.index_of(id);
    dx = std::max(dx, (one.particles().x[i1] - a.x[i2]).norm());
    df = std::max(df, (one.particles().force[i1] - a.force[i2]).norm());
    fmax = std::max(fmax, a.force[i2].norm());
  }
  CHECK(one.rebuild_count() >= 2);
  CHECK(fmax > 0);
  CHECK(dx < 1e-12);
  CHECK(df < 1e-6 * fmax);
}
