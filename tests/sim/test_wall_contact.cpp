// A sphere on a flat frictional wall under gravity: sliding decelerates at mu_s g and turns into
// rolling at t* = 2 v0 / (7 mu_s g) with v = 5/7 v0; under cdt rolling resistance a rolling sphere
// decelerates at mu_r g / 1.4 and stops after s = 0.7 v0^2 / (mu_r g).
#include <doctest/doctest.h>

#include "rheodem/rheodem.hpp"
#include "support/approx.hpp"

using namespace rheodem;
using rheodem_test::rel;

namespace {
constexpr double R = 0.5e-3, g = 9.81;

template <class Friction>
auto sphere_on_wall(double mu_s, double mu_r, Vec3 v0, Vec3 w0, double dt) {
  ParticleStore s;
  // Start at the static Hertz overlap (mg = 4/3 Y* sqrt(R) d^{3/2}) so there is no bounce.
  const Material glass{1e6, 0.3, 2500};
  const double m = 4.0 / 3.0 * M_PI * R * R * R * 2500;
  const double y = y_eff(glass, glass);
  const double d_static = std::pow(m * g / (4.0 / 3.0 * y * std::sqrt(R)), 2.0 / 3.0);
  s.add({.x = Vec3(0, 0, R - d_static), .v = v0, .omega = w0, .radius = R});
  boundary::PeriodicXY b(Vec3(-5e-3, -5e-3, 0), Vec3(5e-3, 5e-3, 0));
  b.set_gravity(Vec3(0, 0, -g));
  b.add_wall({0.0, +1, 0});
  return Simulator<contact::Hertz, Friction, boundary::PeriodicXY>(
      std::move(s), MaterialTable(glass, PairProps{0.5, mu_s, mu_r, 0}), b, SimulatorOptions{.dt = dt, .skin = 0.1e-3});
}
}  // namespace

TEST_CASE("sliding sphere: deceleration mu_s g, rolling from t* = 2 v0/(7 mu_s g), final v = 5/7 v0") {
  const double mu = 0.5, v0 = 0.5, dt = 1e-6;
  auto sim = sphere_on_wall<contact::friction::SlidingHistory>(mu, 0, Vec3(v0, 0, 0), Vec3::Zero(), dt);
  const double t_star = 2 * v0 / (7 * mu * g);
  double v_half = 0, t_roll = -1;
  while (sim.time() < 2 * t_star) {
    sim.step();
    const auto& p = sim.particles();
    if (v_half == 0 && sim.time() >= 0.5 * t_star) v_half = p.v[0][0];
    const double slip = p.v[0][0] - R * p.omega[0][1];
    if (t_roll < 0 && slip < 0.02 * v0) t_roll = sim.time();
  }
  // Slip velocity v0 - 7/2 mu g t falls to 2 % of v0 at t = 0.98 t*.
  CHECK(v_half == rel(v0 - mu * g * 0.5 * t_star, 5e-3));
  CHECK(t_roll == rel(0.98 * t_star, 1e-2));
  CHECK(sim.particles().v[0][0] == rel(5.0 / 7.0 * v0, 5e-3));
}

TEST_CASE("cdt rolling resistance stops a rolling sphere at s = 0.7 v0^2/(mu_r g)") {
  using F = contact::friction::Stack<contact::friction::SlidingHistory, contact::friction::RollingCdt>;
  const double mu_r = 0.01, v0 = 0.05, dt = 2e-6;
  auto sim = sphere_on_wall<F>(0.5, mu_r, Vec3(v0, 0, 0), Vec3(0, v0 / R, 0), dt);
  const double x0 = sim.particles().x[0][0];
  const double s_expected = 0.7 * v0 * v0 / (mu_r * g);
  double v_mid = 0;
  const double t_stop = v0 * 1.4 / (mu_r * g);
  while (sim.particles().v[0][0] > 1e-3 * v0 && sim.time() < 2 * t_stop) {
    sim.step();
    if (v_mid == 0 && sim.time() >= 0.5 * t_stop) v_mid = sim.particles().v[0][0];
  }
  const auto& p = sim.particles();
  const double travelled = p.x[0][0] + p.image[0][0] * 10e-3 - x0;
  CHECK(v_mid == rel(0.5 * v0, 1e-2));
  CHECK(sim.time() == rel(t_stop, 1e-2));
  CHECK(travelled == rel(s_expected, 1e-2));
}

// Only grains within reach of a wall at the last rebuild are tested against it (the simulator
// skips the others); these cases fail if that choice goes stale.
TEST_CASE("a grain dropped from far above a wall (many rebuild intervals away) bounces off it") {
  const Material glass{1e6, 0.3, 2500};
  ParticleStore s;
  const double skin = 0.1e-3, v0 = 1.0, z0 = 100 * skin;  // 100 skins up: 5 lab-frame rebuild reaches
  s.add({.x = Vec3(0, 0, z0), .v = Vec3(0, 0, -v0), .radius = R});
  boundary::PeriodicXY b(Vec3(-5e-3, -5e-3, 0), Vec3(5e-3, 5e-3, 0));
  b.add_wall({0.0, +1, 0});
  Simulator<contact::Hertz, contact::friction::SlidingHistory, boundary::PeriodicXY> sim(
      std::move(s), MaterialTable(glass, PairProps{0.5, 0.5, 0, 0}), b, SimulatorOptions{.dt = 1e-6, .skin = skin});
  const double t_fall = (z0 - R) / v0;
  sim.run(static_cast<std::size_t>(1.3 * t_fall / 1e-6));  // the contact lasts ~0.1 t_fall
  CHECK(sim.rebuild_count() >= 4);
  // e = 0.5 from the damping (same restitution as the head-on case of test_impacts)
  CHECK(sim.particles().v[0][2] > 0.4 * v0);
  CHECK(sim.particles().v[0][2] < 0.6 * v0);
  CHECK(sim.particles().x[0][2] > R);
}

TEST_CASE("a wall added while a sphere rolls keeps the rolling contact's spring (bit-identical)") {
  // Rolling down a gentle slope (gravity tilted by 0.2 g, mu_s = 0.5): the contact point sticks
  // and the tangential spring carries 2/7 of the slope force, so a lost spring changes the run.
  const double dt = 1e-6;
  auto plain = sphere_on_wall<contact::friction::SlidingHistory>(0.5, 0, Vec3::Zero(), Vec3::Zero(), dt);
  auto lidded = sphere_on_wall<contact::friction::SlidingHistory>(0.5, 0, Vec3::Zero(), Vec3::Zero(), dt);
  for (auto* sim : {&plain, &lidded}) {
    sim->boundary().set_gravity(Vec3(0.2 * g, 0, -g));
    sim->run(3000);
  }
  REQUIRE(plain.particles().x[0] == lidded.particles().x[0]);
  lidded.boundary().add_wall({4e-3, -1, 0});  // a lid far above: never touched
  plain.run(20000);
  lidded.run(20000);
  CHECK(plain.particles().v[0][0] > 0.01);  // it rolls
  CHECK(plain.particles().x[0] == lidded.particles().x[0]);
  CHECK(plain.particles().v[0] == lidded.particles().v[0]);
  CHECK(plain.particles().omega[0] == lidded.particles().omega[0]);
}
