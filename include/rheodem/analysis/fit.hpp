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
// Linear models are solved in closed form (scaled normal equations); nonlinear ones by Levenberg-Marquardt (Marquardt
// diagonal scaling, central-difference Jacobian), started from a grid search over the exponent,
// along which the remaining parameters are linear, so no user starting point is needed.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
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
  real tolerance = 1e-12;       // relative change of chi^2 (or of every parameter) that stops LM
};

// N parameters, fixed at compile time: the N x N algebra stays in fixed-size Eigen types and the
// sums over data points are plain loops (dynamic-size Eigen products trip GCC 12's AVX-512
// -Wmaybe-uninitialized false positives, and they would buy nothing for N <= 4).
template <int N>
using ParamVector = Eigen::Matrix<real, N, 1>;
template <int N>
using ParamMatrix = Eigen::Matrix<real, N, N>;

template <int N>
struct FitResult {
  ParamVector<N> params = ParamVector<N>::Zero(), errors = ParamVector<N>::Zero();
  ParamMatrix<N> covariance = ParamMatrix<N>::Zero();
  real chi2 = 0, chi2_reduced = std::numeric_limits<real>::quiet_NaN();
  std::size_t points = 0, dof = 0;
  int iterations = 0;
  bool converged = false;
  Estimate estimate(int j) const { return {params(j), errors(j)}; }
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

inline real weight(std::span<const real> sigma, std::size_t k) { return sigma.empty() ? 1.0 : 1.0 / sigma[k]; }

// Normal equations J^T J and J^T r accumulated over the data.
template <int N>
struct NormalEquations {
  ParamMatrix<N> a = ParamMatrix<N>::Zero();
  ParamVector<N> g = ParamVector<N>::Zero();
  real chi2 = 0;
  void add(const ParamVector<N>& j, real r) {
    a += j * j.transpose();
    g += j * r;
    chi2 += r * r;
  }
};

// Inverse of a small symmetric positive (semi-)definite matrix by Gauss-Jordan with partial
// pivoting, after Jacobi scaling (so parameters of very different size, a threshold ~ 0.1 and an
// amplitude ~ 1e-3, do not spoil the pivots). A direction the data do not determine (pivot below
// 1e-13 of the scaled diagonal) gets an infinite variance instead of a crash. Hand-written:
// Eigen's dense decompositions trip GCC 12's AVX-512 warnings, and N is at most a handful.
template <int N>
ParamMatrix<N> inverse_scaled(const ParamMatrix<N>& a) {
  ParamVector<N> d;
  for (int i = 0; i < N; ++i) d(i) = a(i, i) > 0 ? 1.0 / std::sqrt(a(i, i)) : 1.0;
  ParamMatrix<N> m, inv = ParamMatrix<N>::Identity();
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) m(i, j) = d(i) * a(i, j) * d(j);
  bool singular[N > 0 ? N : 1] = {};
  for (int c = 0; c < N; ++c) {
    int piv = c;
    for (int r = c + 1; r < N; ++r)
      if (std::abs(m(r, c)) > std::abs(m(piv, c))) piv = r;
    if (std::abs(m(piv, c)) < 1e-13) {
      singular[c] = true;
      continue;
    }
    m.row(c).swap(m.row(piv));
    inv.row(c).swap(inv.row(piv));
    const real scale = 1.0 / m(c, c);
    m.row(c) *= scale;
    inv.row(c) *= scale;
    for (int r = 0; r < N; ++r)
      if (r != c && m(r, c) != 0) {
        const real f = m(r, c);
        m.row(r) -= f * m.row(c);
        inv.row(r) -= f * inv.row(c);
      }
  }
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) inv(i, j) *= d(i) * d(j);
  for (int c = 0; c < N; ++c)
    if (singular[c]) inv(c, c) = INFINITY;
  return inv;
}

// Solves (A + lambda diag A) x = g (lambda = 0: the normal equations themselves).
template <int N>
ParamVector<N> solve_damped(ParamMatrix<N> a, const ParamVector<N>& g, real lambda = 0) {
  for (int i = 0; i < N; ++i) a(i, i) *= 1 + lambda;
  ParamMatrix<N> inv = inverse_scaled<N>(a);
  for (int i = 0; i < N; ++i)
    if (!std::isfinite(inv(i, i))) inv(i, i) = 0;  // leave an undetermined parameter where it is
  return inv * g;
}

// Covariance, errors and chi^2 statistics from the normal equations at the optimum.
template <int N>
void finish_fit(FitResult<N>& f, const NormalEquations<N>& ne, std::size_t points, bool absolute_sigma) {
  f.points = points;
  f.dof = points - static_cast<std::size_t>(N);
  f.chi2 = ne.chi2;
  f.chi2_reduced = f.dof > 0 ? f.chi2 / static_cast<real>(f.dof) : std::numeric_limits<real>::quiet_NaN();
  f.covariance = inverse_scaled<N>(ne.a);
  if (!absolute_sigma) f.covariance *= f.chi2_reduced;
  f.errors = f.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
}

}  // namespace detail

// Linear least squares y = sum_j p_j basis(x)_j; basis(x) returns a ParamVector<N>.
template <int N, class Basis>
FitResult<N> fit_linear_model(Basis&& basis, std::span<const real> x, std::span<const real> y,
                              std::span<const real> sigma = {}, const FitOptions& opt = {}) {
  detail::check_fit_input("linear-model fit", x, y, sigma, N);
  detail::NormalEquations<N> ne;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const real w = detail::weight(sigma, k);
    ne.add(basis(x[k]) * w, y[k] * w);
  }
  FitResult<N> f;
  f.params = detail::solve_damped<N>(ne.a, ne.g);
  f.converged = true;
  detail::NormalEquations<N> at;  // residuals at the solution
  for (std::size_t k = 0; k < x.size(); ++k) {
    const real w = detail::weight(sigma, k);
    const ParamVector<N> b = basis(x[k]);
    at.add(b * w, (y[k] - b.dot(f.params)) * w);
  }
  detail::finish_fit(f, at, x.size(), opt.absolute_sigma);
  return f;
}

// Nonlinear least squares, model(x, p) -> y with p a ParamVector<N>, from the starting point p0
// (Levenberg-Marquardt with Marquardt's diagonal scaling; central-difference Jacobian, step
// ~1e-6 relative, accurate to ~1e-10: ample for errors of a few percent).
template <int N, class Model>
FitResult<N> fit_nonlinear(Model&& model, std::span<const real> x, std::span<const real> y, std::span<const real> sigma,
                           const ParamVector<N>& p0, const FitOptions& opt = {}) {
  detail::check_fit_input("nonlinear fit", x, y, sigma, N);
  auto chi2_at = [&](const ParamVector<N>& p) {
    real c = 0;
    for (std::size_t k = 0; k < x.size(); ++k) c += std::pow((y[k] - model(x[k], p)) * detail::weight(sigma, k), 2);
    return c;
  };
  auto normal_equations = [&](const ParamVector<N>& p) {
    detail::NormalEquations<N> ne;
    for (std::size_t k = 0; k < x.size(); ++k) {
      const real w = detail::weight(sigma, k);
      ParamVector<N> j;
      for (int i = 0; i < N; ++i) {
        const real h = 1e-6 * (std::abs(p(i)) + 1e-6);
        ParamVector<N> pp = p, pm = p;
        pp(i) += h;
        pm(i) -= h;
        j(i) = (model(x[k], pp) - model(x[k], pm)) / (2 * h) * w;
      }
      ne.add(j, (y[k] - model(x[k], p)) * w);
    }
    return ne;
  };
  FitResult<N> f;
  ParamVector<N> p = p0;
  real chi2 = chi2_at(p), lambda = 1e-3;
  if (!std::isfinite(chi2)) throw ParameterError("nonlinear fit start", "chi^2 not finite", "a starting point where the model is finite");
  for (f.iterations = 0; f.iterations < opt.max_iterations; ++f.iterations) {
    const detail::NormalEquations<N> ne = normal_equations(p);
    bool accepted = false;
    while (lambda < 1e16) {
      const ParamVector<N> step = detail::solve_damped<N>(ne.a, ne.g, lambda);
      const ParamVector<N> p_new = p + step;
      const real chi2_new = chi2_at(p_new);
      if (std::isfinite(chi2_new) && chi2_new <= chi2) {
        const bool small_step = (step.array().abs() <= opt.tolerance * (p.array().abs() + 1e-30)).all();
        const bool small_gain = chi2 - chi2_new <= opt.tolerance * chi2;
        p = p_new;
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
  detail::finish_fit(f, normal_equations(p), x.size(), opt.absolute_sigma);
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
  const FitResult<2> f = fit_linear_model<2>([](real xi) { return ParamVector<2>(1.0, xi); }, x, y, sigma, opt);
  return {f.estimate(0), f.estimate(1), f.covariance(0, 1), f.chi2_reduced, f.points};
}

// y = slope x (through the origin).
inline LinearFit fit_proportional(std::span<const real> x, std::span<const real> y, std::span<const real> sigma = {},
                                  const FitOptions& opt = {}) {
  detail::check_fit_input("proportional fit", x, y, sigma, 2);
  const FitResult<1> f = fit_linear_model<1>([](real xi) { return ParamVector<1>(xi); }, x, y, sigma, opt);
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
  FitResult<3> raw;  // parameters (y_c, A, exponent) of y = y_c + A x^exponent, with full covariance
};

namespace detail {
// y = y_c + A x^p: for each exponent on a log grid in [0.02, 5] the pair (y_c, A) is linear;
// the best grid point starts Levenberg-Marquardt on all three.
inline ThresholdPowerLawFit fit_offset_power_law(std::span<const real> x, std::span<const real> y,
                                                 std::span<const real> sigma, const FitOptions& opt) {
  check_fit_input("threshold power-law fit", x, y, sigma, 4);
  for (real xi : x) require_positive("threshold power-law fit x", xi);
  real best_chi2 = INFINITY;
  ParamVector<3> p0;
  for (int g = 0; g <= 120; ++g) {
    const real p = 0.02 * std::pow(250.0, g / 120.0);
    const FitResult<2> lin =
        fit_linear_model<2>([p](real xi) { return ParamVector<2>(1.0, std::pow(xi, p)); }, x, y, sigma, opt);
    if (lin.chi2 < best_chi2) {
      best_chi2 = lin.chi2;
      p0 << lin.params(0), lin.params(1), p;
    }
  }
  auto model = [](real xi, const ParamVector<3>& p) { return p(0) + p(1) * std::pow(xi, p(2)); };
  ThresholdPowerLawFit out;
  out.raw = fit_nonlinear<3>(model, x, y, sigma, p0, opt);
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
  const ParamVector<2> p0(std::exp(l.intercept.value), -1.0 / l.slope.value);
  auto model = [](real xi, const ParamVector<2>& p) { return p(0) * std::exp(-xi / p(1)); };
  const FitResult<2> f = fit_nonlinear<2>(model, x, y, sigma, p0, opt);
  return {f.estimate(0), f.estimate(1), f.chi2_reduced, f.points, f.converged};
}

}  // namespace rheodem::analysis
