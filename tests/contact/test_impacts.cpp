// Head-on two-grain collisions against closed-form results: restitution and contact duration,
// for every normal law, with a mobile partner and with a glued (frozen) partner.
#include <doctest/doctest.h>

#include <cmath>

#include "rheodem/rheodem.hpp"
#include "rheodem/setup/incline.hpp"
#include "support/approx.hpp"

using rheodem_test::rel;

using namespace rheodem;

namespace {

struct ImpactResult {
  double restitution;   // separation speed / approach speed
  double contact_time;  // s, from first to last step with overlap
  double max_overlap;   // m
};

template <class Law>
ImpactResult head_on(Law law, double e, double v_approach, bool frozen_partner, double dt = 1e-7,
                     FrozenMass conv = FrozenMass::mobile_mass) {
  ParticleStore s;
  const double R = 0.5e-3;
  const double gap = 0.05e-3;
  if (frozen_partner) {
    s.add({.x = Vec3(-(R + gap / 2), 0, 0), .v = Vec3(v_approach, 0, 0), .radius = R});
    s.add({.x = Vec3(R + gap / 2, 0, 0), .radius = R, .frozen = true});
  } else {
    s.add({.x = Vec3(-(R + gap / 2), 0, 0), .v = Vec3(v_approach / 2, 0, 0), .radius = R});
    s.add({.x = Vec3(R + gap / 2, 0, 0), .v = Vec3(-v_approach / 2, 0, 0), .radius = R});
  }
  MaterialTable mats(Material{1e6, 0.3, 2500}, PairProps{e, 0.0, 0.0, 0.0});
  SimulatorOptions opt{.dt = dt, .skin = 0.1e-3, .frozen_mass = conv};
  Simulator<Law, contact::friction::None, boundary::PeriodicXY> sim(
      std::move(s), mats, boundary::PeriodicXY(Vec3(-5e-3, -5e-3, 0), Vec3(5e-3, 5e-3, 0)), opt, law);
  double t_first = -1, t_last = -1, max_overlap = 0;
  for (int n = 0; n < 200000; ++n) {
    sim.step();
    const auto& p = sim.particles();
    const std::uint32_t a = sim.index_of(0), b = sim.index_of(1);
    const double overlap = 2 * R - (p.x[b] - p.x[a]).norm();
    if (overlap > 0) {
      if (t_first < 0) t_first = sim.time();
      t_last = sim.time();
      max_overlap = std::max(max_overlap, overlap);
    } else if (t_first >= 0) {
      break;
    }
  }
  const auto& p = sim.particles();
  const double v_sep = p.v[sim.index_of(1)][0] - p.v[sim.index_of(0)][0];
  return {v_sep / v_approach, t_last - t_first + dt, max_overlap};
}

}  // namespace

TEST_CASE("Hooke head-on impact gives the requested restitution exactly and the damped half period") {
  for (double e : {0.3, 0.5, 0.9}) {
    for (bool frozen : {false, true}) {
      CAPTURE(e);
      CAPTURE(frozen);
      contact::Hooke law;
      law.characteristic_velocity = 1.0;
      const ImpactResult r = head_on(law, e, 1.0, frozen);
      // Linear spring-dashpot: e is exact up to the time discretisation (dt = 1e-7 s of ~3e-4 s).
      CHECK(r.restitution == rel(e, 2e-3));
      const double R = 0.5e-3, m = 4.0 / 3.0 * M_PI * R * R * R * 2500;
      const double m_eff = frozen ? m : m / 2;
      const auto p = law.mix(Material{1e6, 0.3, 2500}, Material{1e6, 0.3, 2500}, PairProps{e, 0, 0, 0});
      CHECK(r.contact_time == rel(law.collision_time(p, m_eff, R / 2, 1.0), 2e-3));
    }
  }
}

TEST_CASE("Hertz elastic head-on impact: e = 1 and the analytic Hertz contact time") {
  contact::Hertz law;
  for (double v : {0.1, 1.0}) {
    CAPTURE(v);
    const ImpactResult r = head_on(law, 1.0, v, false);
    CHECK(r.restitution == rel(1.0, 1e-4));
    const double R = 0.5e-3, m = 4.0 / 3.0 * M_PI * R * R * R * 2500;
    const auto p = law.mix(Material{1e6, 0.3, 2500}, Material{1e6, 0.3, 2500}, PairProps{1.0, 0, 0, 0});
    const double tc = law.collision_time(p, m / 2, R / 2, v);
    CHECK(r.contact_time == rel(tc, 3e-3));
    // Maximum overlap (5 m* v^2 / (4 K))^{2/5}
    const double K = 4.0 / 3.0 * p.y_eff * std::sqrt(R / 2);
    CHECK(r.max_overlap == rel(std::pow(5.0 * (m / 2) * v * v / (4 * K), 0.4), 1e-3));
  }
}

TEST_CASE("Hertz damped impact: restitution within the known accuracy of the Tsuji damping") {
  // For Hertz with gamma_n ~ sqrt(S_n m*) ~ overlap^{1/4}, e is independent of the impact speed,
  // and LIGGGHTS's 2 sqrt(5/6) beta calibration reproduces the requested e: measured within
  // 1e-4 at dt = 1e-7 s for e = 0.3, 0.5, 0.8 (bound 2e-3 leaves room for the time discretisation).
  contact::Hertz law;
  for (double e : {0.3, 0.5, 0.8}) {
    CAPTURE(e);
    const ImpactResult slow = head_on(law, e, 0.1, false);
    const ImpactResult fast = head_on(law, e, 2.0, false);
    CHECK(slow.restitution == rel(e, 2e-3));
    // velocity independence of e for Hertz + sqrt(S_n m) damping
    CHECK(slow.restitution == rel(fast.restitution, 2e-3));
  }
}

TEST_CASE("Frozen partner: m* is the mobile grain's mass (fix freeze) or m/2 (two_body option)") {
  contact::Hertz law;
  const double R = 0.5e-3, m = 4.0 / 3.0 * M_PI * R * R * R * 2500, v = 1.0;
  const auto p = law.mix(Material{1e6, 0.3, 2500}, Material{1e6, 0.3, 2500}, PairProps{1.0, 0, 0, 0});
  // Elastic: the partner is immovable, so the dynamics has the mobile mass whatever m* is.
  const ImpactResult elastic = head_on(law, 1.0, v, true, 1e-7, FrozenMass::mobile_mass);
  CHECK(elastic.contact_time == rel(law.collision_time(p, m, R / 2, v), 3e-3));
  CHECK(elastic.restitution == rel(1.0, 1e-4));
  // Damped: with m* = m the damping matches the true reduced mass and e comes out as requested;
  // with m* = m/2 the dashpot is sqrt(2) too weak, i.e. beta' = beta/sqrt(2), and the grain
  // rebounds with e' = exp(pi beta' / sqrt(1 - beta'^2)) (the damped-oscillator relation).
  const double e = 0.5;
  const ImpactResult freeze = head_on(law, e, v, true, 1e-7, FrozenMass::mobile_mass);
  const ImpactResult two_body = head_on(law, e, v, true, 1e-7, FrozenMass::two_body);
  CHECK(freeze.restitution == rel(e, 2e-3));
  const double b = beta_from_restitution(e) / std::sqrt(2.0);
  const double e_two_body = std::exp(M_PI * b / std::sqrt(1 - b * b));
  CHECK(two_body.restitution == rel(e_two_body, 5e-3));
}

TEST_CASE("at the incline's refusal limit, dt = 20 % of the Rayleigh time, a Hertz impact keeps its restitution within 8 %") {
  // the incline's grains and its fastest impacts (a fall through a 20 d layer plus 1 m/s);
  // examples/timestep_scan measures up to 5.4 % over contact phases (docs/timestep.md)
  contact::Hertz law;
  const setup::GrainParams g;
  const double dt = setup::time_step_limit(g, 1.63).refusal;
  for (double e : {1.0, 0.5}) {
    CAPTURE(e);
    const ImpactResult r = head_on(law, e, 1.63, false, dt);
    CHECK(r.restitution == rel(e, 0.08));
  }
}
