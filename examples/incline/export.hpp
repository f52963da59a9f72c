#pragma once
// --export-liggghts DIR, --export-lammps DIR: the settled layer, at the moment the incline would
// tilt it, as a LIGGGHTS deck (io/liggghts_deck.hpp) or a LAMMPS deck (io/lammps_deck.hpp) that runs the rest of the protocol at fixed times: the
// start-up tilt for --tilt-duration, --theta for --max-transient (a deck cannot test for a steady
// state), then --measure with frames every --dump-every (else --sample-every). The settled state
// is the one rheodem's own protocol decides (the fill, the base, the energy test of the settling);
// from there the run is plain time stepping, which a deck says in a few lines. docs/export.md.
#include <filesystem>
#include <string>

#include "options.hpp"
#include "rheodem/io/lammps_deck.hpp"
#include "rheodem/io/liggghts_deck.hpp"
#include "run_state.hpp"

namespace incline {

// The deck of the simulator's present state, grains in id order.
template <class Sim>
io::LiggghtsDeck liggghts_deck(const Options& o, const Sim& sim) {
  io::LiggghtsDeck d;
  const auto& g = o.grains;
  d.title = "rheodem incline export: the settled layer before the tilt (" + std::to_string(sim.particles().n_mobile()) +
            " flowing, " + std::to_string(sim.particles().size() - sim.particles().n_mobile()) + " glued grains)";
  const auto box = sim.boundary().domain();
  d.lo = box.lo, d.hi = box.hi;
  d.youngs_modulus = g.youngs_modulus, d.poisson_ratio = g.poisson_ratio, d.restitution = g.restitution;
  d.mu_s = g.mu_s, d.mu_r = g.mu_r;
  d.frictional = o.friction == "frictional";
  d.plate_z = 0.0;  // the plate under the glued grains (program.hpp)
  d.gravity = setup::standard_gravity;
  d.dt = o.dt;
  d.skin = 0.1 * g.diameter;  // as the simulator's
  const auto steps = [&](double s) { return static_cast<std::uint64_t>(s / o.dt + 0.5); };
  const double every = o.dump_every > 0 ? o.dump_every : o.sample_every;
  d.stages = {{"start-up tilt", o.protocol.tilt_deg, steps(o.protocol.tilt_duration), 0},
              {"transient", o.protocol.theta_deg, steps(o.protocol.max_transient), 0},
              {"measurement", o.protocol.theta_deg, steps(o.measure), std::max<std::uint64_t>(1, steps(every))}};
  const auto& p = sim.particles();
  for (std::uint32_t id = 0; id < p.size(); ++id) {
    const std::size_t i = sim.index_of(id);
    d.grains.push_back({p.x[i], p.v[i], p.omega[i], p.radius[i], g.density, p.is_frozen(i)});
  }
  return d;
}

// The LAMMPS deck of the same state: the same grains, box, stages and material, with the
// rolling spring of the incline's grains (io/lammps_deck.hpp).
template <class Sim>
io::LammpsDeck lammps_deck(const Options& o, const Sim& sim) {
  const io::LiggghtsDeck l = liggghts_deck(o, sim);
  io::LammpsDeck d;
  d.title = l.title;
  d.lo = l.lo, d.hi = l.hi;
  d.youngs_modulus = l.youngs_modulus, d.poisson_ratio = l.poisson_ratio, d.restitution = l.restitution;
  d.mu_s = l.mu_s, d.mu_r = l.mu_r;
  d.frictional = l.frictional;
  const auto& g = o.grains;
  d.rolling = io::lammps_rolling_spring(g.youngs_modulus, g.poisson_ratio, g.radius(), g.density, l.gravity);
  d.plate_z = l.plate_z, d.gravity = l.gravity, d.dt = l.dt, d.skin = l.skin;
  d.stages = l.stages;
  d.grains = l.grains;
  return d;
}

// Writes the deck asked for into its directory (created if needed); OutputError on failure.
template <class Sim>
void export_deck(const Options& o, const Sim& sim) {
  const bool lammps = !o.export_lammps.empty();
  const std::filesystem::path dir = lammps ? o.export_lammps : o.export_liggghts;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw io::OutputError(std::string("cannot create ") + (lammps ? "--export-lammps " : "--export-liggghts ") +
                                dir.string() + ": " + ec.message());
  if (lammps)
    io::write_lammps_deck(lammps_deck(o, sim), dir);
  else
    io::write_liggghts_deck(liggghts_deck(o, sim), dir);
}

}  // namespace incline
