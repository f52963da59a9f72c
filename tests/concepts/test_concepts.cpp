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
// A boundary written outside the library: periodic in x and y (10 mm), gravity along -z, and a
// floor at z = 0 given by walls() alone.
struct Floor {
  static constexpr real L = 10e-3;
  std::vector<boundary::FlatWall> floor{{0.0, +1, 0}};
  void min_image(Vec3& d) const {
    for (int k = 0; k < 2; ++k) d[k] -= L * std::round(d[k] / L);
  }
  void wrap(ParticleStore& s) const {
    for (std::size_t i = 0; i < s.size(); ++i)
      for (int k = 0; k < 2; ++k) {
        const real n = std::floor(s.x[i][k] / L);
        s.x[i][k] -= n * L;
        s.image[i][k] += static_cast<int>(n);
      }
  }
  void add_body_forces(ParticleStore& s, real) const {
    for (std::size_t i = 0; i < s.n_mobile(); ++i) s.force[i][2] -= 9.81 * s.mass[i];
  }
  boundary::Box domain() const { return {Vec3::Zero(), Vec3(L, L, 0), {true, true, false}}; }
  const std::vector<boundary::FlatWall>& walls() const { return floor; }
};
struct WallWithoutVelocity {  // broken: no velocity(x)
  std::uint32_t type = 0;
  real distance(const Vec3& x) const { return x[2]; }
  Vec3 normal(const Vec3&) const { return Vec3(0, 0, 1); }
};
struct BrokenFloor : Floor {
  std::vector<WallWithoutVelocity> bad{{}};
  const std::vector<WallWithoutVelocity>& walls() const { return bad; }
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
  // a boundary has walls as soon as it has walls(); they must then be valid walls (the
  // simulator refuses to compile with invalid ones rather than ignore them)
  CHECK(boundary::HasWalls<user::Floor>);
  CHECK(boundary::ValidWalls<user::Floor>);
  CHECK_FALSE(boundary::Wall<user::WallWithoutVelocity>);
  CHECK(boundary::HasWalls<user::BrokenFloor>);
  CHECK_FALSE(boundary::ValidWalls<user::BrokenFloor>);
}

TEST_CASE("a user-written boundary's walls act: a grain dropped on its floor bounces and never passes it") {
  ParticleStore s;
  s.add({.x = Vec3(5e-3, 5e-3, 2e-3)});
  presets::FrictionalFriction fr;
  Simulator<Hertz, presets::FrictionalFriction, user::Floor> sim(
      std::move(s), MaterialTable(Material{}, PairProps{0.5, 0.5, 0.01, 0}), user::Floor{},
      SimulatorOptions{.dt = 2e-6, .skin = 0.1e-3}, Hertz{}, fr);
  real lowest = INFINITY, vz_max = -INFINITY;
  sim.run(40000, [&](const auto& m) {  // 0.08 s: falls 1.5 mm in 0.017 s, bounces
    lowest = std::min(lowest, m.particles().x[0][2]);
    if (m.time() > 0.02) vz_max = std::max(vz_max, m.particles().v[0][2]);
  });
  CHECK(lowest > 0.4e-3);   // the floor held it (radius 0.5 mm, small overlap)
  CHECK(lowest < 0.5e-3);   // and it touched the floor
  CHECK(vz_max > 0.05);     // and came back up (impact at about 0.17 m/s, e = 0.5)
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
