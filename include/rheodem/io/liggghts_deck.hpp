#pragma once
// A LIGGGHTS input deck for a prepared granular layer: `in.run` (the script) and `data.grains`
// (the grains, read by read_data), so a system too large for one machine runs the same model in
// LIGGGHTS with MPI (`mpirun -np N liggghts -in in.run`, from the deck's directory). Written for
// LIGGGHTS-PUBLIC 3.8 (Debian package `liggghts`); docs/export.md says what matches rheodem.
//
// The deck holds: a box periodic in x and y with a shrink-wrapped top; two atom types of one
// material (1: mobile grains, 2: glued base grains, held by `fix freeze`); the Hertz contact with
// tangential history and cdt rolling friction (frictional) or without tangential history and
// friction (frictionless), against each other and a flat plate at plate_z; gravity tilted to each
// stage's angle about y; the stages run one after the other; during the dumped stages, atom
// frames in `dump.lammpstrj` (the columns rheodem-analyse reads: id type x y z ix iy iz vx vy vz
// omegax omegay omegaz radius mass) and the contacts in `pairs.<step>.dump` (compute
// pair/gran/local pos id force, for rheodem-analyse --contacts).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "rheodem/core/error.hpp"
#include "rheodem/core/vec.hpp"
#include "rheodem/io/atomic_file.hpp"
#include "rheodem/io/grain_data.hpp"

namespace rheodem::io {

struct LiggghtsDeck {
  std::string title = "rheodem export";
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // the periodic x, y extent; z: the grains' range is used
  double youngs_modulus = 0, poisson_ratio = 0, restitution = 0, mu_s = 0, mu_r = 0;
  bool frictional = true;   // tangential history + cdt rolling friction; false: neither
  double plate_z = 0;       // the flat wall under the base (normal +z)
  double gravity = 9.81;    // m/s^2
  double dt = 0, skin = 0;  // s, m
  std::vector<DeckStage> stages;
  std::vector<DeckGrain> grains;  // atom ids 1..N in this order
};

// The checks a deck must pass before anything is written (values LIGGGHTS would refuse or
// misread); throws ParameterError naming the field.
inline void validate(const LiggghtsDeck& d) {
  validate_grain_data("liggghts deck", d.lo, d.hi, d.grains);
  require_positive("liggghts deck dt", d.dt, "s");
  require_positive("liggghts deck skin", d.skin, "m");
  if (d.stages.empty()) throw ParameterError("liggghts deck stages", "none", "at least one stage");
}

// data.grains: atom_style granular (io/grain_data.hpp).
inline std::string liggghts_data(const LiggghtsDeck& d) { return grain_data(d.title, d.lo, d.hi, d.plate_z, d.grains); }

// in.run: the script (reads data.grains from the working directory).
inline std::string liggghts_script(const LiggghtsDeck& d) {
  using deck_detail::num;
  const std::string model =
      d.frictional ? "model hertz tangential history rolling_friction cdt" : "model hertz tangential no_history";
  std::ostringstream o;
  o << "# " << d.title << "\n# run from this directory: mpirun -np N liggghts -in in.run\n";
  o << "atom_style granular\natom_modify map array\n";
  o << "boundary p p fm\n";  // periodic x, y; the top follows the highest grain
  o << "newton off\ncommunicate single vel yes\nunits si\n";
  // a layer is split across its plane, never along z (most of the height is empty)
  o << "processors * * 1\n";
  o << "read_data data.grains\n";
  o << "neighbor " << num(d.skin) << " bin\nneigh_modify delay 0\n";
  o << "soft_particles yes\n";  // (LIGGGHTS refuses E below 5e6 Pa without it)
  if (d.youngs_modulus > 1e9) o << "hard_particles yes\n";
  o << "fix m1 all property/global youngsModulus peratomtype " << num(d.youngs_modulus) << ' ' << num(d.youngs_modulus) << "\n";
  o << "fix m2 all property/global poissonsRatio peratomtype " << num(d.poisson_ratio) << ' ' << num(d.poisson_ratio) << "\n";
  auto pairs = [&](double v) { return "2 " + num(v) + ' ' + num(v) + ' ' + num(v) + ' ' + num(v); };
  o << "fix m3 all property/global coefficientRestitution peratomtypepair " << pairs(d.restitution) << "\n";
  o << "fix m4 all property/global coefficientFriction peratomtypepair " << pairs(d.mu_s) << "\n";
  if (d.frictional) o << "fix m5 all property/global coefficientRollingFriction peratomtypepair " << pairs(d.mu_r) << "\n";
  o << "pair_style gran " << model << "\npair_coeff * *\n";
  o << "fix plate all wall/gran " << model << " primitive type 1 zplane " << num(d.plate_z) << "\n";
  o << "group flow type 1\ngroup base type 2\n";
  o << "fix glue base freeze\nfix integr flow nve/sphere\n";
  o << "timestep " << num(d.dt) << "\n";
  o << "compute pc all pair/gran/local pos id force\n";
  bool dumping = false;
  std::uint64_t thermo = 1;
  for (const auto& s : d.stages) thermo = std::max(thermo, s.steps / 10);
  o << "thermo " << thermo << "\n";
  for (std::size_t k = 0; k < d.stages.size(); ++k) {
    const auto& s = d.stages[k];
    const double t = s.theta_deg * M_PI / 180;
    o << "\n# " << s.name << ": " << s.steps << " steps at " << num(s.theta_deg) << " deg\n";
    if (k > 0) o << "unfix grav\n";
    o << "fix grav all gravity " << num(d.gravity) << " vector " << num(std::sin(t)) << " 0 " << num(-std::cos(t)) << "\n";
    if (s.dump_every > 0 && !dumping) {
      o << "dump atoms all custom " << s.dump_every
        << " dump.lammpstrj id type x y z ix iy iz vx vy vz omegax omegay omegaz radius mass\n";
      o << "dump_modify atoms sort id\n";
      o << "dump pairs all local " << s.dump_every << " pairs.*.dump";
      for (int c = 1; c <= 12; ++c) o << " c_pc[" << c << "]";
      o << "\n";
      dumping = true;
    } else if (s.dump_every == 0 && dumping) {
      o << "undump atoms\nundump pairs\n";
      dumping = false;
    }
    o << "run " << s.steps << "\n";
  }
  return o.str();
}

// Writes DIR/data.grains and DIR/in.run (each whole or not at all: io/atomic_file.hpp) after
// validating the deck; DIR must exist. Throws OutputError on a failed write.
inline void write_liggghts_deck(const LiggghtsDeck& d, const std::filesystem::path& dir) {
  validate(d);
  write_file_atomic(dir / "data.grains", liggghts_data(d));
  write_file_atomic(dir / "in.run", liggghts_script(d));
}

}  // namespace rheodem::io
