#pragma once
// A rough base glued the way experimenters glue beads: about two layers poured on a flat
// frictional plate, settled, and the grains touching the plate kept and frozen (docs/incline.md).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "rheodem/setup/grains.hpp"
#include "rheodem/setup/settle.hpp"
#include "rheodem/sim/presets.hpp"

namespace rheodem::setup {

// Geometry of a rough base, with the numbers that describe its roughness.
struct RoughBase {
  std::vector<std::pair<Vec3, real>> grains;  // centre, radius; the plate is z = 0
  real coverage = 0;       // fraction of the plate area covered by the grains' equatorial disks
  real top_z = 0;          // mean height of the grains' tops, m
  real roughness_rms = 0;  // rms of the grain-top heights, m (0 for a monodisperse base on a plate)
  real mean_gap = 0;       // mean distance from a grain to its nearest base neighbour minus contact, m
};

inline RoughBase summarise_base(std::vector<std::pair<Vec3, real>> grains, real lx, real ly) {
  RoughBase b;
  b.grains = std::move(grains);
  real area = 0, top = 0, top2 = 0;
  for (const auto& [x, r] : b.grains) {
    area += std::numbers::pi * r * r;
    top += x[2] + r;
    top2 += (x[2] + r) * (x[2] + r);
  }
  const real n = static_cast<real>(std::max<std::size_t>(1, b.grains.size()));
  b.coverage = area / (lx * ly);
  b.top_z = top / n;
  b.roughness_rms = std::sqrt(std::max(real(0), top2 / n - b.top_z * b.top_z));
  real gap = 0;
  for (std::size_t i = 0; i < b.grains.size(); ++i) {
    real best = INFINITY;
    for (std::size_t j = 0; j < b.grains.size(); ++j) {
      if (i == j) continue;
      Vec3 d = b.grains[i].first - b.grains[j].first;
      d[0] -= lx * std::nearbyint(d[0] / lx);
      d[1] -= ly * std::nearbyint(d[1] / ly);
      best = std::min(best, d.norm() - b.grains[i].second - b.grains[j].second);
    }
    gap += std::isfinite(best) ? best : 0;
  }
  b.mean_gap = gap / n;
  return b;
}

// Grains poured for a rough base on lx x ly: about two layers at volume fraction 0.6.
inline std::size_t rough_base_pour_count(const GrainParams& g, real lx, real ly) {
  const real v_grain = std::numbers::pi / 6.0 * g.diameter * g.diameter * g.diameter;
  return static_cast<std::size_t>(2.0 * 0.6 * lx * ly * g.diameter / v_grain);
}

// The rough base: pours ~2 layers on a flat frictional plate (z = 0), settles them with friction,
// keeps every grain touching the plate (centre within 2 % of its radius of the plate). `progress`
// hears of the pour's settle (steps, simulated time) at each of its energy tests.
inline RoughBase make_rough_base(const GrainParams& g, real lx, real ly, std::uint64_t seed, real dt,
                                 const SettleProgress& progress = {}) {
  std::mt19937_64 rng(seed ^ 0x5eedba5eULL);
  const auto count = rough_base_pour_count(g, lx, ly);
  const auto pos = random_insertion(g, count, Vec3(0, 0, 0), Vec3(lx, ly, 8.0 * g.diameter), rng);
  ParticleStore s;
  for (const auto& [x, r] : pos) s.add({.x = x, .radius = r, .density = g.density});
  boundary::PeriodicXY b(Vec3::Zero(), Vec3(lx, ly, 0));
  b.set_gravity(Vec3(0, 0, -standard_gravity));
  b.add_wall({0.0, +1, 0});
  GrainParams pour = g;
  pour.mu_s = std::max(g.mu_s, real(0.5));  // a frictional pour, whatever the flow's friction
  pour.mu_r = std::max(g.mu_r, real(0.01));
  presets::FrictionalHertz sim(std::move(s), MaterialTable(pour.material(), pour.pair()), b,
                               SimulatorOptions{.dt = dt, .skin = 0.1 * g.diameter});
  settle(sim, g, 1e-5, 1.0, progress);
  std::vector<std::pair<Vec3, real>> keep;
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.x[i][2] < 1.02 * p.radius[i]) keep.push_back({Vec3(p.x[i][0], p.x[i][1], p.radius[i]), p.radius[i]});
  RoughBase base = summarise_base(std::move(keep), lx, ly);
  // a settled pour covers about 0.65 of the plate; far less means the grains never came down
  if (base.coverage < 0.3)
    throw std::runtime_error("the rough base covers only " + detail::format_short(base.coverage) +
                             " of the plate, where a settled pour covers about 0.65 (time step " +
                             detail::format_short(dt) + " s, base " + detail::format_short(lx / g.diameter) + " d x " +
                             detail::format_short(ly / g.diameter) +
                             " d): its pour has most likely not come down within the 1 s it is given");
  return base;
}

}  // namespace rheodem::setup
