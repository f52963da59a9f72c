// Two glass grains (d = 1 mm, E = 1 MPa) collide obliquely with Hertz + tangential history + cdt
// rolling friction; prints the impact summary. The smallest complete use of the Simulator.
#include <cstdio>

#include "rheodem/rheodem.hpp"

int main() {
  using namespace rheodem;
  ParticleStore s;
  s.add({.x = Vec3(-0.55e-3, -0.2e-3, 0), .v = Vec3(0.5, 0, 0), .omega = Vec3(0, 0, 20)});
  s.add({.x = Vec3(0.55e-3, 0.2e-3, 0), .v = Vec3(-0.5, 0, 0)});
  presets::FrictionalHertz sim(std::move(s), MaterialTable(Material{1e6, 0.3, 2500}, PairProps{0.5, 0.5, 0.01, 0}),
                               boundary::PeriodicXY(Vec3(-5e-3, -5e-3, 0), Vec3(5e-3, 5e-3, 0)),
                               SimulatorOptions{.dt = 1e-6, .skin = 0.1e-3});
  sim.run(1000);
  for (std::uint32_t id = 0; id < 2; ++id) {
    const auto i = sim.index_of(id);
    const auto& p = sim.particles();
    std::printf("grain %u: v = (%+.4f %+.4f %+.4f) m/s  omega = (%+.2f %+.2f %+.2f) rad/s\n", id, p.v[i][0],
                p.v[i][1], p.v[i][2], p.omega[i][0], p.omega[i][1], p.omega[i][2]);
  }
  return 0;
}
