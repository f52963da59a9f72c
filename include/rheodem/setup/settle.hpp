#pragma once
// Letting a granular system come to rest under gravity.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "rheodem/setup/grains.hpp"

namespace rheodem::setup {

// Steps between two tests of a settle's kinetic energy: at least `min_steps`, and at least
// 0.05 sqrt(d/g) of simulated time. Grains released at rest have, after that time, a kinetic
// energy of 1.25e-3 m g d, far above the settle thresholds; a test after a fixed number of tiny
// steps (stiff grains: dt ~ 1e-8 s for E = 70 GPa) would find them still at rest and stop.
inline std::uint64_t settle_test_steps(real diameter, real dt, std::uint64_t min_steps = 200) {
  require_positive("dt", dt, "s");
  require_positive("diameter", diameter, "m");
  const real t = 0.05 * std::sqrt(diameter / standard_gravity);
  return std::max<std::uint64_t>(min_steps, static_cast<std::uint64_t>(std::ceil(t / dt)));
}

// The mean kinetic energy per grain below which a settle stops: that of a fall through
// `ke_fraction` grain diameters, ke_fraction m g d.
inline real settle_energy_threshold(const GrainParams& g, real ke_fraction) {
  return ke_fraction * g.mass() * standard_gravity * g.diameter;
}

// Called after each energy test of a settle with the steps and simulated time spent so far.
using SettleProgress = std::function<void(std::uint64_t steps, real time)>;

// Runs `sim` until the mean kinetic energy per mobile grain is below `ke_fraction` m g d (the
// kinetic energy of a fall through ke_fraction grain diameters), testing every
// settle_test_steps(d, dt) steps; stops at max_time. Returns the time spent.
template <class Sim>
real settle(Sim& sim, const GrainParams& g, real ke_fraction, real max_time, const SettleProgress& progress = {}) {
  const real t0 = sim.time();
  const real n = static_cast<real>(std::max<std::size_t>(1, sim.particles().n_mobile()));
  const real threshold = settle_energy_threshold(g, ke_fraction);
  const auto every = settle_test_steps(g.diameter, sim.options().dt);
  std::uint64_t steps = 0;
  while (sim.time() - t0 < max_time) {
    sim.run(static_cast<std::size_t>(every));
    steps += every;
    if (progress) progress(steps, sim.time() - t0);
    if (sim.kinetic_energy() / n < threshold) break;
  }
  return sim.time() - t0;
}

}  // namespace rheodem::setup
