#pragma once
// Elastic-plastic spring-dashpot rolling resistance: LIGGGHTS `rolling_friction epsd`
// (LIGGGHTS-PUBLIC 3.8.0 src/rolling_model_epsd.h; Ai et al. 2011 model C).
// History: M_k (3 reals), the spring torque; zeroed at separation; not rotated with the contact;
// sign flips when (i, j) is swapped.
//   w_t = w_r - (w_r.n) n,  k_r = 2.25 k_n mu_r^2 R*^2
//   M = M_k + k_r w_t dt;  M_max = mu_r R* |F_n|
//   if |M| > M_max: M *= M_max/|M|, M_k = M (no dashpot)
//   else M_k = M; M += C_r w_t with C_r = eta_r 2 sqrt(I_r k_r),
//        I_r = 1.4 (m_i R_i^2)(m_j R_j^2)/(m_i R_i^2 + m_j R_j^2)   (1.4 m_i R_i^2 for a wall)
//   torque_i -= M, torque_j += M
#include <cmath>

#include "rheodem/contact/concepts.hpp"

namespace rheodem::contact::friction {

struct RollingEpsd {
  static constexpr std::string_view keyword = "epsd";
  static constexpr std::size_t history_size = 3;
  static constexpr std::array<std::int8_t, 3> history_parity{-1, -1, -1};

  struct Params {
    real mu_r;
    real eta_r;
  };
  Params mix(const Material&, const Material&, const PairProps& ab) const { return {ab.mu_r, ab.eta_r}; }

  void apply(const Params& p, const ContactGeometry& g, const NormalForce& nf, std::span<real> hist,
             PairForce& out) const {
    const Vec3 w_t = g.omega_rel - g.omega_rel.dot(g.n) * g.n;
    const real kr = 2.25 * nf.kn * p.mu_r * p.mu_r * g.r_eff * g.r_eff;
    Vec3 m = Vec3(hist[0], hist[1], hist[2]);
    if (g.update_history) m += (g.dt * kr) * w_t;
    const real m_mag = m.norm();
    const real m_max = std::abs(nf.fn) * g.r_eff * p.mu_r;
    if (m_mag > m_max) {
      m *= m_max / m_mag;
      hist[0] = m[0];
      hist[1] = m[1];
      hist[2] = m[2];
    } else {
      hist[0] = m[0];
      hist[1] = m[1];
      hist[2] = m[2];
      const real ii = g.m_i * g.r_i * g.r_i;
      const real ij = g.m_j * g.r_j * g.r_j;
      const real r_inertia = g.is_wall ? 1.4 * ii : 1.4 * ii * ij / (ii + ij);
      m += (p.eta_r * 2.0 * std::sqrt(r_inertia * kr)) * w_t;
    }
    out.torque_i -= m;
    out.torque_j += m;
  }
};

static_assert(FrictionModel<RollingEpsd>);

}  // namespace rheodem::contact::friction
