// Least-squares fits on synthetic data with known parameters: exact data are recovered to
// rounding; noisy data within 3 stated sigma, and over many seeds the pulls
// (estimate - truth) / sigma have an rms near 1 (the stated sigma are neither too small nor too big).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "rheodem/analysis/fit.hpp"
#include "support/approx.hpp"

using rheodem_test::rel;
using namespace rheodem;
using namespace rheodem::analysis;

namespace {

std::vector<double> log_spaced(double lo, double hi, int n) {
  std::vector<double> x(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) x[static_cast<std::size_t>(k)] = lo * std::pow(hi / lo, k / double(n - 1));
  return x;
}

// Accumulates pulls of one parameter over seeds.
struct Pulls {
  double sum2 = 0, max_abs = 0;
  int n = 0;
  void add(double est, double truth, double sigma) {
    const double p = (est - truth) / sigma;
    sum2 += p * p;
    max_abs = std::max(max_abs, std::abs(p));
    ++n;
  }
  double rms() const { return std::sqrt(sum2 / n); }
};

}  // namespace

TEST_CASE("linear and proportional fits: exact data, errors against the closed form") {
  const std::vector<double> x = {0, 1, 2, 3, 4, 5};
  std::vector<double> y;
  for (double xi : x) y.push_back(1.5 - 0.25 * xi);
  const LinearFit f = fit_linear(x, y);
  CHECK(f.intercept.value == doctest::Approx(1.5).epsilon(1e-12));
  CHECK(f.slope.value == rel(-0.25, 1e-12));
  CHECK(f.slope.error < 1e-12);
  // Known absolute sigma: se(slope) = sigma / sqrt(sum (x - xbar)^2) = 0.1 / sqrt(17.5).
  const std::vector<double> s(x.size(), 0.1);
  FitOptions abs_sigma;
  abs_sigma.absolute_sigma = true;
  const LinearFit fa = fit_linear(x, y, s, abs_sigma);
  CHECK(fa.slope.error == rel(0.1 / std::sqrt(17.5), 1e-10));
  CHECK(fa.intercept.error == rel(0.1 * std::sqrt(1.0 / 6 + 2.5 * 2.5 / 17.5), 1e-10));

  std::vector<double> yp;
  for (double xi : x) yp.push_back(3.0 * xi);
  CHECK(fit_proportional(x, yp).slope.value == rel(3.0, 1e-12));

  CHECK_THROWS_AS(fit_linear(std::vector<double>{1, 2, 3}, std::vector<double>{1, 2}), ParameterError);
  CHECK_THROWS_AS(fit_linear(std::vector<double>{1, 2}, std::vector<double>{1, 2}), ParameterError);  // no dof
}

TEST_CASE("threshold power laws: mu - mu_c = A I^gamma and phi_c - phi = B I^alpha") {
  const std::vector<double> inertial = log_spaced(1e-3, 0.5, 20);
  REQUIRE(inertial.size() == 20);
  CHECK(inertial.front() == rel(1e-3, 1e-12));
  CHECK(inertial.back() == rel(0.5, 1e-12));
  CHECK(inertial[10] / inertial[9] == rel(inertial[1] / inertial[0], 1e-12));  // log-spaced
  SUBCASE("exact data") {
    std::vector<double> mu, phi;
    for (double i : inertial) {
      mu.push_back(0.1 + 0.6 * std::pow(i, 0.4));
      phi.push_back(0.6 - 0.3 * std::pow(i, 0.9));
    }
    const ThresholdPowerLawFit fm = fit_power_law_above_threshold(inertial, mu);
    CHECK(fm.converged);
    CHECK(fm.threshold.value == rel(0.1, 1e-7));
    CHECK(fm.amplitude.value == rel(0.6, 1e-7));
    CHECK(fm.exponent.value == rel(0.4, 1e-7));
    const ThresholdPowerLawFit fp = fit_power_law_below_threshold(inertial, phi);
    CHECK(fp.threshold.value == rel(0.6, 1e-7));
    CHECK(fp.amplitude.value == rel(0.3, 1e-7));  // B > 0 for phi below phi_c
    CHECK(fp.exponent.value == rel(0.9, 1e-7));
  }
  SUBCASE("noisy data over 40 seeds: within 3 sigma and pull rms near 1") {
    Pulls pc, pa, pg, qc, qa, qg;
    double chi2_mu = 0;
    for (unsigned seed = 1; seed <= 40; ++seed) {
      std::mt19937_64 rng(seed);
      std::normal_distribution<double> n_mu(0.0, 0.005), n_phi(0.0, 0.002);
      std::vector<double> mu, phi;
      for (double i : inertial) {
        mu.push_back(0.1 + 0.6 * std::pow(i, 0.4) + n_mu(rng));
        phi.push_back(0.6 - 0.3 * std::pow(i, 0.9) + n_phi(rng));
      }
      const ThresholdPowerLawFit fm = fit_power_law_above_threshold(inertial, mu);
      const ThresholdPowerLawFit fp = fit_power_law_below_threshold(inertial, phi);
      REQUIRE(fm.converged);
      REQUIRE(fp.converged);
      pc.add(fm.threshold.value, 0.1, fm.threshold.error);
      pa.add(fm.amplitude.value, 0.6, fm.amplitude.error);
      pg.add(fm.exponent.value, 0.4, fm.exponent.error);
      qc.add(fp.threshold.value, 0.6, fp.threshold.error);
      qa.add(fp.amplitude.value, 0.3, fp.amplitude.error);
      qg.add(fp.exponent.value, 0.9, fp.exponent.error);
      chi2_mu += fm.chi2_reduced / 40;
      if (seed == 1) {
        MESSAGE("seed 1: mu_c = " << fm.threshold.value << " +- " << fm.threshold.error << ", A = " << fm.amplitude.value
                                  << " +- " << fm.amplitude.error << ", gamma = " << fm.exponent.value << " +- "
                                  << fm.exponent.error);
        MESSAGE("seed 1: phi_c = " << fp.threshold.value << " +- " << fp.threshold.error << ", B = " << fp.amplitude.value
                                   << " +- " << fp.amplitude.error << ", alpha = " << fp.exponent.value << " +- "
                                   << fp.exponent.error);
      }
    }
    MESSAGE("pull rms mu fit (mu_c, A, gamma): " << pc.rms() << " " << pa.rms() << " " << pg.rms() << "; max |pull| "
                                                 << std::max({pc.max_abs, pa.max_abs, pg.max_abs}));
    MESSAGE("pull rms phi fit (phi_c, B, alpha): " << qc.rms() << " " << qa.rms() << " " << qg.rms() << "; max |pull| "
                                                   << std::max({qc.max_abs, qa.max_abs, qg.max_abs}));
    for (const Pulls* p : {&pc, &pa, &pg, &qc, &qa, &qg}) {
      CHECK(p->rms() > 0.6);
      CHECK(p->rms() < 1.5);
      CHECK(p->max_abs < 4.0);
    }
    // Unweighted: chi2_reduced is the residual variance, sigma^2 = 2.5e-5.
    CHECK(chi2_mu == rel(2.5e-5, 0.15));
  }
}

TEST_CASE("pure power law y = c x^-beta (log-log) and exponential decay") {
  const std::vector<double> x = log_spaced(0.003, 0.05, 15);
  Pulls pb, pc, pt, pa;
  for (unsigned seed = 1; seed <= 40; ++seed) {
    std::mt19937_64 rng(100 + seed);
    std::normal_distribution<double> noise(0.0, 0.03);
    std::vector<double> y;
    for (double xi : x) y.push_back(0.4 * std::pow(xi, -0.52) * std::exp(noise(rng)));  // 3 % multiplicative
    const PowerLawFit f = fit_power_law(x, y);
    pb.add(f.exponent.value, 0.52, f.exponent.error);
    pc.add(f.prefactor.value, 0.4, f.prefactor.error);
    if (seed == 1) MESSAGE("seed 1: beta = " << f.exponent.value << " +- " << f.exponent.error);

    std::vector<double> t, c;
    for (int k = 0; k < 30; ++k) {
      t.push_back(0.5 * k);
      c.push_back(1.5 * std::exp(-t.back() / 3.0) + 0.01 * noise(rng) / 0.03);  // additive, sigma 0.01
    }
    const ExponentialFit e = fit_exponential(t, c);
    REQUIRE(e.converged);
    pt.add(e.decay_time.value, 3.0, e.decay_time.error);
    pa.add(e.amplitude.value, 1.5, e.amplitude.error);
    if (seed == 1) MESSAGE("seed 1: tau = " << e.decay_time.value << " +- " << e.decay_time.error);
  }
  MESSAGE("pull rms (beta, c, tau, A): " << pb.rms() << " " << pc.rms() << " " << pt.rms() << " " << pa.rms());
  for (const Pulls* p : {&pb, &pc, &pt, &pa}) {
    CHECK(p->rms() > 0.6);
    CHECK(p->rms() < 1.5);
    CHECK(p->max_abs < 4.0);
  }
  // Exact data.
  std::vector<double> y;
  for (double xi : x) y.push_back(0.4 * std::pow(xi, -0.52));
  CHECK(fit_power_law(x, y).exponent.value == rel(0.52, 1e-12));
  CHECK_THROWS_AS(fit_power_law(std::vector<double>{1, 2, -3}, std::vector<double>{1, 2, 3}), ParameterError);
}

TEST_CASE("generic Levenberg-Marquardt from a poor start") {
  // y = p0 sin(p1 x) + p2, started 30 % off.
  std::vector<double> x, y;
  for (int k = 0; k < 40; ++k) {
    x.push_back(0.1 * k);
    y.push_back(2.0 * std::sin(1.3 * x.back()) + 0.5);
  }
  const ParamVector<3> p0(1.4, 1.0, 0.0);
  const FitResult<3> f =
      fit_nonlinear<3>([](double xi, const ParamVector<3>& p) { return p(0) * std::sin(p(1) * xi) + p(2); }, x, y, {}, p0);
  CHECK(f.converged);
  CHECK(f.params(0) == rel(2.0, 1e-8));
  CHECK(f.params(1) == rel(1.3, 1e-8));
  CHECK(f.params(2) == rel(0.5, 1e-8));
  CHECK(f.dof == 37);
}
