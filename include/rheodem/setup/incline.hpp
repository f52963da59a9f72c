#pragma once
// Inclined-plane flows as in Dumont et al. ("Microscopic foundation of the mu(I) rheology for dense
// granular flows on inclined planes"): the layer of grains on the rough base. The grains, the
// base and the time step have headers of their own (grains.hpp, rough_base.hpp, time_step.hpp);
// the tilt protocol is protocol.hpp. See docs/incline.md for the method and its choices.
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

#include "rheodem/particles/particle_store.hpp"
#include "rheodem/setup/grains.hpp"
#include "rheodem/setup/rough_base.hpp"
#include "rheodem/setup/settle.hpp"
#include "rheodem/setup/time_step.hpp"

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
