#pragma once
// Layering order parameter from a fine volume-fraction profile, and the "ordered flow" flag.
//   phi_k = sum_i V(i in slab k) / (lx ly w),   w = d / 20 by default,
// with V the exact sphere-slab volume (slab_volume.hpp), so phi(z) resolves layers thinner than d.
// In each window of W = 4 d (sliding by d / 2), with Hann weights h_k = sin^2(pi (k + 1/2) / n)
// (they keep a trend of phi across the window, e.g. near the free surface, out of the band):
//   m     = sum h_k phi_k / sum h_k
//   A(l)  = 2 |sum h_k (phi_k - m) exp(-2 pi i z_k / l)| / sum h_k     (a cosine of amplitude a gives a)
//   L     = max over l in [0.8 d, 1.0 d] of A(l) / m                    (41 wavelengths)
// Close-packed layers stacked at spacing s = sqrt(2/3) d = 0.816 d give L = 2 F(pi d / s) = 0.24
// (F(u) = 3 (sin u - u cos u) / u^3, the form factor of a sphere of radius d / 2); layers sliding
// over each other at s ~ 0.9 d give more (0.4). An amorphous packing gives only the noise of its
// density fluctuations, which shrinks as the box area grows (tests: L < 0.05 for 10 d x 10 d).
// The band starts at 0.8 d: close-packed layers cannot be closer than 0.816 d.
//
// Ordered flow (classify_order): above z_base + 5 d (the rough base layers the packing next to it
// in any flow) and below z_top (pass the free surface minus ~2 d), the flow is ORDERED if both
//   mean L over the windows lying wholly in that range >= 0.1   and
//   crystal fraction of the grains in that range (local_structure.hpp) >= 0.2.
// Both are needed: a small box can show layering noise of a few per cent, and a crystallite at rest
// can raise the crystal fraction without layers spanning the flow. The thresholds sit between what
// the tests measure for layered stacks (L >= 0.18 with 0.05 d jitter, crystal fraction ~1) and for
// amorphous packings (L < 0.05, crystal fraction < 0.05).
// A layer too thin for that range (less than one layering window, 4 d, plus one window step between
// z_base + 5 d and z_top) is judged on the 4.5 d just below z_top: an 8 d
// frictionless layer can crystallise whole, and a rule that cannot see it would pass it as
// amorphous. The crystal fraction keeps a frictional layer, layered next to its base only, out.
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "rheodem/analysis/local_structure.hpp"
#include "rheodem/analysis/slab_volume.hpp"
#include "rheodem/core/error.hpp"
#include "rheodem/core/vec.hpp"

namespace rheodem::analysis {

struct LayeringParams {
  real d = 1e-3;                            // grain diameter, m (radius d/2 when no radii are given)
  real lx = 0.0, ly = 0.0;                  // box lengths, m: slab volume lx ly w
  real z_lo = 0.0, z_hi = 0.0;              // profile range, m
  real slab_width = 0.0;                    // w, m; 0 = d / 20
  real window = 0.0;                        // W, m; 0 = 4 d
  real window_step = 0.0;                   // m; 0 = d / 2
  real lambda_min = 0.8, lambda_max = 1.0;  // band, in units of d
  std::size_t lambda_samples = 41;
};

struct LayeringProfile {
  real d = 0.0, slab_width = 0.0;
  std::vector<real> z, phi;                // fine profile: slab centres (m) and phi
  std::vector<real> window_lo, window_hi;  // window extents, m
  std::vector<real> window_phi;            // Hann-weighted mean phi of the window
  std::vector<real> amplitude;             // L of the window (NaN where the window is empty)
  std::vector<real> wavelength;            // the l of the maximum, m

  std::size_t windows() const { return amplitude.size(); }
  // Mean L of the windows lying wholly inside [from, to]; NaN if none; count in *used.
  real average(real from, real to, std::size_t* used = nullptr) const {
    const real eps = 1e-9 * d;
    real sum = 0.0;
    std::size_t n = 0;
    for (std::size_t k = 0; k < windows(); ++k)
      if (window_lo[k] >= from - eps && window_hi[k] <= to + eps && std::isfinite(amplitude[k]))
        sum += amplitude[k], ++n;
    if (used) *used = n;
    return n > 0 ? sum / static_cast<real>(n) : std::numeric_limits<real>::quiet_NaN();
  }
};

namespace detail {
inline LayeringParams resolved(LayeringParams p) {
  require_positive("LayeringParams.d", p.d, "m");
  if (p.slab_width == 0.0) p.slab_width = p.d / 20.0;
  if (p.window == 0.0) p.window = 4.0 * p.d;
  if (p.window_step == 0.0) p.window_step = 0.5 * p.d;
  require_positive("LayeringParams.slab_width", p.slab_width, "m");
  require_range("LayeringParams.window", p.window, 4.0 * p.slab_width, INFINITY, false, true, "m");
  require_positive("LayeringParams.window_step", p.window_step, "m");
  require_positive("LayeringParams.lambda_min", p.lambda_min);
  require_range("LayeringParams.lambda_max", p.lambda_max, p.lambda_min, INFINITY);
  require_range("LayeringParams.lambda_samples", static_cast<real>(p.lambda_samples), 1, 1e6);
  return p;
}
}  // namespace detail

// phi in slabs [z_lo + k w, z_lo + (k + 1) w) covering [z_lo, z_hi).
inline std::vector<real> fine_phi_profile(std::span<const Vec3> x, std::span<const real> radius,
                                          const LayeringParams& params) {
  const LayeringParams p = detail::resolved(params);
  require_positive("LayeringParams.lx", p.lx, "m");
  require_positive("LayeringParams.ly", p.ly, "m");
  require_positive("LayeringParams.z_hi - z_lo", p.z_hi - p.z_lo, "m");
  if (!radius.empty() && radius.size() != x.size())
    throw ParameterError("radius span size", std::to_string(radius.size()), "0 or " + std::to_string(x.size()));
  const auto n = static_cast<std::size_t>(std::ceil((p.z_hi - p.z_lo) / p.slab_width - 1e-9));
  std::vector<real> phi(n, 0.0);
  const real vol = p.lx * p.ly * p.slab_width;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const real r = radius.empty() ? 0.5 * p.d : radius[i], zc = x[i].z();
    // Only the slabs the grain's extent touches.
    const real k0 = std::max(0.0, std::floor((zc - r - p.z_lo) / p.slab_width));
    const real k1 = std::min(static_cast<real>(n) - 1.0, std::floor((zc + r - p.z_lo) / p.slab_width));
    for (real k = k0; k <= k1; k += 1.0) {
      const real lo = p.z_lo + k * p.slab_width;
      phi[static_cast<std::size_t>(k)] += sphere_slab_volume(zc, r, lo, lo + p.slab_width) / vol;
    }
  }
  return phi;
}

// Layering of a given fine profile: phi[k] in slabs of width params.slab_width from params.z_lo
// (any code's phi(z) works; z_hi, lx and ly are not used).
inline LayeringProfile layering_from_phi(std::span<const real> phi, const LayeringParams& params) {
  const LayeringParams p = detail::resolved(params);
  const real nan = std::numeric_limits<real>::quiet_NaN();
  LayeringProfile out;
  out.d = p.d;
  out.slab_width = p.slab_width;
  for (std::size_t k = 0; k < phi.size(); ++k) {
    out.z.push_back(p.z_lo + (static_cast<real>(k) + 0.5) * p.slab_width);
    out.phi.push_back(phi[k]);
  }
  const auto per_window = static_cast<std::size_t>(std::llround(p.window / p.slab_width));
  const auto step = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(p.window_step / p.slab_width)));
  std::vector<real> h(per_window);
  for (std::size_t k = 0; k < per_window; ++k)
    h[k] = std::pow(std::sin(std::numbers::pi * (static_cast<real>(k) + 0.5) / static_cast<real>(per_window)), 2);
  for (std::size_t s = 0; s + per_window <= phi.size(); s += step) {
    real hs = 0.0, m = 0.0;
    for (std::size_t k = 0; k < per_window; ++k) hs += h[k], m += h[k] * phi[s + k];
    m /= hs;
    real best = nan, best_l = nan;
    if (m > 0.0) {
      best = 0.0;
      for (std::size_t q = 0; q < p.lambda_samples; ++q) {
        const real t = p.lambda_samples > 1 ? static_cast<real>(q) / static_cast<real>(p.lambda_samples - 1) : 0.0;
        const real lambda = (p.lambda_min + t * (p.lambda_max - p.lambda_min)) * p.d;
        std::complex<real> sum(0.0);
        for (std::size_t k = 0; k < per_window; ++k)
          // The phase is measured from the window start: only the modulus is used.
          sum += h[k] * (phi[s + k] - m) *
                 std::polar(1.0, -2.0 * std::numbers::pi * (static_cast<real>(k) + 0.5) * p.slab_width / lambda);
        const real a = 2.0 * std::abs(sum) / hs / m;
        if (a > best) best = a, best_l = lambda;
      }
    }
    out.window_lo.push_back(p.z_lo + static_cast<real>(s) * p.slab_width);
    out.window_hi.push_back(p.z_lo + static_cast<real>(s + per_window) * p.slab_width);
    out.window_phi.push_back(m);
    out.amplitude.push_back(best);
    out.wavelength.push_back(best_l);
  }
  return out;
}

inline LayeringProfile layering_profile(std::span<const Vec3> x, std::span<const real> radius,
                                        const LayeringParams& params) {
  return layering_from_phi(fine_phi_profile(x, radius, params), params);
}

struct OrderedFlowRule {
  real z_base = 0.0;                 // bed height, m
  real min_height = 5.0;             // in d: only windows and grains above z_base + min_height d
  real z_top = INFINITY;             // upper bound, m (e.g. the free surface minus 2 d)
  real min_layering = 0.1;           // on the mean L
  real min_crystal_fraction = 0.2;   // on the crystal-like fraction of the grains in range
};

// The lower end of the range the rule judges: z_base + min_height d, or, for a layer too thin
// for one window plus one window step (`need`, m) above that, z_top - need.
inline real judged_from(const OrderedFlowRule& rule, real d, real need) {
  const real from = rule.z_base + rule.min_height * d;
  return rule.z_top - from < need ? rule.z_top - need : from;
}

struct OrderVerdict {
  bool ordered = false;
  real layering = std::numeric_limits<real>::quiet_NaN();          // mean L in range
  real crystal_fraction = std::numeric_limits<real>::quiet_NaN();  // in range
  std::size_t windows = 0, grains = 0;                              // what the two numbers rest on
  real from = 0, to = 0;                                            // the range judged, m
  bool thin_layer = false;                                          // the thin-layer range was used
};

// The rule of the header comment; `structure` and `x` are the same grains (the layering profile
// may come from any source on the same z axis). NaN values (nothing in range) give ordered = false.
inline OrderVerdict classify_order(const LayeringProfile& layering, const LocalStructure& structure,
                                   std::span<const Vec3> x, const OrderedFlowRule& rule) {
  RHEODEM_ASSERT(structure.size() == x.size(), "classify_order: structure and positions differ in size");
  require_positive("LayeringProfile.d", layering.d, "m");
  OrderVerdict v;
  // one window wide plus one window step, so that a whole window always fits in the range
  const std::size_t nw = layering.windows();
  const real span = nw > 0 ? layering.window_hi[0] - layering.window_lo[0] : 0.0;
  const real step = nw > 1 ? layering.window_lo[1] - layering.window_lo[0] : 0.0;
  const real from = judged_from(rule, layering.d, span + step);
  v.thin_layer = from != rule.z_base + rule.min_height * layering.d;
  v.from = from;
  v.to = rule.z_top;
  v.layering = layering.average(from, rule.z_top, &v.windows);
  std::size_t crystal = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (x[i].z() >= from && x[i].z() <= rule.z_top) ++v.grains, crystal += structure.crystal[i];
  if (v.grains > 0) v.crystal_fraction = static_cast<real>(crystal) / static_cast<real>(v.grains);
  v.ordered = v.layering >= rule.min_layering && v.crystal_fraction >= rule.min_crystal_fraction;
  return v;
}

inline OrderVerdict classify_order(std::span<const Vec3> x, std::span<const real> radius, const StructureParams& sp,
                                   const LayeringParams& lp, const OrderedFlowRule& rule) {
  return classify_order(layering_profile(x, radius, lp), local_structure(x, radius, sp), x, rule);
}

}  // namespace rheodem::analysis
