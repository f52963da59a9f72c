// timestep_scan: where velocity Verlet + Hertz (with its restitution damping) stops resolving a
// collision. Two grains of the incline's default material meet head on at a given approach
// speed; for each time step, given as a fraction of the Rayleigh time T_R, the impact is run
// from several starting phases (the step at which contact begins) and the worst deviation of the
// restitution and of the maximum overlap from a reference run at dt = 0.1 % T_R is printed.
// See docs/timestep.md.
//
// usage: timestep_scan [v_approach_m_per_s (default 1.63, the incline's v_max at H_i = 20 d)]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "rheodem/rheodem.hpp"
#include "rheodem/setup/incline.hpp"

using namespace rheodem;

namespace {

struct Impact {
  double restitution = NAN, max_overlap = NAN;
  bool fault = false;  // the simulator stopped it: the integration diverged
};

// frozen: the partner is glued (m* = m, as a grain on the base); else both move (m* = m/2).
Impact head_on(const setup::GrainParams& g, double e, double v, double dt, double phase, bool frozen) {
  const double R = g.radius();
  // the gap closes in (1 + phase) steps of the approach, so contact starts at a chosen sub-step
  const double gap = (2.0 + phase) * v * dt;
  ParticleStore s;
  if (frozen) {
    s.add({.x = Vec3(-(R + gap), 0, 0), .v = Vec3(v, 0, 0), .radius = R, .density = g.density});
    s.add({.x = Vec3(R, 0, 0), .radius = R, .density = g.density, .frozen = true});
  } else {
    s.add({.x = Vec3(-(R + gap / 2), 0, 0), .v = Vec3(v / 2, 0, 0), .radius = R, .density = g.density});
    s.add({.x = Vec3(R + gap / 2, 0, 0), .v = Vec3(-v / 2, 0, 0), .radius = R, .density = g.density});
  }
  MaterialTable mats(g.material(), PairProps{e, 0.0, 0.0, 0.0});
  const double box = 20 * R + 4 * gap;
  Simulator<contact::Hertz, contact::friction::None, boundary::PeriodicXY> sim(
      std::move(s), mats, boundary::PeriodicXY(Vec3(-box, -box, 0), Vec3(box, box, 0)),
      SimulatorOptions{.dt = dt, .skin = 0.2 * R, .max_overlap_fraction = INFINITY});  // the integrator, not the overlap guard
  Impact r;
  r.max_overlap = 0;
  bool touched = false;
  try {
    for (int n = 0; n < 2000000; ++n) {
      sim.step();
      const auto& p = sim.particles();
      const double overlap = 2 * R - (p.x[sim.index_of(1)] - p.x[sim.index_of(0)]).norm();
      if (overlap > 0) {
        touched = true;
        r.max_overlap = std::max(r.max_overlap, overlap);
      } else if (touched) {
        break;
      }
    }
  } catch (const SimulationFault&) {
    r.fault = true;
    return r;
  }
  const auto& p = sim.particles();
  r.restitution = (p.v[sim.index_of(1)][0] - p.v[sim.index_of(0)][0]) / v;
  if (!std::isfinite(r.restitution)) r.fault = true;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const double v = argc > 1 ? std::atof(argv[1]) : 1.63;
  if (!(v > 0 && v < 100)) {
    std::fprintf(stderr, "timestep_scan: v_approach = %s is out of range; allowed: (0, 100) m/s\n", argv[1]);
    return 2;
  }
  const setup::GrainParams g;  // the incline's defaults: d = 1 mm, E = 1 MPa, nu = 0.3, rho = 2500
  const double tr = rayleigh_time(g.material(), g.radius());
  std::printf("# Hertz head-on impact, d = %g m, E = %g Pa, nu = %g, rho = %g kg/m^3, v = %g m/s, T_R = %.6g s\n",
              g.diameter, g.youngs_modulus, g.poisson_ratio, g.density, v, tr);
  std::printf("# worst over 8 contact phases; deviations relative to dt = 0.1 %% T_R\n");
  std::printf("partner,e,dt_over_TR,dt_s,restitution_worst,restitution_dev,max_overlap_dev,faults\n");
  const double fractions[] = {0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.2, 1.5};
  for (bool frozen : {false, true}) {
    for (double e : {1.0, 0.5}) {
      const Impact ref = head_on(g, e, v, 0.001 * tr, 0.5, frozen);
      std::printf("# %s partner, e = %.2f: reference restitution %.5f, max overlap %.4f R\n", frozen ? "glued" : "mobile",
                  e, ref.restitution, ref.max_overlap / g.radius());
      for (double f : fractions) {
        const double dt = f * tr;
        double worst_e = ref.restitution, dev_e = 0, dev_o = 0;
        int faults = 0;
        for (int k = 0; k < 8; ++k) {
          const Impact r = head_on(g, e, v, dt, k / 8.0, frozen);
          if (r.fault) {
            ++faults;
            continue;
          }
          const double de = std::abs(r.restitution / ref.restitution - 1);
          if (de > dev_e) dev_e = de, worst_e = r.restitution;
          dev_o = std::max(dev_o, std::abs(r.max_overlap / ref.max_overlap - 1));
        }
        std::printf("%s,%.2f,%.3f,%.4g,%.5f,%.5f,%.5f,%d\n", frozen ? "glued" : "mobile", e, f, dt, worst_e, dev_e,
                    dev_o, faults);
      }
    }
  }
  return 0;
}
