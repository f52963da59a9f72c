#pragma once
// The scaling model of the paper (Dumont et al., "Microscopic foundation of the mu(I) rheology"):
// clusters of N_c ~ 1/(phi_c - phi) grains, random-walk shaped, of size l_c ~ d N_c^nu with
// nu = 0.5 .. 0.6; an effective temperature k T ~ m delta v^2 with delta v ~ l_c gammadot; the
// hard-sphere equation of state near jamming, P d^3 / (k T) = phi_J / (phi_J - phi), phi_J = phi_c.
// It predicts the exponents
//   phi_c - phi ~ I^alpha,  alpha = 2 / (2 nu + 1)          (Fig. 1d; 0.909 .. 1)
//   l_c / d     ~ I^-beta,  beta  = 2 nu / (2 nu + 1)        (Fig. 2a; 0.5 .. 0.545)
//   mu - mu_c   ~ I^gamma,  gamma = 2 - 3 beta = (2 - 2 nu) / (2 nu + 1)   (Fig. 1c; 0.364 .. 0.5)
// (the last from the power balance W_d ~ rho_p phi g (H - z) d^3 (theta - theta_c) gammadot
//  = W_c ~ m delta v^2 / tau, tau ~ d / (l_c gammadot); valid for collisional, i.e. frictionless,
//  dissipation), and the correlation time tau = 0.26 d / (l_c gammadot) (Fig. 2d).
// All "~" relations are scalings: the power functions below carry no prefactor (set to 1).
// check_scaling_exponents() compares measured exponents with the predicted ranges and gives the
// nu interval each measurement allows.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string_view>

#include "rheodem/analysis/fit.hpp"
#include "rheodem/core/error.hpp"

namespace rheodem::analysis {

constexpr real alpha_of_nu(real nu) { return 2.0 / (2.0 * nu + 1.0); }
constexpr real beta_of_nu(real nu) { return 2.0 * nu / (2.0 * nu + 1.0); }
constexpr real gamma_of_nu(real nu) { return 2.0 - 3.0 * beta_of_nu(nu); }

// Inverses (each map is monotonic for nu >= 0); +inf where the exponent is out of the image.
inline real nu_of_alpha(real alpha) { return alpha > 0 ? 1.0 / alpha - 0.5 : INFINITY; }
inline real nu_of_beta(real beta) { return beta < 1 ? beta / (2.0 * (1.0 - beta)) : INFINITY; }
inline real nu_of_gamma(real gamma) { return gamma > -1 ? (2.0 - gamma) / (2.0 * (gamma + 1.0)) : INFINITY; }

// Hard-sphere fluid near jamming: P d^3 / (k T) = phi_J / (phi_J - phi), for 0 <= phi < phi_J.
inline real hard_sphere_reduced_pressure(real phi, real phi_j) {
  require_range("hard-sphere EOS phi_J", phi_j, 0, 1, true);
  require_range("hard-sphere EOS phi", phi, 0, phi_j, false, true);
  return phi_j / (phi_j - phi);
}
// The same as a pressure, Pa, for a temperature k T (J) and diameter d (m).
inline real hard_sphere_pressure(real phi, real phi_j, real kT, real d) {
  require_positive("hard-sphere EOS kT", kT, "J");
  require_positive("hard-sphere EOS d", d, "m");
  return hard_sphere_reduced_pressure(phi, phi_j) * kT / (d * d * d);
}

// tau = prefactor d / (l_c gammadot), s; lc_over_d = l_c / d, gammadot in 1/s. Paper: 0.26.
inline real predicted_correlation_time(real lc_over_d, real gammadot, real prefactor = 0.26) {
  require_positive("predicted tau l_c/d", lc_over_d);
  require_positive("predicted tau gammadot", std::abs(gammadot), "1/s");
  return prefactor / (lc_over_d * std::abs(gammadot));
}

// Driving power on a grain at depth H - z: rho_p phi g (H - z) d^3 (theta - theta_c) gammadot, W.
inline real driving_power(real rho_p, real phi, real g, real depth, real d, real theta, real theta_c, real gammadot) {
  return rho_p * phi * g * depth * d * d * d * (theta - theta_c) * gammadot;
}
// Power dissipated by collisions: m delta v^2 / tau, W.
inline real collisional_power(real m, real dv2, real tau) {
  require_positive("collisional power tau", tau, "s");
  return m * dv2 / tau;
}
// W_d / W_c: of order one (the same for every z and theta) if the balance holds.
inline real power_balance_ratio(real driving, real collisional) { return driving / collisional; }
// The shear rate the balance predicts, gammadot ~ [g phi (H - z) / d^2]^1/2 (theta - theta_c)^(1/(2 - 3 beta)).
inline real predicted_shear_rate(real g, real phi, real depth, real d, real theta, real theta_c, real beta) {
  require_range("predicted shear rate beta", beta, -INFINITY, 2.0 / 3.0, false, true);
  return std::sqrt(g * phi * depth / (d * d)) * std::pow(std::max(theta - theta_c, 0.0), 1.0 / (2.0 - 3.0 * beta));
}

// ---------------------------------------------------------------------------------------------
enum class ScalingExponent { alpha, beta, gamma };

struct ExponentCheck {
  ScalingExponent which = ScalingExponent::alpha;
  std::string_view name;
  Estimate measured;                  // NaN value: not measured (skipped)
  real predicted_lo = 0, predicted_hi = 0;  // over nu in [model nu_lo, nu_hi]
  bool measured_given = false;
  bool agrees = false;  // [v - n e, v + n e] meets [predicted_lo, predicted_hi]
  real nu_lo = std::numeric_limits<real>::quiet_NaN();  // nu >= 0 whose prediction lies in v +- n e
  real nu_hi = std::numeric_limits<real>::quiet_NaN();  // (+inf when unbounded); NaN: no such nu
};

struct ScalingCheck {
  std::array<ExponentCheck, 3> exponents;  // alpha, beta, gamma
  real nu_lo = std::numeric_limits<real>::quiet_NaN();  // intersection of the measured exponents'
  real nu_hi = std::numeric_limits<real>::quiet_NaN();  // nu intervals; NaN if empty
  bool consistent = false;  // that intersection is non-empty
};

// n_sigma = 1: "within the error bar". Errors must be >= 0 (0: the exact value).
inline ScalingCheck check_scaling_exponents(const Estimate& alpha, const Estimate& beta, const Estimate& gamma,
                                            real model_nu_lo = 0.5, real model_nu_hi = 0.6, real n_sigma = 1.0) {
  require_range("scaling model nu_lo", model_nu_lo, 0, INFINITY);
  require_range("scaling model nu_hi", model_nu_hi, model_nu_lo, INFINITY);
  require_range("scaling check n_sigma", n_sigma, 0, INFINITY);
  ScalingCheck out;
  const Estimate measured[3] = {alpha, beta, gamma};
  constexpr std::string_view names[3] = {"alpha", "beta", "gamma"};
  real (*const of_nu[3])(real) = {[](real v) { return alpha_of_nu(v); }, [](real v) { return beta_of_nu(v); },
                                  [](real v) { return gamma_of_nu(v); }};
  real (*const nu_of[3])(real) = {nu_of_alpha, nu_of_beta, nu_of_gamma};
  real lo_all = 0, hi_all = INFINITY;
  bool any = false;
  for (int k = 0; k < 3; ++k) {
    ExponentCheck& c = out.exponents[static_cast<std::size_t>(k)];
    c.which = static_cast<ScalingExponent>(k);
    c.name = names[k];
    c.measured = measured[k];
    const real p1 = of_nu[k](model_nu_lo), p2 = of_nu[k](model_nu_hi);
    c.predicted_lo = std::min(p1, p2);
    c.predicted_hi = std::max(p1, p2);
    c.measured_given = std::isfinite(c.measured.value);
    if (!c.measured_given) continue;
    const real e = std::isfinite(c.measured.error) ? std::abs(c.measured.error) * n_sigma : 0.0;
    const real m_lo = c.measured.value - e, m_hi = c.measured.value + e;
    c.agrees = m_hi >= c.predicted_lo && m_lo <= c.predicted_hi;
    // Monotonic maps: the nu interval is spanned by the images of the two ends; nu >= 0.
    const real n1 = nu_of[k](m_lo), n2 = nu_of[k](m_hi);
    const real lo = std::max(std::min(n1, n2), 0.0), hi = std::max(n1, n2);
    if (hi >= lo) {
      c.nu_lo = lo;
      c.nu_hi = hi;
    }
    any = true;
    if (std::isnan(c.nu_lo)) {  // no nu fits this exponent: the intersection is empty
      lo_all = INFINITY;
      hi_all = -INFINITY;
    } else {
      lo_all = std::max(lo_all, c.nu_lo);
      hi_all = std::min(hi_all, c.nu_hi);
    }
  }
  if (any && hi_all >= lo_all) {
    out.nu_lo = lo_all;
    out.nu_hi = hi_all;
    out.consistent = true;
  }
  return out;
}

}  // namespace rheodem::analysis
