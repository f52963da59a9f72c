// The settle loop stops only once the grains are at rest, at any time step: a grain dropped on a
// plate, and the rough base's pour, at the default time step and at the tiny steps that stiff
// grains need.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "rheodem/setup/rough_base.hpp"
#include "rheodem/setup/settle.hpp"
#include "rheodem/setup/time_step.hpp"

using namespace rheodem;
using namespace rheodem::setup;

namespace {
// One paper grain released at rest 2 d above a frictional plate, settled at time step dt.
// Returns {time spent settling, height of its centre above the plate in radii}.
std::pair<real, real> drop_and_settle(real dt) {
  const GrainParams g;
  ParticleStore s;
  s.add({.x = Vec3(0.002, 0.002, 2.5 * g.diameter), .radius = g.radius(), .density = g.density});
  boundary::PeriodicXY b(Vec3::Zero(), Vec3(4 * g.diameter, 4 * g.diameter, 0));
  b.set_gravity(Vec3(0, 0, -standard_gravity));
  b.add_wall({0.0, +1, 0});
  presets::FrictionalHertz sim(std::move(s), MaterialTable(g.material(), g.pair()), b,
                               SimulatorOptions{.dt = dt, .skin = 0.1 * g.diameter});
  const real t = settle(sim, g, 1e-5, 1.0);
  return {t, sim.particles().x[0][2] / g.radius()};
}
}  // namespace

TEST_CASE("a dropped grain settles on the plate at the default and at tiny time steps") {
  const GrainParams g;
  const real fall = std::sqrt(2 * 2 * g.diameter / standard_gravity);  // free fall to the plate, 20 ms
  for (const real dt : {checked_time_step(g, 0, 1.0), real(2e-7)}) {
    CAPTURE(dt);
    const auto [t, z] = drop_and_settle(dt);
    CHECK(t > fall);                     // it spent at least the fall
    CHECK(t < 1.0);                      // and came to rest before the limit
    CHECK(z == doctest::Approx(1.0).epsilon(0.02));  // resting on the plate, not in the air
  }
}

TEST_CASE("a rough base's pour reports its progress at each energy test, up to the time it settled") {
  const GrainParams g;
  const real dt = checked_time_step(g, 0, 1.0);
  std::vector<std::pair<std::uint64_t, real>> calls;
  make_rough_base(g, 4 * g.diameter, 4 * g.diameter, 7, dt,
                  [&](std::uint64_t steps, real t) { calls.push_back({steps, t}); });
  REQUIRE(calls.size() > 10);
  for (std::size_t k = 0; k < calls.size(); ++k) {
    CHECK(calls[k].first == (k + 1) * settle_test_steps(g.diameter, dt));  // every test, none skipped
    CHECK(calls[k].second == doctest::Approx(static_cast<double>(calls[k].first) * dt).epsilon(1e-9));
  }
  CHECK(calls.back().second < 1.0);  // it settled before the limit
}

TEST_CASE("the energy test interval: 200 steps at the paper's time steps, so their runs are unchanged") {
  const GrainParams g;
  const real dt = checked_time_step(g, 0, 1.0);
  // the paper's grains, at 5 % and 10 % of the Rayleigh time: the fixed 200 steps, so their runs
  // test at the same steps as they always did
  CHECK(settle_test_steps(g.diameter, dt) == 200);
  CHECK(settle_test_steps(g.diameter, dt / 2) == 200);
  CHECK_THROWS_AS(settle_test_steps(g.diameter, 0), ParameterError);  // no step: no interval
}

TEST_CASE("a rough base poured at a tiny time step covers the plate as at the default one") {
  const GrainParams g;
  const real l = 4 * g.diameter;
  const auto soft = make_rough_base(g, l, l, 7, checked_time_step(g, 0, 1.0));
  const auto tiny = make_rough_base(g, l, l, 7, 2e-7);
  CHECK(soft.coverage > 0.5);
  CHECK(tiny.coverage > 0.5);  // a test after 200 tiny steps found the pour at rest in the air: 0
  CHECK(tiny.coverage == doctest::Approx(soft.coverage).epsilon(0.15));
}
