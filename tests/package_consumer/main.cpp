// A user's program built only through find_package(rheodem): two grains collide head-on.
#include <rheodem/rheodem.hpp>

#include <cstdio>

// rheodem::rheodem is serial; rheodem::openmp brings OpenMP and the threaded engine
#if defined(EXPECT_OPENMP) && EXPECT_OPENMP && !defined(RHEODEM_HAVE_OPENMP)
#error "rheodem::openmp must define RHEODEM_HAVE_OPENMP"
#endif
#if defined(EXPECT_OPENMP) && !EXPECT_OPENMP && defined(RHEODEM_HAVE_OPENMP)
#error "rheodem::rheodem must not impose OpenMP on its consumer"
#endif

int main() {
  using namespace rheodem;
  ParticleStore s;
  s.add({.x = Vec3(-0.6e-3, 0, 0), .v = Vec3(0.5, 0, 0)});
  s.add({.x = Vec3(0.6e-3, 0, 0), .v = Vec3(-0.5, 0, 0)});
  presets::FrictionalHertz sim(std::move(s), MaterialTable(Material{}, PairProps{}),
                               boundary::PeriodicXY(Vec3(-0.01, -0.01, 0), Vec3(0.01, 0.01, 0)),
                               SimulatorOptions{.dt = 1e-6, .skin = 1e-4, .threads = 2});
  sim.run(2000);
  const double v_out = sim.particles().v[sim.index_of(1)][0] - sim.particles().v[sim.index_of(0)][0];
  std::printf("relative velocity after impact: %.6f m/s (e = %.4f)\n", v_out, v_out / 1.0);
  return (v_out > 0.4 && v_out < 0.6) ? 0 : 1;  // e = 0.5 requested
}
