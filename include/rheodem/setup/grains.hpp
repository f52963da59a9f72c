#pragma once
// The grains of a setup: their material and size distribution (the paper's glass beads by
// default), and random sequential insertion of non-overlapping grains.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "rheodem/core/error.hpp"
#include "rheodem/core/material.hpp"
#include "rheodem/core/vec.hpp"

namespace rheodem::setup {

inline constexpr real standard_gravity = 9.81;  // m/s^2

// The paper's grains (glass beads): d = 1 mm, rho = 2500 kg/m^3, E = 1 MPa, mu_s = 0.5, mu_r = 0.01.
// Poisson ratio and restitution are not given by the paper; our defaults are documented choices.
struct GrainParams {
  real diameter = 1e-3;        // m
  real density = 2500.0;       // kg/m^3
  real youngs_modulus = 1e6;   // Pa
  real poisson_ratio = 0.3;    // typical of glass (0.2-0.3)
  real restitution = 0.5;      // not given in the paper; dense-flow rheology depends weakly on it
  real mu_s = 0.5;             // sliding friction
  real mu_r = 0.01;            // rolling friction (cdt)
  real polydispersity = 0.0;   // relative spread of the radii (0 = monodisperse): the half-width of a
                               // uniform distribution, or the standard deviation of a Gaussian
  bool gaussian = false;       // Gaussian radii (truncated at +-2.5 sigma) instead of uniform

  Material material() const { return {youngs_modulus, poisson_ratio, density}; }
  PairProps pair() const { return {restitution, mu_s, mu_r, 0.0}; }
  real radius() const { return 0.5 * diameter; }
  real mass() const { return std::numbers::pi / 6.0 * diameter * diameter * diameter * density; }

  void validate() const {
    require_positive("diameter", diameter, "m");
    require_positive("density", density, "kg/m^3");
    require_positive("youngs_modulus", youngs_modulus, "Pa");
    require_range("poisson_ratio", poisson_ratio, 0.0, 0.5);
    require_range("restitution", restitution, 0.05, 1.0, true, false);
    require_range("mu_s", mu_s, 0.0, 10.0);
    require_range("mu_r", mu_r, 0.0, 1.0);
    require_range("polydispersity", polydispersity, 0.0, gaussian ? 0.12 : 0.3, false, false);
  }
};

inline real draw_radius(const GrainParams& g, std::mt19937_64& rng) {
  if (g.polydispersity == 0.0) return g.radius();
  if (g.gaussian) {
    std::normal_distribution<real> n(1.0, g.polydispersity);
    return g.radius() * std::clamp(n(rng), 1.0 - 2.5 * g.polydispersity, 1.0 + 2.5 * g.polydispersity);
  }
  std::uniform_real_distribution<real> u(1.0 - g.polydispersity, 1.0 + g.polydispersity);
  return g.radius() * u(rng);
}

// Random sequential addition of non-overlapping spheres in the box [lo, hi) (periodic in x, y),
// using a coarse grid for the overlap checks. Throws if the target count cannot be placed.
inline std::vector<std::pair<Vec3, real>> random_insertion(const GrainParams& g, std::size_t count, const Vec3& lo,
                                                           const Vec3& hi, std::mt19937_64& rng,
                                                           const std::vector<std::pair<Vec3, real>>& existing = {}) {
  const real cell = g.diameter * (1.0 + (g.gaussian ? 2.5 : 1.0) * g.polydispersity);
  std::array<int, 3> nc{};
  for (int k = 0; k < 3; ++k) nc[k] = std::max(1, static_cast<int>((hi[k] - lo[k]) / cell));
  const Vec3 len = hi - lo;
  std::vector<std::vector<std::uint32_t>> grid(static_cast<std::size_t>(nc[0]) * nc[1] * nc[2]);
  std::vector<std::pair<Vec3, real>> placed;
  auto cell_of = [&](const Vec3& x, int k) {
    return std::clamp(static_cast<int>((x[k] - lo[k]) / len[k] * nc[k]), 0, nc[k] - 1);
  };
  auto fits = [&](const Vec3& x, real r, const std::vector<std::pair<Vec3, real>>& others, bool use_grid) {
    auto overlap = [&](const std::pair<Vec3, real>& o) {
      Vec3 d = x - o.first;
      for (int k = 0; k < 2; ++k) d[k] -= len[k] * std::nearbyint(d[k] / len[k]);
      return d.squaredNorm() < (r + o.second) * (r + o.second);
    };
    if (!use_grid) {
      for (const auto& o : others)
        if (overlap(o)) return false;
      return true;
    }
    const int cx = cell_of(x, 0), cy = cell_of(x, 1), cz = cell_of(x, 2);
    for (int dz = -1; dz <= 1; ++dz) {
      const int z = cz + dz;
      if (z < 0 || z >= nc[2]) continue;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = ((cx + dx) % nc[0] + nc[0]) % nc[0], yy = ((cy + dy) % nc[1] + nc[1]) % nc[1];
          for (auto q : grid[(static_cast<std::size_t>(z) * nc[1] + yy) * nc[0] + xx])
            if (overlap(placed[q])) return false;
        }
    }
    return true;
  };
  std::uniform_real_distribution<real> u(0.0, 1.0);
  std::size_t attempts = 0;
  const std::size_t max_attempts = 200 * count + 1000;
  while (placed.size() < count) {
    if (++attempts > max_attempts)
      throw ParameterError("insertion volume", "too small for " + std::to_string(count) + " grains",
                           "a taller insertion region (lower target volume fraction)");
    const real r = draw_radius(g, rng);
    Vec3 x;
    for (int k = 0; k < 3; ++k) x[k] = lo[k] + u(rng) * len[k];
    if (x[2] - r < lo[2] || x[2] + r > hi[2]) continue;
    if (!fits(x, r, existing, false) && !existing.empty()) continue;
    if (!fits(x, r, placed, true)) continue;
    grid[(static_cast<std::size_t>(cell_of(x, 2)) * nc[1] + cell_of(x, 1)) * nc[0] + cell_of(x, 0)].push_back(
        static_cast<std::uint32_t>(placed.size()));
    placed.push_back({x, r});
  }
  return placed;
}

}  // namespace rheodem::setup
