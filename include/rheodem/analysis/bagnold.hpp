#pragma once
// Fit of the Bagnold velocity profile of a steady flow down an incline,
//   v(z) = v0 + A [H^{3/2} - (H - z)^{3/2}],   0 <= z <= H,
// with z measured from the bottom of the flowing layer and H its thickness. Linear least squares
// in (v0, A) for a given H, with the standard error of A from the residual variance, and the
// relative residual rms(v - fit) / (v(H) - v0), the fit-quality number reported by the example.
#include <cmath>
#include <span>
#include <vector>

#include "rheodem/core/config.hpp"
#include "rheodem/core/error.hpp"

namespace rheodem::analysis {

struct BagnoldFit {
  real v0 = 0;             // m/s, slip velocity at z = 0
  real a = 0;              // m^-1/2 s^-1, the Bagnold amplitude A
  real a_error = 0;        // standard error of A
  real relative_residual = 0;
  std::size_t points = 0;
};

// z: heights above the layer bottom (m); v: mean velocities; uses the points with 0 <= z <= H.
inline BagnoldFit fit_bagnold(std::span<const real> z, std::span<const real> v, real h) {
  if (z.size() != v.size()) throw ParameterError("bagnold fit", "z and v sizes differ", "equal sizes");
  require_positive("bagnold fit H", h, "m");
  real s1 = 0, sx = 0, sxx = 0, sy = 0, sxy = 0;
  std::vector<real> xs, ys;
  for (std::size_t k = 0; k < z.size(); ++k) {
    if (z[k] < 0 || z[k] > h || !std::isfinite(v[k])) continue;
    const real x = std::pow(h, 1.5) - std::pow(h - z[k], 1.5);
    xs.push_back(x);
    ys.push_back(v[k]);
    s1 += 1;
    sx += x;
    sxx += x * x;
    sy += v[k];
    sxy += x * v[k];
  }
  BagnoldFit f;
  f.points = xs.size();
  const real det = s1 * sxx - sx * sx;
  if (f.points < 3 || det <= 0) throw ParameterError("bagnold fit points", std::to_string(f.points), ">= 3 inside [0, H]");
  f.a = (s1 * sxy - sx * sy) / det;
  f.v0 = (sy - f.a * sx) / s1;
  real rss = 0;
  for (std::size_t k = 0; k < xs.size(); ++k) rss += std::pow(ys[k] - f.v0 - f.a * xs[k], 2);
  const real sigma2 = rss / static_cast<real>(f.points - 2);
  f.a_error = std::sqrt(sigma2 * s1 / det);
  const real span = f.a * std::pow(h, 1.5);
  f.relative_residual = span != 0 ? std::sqrt(rss / f.points) / std::abs(span) : INFINITY;
  return f;
}

}  // namespace rheodem::analysis
