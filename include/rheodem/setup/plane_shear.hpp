#pragma once
// Plane shear at imposed pressure (docs/plane-shear.md): grains between two rough walls of glued
// grains, periodic in x and y, without gravity. The bottom wall is still; the top wall is a
// rigid group (sim/rigid_group.hpp) moving at V along x, its height set by the balance of the
// grains' forces on it against P A.
//  * Walls: the incline's rough base (rough_base.hpp) at the bottom, and the same grains turned
//    upside down, shifted by half a box in x and y, as the top; each backed by a plate of glued
//    grains that no grain passes.
//  * Filling: random sequential insertion between the walls at a low volume fraction; the top
//    wall, pushed by P, then compresses the layer.
//  * Wall dynamics: the mass of the top wall's rough layer, and critical damping of its oscillation
//    on the layer (wall_damping below), so that it neither rings nor lags behind the layer.
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "rheodem/core/material.hpp"
#include "rheodem/particles/particle_store.hpp"
#include "rheodem/setup/grains.hpp"
#include "rheodem/setup/rough_base.hpp"
#include "rheodem/sim/rigid_group.hpp"

namespace rheodem::setup {

struct ShearCell {
  ParticleStore grains;            // the mobile grains, then the two walls' (frozen)
  std::vector<std::uint32_t> top;  // ids of the top wall's grains: its rough layer, then its plate
  std::size_t top_layer = 0;       // how many of them form the rough layer
  real lx = 0, ly = 0;             // box, m
  real bottom_z = 0;               // mean height of the bottom wall's grain tops, m
  real top_mass = 0;               // mass of the top wall's rough layer (not its plate), kg
  // The mean height of the bottoms of the top wall's rough-layer grains in a simulator of this
  // cell, m.
  template <class Sim>
  real top_surface(const Sim& sim) const {
    real z = 0;
    for (std::size_t k = 0; k < top_layer; ++k) {
      const std::uint32_t i = sim.index_of(top[k]);
      z += sim.particles().x[i][2] - sim.particles().radius[i];
    }
    return z / static_cast<real>(top_layer);
  }
};

// n_grains mobile grains inserted at volume fraction `insert_fraction` between the walls of
// `base` (make_rough_base with the same lx, ly).
inline ShearCell make_shear_cell(const GrainParams& g, real lx, real ly, const RoughBase& base, std::size_t n_grains,
                                 real insert_fraction, std::uint64_t seed) {
  require_range("insert_fraction", insert_fraction, 0.0, 0.4, true, false);
  std::mt19937_64 rng(seed);
  real base_top = 0;
  for (const auto& [x, r] : base.grains) base_top = std::max(base_top, x[2] + r);
  const real v_grain = std::numbers::pi / 6.0 * g.diameter * g.diameter * g.diameter;
  const real z0 = base_top + 0.05 * g.diameter;
  const real z1 = z0 + static_cast<real>(n_grains) * v_grain / (lx * ly * insert_fraction) + g.diameter;
  const auto pos = random_insertion(g, n_grains, Vec3(0, 0, z0), Vec3(lx, ly, z1), rng);
  ShearCell c;
  c.lx = lx, c.ly = ly, c.bottom_z = base.top_z;
  for (const auto& [x, r] : pos) c.grains.add({.x = x, .radius = r, .density = g.density});
  for (const auto& [x, r] : base.grains) c.grains.add({.x = x, .radius = r, .density = g.density, .frozen = true});
  // The top wall: the base turned upside down about the plane z = m, shifted by half a box.
  real r_max = 0;
  for (const auto& [x, r] : base.grains) r_max = std::max(r_max, r);
  const real m = z1 + 0.05 * g.diameter + 2 * r_max;
  for (const auto& [x, r] : base.grains) {
    const Vec3 at(std::fmod(x[0] + 0.5 * lx, lx), std::fmod(x[1] + 0.5 * ly, ly), m - x[2]);
    c.top.push_back(c.grains.add({.x = at, .radius = r, .density = g.density, .frozen = true}));
    c.top_mass += c.grains.mass.back();
  }
  c.top_layer = c.top.size();
  // Behind each rough layer a plate no grain passes: glued grains of radius d/2 on a square
  // lattice of spacing at most d/2, their surface at the plate (z = 0 below, z = m above). The
  // rough layers have holes; without the plates grains leak out of the cell.
  const auto nx = static_cast<int>(std::ceil(lx / (0.5 * g.diameter))), ny = static_cast<int>(std::ceil(ly / (0.5 * g.diameter)));
  for (int a = 0; a < nx; ++a)
    for (int b = 0; b < ny; ++b) {
      const real x = (a + 0.5) * lx / nx, y = (b + 0.5) * ly / ny;
      c.grains.add({.x = Vec3(x, y, -g.radius()), .radius = g.radius(), .density = g.density, .frozen = true});
      c.top.push_back(c.grains.add({.x = Vec3(x, y, m + g.radius()), .radius = g.radius(), .density = g.density, .frozen = true}));
    }
  return c;
}

// Critical damping c = 2 sqrt(k M) of a wall of mass M on a layer of `layers` grain layers
// under pressure P: each grain column of cross-section d^2 carries F = P d^2 through `layers`
// Hertz contacts in series, of stiffness dF/dδ = 3 F / (2 δ) at that load, so that the layer's
// stiffness over the area A is k = (A / d^2) (3 F / 2 δ) / layers. A real packing carries the
// load on fewer chains and is softer, which only damps the wall more.
inline real wall_damping(const GrainParams& g, real pressure, real area, real mass, real layers) {
  require_positive("pressure", pressure, "Pa");
  require_positive("layers", layers);
  const real d = g.diameter, f = pressure * d * d;
  const real e_star = y_eff(g.material(), g.material()), r_star = 0.25 * d;
  const real delta = std::pow(3.0 * f / (4.0 * e_star * std::sqrt(r_star)), 2.0 / 3.0);
  const real k = area / (d * d) * (1.5 * f / delta) / layers;
  return 2.0 * std::sqrt(k * mass);
}

// The top wall as a rigid group at velocity V along x, pushed down by P over the box.
inline RigidGroup top_wall(const ShearCell& c, const GrainParams& g, real velocity, real pressure, real layers) {
  const real area = c.lx * c.ly;
  return RigidGroup(c.top, Vec3(velocity, 0, 0),
                    PressureControl{pressure, area, c.top_mass, wall_damping(g, pressure, area, c.top_mass, layers)});
}

}  // namespace rheodem::setup
