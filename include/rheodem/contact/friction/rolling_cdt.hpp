#pragma once
// Rolling resistance as a constant directional torque: LIGGGHTS `rolling_friction cdt`
// (src/rolling_model_cdt.h; Ai et al. 2011 model A; shared/contact-models.md section 5).
//   w_r = w_i - w_j (w_i for a wall);  if |w_r| > 0:
//   M = mu_r (k_n d) R* w_r/|w_r|, then M -= (M.n) n (no torsion torque);  torque_i -= M, torque_j += M.
// Uses the elastic normal force k_n d (no damping). No history. It chatters when w_r changes sign:
// it dissipates but cannot hold a static torque.
#include <cmath>

#include "rheodem/contact/concepts.hpp"

namespace rheodem::contact::friction {

struct RollingCdt {
  static constexpr std::string_view keyword = "cdt";
  static constexpr std::size_t history_size = 0;
  static constexpr std::array<std::int8_t, 0> history_parity{};
  static constexpr bool uses_spin = true;

  struct Params {
    real mu_r;
  };
  Params mix(const Material&, const Material&, const PairProps& ab) const { return {ab.mu_r}; }

  void apply(const Params& p, const ContactGeometry& g, const NormalForce& nf, std::span<real>,
             PairForce& out) const {
    const real w_mag = g.omega_rel.norm();
    if (w_mag > 0.0) {
      Vec3 m = (p.mu_r * nf.fn_elastic * g.r_eff / w_mag) * g.omega_rel;
      m -= m.dot(g.n) * g.n;
      out.torque_i -= m;
      out.torque_j += m;
    }
  }
};

static_assert(FrictionModel<RollingCdt>);

}  // namespace rheodem::contact::friction
