#pragma once
// Sphere-slab weights: how much of a grain a horizontal slab lo <= z < hi receives when profiles
// are binned along z (the "Function" of MercuryDPM's Coordinates x Function x Fields split).
//   Volume of a sphere (radius r, centre zc) below the plane z = zc + h, |h| <= r (spherical cap):
//     V_below(h) = pi (r + h)^2 (2 r - h) / 3          (0 at h = -r, 4/3 pi r^3 at h = r)
//   Volume inside the slab: V_below(clamp(hi - zc)) - V_below(clamp(lo - zc)).
// The exact volume makes phi(z) smooth and exact for any slab width, even below one diameter;
// counting centres is what many papers do (noisy for slabs thinner than d, biased at walls).
// A weight returns a volume in m^3 and must be zero for slabs that miss [zc - r, zc + r]: the
// profile binner only asks the slabs that the grain's extent touches.
#include <algorithm>
#include <concepts>
#include <numbers>

#include "rheodem/core/config.hpp"

namespace rheodem::analysis {

template <class K>
concept SlabWeight = requires(const K& k, real zc, real r, real lo, real hi) {
  { k(zc, r, lo, hi) } -> std::convertible_to<real>;  // grain volume assigned to [lo, hi), m^3
};

inline real sphere_volume(real r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r; }

// Exact volume of the sphere (centre height zc, radius r) inside lo <= z < hi, m^3.
inline real sphere_slab_volume(real zc, real r, real lo, real hi) {
  if (hi <= lo) return 0.0;
  auto below = [r](real h) {  // cap volume below zc + h
    h = std::clamp(h, -r, r);
    return std::numbers::pi * (r + h) * (r + h) * (2.0 * r - h) / 3.0;
  };
  return below(hi - zc) - below(lo - zc);
}

// Default weight: the exact sphere-slab volume.
struct ExactVolume {
  real operator()(real zc, real r, real lo, real hi) const { return sphere_slab_volume(zc, r, lo, hi); }
};

// The whole grain volume goes to the slab holding its centre (half-open, so each grain is
// counted exactly once over a partition of slabs).
struct CentreCount {
  real operator()(real zc, real r, real lo, real hi) const {
    return (zc >= lo && zc < hi) ? sphere_volume(r) : 0.0;
  }
};

static_assert(SlabWeight<ExactVolume>);
static_assert(SlabWeight<CentreCount>);

}  // namespace rheodem::analysis
