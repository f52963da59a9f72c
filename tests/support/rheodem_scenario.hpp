#pragma once
// Runs a rheodem_test::Scenario in rheodem and returns the same per-step trace LIGGGHTS writes
// (rows ordered by step, id; step 0 = after setup; velocities are end-of-step values), so the two
// codes can be compared row by row. Model keywords pick the compile-time composition.
#include <stdexcept>
#include <vector>

#include "liggghts_scenario.hpp"
#include "rheodem/rheodem.hpp"

namespace rheodem_test {

inline rheodem::MaterialTable scenario_materials(const Scenario& sc) {
  std::vector<rheodem::Material> types;
  for (int t = 0; t < sc.ntypes; ++t)
    types.push_back({sc.youngs_modulus.at(t), sc.poisson_ratio.at(t), 2500.0});
  std::vector<rheodem::PairProps> pairs;
  for (int k = 0; k < sc.ntypes * sc.ntypes; ++k) {
    rheodem::PairProps p;
    p.restitution = sc.restitution.at(k);
    p.mu_s = sc.friction.empty() ? 0.0 : sc.friction.at(k);
    p.mu_r = sc.rolling_friction.empty() ? 0.0 : sc.rolling_friction.at(k);
    p.eta_r = sc.rolling_viscous_damping.empty() ? 0.0 : sc.rolling_viscous_damping.at(k);
    pairs.push_back(p);
  }
  return rheodem::MaterialTable(types, pairs);
}

template <class Law, class Friction>
std::vector<TraceRow> run_rheodem_as(const Scenario& sc, Law law) {
  using namespace rheodem;
  ParticleStore s;
  for (const auto& g : sc.grains) {
    GrainInit gi;
    gi.x = Vec3(g.x[0], g.x[1], g.x[2]);
    gi.v = Vec3(g.v[0], g.v[1], g.v[2]);
    gi.omega = Vec3(g.omega[0], g.omega[1], g.omega[2]);
    gi.radius = g.radius;
    gi.density = g.density;
    gi.type = static_cast<std::uint32_t>(g.type - 1);
    gi.frozen = g.frozen;
    s.add(gi);  // ids 0..N-1 in creation order = LIGGGHTS ids 1..N
  }
  const Vec3 lo(sc.box_lo[0], sc.box_lo[1], sc.box_lo[2]), hi(sc.box_hi[0], sc.box_hi[1], sc.box_hi[2]);
  boundary::PeriodicXY b(lo, hi, sc.periodic[2]);
  b.set_gravity(Vec3(sc.gravity[0], sc.gravity[1], sc.gravity[2]));
  if (sc.wall.enabled) b.add_wall({sc.wall.z0, +1, static_cast<std::uint32_t>(sc.wall.type - 1)});
  SimulatorOptions opt;
  opt.dt = sc.dt;
  opt.skin = sc.skin;
  Simulator<Law, Friction, boundary::PeriodicXY> sim(std::move(s), scenario_materials(sc), b, opt, law);
  std::vector<TraceRow> rows;
  auto dump = [&](long step) {
    const auto& p = sim.particles();
    for (std::uint32_t id = 0; id < p.size(); ++id) {
      const std::uint32_t i = sim.index_of(id);
      TraceRow r;
      r.step = step;
      r.id = static_cast<int>(id) + 1;
      for (int k = 0; k < 3; ++k) {
        r.x[k] = p.x[i][k];
        r.v[k] = p.v[i][k];
        // LIGGGHTS `fix freeze` zeroes force and torque of frozen grains; rheodem keeps the contact
        // reaction on them (useful for base stresses), so report zero for the comparison.
        r.f[k] = p.is_frozen(i) ? 0.0 : p.force[i][k];
        r.omega[k] = p.omega[i][k];
        r.torque[k] = p.is_frozen(i) ? 0.0 : p.torque[i][k];
      }
      rows.push_back(r);
    }
  };
  sim.setup();
  dump(0);
  for (int n = 1; n <= sc.nsteps; ++n) {
    sim.step();
    dump(n);
  }
  return rows;
}

template <class Law>
std::vector<TraceRow> run_rheodem_law(const Scenario& sc, Law law) {
  using namespace rheodem::contact::friction;
  const bool hist = sc.tangential_model == "history";
  if (sc.tangential_model != "history" && sc.tangential_model != "no_history")
    throw std::invalid_argument("tangential_model " + sc.tangential_model);
  if (sc.rolling_model == "off") return hist ? run_rheodem_as<Law, SlidingHistory>(sc, law) : run_rheodem_as<Law, None>(sc, law);
  if (!hist) throw std::invalid_argument("rolling friction needs tangential history in this harness");
  if (sc.rolling_model == "cdt") return run_rheodem_as<Law, Stack<SlidingHistory, RollingCdt>>(sc, law);
  if (sc.rolling_model == "epsd") return run_rheodem_as<Law, Stack<SlidingHistory, RollingEpsd>>(sc, law);
  throw std::invalid_argument("rolling_model " + sc.rolling_model);
}

inline std::vector<TraceRow> run_rheodem(const Scenario& sc) {
  if (sc.normal_model == "hertz") return run_rheodem_law(sc, rheodem::contact::Hertz{});
  if (sc.normal_model == "hooke") {
    rheodem::contact::Hooke h;
    h.characteristic_velocity = sc.characteristic_velocity;
    return run_rheodem_law(sc, h);
  }
  throw std::invalid_argument("normal_model " + sc.normal_model);
}

}  // namespace rheodem_test
