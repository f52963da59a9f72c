#pragma once
// From a normalised velocity autocorrelation C(t) (correlator.hpp, Fig. S3b of the paper):
//   tau_exp   the exponential-decay time, C ~ A exp(-t / tau)  (Fig. 2d: tau vs I)
//   tau_int   the integral time, integral_0^t_cut C dt
//   D_kubo    = <w^2> tau_int, the Kubo (Green-Kubo) relation D_z = integral <w(0) w(t)> dt
// and a check of D_kubo against the D_z of the mean-square displacement (msd.hpp, Fig. 2c).
//
// Exponential-fit window: the lags 0 < t < t_1, t_1 the first lag with C <= fit_threshold
// (default 0.2, i.e. about 1.6 tau of an exponential); fit ln C = ln A - t / tau by least
// squares, intercept free (collisional decay at the shortest lags is not exactly exponential,
// so A is not forced to 1). Stopping at C = 0.2 keeps the noisy tail and the negative lobe /
// power-law tail of dense flows (which the paper neglects) out of the fit. Lag 0 is left out:
// C(0) = 1 by construction.
// Kubo cut-off: trapezoid over the multiple-tau lags from 0 to t_cut = cutoff_times_tau * tau_exp
// (default 10 tau: an exponential has then lost e^-10 of its integral, yet a negative lobe within
// a few tau is included), or to the last lag with data if that comes first (flagged).
// Errors: the spread over the correlator's grain groups / sqrt(groups) when >= 2 groups, else
// least squares (optimistic: successive lags are correlated).
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "rheodem/analysis/correlator.hpp"
#include "rheodem/analysis/fit.hpp"
#include "rheodem/core/error.hpp"

namespace rheodem::analysis {

struct KuboParams {
  real fit_threshold = 0.2;       // exponential fit over the initial decay, while C > threshold
  std::size_t min_fit_points = 3; // fewer: sample w more often than tau
  real cutoff_times_tau = 10.0;   // Kubo integral up to this many tau_exp
};

struct CorrelationTimeFit {
  bool ok = false;
  Estimate tau;        // s
  Estimate amplitude;  // A of C = A exp(-t / tau)
  real t_hi = std::numeric_limits<real>::quiet_NaN();  // last lag in the fit, s
  std::size_t points = 0;
  std::string reason;  // why the fit failed
};

// Exponential fit of the initial decay (window above); the error is the least-squares one.
inline CorrelationTimeFit fit_correlation_time(std::span<const real> t, std::span<const real> c, const KuboParams& p = {},
                                               real t_hi_max = INFINITY) {
  if (t.size() != c.size()) throw ParameterError("correlation-time fit C size", std::to_string(c.size()), std::to_string(t.size()));
  require_range("kubo fit_threshold", p.fit_threshold, 0, 1, true, true);
  CorrelationTimeFit f;
  std::vector<real> xs, ys;
  for (std::size_t k = 0; k < t.size() && t[k] <= t_hi_max; ++k) {
    if (t[k] <= 0) continue;
    if (!std::isfinite(c[k]) || c[k] <= p.fit_threshold) break;
    xs.push_back(t[k]);
    ys.push_back(std::log(c[k]));
  }
  f.points = xs.size();
  if (f.points < std::max<std::size_t>(p.min_fit_points, 3)) {
    f.reason = "only " + std::to_string(f.points) + " lags before C falls to fit_threshold: sample more often";
    return f;
  }
  const LinearFit l = fit_linear(xs, ys);
  if (!(l.slope.value < 0)) {
    f.reason = "ln C does not decrease over the window";
    return f;
  }
  f.ok = true;
  f.tau = {-1.0 / l.slope.value, l.slope.error / (l.slope.value * l.slope.value)};
  f.amplitude = {std::exp(l.intercept.value), std::exp(l.intercept.value) * l.intercept.error};
  f.t_hi = xs.back();
  return f;
}

// Trapezoid integral of C from t[0] to t_cut (linear interpolation in the last interval);
// running[k] = integral up to t[k] (NaN beyond the cut). NaN lags end the integral.
struct CorrelationIntegral {
  real value = 0;     // s
  real t_end = 0;     // where the integral actually stopped, s
  bool truncated = false;  // stopped before t_cut: no more data
  std::vector<real> running;
};

inline CorrelationIntegral integrate_correlation(std::span<const real> t, std::span<const real> c, real t_cut) {
  if (t.size() != c.size()) throw ParameterError("correlation integral C size", std::to_string(c.size()), std::to_string(t.size()));
  CorrelationIntegral out;
  out.running.assign(t.size(), std::numeric_limits<real>::quiet_NaN());
  if (t.empty() || !std::isfinite(c[0])) {
    out.truncated = true;
    return out;
  }
  out.running[0] = 0;
  out.t_end = t[0];
  for (std::size_t k = 1; k < t.size(); ++k) {
    if (!std::isfinite(c[k])) break;
    if (t[k] >= t_cut) {  // partial last interval
      const real u = (t_cut - t[k - 1]) / (t[k] - t[k - 1]);
      const real c_cut = c[k - 1] + u * (c[k] - c[k - 1]);
      out.value += 0.5 * (c[k - 1] + c_cut) * (t_cut - t[k - 1]);
      out.t_end = t_cut;
      return out;
    }
    out.value += 0.5 * (c[k - 1] + c[k]) * (t[k] - t[k - 1]);
    out.running[k] = out.value;
    out.t_end = t[k];
  }
  out.truncated = true;
  return out;
}

struct KuboResult {
  Estimate variance;               // <w^2> - <w>^2, (m/s)^2
  CorrelationTimeFit exponential;  // tau_exp; its error replaced by the group spread when available
  Estimate tau_integral;           // integral_0^t_cut C dt, s
  Estimate diffusion;              // D = <w^2> tau_int, m^2/s
  real t_cut = std::numeric_limits<real>::quiet_NaN();
  bool truncated = false;          // the integral ran out of lags before t_cut
  std::vector<real> running_diffusion;  // <w^2> integral_0^t C, per lag: should plateau
};

// One curve (no group errors).
inline KuboResult kubo_analysis(std::span<const real> t, const CorrelationCurve& curve, const KuboParams& p = {}) {
  require_positive("kubo cutoff_times_tau", p.cutoff_times_tau);
  KuboResult r;
  r.variance = {curve.variance, std::numeric_limits<real>::quiet_NaN()};
  r.exponential = fit_correlation_time(t, curve.c, p);
  if (!r.exponential.ok) return r;
  r.t_cut = p.cutoff_times_tau * r.exponential.tau.value;
  const CorrelationIntegral in = integrate_correlation(t, curve.c, r.t_cut);
  r.truncated = in.truncated;
  r.tau_integral = {in.value, std::numeric_limits<real>::quiet_NaN()};
  r.diffusion = {curve.variance * in.value, std::numeric_limits<real>::quiet_NaN()};
  r.running_diffusion = in.running;
  for (real& v : r.running_diffusion) v *= curve.variance;
  return r;
}

// Thickness-averaged analysis of a correlator result, errors from the group spread.
inline KuboResult kubo_analysis(const CorrelationResult& res, const KuboParams& p = {}) {
  KuboResult r = kubo_analysis(res.t, res.total, p);
  if (!r.exponential.ok || res.groups.size() < 2) return r;
  std::vector<real> tau, tau_int, dif, var;
  for (const CorrelationCurve& g : res.groups) {
    // Same window and cut-off as the total, so the groups differ by noise only.
    const CorrelationTimeFit fg = fit_correlation_time(res.t, g.c, p, r.exponential.t_hi);
    const CorrelationIntegral ig = integrate_correlation(res.t, g.c, r.t_cut);
    if (!fg.ok || ig.truncated != r.truncated) continue;
    tau.push_back(fg.tau.value);
    tau_int.push_back(ig.value);
    dif.push_back(g.variance * ig.value);
    var.push_back(g.variance);
  }
  if (tau.size() < 2) return r;
  auto sem = [](const std::vector<real>& v) {
    real mean = 0, s2 = 0;
    for (real x : v) mean += x / static_cast<real>(v.size());
    for (real x : v) s2 += (x - mean) * (x - mean) / static_cast<real>(v.size() - 1);
    return std::sqrt(s2 / static_cast<real>(v.size()));
  };
  r.exponential.tau.error = sem(tau);
  r.tau_integral.error = sem(tau_int);
  r.diffusion.error = sem(dif);
  r.variance.error = sem(var);
  return r;
}

// Kubo D against MSD D: agree when |D_kubo - D_msd| <= n_sigma sqrt(err_kubo^2 + err_msd^2).
struct DiffusionComparison {
  real ratio = 0;           // D_kubo / D_msd
  real difference = 0;      // D_kubo - D_msd, m^2/s
  real combined_error = 0;  // m^2/s
  real pull = 0;            // difference / combined_error
  bool agree = false;
};

inline DiffusionComparison compare_kubo_msd(const Estimate& kubo, const Estimate& msd, real n_sigma = 3.0) {
  require_positive("kubo-msd comparison n_sigma", n_sigma);
  DiffusionComparison c;
  c.ratio = kubo.value / msd.value;
  c.difference = kubo.value - msd.value;
  const real ek = std::isfinite(kubo.error) ? kubo.error : 0.0, em = std::isfinite(msd.error) ? msd.error : 0.0;
  c.combined_error = std::sqrt(ek * ek + em * em);
  c.pull = c.combined_error > 0 ? c.difference / c.combined_error : (c.difference == 0 ? 0.0 : INFINITY);
  c.agree = std::isfinite(c.difference) && std::abs(c.pull) <= n_sigma;
  return c;
}

}  // namespace rheodem::analysis
