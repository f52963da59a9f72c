// Scaling model of the paper against hand values: the exponents at nu = 0.5 and 0.6, their
// inverses, the hard-sphere EOS, the predicted correlation time and power balance, and the
// exponent check on the paper's own measured exponents.
#include <doctest/doctest.h>

#include <cmath>

#include "rheodem/analysis/scaling_model.hpp"
#include "support/approx.hpp"

using rheodem_test::rel;
using namespace rheodem;
using namespace rheodem::analysis;

TEST_CASE("scaling exponents at the ends of nu = 0.5 .. 0.6 (hand values)") {
  CHECK(alpha_of_nu(0.5) == rel(1.0, 1e-14));
  CHECK(beta_of_nu(0.5) == rel(0.5, 1e-14));
  CHECK(gamma_of_nu(0.5) == rel(0.5, 1e-14));
  CHECK(alpha_of_nu(0.6) == rel(2.0 / 2.2, 1e-14));  // 0.90909...
  CHECK(beta_of_nu(0.6) == rel(1.2 / 2.2, 1e-14));   // 0.54545...
  CHECK(gamma_of_nu(0.6) == rel(0.8 / 2.2, 1e-14));  // 0.36363...
  CHECK(alpha_of_nu(0.6) == rel(0.909090909, 1e-8));
  CHECK(beta_of_nu(0.6) == rel(0.545454545, 1e-8));
  CHECK(gamma_of_nu(0.6) == rel(0.363636364, 1e-8));
  static_assert(alpha_of_nu(0.5) == 1.0);  // constexpr: usable in tables
  for (double nu : {0.0, 0.3, 0.5, 0.55, 0.6, 1.0, 2.0}) {
    CHECK(nu_of_alpha(alpha_of_nu(nu)) == doctest::Approx(nu).epsilon(1e-12));
    CHECK(nu_of_beta(beta_of_nu(nu)) == doctest::Approx(nu).epsilon(1e-12));
    CHECK(nu_of_gamma(gamma_of_nu(nu)) == doctest::Approx(nu).epsilon(1e-12));
    CHECK(gamma_of_nu(nu) == doctest::Approx((2 - 2 * nu) / (2 * nu + 1)).epsilon(1e-12));  // 0 at nu = 1
  }
}

TEST_CASE("hard-sphere EOS, predicted tau and the power balance") {
  CHECK(hard_sphere_reduced_pressure(0.0, 0.64) == rel(1.0, 1e-14));
  CHECK(hard_sphere_reduced_pressure(0.6, 0.64) == rel(16.0, 1e-12));  // 0.64 / 0.04
  CHECK(hard_sphere_pressure(0.6, 0.64, 2e-9, 1e-3) == rel(16.0 * 2e-9 / 1e-9, 1e-12));
  CHECK_THROWS_AS(hard_sphere_reduced_pressure(0.64, 0.64), ParameterError);
  CHECK_THROWS_AS(hard_sphere_reduced_pressure(0.7, 0.64), ParameterError);

  // Fig. 2d: tau = 0.26 d / (l_c gammadot), l_c / d = 0.25 (1 + 1.5 / I^0.52).
  const double inertial = 0.1, gammadot = 20.0;
  const double lc = 0.25 * (1 + 1.5 / std::pow(inertial, 0.52));
  CHECK(predicted_correlation_time(lc, gammadot) == rel(0.26 / (lc * gammadot), 1e-14));
  CHECK(predicted_correlation_time(2.0, -10.0, 1.0) == rel(0.05, 1e-14));  // sign of gammadot irrelevant
  CHECK_THROWS_AS(predicted_correlation_time(0.0, 1.0), ParameterError);

  // W_d = rho phi g (H - z) d^3 (theta - theta_c) gammadot; W_c = m dv^2 / tau.
  const double wd = driving_power(2500, 0.6, 9.81, 0.02, 1e-3, 0.42, 0.40, 20.0);
  CHECK(wd == rel(2500 * 0.6 * 9.81 * 0.02 * 1e-9 * 0.02 * 20.0, 1e-12));
  const double wc = collisional_power(1.3e-6, 1e-4, 1e-3);
  CHECK(wc == rel(1.3e-7, 1e-12));
  CHECK(power_balance_ratio(wd, wc) == rel(wd / wc, 1e-14));
  // gammadot ~ [g phi (H - z) / d^2]^1/2 (theta - theta_c)^(1/(2 - 3 beta)); beta = 0.5: exponent 2.
  CHECK(predicted_shear_rate(9.81, 0.6, 0.02, 1e-3, 0.5, 0.4, 0.5) ==
        rel(std::sqrt(9.81 * 0.6 * 0.02 / 1e-6) * 0.01, 1e-12));
}

TEST_CASE("exponent check on the paper's measured exponents") {
  // Frictionless: beta = 0.52 +- 0.01 (Fig. 2a), gamma = 0.40 +- 0.01 (Fig. 1c), alpha = 0.73 +- 0.34 (Fig. 1d).
  const ScalingCheck c = check_scaling_exponents({0.73, 0.34}, {0.52, 0.01}, {0.40, 0.01});
  const ExponentCheck& a = c.exponents[0];
  const ExponentCheck& b = c.exponents[1];
  const ExponentCheck& g = c.exponents[2];
  CHECK(a.name == "alpha");
  CHECK(a.predicted_lo == rel(2.0 / 2.2, 1e-12));
  CHECK(a.predicted_hi == rel(1.0, 1e-12));
  CHECK(b.predicted_lo == rel(0.5, 1e-12));
  CHECK(b.predicted_hi == rel(1.2 / 2.2, 1e-12));
  CHECK(g.predicted_lo == rel(0.8 / 2.2, 1e-12));
  CHECK(g.predicted_hi == rel(0.5, 1e-12));
  CHECK(a.agrees);  // 0.73 + 0.34 = 1.07 reaches the range
  CHECK(b.agrees);
  CHECK(g.agrees);
  // nu from beta in [0.51, 0.53]: beta / (2 (1 - beta)).
  CHECK(b.nu_lo == rel(0.51 / 0.98, 1e-12));
  CHECK(b.nu_hi == rel(0.53 / 0.94, 1e-12));
  // nu from gamma in [0.39, 0.41]: (2 - gamma) / (2 (gamma + 1)), decreasing.
  CHECK(g.nu_lo == rel(1.59 / 2.82, 1e-12));
  CHECK(g.nu_hi == rel(1.61 / 2.78, 1e-12));
  // nu from alpha in [0.39, 1.07]: 1 / alpha - 1/2.
  CHECK(a.nu_lo == rel(1 / 1.07 - 0.5, 1e-12));
  CHECK(a.nu_hi == rel(1 / 0.39 - 0.5, 1e-12));

  // Frictional: alpha = 0.89 +- 0.10 agrees, gamma = 0.95 +- 0.01 does not (friction adds dissipation).
  const ScalingCheck f = check_scaling_exponents({0.89, 0.10}, {0.52, 0.01}, {0.95, 0.01});
  CHECK(f.exponents[0].agrees);
  CHECK(f.exponents[0].nu_lo == rel(1 / 0.99 - 0.5, 1e-12));
  CHECK_FALSE(f.exponents[2].agrees);
  CHECK(f.exponents[2].nu_hi == rel(1.06 / 3.88, 1e-12));  // nu ~ 0.27, far below 0.5
  CHECK_FALSE(f.consistent);                                // beta and gamma want different nu

  // Overlapping intervals: the intersection is reported.
  const ScalingCheck o = check_scaling_exponents({0.89, 0.10}, {0.52, 0.02}, {0.40, 0.01});
  CHECK(o.consistent);
  CHECK(o.nu_lo == rel(1.59 / 2.82, 1e-12));  // gamma's lower end
  CHECK(o.nu_hi == rel(1.61 / 2.78, 1e-12));  // gamma's upper end (beta's, 0.54 / 0.92, is above)

  // Not measured: skipped, and does not constrain nu.
  const double nan = std::nan("");
  const ScalingCheck s = check_scaling_exponents({nan, nan}, {0.52, 0.01}, {nan, nan});
  CHECK_FALSE(s.exponents[0].measured_given);
  CHECK(s.consistent);
  CHECK(s.nu_lo == rel(0.51 / 0.98, 1e-12));
  // Two error bars: wider agreement.
  CHECK_FALSE(check_scaling_exponents({nan, nan}, {0.57, 0.01}, {nan, nan}).exponents[1].agrees);
  CHECK(check_scaling_exponents({nan, nan}, {0.57, 0.01}, {nan, nan}, 0.5, 0.6, 3.0).exponents[1].agrees);
}
