#pragma once
// Inclined-plane flows as in Dumont et al. ("Microscopic foundation of the mu(I) rheology for dense
// granular flows on inclined planes"): grains, the rough base, the filling
// and the tilt protocol. See docs/incline.md for the method and its choices.
//
//  * Rough base: the way experimenters glue beads: pour about two layers of grains on a flat
//    frictional plate, let them settle, keep the grains touching the plate and freeze them. The
//    plate stays under the base (grains may not fall through holes), as in experiments.
//  * Filling: random sequential insertion of non-overlapping grains at a low volume fraction
//    above the base, then settling under normal gravity until the kinetic energy has relaxed.
//  * Protocol: tilt gravity to 30 deg for `tilt_duration`, then hold the target angle; the flow
//    is declared steady when the window-averaged mean velocity and kinetic energy stop changing.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "rheodem/core/error.hpp"
#include "rheodem/core/material.hpp"
#include "rheodem/particles/particle_store.hpp"
#include "rheodem/sim/timestep.hpp"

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

// Time-step limits, as fractions of min(Rayleigh time, Hertz time at v_max) (sim/timestep.hpp):
//  * guideline, 10 %: LIGGGHTS's rule (its examples stay below it; `fix check/timestep/gran`
//    warns above it);
//  * refusal, 20 %: above it a head-on Hertz impact at the incline's speeds loses its
//    restitution by more than 5 % (e = 0.5; velocity Verlet goes unstable, e > 1, from about
//    70 %), measured by examples/timestep_scan (docs/timestep.md);
//  * recommended (the default), 5 %.
inline constexpr real time_step_guideline_fraction = 0.1;
inline constexpr real time_step_refusal_fraction = 0.2;

struct TimeStepLimit {
  real rayleigh, hertz;  // s, for the smallest grain
  real guideline;        // s: above it, a warning
  real refusal;          // s: above it, refused
  real recommended;      // s: the default
};
inline TimeStepLimit time_step_limit(const GrainParams& g, real v_max) {
  const real r_min = g.radius() * (1.0 - (g.gaussian ? 2.5 : 1.0) * g.polydispersity);
  const real tr = rayleigh_time(g.material(), r_min);
  const real th = hertz_time(g.material(), r_min, std::max(v_max, real(0.1)));
  const real t = std::min(tr, th);
  return {tr, th, time_step_guideline_fraction * t, time_step_refusal_fraction * t, 0.5 * time_step_guideline_fraction * t};
}

// A checked time step: the dt to use, and a warning (empty unless dt is above the guideline)
// for the caller to show.
struct TimeStep {
  real dt = 0;
  real percent_of_limiting_time = 0;  // dt as % of min(Rayleigh, Hertz time)
  bool above_guideline = false;
  std::string warning;
};
// Returns the recommended dt when requested <= 0; throws ParameterError above the refusal limit.
// A limit printed to 6 digits and typed back (rounded up by up to 5e-6) counts as the limit.
inline TimeStep check_time_step(const GrainParams& g, real requested, real v_max) {
  const TimeStepLimit t = time_step_limit(g, v_max);
  constexpr real typed = 1.0 + 1e-5;
  const real dt = requested <= 0 ? t.recommended : requested;
  const std::string times = "Rayleigh time " + detail::format_short(t.rayleigh) + " s, Hertz time " +
                            detail::format_short(t.hertz) + " s at v_max = " + detail::format_short(v_max) + " m/s";
  if (dt > t.refusal * typed)
    throw ParameterError("dt", detail::format_real(dt) + " s",
                         "(0, " + detail::format_real(t.refusal) + "] s = 20 % of min(" + times +
                             "); a collision is no longer resolved above it");
  TimeStep r;
  r.dt = dt;
  r.percent_of_limiting_time = 100 * dt / std::min(t.rayleigh, t.hertz);
  r.above_guideline = dt > t.guideline * typed;
  if (r.above_guideline)
    r.warning = "dt = " + detail::format_real(dt) + " s is " + detail::format_short(r.percent_of_limiting_time) +
                " % of min(" + times + "), above the 10 % guideline (up to 20 % is allowed): a damped collision's restitution " +
                "is off by up to about 5 % there (docs/timestep.md)";
  return r;
}
// The dt alone (callers that only take the default or a checked value, without showing warnings).
inline real checked_time_step(const GrainParams& g, real requested, real v_max) {
  return check_time_step(g, requested, v_max).dt;
}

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

}  // namespace rheodem::setup

// ----------------------------------------------------------------------------------------------
// Building the system: needs the simulator.
#include "rheodem/sim/presets.hpp"

namespace rheodem::setup {

struct Geometry {
  real lx_d = 20, ly_d = 20;  // base size in grain diameters
  real h_i_d = 10;            // initial vertical layer thickness in grain diameters
  void validate() const {
    require_range("lx", lx_d, 4.0, 1e4, false, false, "d");
    require_range("ly", ly_d, 4.0, 1e4, false, false, "d");
    require_range("H_i", h_i_d, 1.0, 1e4, false, false, "d");
  }
};

// Runs `sim` until the mean kinetic energy per mobile grain is below `ke_fraction` m g d (the
// kinetic energy of a fall through ke_fraction grain diameters), checking every `check_every`
// steps; stops at max_time. Returns the time spent.
template <class Sim>
real settle(Sim& sim, const GrainParams& g, real ke_fraction, real max_time, std::size_t check_every = 200) {
  const real t0 = sim.time();
  const real n = static_cast<real>(std::max<std::size_t>(1, sim.particles().n_mobile()));
  const real threshold = ke_fraction * g.mass() * standard_gravity * g.diameter;
  while (sim.time() - t0 < max_time) {
    sim.run(check_every);
    if (sim.kinetic_energy() / n < threshold) break;
  }
  return sim.time() - t0;
}

// The rough base: pours ~2 layers on a flat frictional plate (z = 0), settles them with friction,
// keeps every grain touching the plate (centre within 2 % of its radius of the plate).
inline RoughBase make_rough_base(const GrainParams& g, real lx, real ly, std::uint64_t seed, real dt) {
  std::mt19937_64 rng(seed ^ 0x5eedba5eULL);
  const real v_grain = std::numbers::pi / 6.0 * g.diameter * g.diameter * g.diameter;
  const auto count = static_cast<std::size_t>(2.0 * 0.6 * lx * ly * g.diameter / v_grain);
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
  settle(sim, g, 1e-5, 1.0);
  std::vector<std::pair<Vec3, real>> keep;
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.x[i][2] < 1.02 * p.radius[i]) keep.push_back({Vec3(p.x[i][0], p.x[i][1], p.radius[i]), p.radius[i]});
  return summarise_base(std::move(keep), lx, ly);
}

// Base (frozen) plus the mobile grains of a layer of initial thickness ~H_i, inserted at random
// at volume fraction 0.3 above the base and not yet settled. The count is that of a layer of
// volume fraction 0.6 and thickness H_i; the settled thickness is measured afterwards.
inline ParticleStore make_layer(const GrainParams& g, const Geometry& geo, const RoughBase& base, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const real lx = geo.lx_d * g.diameter, ly = geo.ly_d * g.diameter;
  const real v_grain = std::numbers::pi / 6.0 * g.diameter * g.diameter * g.diameter;
  const auto count = static_cast<std::size_t>(0.6 * lx * ly * geo.h_i_d * g.diameter / v_grain);
  const real z0 = base.top_z + 0.05 * g.diameter;
  const real height = 0.6 / 0.3 * geo.h_i_d * g.diameter + 2 * g.diameter;
  const auto pos = random_insertion(g, count, Vec3(0, 0, z0), Vec3(lx, ly, z0 + height), rng);
  ParticleStore s;
  for (const auto& [x, r] : pos) s.add({.x = x, .radius = r, .density = g.density});
  for (const auto& [x, r] : base.grains) s.add({.x = x, .radius = r, .density = g.density, .frozen = true});
  return s;
}

}  // namespace rheodem::setup
