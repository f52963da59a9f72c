#pragma once
// Linear spring-dashpot: LIGGGHTS `model hooke` (LIGGGHTS-PUBLIC 3.8.0 src/normal_model_hooke.h).
//   k_n = 16/15 sqrt(R*) Y* [15 m* V_c^2 / (16 sqrt(R*) Y*)]^{1/5}   (V_c: characteristic velocity)
//   k_t = k_n  (LIGGGHTS default; (2/7) k_n with kt_to_kn = true, `ktToKnUser on`)
//   gamma_n = sqrt(4 m* k_n ln^2 e / (ln^2 e + pi^2)),  gamma_t = gamma_n (tangential_damping on)
//   F_n = k_n d - gamma_n v_n
// With the contact ending when the overlap returns to zero, this gives the restitution e exactly
// (damped half-oscillation), which the tests check.
#include <cmath>
#include <numbers>

#include "rheodem/contact/concepts.hpp"

namespace rheodem::contact {

struct Hooke {
  static constexpr std::string_view keyword = "hooke";
  real characteristic_velocity = 1.0;  // V_c, m/s (LIGGGHTS characteristicVelocity, >= 1e-2 in SI)
  bool tangential_damping = true;
  bool kt_to_kn = false;

  struct Params {
    real y_eff;
    real log_e2;  // ln^2 e
  };

  Params mix(const Material& a, const Material& b, const PairProps& ab) const {
    require_range("characteristic_velocity", characteristic_velocity, 1e-2, INFINITY, false, true, "m/s");
    const real l = std::log(ab.restitution);
    return {rheodem::y_eff(a, b), l * l};
  }

  real stiffness(const Params& p, real m_eff, real r_eff) const {
    const real sqrt_r = std::sqrt(r_eff);
    const real vc = characteristic_velocity;
    return 16.0 / 15.0 * sqrt_r * p.y_eff * std::pow(15.0 * m_eff * vc * vc / (16.0 * sqrt_r * p.y_eff), 0.2);
  }
  real damping(const Params& p, real m_eff, real kn) const {
    return std::sqrt(4.0 * m_eff * kn * p.log_e2 / (p.log_e2 + std::numbers::pi * std::numbers::pi));
  }

  NormalForce normal(const Params& p, const ContactGeometry& g) const {
    NormalForce nf;
    nf.kn = stiffness(p, g.m_eff, g.r_eff);
    nf.kt = kt_to_kn ? 2.0 / 7.0 * nf.kn : nf.kn;
    nf.gamma_n = damping(p, g.m_eff, nf.kn);
    nf.gamma_t = tangential_damping ? nf.gamma_n : 0.0;
    nf.fn_elastic = nf.kn * g.overlap;
    nf.fn = nf.fn_elastic - nf.gamma_n * g.v_n;
    return nf;
  }

  // Damped half period pi / sqrt(k/m - (gamma/2m)^2); independent of v for a linear spring.
  real collision_time(const Params& p, real m_eff, real r_eff, real /*v*/) const {
    const real kn = stiffness(p, m_eff, r_eff);
    const real gn = damping(p, m_eff, kn);
    return std::numbers::pi / std::sqrt(kn / m_eff - (gn / (2.0 * m_eff)) * (gn / (2.0 * m_eff)));
  }
};

static_assert(ContactLaw<Hooke>);

}  // namespace rheodem::contact
