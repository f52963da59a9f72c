#pragma once
// Dynamic-cluster length of the paper (Fig. 2a), from the velocity fluctuations of a profile:
//   l_c(z) / d = delta v(z) / (gammadot(z) d),   delta v = sqrt(<(v_x - <v_x>)^2>)   ("lever" rule)
// per slab and thickness-averaged. The paper's thickness average is the RATIO OF AVERAGES,
//   overline(l_c) / d = overline(delta v) / (d overline(gammadot)),
// which is what Fig. 2a plots; the average of the per-slab ratios is returned beside it.
// Then the crossover form fitted to a set of runs (one point per run):
//   l_c / d = a (1 + b / I^beta)     (paper: a = 0.25, b = 1.5, beta = 0.52)
// by Levenberg-Marquardt, started from a grid over beta along which (a, a b) is linear. Without
// given errors each point is weighted by 1 / y (equal relative errors: the data span a decade
// and the figure is log-log), so chi2_reduced is then the relative residual variance.
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "rheodem/analysis/fit.hpp"
#include "rheodem/analysis/profile_binning.hpp"
#include "rheodem/core/error.hpp"

namespace rheodem::analysis {

struct ClusterLengthProfile {
  std::vector<real> lc_over_d;  // per slab; NaN where delta v or gammadot is not finite or gammadot = 0
  real ratio_of_averages = std::numeric_limits<real>::quiet_NaN();  // the paper's overline l_c / d
  real average_of_ratios = std::numeric_limits<real>::quiet_NaN();
  std::size_t slabs_used = 0;
};

// dvx2: delta v^2 per slab (m^2/s^2, ProfileSnapshot::dvx2); gammadot: per slab (1/s); d: m.
// The averages use the slabs in [first, last) where both columns are finite (the bulk: pass the
// slab range that excludes the base and the free surface).
inline ClusterLengthProfile cluster_length(std::span<const real> dvx2, std::span<const real> gammadot, real d,
                                           std::size_t first = 0, std::size_t last = static_cast<std::size_t>(-1)) {
  if (dvx2.size() != gammadot.size())
    throw ParameterError("cluster length gammadot size", std::to_string(gammadot.size()), std::to_string(dvx2.size()));
  require_positive("cluster length d", d, "m");
  ClusterLengthProfile p;
  const real nan = std::numeric_limits<real>::quiet_NaN();
  p.lc_over_d.assign(dvx2.size(), nan);
  real sum_dv = 0, sum_gd = 0, sum_ratio = 0;
  last = std::min(last, dvx2.size());
  for (std::size_t k = 0; k < dvx2.size(); ++k) {
    const real g = std::abs(gammadot[k]);  // the flow direction does not change a length
    if (!std::isfinite(dvx2[k]) || !std::isfinite(g) || dvx2[k] < 0 || g == 0) continue;
    const real dv = std::sqrt(dvx2[k]);
    p.lc_over_d[k] = dv / (g * d);
    if (k < first || k >= last) continue;
    sum_dv += dv;
    sum_gd += g;
    sum_ratio += p.lc_over_d[k];
    ++p.slabs_used;
  }
  if (p.slabs_used > 0) {
    p.ratio_of_averages = sum_dv / (d * sum_gd);
    p.average_of_ratios = sum_ratio / static_cast<real>(p.slabs_used);
  }
  return p;
}

// From a profile snapshot: the bulk is the slabs that ProfileSnapshot::bulk_average uses
// (wholly inside [z_base + margin, z_surface - margin]).
inline ClusterLengthProfile cluster_length(const ProfileSnapshot& s, real z_surface, real margin) {
  ClusterLengthProfile p = cluster_length(s.dvx2, s.gammadot, s.d);
  const real eps = 1e-9 * s.width;
  real sum_dv = 0, sum_gd = 0, sum_ratio = 0;
  p.slabs_used = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (!std::isfinite(p.lc_over_d[k])) continue;
    if (s.slab_lo(k) < s.z_base + margin - eps || s.slab_hi(k) > z_surface - margin + eps) continue;
    sum_dv += std::sqrt(s.dvx2[k]);
    sum_gd += std::abs(s.gammadot[k]);
    sum_ratio += p.lc_over_d[k];
    ++p.slabs_used;
  }
  const real nan = std::numeric_limits<real>::quiet_NaN();
  p.ratio_of_averages = p.slabs_used ? sum_dv / (s.d * sum_gd) : nan;
  p.average_of_ratios = p.slabs_used ? sum_ratio / static_cast<real>(p.slabs_used) : nan;
  return p;
}

struct CrossoverFit {
  Estimate a, b, beta;  // l_c / d = a (1 + b / I^beta)
  real chi2_reduced = 0;
  std::size_t points = 0;
  bool converged = false;
  FitResult<3> raw;
  real operator()(real inertial) const { return a.value * (1 + b.value * std::pow(inertial, -beta.value)); }
};

// inertial: I of each run (> 0); lc_over_d: its thickness-averaged l_c / d; sigma: errors of
// l_c / d (empty: relative weighting, see above).
inline CrossoverFit fit_crossover(std::span<const real> inertial, std::span<const real> lc_over_d,
                                  std::span<const real> sigma = {}, const FitOptions& opt = {}) {
  detail::check_fit_input("crossover fit", inertial, lc_over_d, sigma, 4);
  std::vector<real> s(sigma.begin(), sigma.end());
  if (s.empty())
    for (real y : lc_over_d) s.push_back(std::abs(y) > 0 ? std::abs(y) : 1.0);
  for (real x : inertial) require_positive("crossover fit I", x);
  // Grid over beta: y = a + (a b) I^-beta is linear in (a, a b).
  real best = INFINITY;
  ParamVector<3> p0(1.0, 1.0, 0.5);
  for (int g = 0; g <= 100; ++g) {
    const real beta = 0.05 + 1.95 * g / 100.0;
    const FitResult<2> lin = fit_linear_model<2>(
        [beta](real x) { return ParamVector<2>(1.0, std::pow(x, -beta)); }, inertial, lc_over_d, s, opt);
    if (lin.chi2 < best && lin.params(0) != 0) {
      best = lin.chi2;
      p0 << lin.params(0), lin.params(1) / lin.params(0), beta;
    }
  }
  auto model = [](real x, const ParamVector<3>& p) { return p(0) * (1 + p(1) * std::pow(x, -p(2))); };
  CrossoverFit f;
  f.raw = fit_nonlinear<3>(model, inertial, lc_over_d, s, p0, opt);
  f.a = f.raw.estimate(0);
  f.b = f.raw.estimate(1);
  f.beta = f.raw.estimate(2);
  f.chi2_reduced = f.raw.chi2_reduced;
  f.points = f.raw.points;
  f.converged = f.raw.converged;
  return f;
}

}  // namespace rheodem::analysis
