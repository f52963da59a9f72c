// The policy concepts accept a minimal user-written type and reject broken ones, so a change to
// a concept cannot slip past users; and a user law runs in the Simulator.
#include <doctest/doctest.h>

#include "rheodem/rheodem.hpp"

using namespace rheodem;
using namespace rheodem::contact;

namespace user {
// A linear spring without damping, written outside the library.
struct LinearSpring {
  static constexpr std::string_view keyword = "user_linear";
  struct Params {
    real k;
  };
  Params mix(const Material&, const Material&, const PairProps&) const { return {50.0}; }
  NormalForce normal(const Params& p, const ContactGeometry& g) const {
    return {p.k * g.overlap, p.k * g.overlap, p.k, p.k, 0.0, 0.0};
  }
  real collision_time(const Params& p, real m_eff, real, real) const { return M_PI * std::sqrt(m_eff / p.k); }
};
struct NoCollisionTime {  // broken: no collision_time
  static constexpr std::string_view keyword = "broken";
  struct Params {
    real k;
  };
  Params mix(const Material&, const Material&, const PairProps&) const { return {1}; }
  NormalForce normal(const Params&, const ContactGeometry&) const { return {}; }
};
struct FrictionWithoutParity {  // broken: no history_parity
  static constexpr std::size_t history_size = 1;
  static constexpr std::string_view keyword = "broken";
  struct Params {};
  Params mix(const Material&, const Material&, const PairProps&) const { return {}; }
  void apply(const Params&, const ContactGeometry&, const NormalForce&, std::span<real>, PairForce&) const {}
};
}  // namespace user

TEST_CASE("concepts accept minimal user types and reject broken ones") {
  CHECK(ContactLaw<user::LinearSpring>);
  CHECK_FALSE(ContactLaw<user::NoCollisionTime>);
  CHECK_FALSE(FrictionModel<user::FrictionWithoutParity>);
  CHECK(FrictionModel<friction::Stack<friction::SlidingHistory, friction::RollingEpsd>>);
  CHECK(friction::Stack<friction::SlidingHistory, friction::RollingEpsd>::history_size == 6);
  CHECK(boundary::Boundary<boundary::PeriodicXY>);
  CHECK(integrate::Integrator<integrate::VelocityVerlet>);
}

TEST_CASE("a user-written contact law runs in the Simulator: elastic bounce lasts pi sqrt(m*/k)") {
  ParticleStore s;
  s.add({.x = Vec3(-0.51e-3, 0, 0), .v = Vec3(0.05, 0, 0)});
  s.add({.x = Vec3(0.51e-3, 0, 0), .v = Vec3(-0.05, 0, 0)});
  Simulator<user::LinearSpring, friction::None, boundary::PeriodicXY> sim(
      std::move(s), MaterialTable(Material{}, PairProps{}), boundary::PeriodicXY(Vec3(-5e-3, -5e-3, 0), Vec3(5e-3, 5e-3, 0)),
      SimulatorOptions{.dt = 1e-7, .skin = 0.1e-3});
  double t_in = -1, t_out = -1;
  while (t_out < 0 && sim.time() < 0.01) {
    sim.step();
    const auto& p = sim.particles();
    const bool touching = (p.x[0] - p.x[1]).norm() < 1e-3;
    if (touching && t_in < 0) t_in = sim.time();
    if (!touching && t_in >= 0) t_out = sim.time();
  }
  const double m = sim.particles().mass[0];
  CHECK(std::abs((t_out - t_in) - M_PI * std::sqrt(m / 2 / 50.0)) < 2e-7);
  CHECK(std::abs(sim.particles().v[sim.index_of(0)][0] + 0.05) < 1e-4);  // elastic: velocity reversed
}
