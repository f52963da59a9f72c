// A contact law of one's own: a linear spring of given stiffness k_n with the viscous damping
// that gives a chosen restitution e (the Cundall-Strack spring-dashpot). The ContactLaw concept
// (rheodem/contact/concepts.hpp) asks for a keyword, per-pair parameters mixed from the
// materials, the normal force at a contact and a collision time; the Simulator then runs the law
// with any friction stage, boundary and integrator, on any number of threads.
// The program collides two grains head-on and compares the rebound with the closed form: for
// F = k_n d - gamma_n v_n the contact lasts pi / omega_d and the velocity reverses by exactly e.
// It exits with 1 when they differ by more than the time-step error allows.
#include <cmath>
#include <cstdio>
#include <numbers>

#include "rheodem/rheodem.hpp"

using namespace rheodem;

struct LinearSpring {
  static constexpr std::string_view keyword = "linear_spring";
  real k_n = 50.0;  // N/m

  struct Params {
    real log_e;  // ln e of the pair
  };
  Params mix(const Material&, const Material&, const PairProps& ab) const { return {std::log(ab.restitution)}; }

  // gamma_n = 2 sqrt(m* k_n) (-ln e) / sqrt(ln^2 e + pi^2): a damping ratio that gives e.
  real damping(const Params& p, real m_eff) const {
    return 2.0 * std::sqrt(m_eff * k_n) * -p.log_e / std::sqrt(p.log_e * p.log_e + std::numbers::pi * std::numbers::pi);
  }
  contact::NormalForce normal(const Params& p, const contact::ContactGeometry& g) const {
    contact::NormalForce nf;
    nf.kn = k_n;
    nf.kt = k_n;
    nf.gamma_n = damping(p, g.m_eff);
    nf.gamma_t = 0.0;
    nf.fn_elastic = k_n * g.overlap;
    nf.fn = nf.fn_elastic - nf.gamma_n * g.v_n;
    return nf;
  }
  // The damped half period pi / omega_d.
  real collision_time(const Params& p, real m_eff, real /*r_eff*/, real /*v*/) const {
    const real w0 = std::sqrt(k_n / m_eff), zeta = damping(p, m_eff) / (2.0 * std::sqrt(m_eff * k_n));
    return std::numbers::pi / (w0 * std::sqrt(1.0 - zeta * zeta));
  }
};
static_assert(contact::ContactLaw<LinearSpring>);

int main() {
  const real e = 0.6, v0 = 0.2;  // restitution, approach speed of each grain (m/s)
  ParticleStore s;  // two grains of d = 1 mm, 0.1 mm apart, approaching head-on
  s.add({.x = Vec3(-0.55e-3, 0, 0), .v = Vec3(v0, 0, 0)});
  s.add({.x = Vec3(0.55e-3, 0, 0), .v = Vec3(-v0, 0, 0)});
  const MaterialTable materials(Material{1e6, 0.3, 2500}, PairProps{e, 0.5, 0.0, 0});
  const real m = s.mass[0];
  const LinearSpring law;
  const real t_c = law.collision_time({std::log(e)}, 0.5 * m, 0.25e-3, v0);
  Simulator<LinearSpring, contact::friction::None, boundary::PeriodicXY> sim(
      std::move(s), materials, boundary::PeriodicXY(Vec3(-5e-3, -5e-3, 0), Vec3(5e-3, 5e-3, 0)),
      SimulatorOptions{.dt = t_c / 1000, .skin = 0.1e-3}, law);
  sim.run(static_cast<std::size_t>(std::ceil((0.1e-3 / (2 * v0) + 2 * t_c) / sim.options().dt)));
  const auto& p = sim.particles();
  const real rebound = (p.v[sim.index_of(1)][0] - p.v[sim.index_of(0)][0]) / (2 * v0);
  std::printf("linear spring k_n = %g N/m, contact time %.4g s: restitution %.5f (closed form %.5f)\n", law.k_n, t_c,
              rebound, e);
  return std::abs(rebound - e) < 1e-3 ? 0 : 1;  // the time-step error at dt = t_c / 1000 is a few 1e-4
}
