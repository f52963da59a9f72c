#pragma once
// Least-squares fits with parameter uncertainties, for the rheology laws of the paper
// (Fig. 1c mu - mu_c = A I^gamma, Fig. 1d phi_c - phi = B I^alpha, Fig. 2a dv/(gammadot d) ~ I^-beta)
// and for the microscopic analysis (MSD lines, exponential decays).
//
// Every fit minimises chi^2 = sum_k r_k^2 with r_k = (y_k - f(x_k; p)) / sigma_k (sigma_k = 1
// when no sigma is given). With J_kj = d r_k / d p_j at the optimum,
//   covariance = (J^T J)^-1 * s^2,  s^2 = chi^2 / (n - n_p)   (the residual variance)
// unless FitOptions::absolute_sigma says the sigma are true standard deviations (then s^2 = 1).
// standard error = sqrt(diag covariance); chi2_reduced = chi^2 / (n - n_p): close to 1 when
// absolute sigma are right, and the residual variance itself for unweighted fits.
// Caveat: the errors assume independent residuals; points of one trajectory (MSD lags) are
// correlated, so msd.hpp and kubo.hpp quote the spread over independent groups of grains instead.
//
// Linear models are solved in closed form (QR); nonlinear ones by Levenberg-Marquardt (Marquardt
// diagonal scaling, central-difference Jacobian), started from a grid search over the exponent,
// along which the remaining parameters are linear, so no user starting point is needed.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "rheodem/core/config.hpp"
#include "rheodem/core/error.hpp"

namespace rheodem::analysis {

// A fitted or measured quantity with its standard error (NaN when unknown).
struct Estimate {
  real value = std::numeric_limits<real>::quiet_NaN();
  real error = std::numeric_limits<real>::quiet_NaN();
};

struct FitOptions {
  bool absolute_sigma = false;  // true: do not rescale the covariance by chi2_reduced
  int max_iterations = 200;     // Levenberg-Marquardt iterations
  real tolerance = 1e-12;       // relative change of chi^2 (and of every parameter) that stops LM
};

struct FitResult {
  Eigen::VectorXd params, errors;
  Eigen::MatrixXd covariance;
  real chi2 = 0, chi2_reduced = std::numeric_limits<real>::quiet_NaN();
  std::size_t points = 0, dof = 0;
  int iterations = 0;
  bool converged = false;
  Estimate estimate(Eigen::Index j) const { return {params(j), errors(j)}; }
};

namespace detail {

inline void check_fit_input(const char* what, std::span<const real> x, std::span<const real> y,
                            std::span<const real> sigma, std::size_t n_params) {
  if (x.size() != y.size()) throw ParameterError(std::string(what) + " y size", std::to_string(y.size()), "x size " + std::to_string(x.size()));
  if (!sigma.empty() && sigma.size() != y.size())
    throw ParameterError(std::string(what) + " sigma size", std::to_string(sigma.size()), "0 or " + std::to_string(y.size()));
  if (x.size() < n_params)
    throw ParameterError(std::string(what) + " points", std::to_string(x.size()), ">= " + std::to_string(n_params));
  for (std::size_t k = 0; k < x.size(); ++k) {
    if (!std::isfinite(x[k]) || !std::isfinite(y[k])) throw ParameterError(std::string(what) + " data", "non-finite value", "finite x and y");
    if (!sigma.empty()) require_positive(std::string(what) + " sigma", sigma[k]);
  }
}

// Fills covariance, errors and chi2 statistics from the weighted Jacobian at the optimum.
inline void finish_fit(FitResult& f, const Eigen::MatrixXd& jw, const Eigen::VectorXd& rw, bool absolute_sigma) {
  f.points = static_cast<std::size_t>(rw.size());
  f.dof = f.points - static_cast<std::size_t>(f.params.size());
  f.chi2 = rw.squaredNorm();
  f.chi2_reduced = f.dof > 0 ? f.chi2 / static_cast<real>(f.dof) : std::numeric_limits<real>::quiet_NaN();
  // Pseudo-inverse: a degenerate direction gives a huge error instead of a crash.
  const Eigen::MatrixXd jtj = jw.transpose() * jw;
  f.covariance = jtj.completeOrthogonalDecomposition().pseudoInverse();
  if (!absolute_sigma) f.covariance *= f.chi2_reduced;
  f.errors = f.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
}

inline real weight(std::span<const real> sigma, std::size_t k) { return sigma.empty() ? 1.0 : 1.0 / sigma[k]; }

}  // namespace detail

// Linear least squares y = sum_j p_j basis_j(x): design matrix given column by column.
inline FitResult fit_linear_model(const Eigen::MatrixXd& design, std::span<const real> y, std::span<const real> sigma = {},
                                  const FitOptions& opt = {}) {
  const auto n = static_cast<Eigen::Index>(y.size());
  Eigen::MatrixXd jw(n, design.cols());
  Eigen::VectorXd yw(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const real w = detail::weight(sigma, static_cast<std::size_t>(k));
    jw.row(k) = design.row(k) * w;
    yw(k) = y[static_cast<std::size_t>(k)] * w;
  }
  FitResult f;
  f.params = jw.colPivHouseholderQr().solve(yw);
  f.converged = true;
  detail::finish_fit(f, jw, yw - jw * f.params, opt.absolute_sigma);
  return f;
}

// Nonlinear least squares, model(x, p) -> y, from the starting point p0 (Levenberg-Marquardt).
template <class Model>
FitResult fit_nonlinear(Model&& model, std::span<const real> x, std::span<const real> y, std::span<const real> sigma,
                        Eigen::VectorXd p0, const FitOptions& opt = {}) {
  detail::check_fit_input("nonlinear fit", x, y, sigma, static_cast<std::size_t>(p0.size()));
  const auto n = static_cast<Eigen::Index>(y.size());
  const Eigen::Index np = p0.size();
  auto residuals = [&](const Eigen::VectorXd& p) {
    Eigen::VectorXd r(n);
    for (Eigen::Index k = 0; k < n; ++k) {
      const auto ku = static_cast<std::size_t>(k);
      r(k) = (y[ku] - model(x[ku], p)) * detail::weight(sigma, ku);
    }
    return r;
  };
  // Central differences: step ~ 1e-6 relative, accurate to ~1e-10, ample for errors of a few %.
  auto jacobian = [&](const Eigen::VectorXd& p) {
    Eigen::MatrixXd jac(n, np);
    for (Eigen::Index j = 0; j < np; ++j) {
      const real h = 1e-6 * (std::abs(p(j)) + 1e-6);
      Eigen::VectorXd pp = p, pm = p;
      pp(j) += h;
      pm(j) -= h;
      jac.col(j) = -(residuals(pp) - residuals(pm)) / (2 * h);  // d f / d p, weighted
    }
    return jac;
  };
  FitResult f;
  Eigen::VectorXd p = p0, r = residuals(p);
  real chi2 = r.squaredNorm(), lambda = 1e-3;
  if (!std::isfinite(chi2)) throw ParameterError("nonlinear fit start", "chi^2 not finite", "a starting point where the model is finite");
  for (f.iterations = 0; f.iterations < opt.max_iterations; ++f.iterations) {
    const Eigen::MatrixXd jac = jacobian(p);
    const Eigen::MatrixXd jtj = jac.transpose() * jac;
    const Eigen::VectorXd g = jac.transpose() * r;
    bool accepted = false;
    while (lambda < 1e16) {
      Eigen::MatrixXd a = jtj;
      a.diagonal() += lambda * jtj.diagonal().cwiseMax(1e-300);
      const Eigen::VectorXd step = a.ldlt().solve(g);
      const Eigen::VectorXd p_new = p + step;
      const Eigen::VectorXd r_new = residuals(p_new);
      const real chi2_new = r_new.squaredNorm();
      if (std::isfinite(chi2_new) && chi2_new <= chi2) {
        const bool small_step = (step.array().abs() <= opt.tolerance * (p.array().abs() + 1e-30)).all();
        const bool small_gain = chi2 - chi2_new <= opt.tolerance * chi2;
        p = p_new;
        r = r_new;
        chi2 = chi2_new;
        lambda = std::max(lambda * 0.1, 1e-12);
        accepted = true;
        f.converged = small_step || small_gain || chi2 == 0;
        break;
      }
      lambda *= 10;
    }
    if (!accepted) {  // no downhill step at any damping: we sit at the minimum (to rounding)
      f.converged = true;
      break;
    }
    if (f.converged) break;
  }
  f.params = p;
  detail::finish_fit(f, jacobian(p), r, opt.absolute_sigma);
  return f;
}

// ---------------------------------------------------------------------------------------------
struct LinearFit {
  Estimate intercept, slope;
  real covariance = 0;  // cov(intercept, slope)
  real chi2_reduced = 0;
  std::size_t points = 0;
};

// y = intercept + slope x.
inline LinearFit fit_linear(std::span<const real> x, std::span<const real> y, std::span<const real> sigma = {},
                            const FitOptions& opt = {}) {
  detail::check_fit_input("linear fit", x, y, sigma, 3);
  Eigen::MatrixXd design(static_cast<Eigen::Index>(x.size()), 2);
  for (std::size_t k = 0; k < x.size(); ++k) design.row(static_cast<Eigen::Index>(k)) << 1.0, x[k];
  const FitResult f = fit_linear_model(design, y, sigma, opt);
  return {f.estimate(0), f.estimate(1), f.covariance(0, 1), f.chi2_reduced, f.points};
}

// y = slope x (through the origin).
inline LinearFit fit_proportional(std::span<const real> x, std::span<const real> y, std::span<const real> sigma = {},
                                  const FitOptions& opt = {}) {
  detail::check_fit_input("proportional fit", x, y, sigma, 2);
  Eigen::MatrixXd design(static_cast<Eigen::Index>(x.size()), 1);
  for (std::size_t k = 0; k < x.size(); ++k) design(static_cast<Eigen::Index>(k), 0) = x[k];
  const FitResult f = fit_linear_model(design, y, sigma, opt);
  return {{0.0, 0.0}, f.estimate(0), 0.0, f.chi2_reduced, f.points};
}

// ---------------------------------------------------------------------------------------------
struct PowerLawFit {
  Estimate prefactor;  // c
  Estimate exponent;   // beta, of y = c x^-beta (a decay has beta > 0)
  real chi2_reduced = 0;  // of ln y: the relative residual variance when unweighted
  std::size_t points = 0;
};

// y = c x^-beta, fitted as the straight line ln y = ln c - beta ln x (x, y > 0): scatter in a
// power law is multiplicative, and a log-log fit weighs each decade alike, as the plots do.
// sigma, if given, are errors of y, turned into errors of ln y (sigma / y).
inline PowerLawFit fit_power_law(std::span<const real> x, std::span<const real> y, std::span<const real> sigma = {},
                                 const FitOptions& opt = {}) {
  detail::check_fit_input("power-law fit", x, y, sigma, 3);
  std::vector<real> lx(x.size()), ly(y.size()), ls;
  for (std::size_t k = 0; k < x.size(); ++k) {
    require_positive("power-law fit x", x[k]);
    require_positive("power-law fit y", y[k]);
    lx[k] = std::log(x[k]);
    ly[k] = std::log(y[k]);
    if (!sigma.empty()) ls.push_back(sigma[k] / y[k]);
  }
  const LinearFit l = fit_linear(lx, ly, ls, opt);
  const real c = std::exp(l.intercept.value);
  return {{c, c * l.intercept.error}, {-l.slope.value, l.slope.error}, l.chi2_reduced, l.points};
}

// ---------------------------------------------------------------------------------------------
struct ThresholdPowerLawFit {
  Estimate threshold;  // y_c
  Estimate amplitude;  // A (above) or B (below)
  Estimate exponent;   // gamma or alpha
  real chi2_reduced = 0;
  std::size_t points = 0;
  bool converged = false;
  FitResult raw;  // parameters (y_c, A, exponent) of y = y_c + A x^exponent, with full covariance
};

namespace detail {
// y = y_c + A x^p: for each exponent on a log grid in [0.02, 5] the pair (y_c, A) is linear;
// the best grid point starts Levenberg-Marquardt on all three.
inline ThresholdPowerLawFit fit_offset_power_law(std::span<const real> x, std::span<const real> y,
                                                 std::span<const real> sigma, const FitOptions& opt) {
  check_fit_input("threshold power-law fit", x, y, sigma, 4);
  for (real xi : x) require_positive("threshold power-law fit x", xi);
  const auto n = static_cast<Eigen::Index>(x.size());
  real best_chi2 = INFINITY;
  Eigen::VectorXd p0(3);
  for (int g = 0; g <= 120; ++g) {
    const real p = 0.02 * std::pow(250.0, g / 120.0);
    Eigen::MatrixXd design(n, 2);
    for (Eigen::Index k = 0; k < n; ++k) design.row(k) << 1.0, std::pow(x[static_cast<std::size_t>(k)], p);
    const FitResult lin = fit_linear_model(design, y, sigma, opt);
    if (lin.chi2 < best_chi2) {
      best_chi2 = lin.chi2;
      p0 << lin.params(0), lin.params(1), p;
    }
  }
  auto model = [](real xi, const Eigen::VectorXd& p) { return p(0) + p(1) * std::pow(xi, p(2)); };
  ThresholdPowerLawFit out;
  out.raw = fit_nonlinear(model, x, y, sigma, p0, opt);
  out.threshold = out.raw.estimate(0);
  out.amplitude = out.raw.estimate(1);
  out.exponent = out.raw.estimate(2);
  out.chi2_reduced = out.raw.chi2_reduced;
  out.points = out.raw.points;
  out.converged = out.raw.converged;
  return out;
}
}  // namespace detail

// y - y_c = A x^gamma (mu - mu_c = A I^gamma, Fig. 1c). x > 0.
inline ThresholdPowerLawFit fit_power_law_above_threshold(std::span<const real> x, std::span<const real> y,
                                                          std::span<const real> sigma = {}, const FitOptions& opt = {}) {
  return detail::fit_offset_power_law(x, y, sigma, opt);
}

// y_c - y = B x^alpha (phi_c - phi = B I^alpha, Fig. 1d). x > 0. Same fit with B = -A.
inline ThresholdPowerLawFit fit_power_law_below_threshold(std::span<const real> x, std::span<const real> y,
                                                          std::span<const real> sigma = {}, const FitOptions& opt = {}) {
  ThresholdPowerLawFit f = detail::fit_offset_power_law(x, y, sigma, opt);
  f.amplitude.value = -f.amplitude.value;
  return f;
}

// ---------------------------------------------------------------------------------------------
struct ExponentialFit {
  Estimate amplitude;   // A
  Estimate decay_time;  // tau, of y = A exp(-x / tau)
  real chi2_reduced = 0;
  std::size_t points = 0;
  bool converged = false;
};

// y = A exp(-x / tau), least squares on y itself (noise additive, points near zero allowed),
// started from the log-linear fit of the points with y > 0.
inline ExponentialFit fit_exponential(std::span<const real> x, std::span<const real> y, std::span<const real> sigma = {},
                                      const FitOptions& opt = {}) {
  detail::check_fit_input("exponential fit", x, y, sigma, 3);
  std::vector<real> px, py;
  for (std::size_t k = 0; k < x.size(); ++k)
    if (y[k] > 0) {
      px.push_back(x[k]);
      py.push_back(std::log(y[k]));
    }
  if (px.size() < 3) throw ParameterError("exponential fit positive points", std::to_string(px.size()), ">= 3");
  const LinearFit l = fit_linear(px, py);
  if (!(l.slope.value < 0)) throw ParameterError("exponential fit initial slope", rheodem::detail::format_real(l.slope.value), "< 0 (a decay)");
  Eigen::VectorXd p0(2);
  p0 << std::exp(l.intercept.value), -1.0 / l.slope.value;
  auto model = [](real xi, const Eigen::VectorXd& p) { return p(0) * std::exp(-xi / p(1)); };
  const FitResult f = fit_nonlinear(model, x, y, sigma, p0, opt);
  return {f.estimate(0), f.estimate(1), f.chi2_reduced, f.points, f.converged};
}

}  // namespace rheodem::analysis
