#pragma once
// Letting a granular system come to rest under gravity.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "rheodem/setup/grains.hpp"

namespace rheodem::setup {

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

}  // namespace rheodem::setup
