// An elastic (e = 1) frictionless Hertz gas in a fully periodic box: total energy (kinetic +
// Hertz elastic) and momentum are conserved over 10^5 steps.
#include <doctest/doctest.h>

#include <random>

#include "rheodem/rheodem.hpp"
#include "support/approx.hpp"

using namespace rheodem;

TEST_CASE("elastic frictionless gas conserves energy and momentum over 1e5 steps") {
  const double R = 0.5e-3, L = 8e-3, spacing = 1.6e-3;
  ParticleStore s;
  std::mt19937_64 rng(42);
  std::normal_distribution<double> gauss(0.0, 0.2);
  for (int a = 0; a < 5; ++a)
    for (int b = 0; b < 5; ++b)
      for (int c = 0; c < 5; ++c)
        s.add({.x = Vec3((a + 0.5) * spacing, (b + 0.5) * spacing, (c + 0.5) * spacing),
               .v = Vec3(gauss(rng), gauss(rng), gauss(rng)),
               .radius = R});
  Vec3 p0 = Vec3::Zero();
  for (auto& v : s.v) p0 += v;
  for (auto& v : s.v) v -= p0 / static_cast<double>(s.size());  // zero total momentum
  MaterialTable mats(Material{1e6, 0.3, 2500}, PairProps{1.0, 0, 0, 0});
  Simulator<contact::Hertz, contact::friction::None, boundary::PeriodicXY> sim(
      std::move(s), mats, boundary::PeriodicXY(Vec3::Zero(), Vec3(L, L, L), true),
      SimulatorOptions{.dt = 1e-6, .skin = 0.2e-3});
  sim.record_contacts(true);
  const auto law_params = contact::Hertz{}.mix(mats.material(0), mats.material(0), mats.pair(0, 0));
  // Hertz elastic energy of one contact: 8/15 Y* sqrt(R*) overlap^{5/2}
  auto energy = [&] {
    double e = sim.kinetic_energy();
    for (const auto& c : sim.contacts()) {
      const double overlap = 2 * R - c.branch.norm();
      e += 8.0 / 15.0 * law_params.y_eff * std::sqrt(R / 2) * std::pow(overlap, 2.5);
    }
    return e;
  };
  sim.setup();
  const double e0 = energy();
  const double p_scale = sim.particles().mass[0] * 0.2 * std::sqrt(125.0);
  double worst_e = 0, worst_p = 0;
  std::size_t contacts_seen = 0;
  for (int n = 0; n < 100000; ++n) {
    sim.step();
    if (n % 100 == 0) {
      worst_e = std::max(worst_e, std::abs(energy() - e0) / e0);
      worst_p = std::max(worst_p, sim.momentum().norm() / p_scale);
      contacts_seen += sim.contacts().size();
    }
  }
  MESSAGE("max |dE|/E0 = " << worst_e << ", max |p|/p_scale = " << worst_p << ", rebuilds " << sim.rebuild_count());
  CHECK(contacts_seen > 1000);  // it is a colliding gas, not free flight
  CHECK(worst_e < 1e-4);        // velocity Verlet, dt ~ t_c/300: energy error O(dt^2), bounded
  CHECK(worst_p < 1e-12);       // pair forces are exactly antisymmetric
}
