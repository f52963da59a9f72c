#pragma once
// Coulomb friction on a tangential spring-dashpot whose whole force is capped at mu_s F_n:
// the friction of the consistent composition (sim/presets.hpp). Against SlidingHistory (LIGGGHTS
// `tangential history`) it differs in three ways, each a template or member option:
//   - the cap holds in both branches: |F_t| <= mu_s max(F_n, 0), dashpot included, so no step
//     exceeds Coulomb's bound and no friction acts while F_n <= 0;
//   - the lever arm is a template parameter (contact/lever_arm.hpp; R by default);
//   - the spring is incremental or total (TangentialSpring): k_t comes from the law
//     (8 G* a for Hertz, Mindlin's no-slip stiffness) and multiplies either each increment of
//     tangential displacement (dF_s = -k_t(d) v_tr dt, Mindlin's incremental form, history = F_s)
//     or the total displacement (F_s = -k_t(d) xi, LIGGGHTS's form, history = xi).
// Each step (incremental; the total form keeps xi and F_s = -k_t xi instead):
//   1. F_s is projected onto the tangent plane and given back its length, then F_s += -k_t v_tr dt
//   2. F_t = F_s - gamma_t v_tr
//   3. if |F_t| > mu_s max(F_n, 0): F_t *= cap/|F_t| and F_s = F_t (the spring holds the sliding force)
//   4. torque_i = -c_i n x F_t, torque_j = -c_j n x F_t
// History (3 reals) flips sign when (i, j) is swapped, and is zeroed when the pair separates.
#include <cmath>

#include "rheodem/contact/concepts.hpp"
#include "rheodem/contact/lever_arm.hpp"

namespace rheodem::contact::friction {

enum class TangentialSpring : std::uint8_t { incremental, total };

template <LeverArm Lever = LeverArm::radius, TangentialSpring Spring = TangentialSpring::incremental>
struct SlidingCapped {
  static constexpr std::string_view keyword = "history/capped";
  static constexpr std::size_t history_size = 3;
  static constexpr std::array<std::int8_t, 3> history_parity{-1, -1, -1};
  static constexpr LeverArm lever_arm = Lever;

  struct Params {
    real mu_s;
  };
  Params mix(const Material&, const Material&, const PairProps& ab) const { return {ab.mu_s}; }

  void apply(const Params& p, const ContactGeometry& g, const NormalForce& nf, std::span<real> hist,
             PairForce& out) const {
    Vec3 h(hist[0], hist[1], hist[2]);  // F_s (incremental) or xi (total)
    if (g.update_history) {
      const real len = h.norm();
      h -= h.dot(g.n) * g.n;  // the stored part turns with the tangent plane, keeping its length
      const real turned = h.norm();
      if (turned > 0.0) h *= len / turned;
      h += (Spring == TangentialSpring::incremental ? -nf.kt : 1.0) * g.dt * g.v_tr;  // (v_tr is tangential)
    }
    const Vec3 fs = Spring == TangentialSpring::incremental ? h : Vec3(-nf.kt * h);
    Vec3 ft = fs - nf.gamma_t * g.v_tr;
    const real cap = p.mu_s * std::max(nf.fn, 0.0);
    const real ft_mag = ft.norm();
    if (ft_mag > cap) {
      ft *= ft_mag > 0.0 ? cap / ft_mag : 0.0;
      if constexpr (Spring == TangentialSpring::incremental)
        h = ft;
      else
        h = nf.kt > 0.0 ? Vec3(-ft / nf.kt) : Vec3::Zero();
    }
    hist[0] = h[0];
    hist[1] = h[1];
    hist[2] = h[2];
    out.add_tangential(ft, g.n, g.c_i, g.c_j);
  }
};

static_assert(FrictionModel<SlidingCapped<>>);
static_assert(FrictionModel<SlidingCapped<LeverArm::reduced, TangentialSpring::total>>);

}  // namespace rheodem::contact::friction
