#pragma once
// Coulomb sliding friction with an incremental tangential spring: LIGGGHTS `tangential history`
// (src/tangential_model_history.h; shared/contact-models.md section 4).
// History: xi (3 reals), the accumulated tangential displacement of i relative to j at the contact;
// zeroed when the pair separates; sign flips when (i, j) is swapped.
// Each step:
//   1. xi += v_tr dt                 (only when the history may advance, i.e. not during setup)
//   2. xi -= (xi.n) n                (projection onto the tangent plane, no rescaling)
//   3. F_t = -k_t xi
//   4. if k_t|xi| > mu_s |F_n|: F_t *= mu_s|F_n| / (k_t|xi|), xi = -F_t/k_t, no dashpot (sliding)
//      else F_t -= gamma_t v_tr  (stick; |F_t| may exceed the cap for a step, as in LIGGGHTS)
//   5. torque_i = -c_i n x F_t, torque_j = -c_j n x F_t
#include <cmath>

#include "rheodem/contact/concepts.hpp"

namespace rheodem::contact::friction {

struct SlidingHistory {
  static constexpr std::string_view keyword = "history";
  static constexpr std::size_t history_size = 3;
  static constexpr std::array<std::int8_t, 3> history_parity{-1, -1, -1};
  static constexpr bool uses_spin = true;

  struct Params {
    real mu_s;
  };
  Params mix(const Material&, const Material&, const PairProps& ab) const { return {ab.mu_s}; }

  void apply(const Params& p, const ContactGeometry& g, const NormalForce& nf, std::span<real> hist,
             PairForce& out) const {
    Vec3 xi(hist[0], hist[1], hist[2]);
    if (g.update_history) {
      xi += g.v_tr * g.dt;
      xi -= xi.dot(g.n) * g.n;
    }
    const real xi_mag = xi.norm();
    Vec3 ft = -nf.kt * xi;
    const real ft_shear = nf.kt * xi_mag;
    const real ft_cap = p.mu_s * std::abs(nf.fn);
    if (ft_shear > ft_cap) {
      if (xi_mag != 0.0) {
        ft *= ft_cap / ft_shear;
        xi = -ft / nf.kt;
      } else {
        ft.setZero();
      }
    } else {
      ft -= nf.gamma_t * g.v_tr;
    }
    hist[0] = xi[0];
    hist[1] = xi[1];
    hist[2] = xi[2];
    const Vec3 nxf = g.n.cross(ft);
    out.force += ft;
    out.torque_i -= g.c_i * nxf;
    out.torque_j -= g.c_j * nxf;
  }
};

static_assert(FrictionModel<SlidingHistory>);

}  // namespace rheodem::contact::friction
