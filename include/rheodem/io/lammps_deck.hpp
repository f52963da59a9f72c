#pragma once
// A LAMMPS input deck for a prepared granular layer: `in.run` (the script) and `data.grains`
// (the grains, read by read_data: io/grain_data.hpp, the same file as LIGGGHTS's), so a system too
// large for one machine runs in LAMMPS with MPI (`mpirun -np N lmp -in in.run`, from the deck's
// directory). Written for LAMMPS 29 Sep 2021 (Debian package `lammps` 20220106, GRANULAR package);
// docs/export.md says what matches rheodem and what does not.
//
// The deck holds: a box periodic in x and y with a shrink-wrapped top; two atom types of one
// material (1: mobile grains, 2: glued base grains, held by `fix freeze` at the zero velocity of
// the data file, so that a contact with one uses the mobile grain's mass, as rheodem does);
// `pair_style granular` with Hertz normal force (`hertz/material`) and Tsuji damping whose
// coefficient is rheodem's (lammps_tsuji_input), Mindlin tangential stiffness 8 G* a with history
// and rheodem's tangential damping, and `rolling sds` limited at mu_r (frictional), or no
// tangential force (frictionless), against each other and a flat plate at plate_z; gravity tilted
// to each stage's angle about y; the stages run one after the other; during the dumped stages,
// atom frames in `dump.lammpstrj` (the columns rheodem-analyse reads: id type x y z ix iy iz vx vy
// vz omegax omegay omegaz radius mass).
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "rheodem/core/error.hpp"
#include "rheodem/core/material.hpp"
#include "rheodem/core/vec.hpp"
#include "rheodem/io/atomic_file.hpp"
#include "rheodem/io/grain_data.hpp"

namespace rheodem::io {

// LAMMPS's `damping tsuji` reads the number after E in `hertz/material E c nu` as a restitution
// and damps with alpha(c) sqrt(m* k_n) v_n, k_n = 4/3 Y* a, alpha(c) the polynomial fit below.
// rheodem's law (contact/normal/hertz.hpp) damps with 2 sqrt(5/6) (-beta) sqrt(2 Y* a m*) v_n =
// sqrt(5) (-beta) sqrt(m* k_n) v_n, beta = ln e / sqrt(ln^2 e + pi^2): the same form with
// alpha = -sqrt(5) beta(e). The deck gives LAMMPS the c whose alpha(c) is that, so its forces are
// rheodem's; c is not e (alpha(e) itself is about 1/sqrt(2) of rheodem's: e = 0.5 gives 0.341
// against 0.482, and an impact written with c = e = 0.3 rebounds with e = 0.44).
inline double lammps_tsuji_alpha(double c) {
  const double c2 = c * c, c3 = c2 * c;
  return 1.2728 - 4.2783 * c + 11.087 * c2 - 22.348 * c3 + 27.467 * c2 * c2 - 18.022 * c2 * c3 + 4.8218 * c3 * c3;
}

namespace deck_detail {
// alpha(c) falls from +infinity (c -> -infinity) to its minimum, -0.032 at c_min ~ 1.119 (its
// derivative is negative for all c < 0 and, as sampled, on [0, c_min]), passing 0 near c = 1: every
// alpha >= 0, i.e. every restitution in (0, 1], has its c. c_min by bisection on the derivative.
inline double tsuji_c_min() {
  auto slope = [](double c) {
    const double c2 = c * c;
    return -4.2783 + 2 * 11.087 * c - 3 * 22.348 * c2 + 4 * 27.467 * c2 * c - 5 * 18.022 * c2 * c2 + 6 * 4.8218 * c2 * c2 * c;
  };
  double lo = 1.0, hi = 1.3;  // slope(1) < 0 < slope(1.3)
  for (int k = 0; k < 200 && hi - lo > 1e-16; ++k) (slope(0.5 * (lo + hi)) < 0 ? lo : hi) = 0.5 * (lo + hi);
  return lo;
}
inline double rheodem_alpha(double e) { return -std::sqrt(5.0) * beta_from_restitution(e); }
}  // namespace deck_detail

// The c to write for restitution e in (0, 1): alpha(c) = -sqrt(5) beta(e), by bisection on
// (-50, c_min], where alpha falls monotonically from above 1e8 to -0.032 (e = 1 is written as no
// damping: `damping velocity` with coefficient 0).
inline double lammps_tsuji_input(double e) {
  if (!(e > 0) || !(e < 1))
    throw ParameterError("lammps deck restitution", rheodem::detail::format_real(e), "in (0, 1) for Tsuji damping");
  const double target = deck_detail::rheodem_alpha(e);
  double lo = -50.0, hi = deck_detail::tsuji_c_min();
  for (int k = 0; k < 400; ++k) {
    const double mid = 0.5 * (lo + hi);
    if (mid == lo || mid == hi) break;
    (lammps_tsuji_alpha(mid) > target ? lo : hi) = mid;
  }
  return std::abs(lammps_tsuji_alpha(lo) - target) < std::abs(lammps_tsuji_alpha(hi) - target) ? lo : hi;
}

// rheodem's tangential damping is gamma_n sqrt(S_t / S_n) = gamma_n sqrt(4 G*/Y*) (one material);
// LAMMPS's is its tangential damping coefficient times gamma_n.
inline double lammps_tangential_damping_ratio(double youngs_modulus, double poisson_ratio) {
  const Material m{youngs_modulus, poisson_ratio, 1.0};
  return std::sqrt(4.0 * g_eff(m, m) / y_eff(m, m));
}

// `rolling sds k gamma mu_r`: LAMMPS's rolling resistance is a spring-dashpot with a slider at
// mu_r |F_n| R*, where rheodem's (cdt) is the slider alone (a torque mu_r k_n delta R* against the
// relative spin). The spring: the Hertz normal stiffness k_n = 4/3 Y* sqrt(R* delta_w) of two
// like grains pressed by one grain's weight (R* = r/2), so it slips after a rolling displacement
// of about mu_r delta_w; the dashpot: critical for the relative rotation of two like free grains
// (I/2 = m r^2/5 about the contact: gamma = 2 sqrt(k I/2) / R*).
struct RollingSpring {
  double k = 0, gamma = 0;
};
inline RollingSpring lammps_rolling_spring(double youngs_modulus, double poisson_ratio, double radius, double density,
                                           double gravity) {
  const Material mat{youngs_modulus, poisson_ratio, density};
  const double r_eff = 0.5 * radius;
  const double m = 4.0 / 3.0 * std::numbers::pi * radius * radius * radius * density;
  const double big_k = 4.0 / 3.0 * y_eff(mat, mat) * std::sqrt(r_eff);
  const double delta_w = std::pow(m * gravity / big_k, 2.0 / 3.0);
  RollingSpring s;
  s.k = big_k * std::sqrt(delta_w);
  s.gamma = 2.0 * std::sqrt(s.k * 0.2 * m * radius * radius) / r_eff;
  return s;
}

struct LammpsDeck {
  std::string title = "rheodem export";
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // the periodic x, y extent; z: the grains' range is used
  double youngs_modulus = 0, poisson_ratio = 0, restitution = 0, mu_s = 0, mu_r = 0;
  bool frictional = true;   // Mindlin tangential with history (+ sds rolling if mu_r > 0); false: no tangential force
  RollingSpring rolling;    // the sds spring and dashpot (lammps_rolling_spring)
  double plate_z = 0;       // the flat wall under the base (normal +z)
  double gravity = 9.81;    // m/s^2
  double dt = 0, skin = 0;  // s, m
  std::vector<DeckStage> stages;
  std::vector<DeckGrain> grains;  // atom ids 1..N in this order
};

// The checks a deck must pass before anything is written (values LAMMPS would refuse or misread);
// throws ParameterError naming the field.
inline void validate(const LammpsDeck& d) {
  validate_grain_data("lammps deck", d.lo, d.hi, d.grains);
  require_positive("lammps deck dt", d.dt, "s");
  require_positive("lammps deck skin", d.skin, "m");
  require_positive("lammps deck youngs_modulus", d.youngs_modulus, "Pa");
  if (!(d.poisson_ratio >= 0 && d.poisson_ratio <= 0.5))
    throw ParameterError("lammps deck poisson_ratio", rheodem::detail::format_real(d.poisson_ratio), "in [0, 0.5]");
  if (!(d.restitution > 0 && d.restitution <= 1))
    throw ParameterError("lammps deck restitution", rheodem::detail::format_real(d.restitution), "in (0, 1]");
  if (d.frictional && d.mu_r > 0 && (!(d.rolling.k > 0) || !(d.rolling.gamma >= 0)))
    throw ParameterError("lammps deck rolling spring", "not positive", "k > 0, gamma >= 0 (lammps_rolling_spring)");
  if (d.stages.empty()) throw ParameterError("lammps deck stages", "none", "at least one stage");
}

// The granular model's keywords: for the pairs, and for the plate (wall = true). The tangential
// stiffness is written as its value per contact radius, 8 G* (LAMMPS's mindlin multiplies it by
// a = sqrt(R* delta)). The plate's E: `fix wall/gran` of LAMMPS 29 Sep 2021 turns `hertz/material
// E damp nu` into Y* = E / (2 (1 - nu)) where its pair style (and rheodem, for a plate of the
// grains' material, as LIGGGHTS) has E / (2 (1 - nu^2)); it is given E / (1 + nu), so that both
// are rheodem's Y* (measured: a grain resting on the plate; docs/export.md).
inline std::string lammps_model(const LammpsDeck& d, bool wall = false) {
  using deck_detail::num;
  std::ostringstream o;
  const bool elastic = d.restitution == 1.0;
  const Material m{d.youngs_modulus, d.poisson_ratio, 1.0};
  const double e_written = wall ? d.youngs_modulus / (1 + d.poisson_ratio) : d.youngs_modulus;
  o << "hertz/material " << num(e_written) << ' ' << (elastic ? "0" : num(lammps_tsuji_input(d.restitution))) << ' '
    << num(d.poisson_ratio) << (elastic ? " damping velocity" : " damping tsuji");
  if (d.frictional) {
    o << " tangential mindlin " << num(8 * g_eff(m, m)) << ' '
      << num(lammps_tangential_damping_ratio(d.youngs_modulus, d.poisson_ratio)) << ' ' << num(d.mu_s);
    if (d.mu_r > 0) o << " rolling sds " << num(d.rolling.k) << ' ' << num(d.rolling.gamma) << ' ' << num(d.mu_r);
  } else {
    o << " tangential linear_nohistory 0 0";
  }
  return o.str();
}

// data.grains: atom_style sphere reads the same columns as LIGGGHTS's atom_style granular.
inline std::string lammps_data(const LammpsDeck& d) { return grain_data(d.title, d.lo, d.hi, d.plate_z, d.grains); }

// in.run: the script (reads data.grains from the working directory).
inline std::string lammps_script(const LammpsDeck& d) {
  using deck_detail::num;
  std::ostringstream o;
  o << "# " << d.title << "\n# run from this directory: mpirun -np N lmp -in in.run\n";
  o << "units si\natom_style sphere\natom_modify map array\n";
  o << "boundary p p fm\n";  // periodic x, y; the top follows the highest grain
  o << "newton off\ncomm_modify vel yes\n";
  o << "processors * * 1\n";  // a layer is split across its plane, never along z (mostly empty)
  o << "read_data data.grains\n";
  o << "group flow type 1\ngroup base type 2\n";
  o << "neighbor " << num(d.skin) << " bin\nneigh_modify delay 0 exclude type 2 2\n";  // (glued pairs exert nothing)
  o << "pair_style granular\npair_coeff * * " << lammps_model(d) << "\n";
  o << "fix plate flow wall/gran granular " << lammps_model(d, true) << " zplane " << num(d.plate_z) << " NULL\n";
  o << "fix glue base freeze\nfix integr flow nve/sphere\n";
  o << "timestep " << num(d.dt) << "\n";
  bool dumping = false;
  std::uint64_t thermo = 1;
  for (const auto& s : d.stages) thermo = std::max(thermo, s.steps / 10);
  o << "thermo " << thermo << "\n";
  for (std::size_t k = 0; k < d.stages.size(); ++k) {
    const auto& s = d.stages[k];
    const double t = s.theta_deg * std::numbers::pi / 180;
    o << "\n# " << s.name << ": " << s.steps << " steps at " << num(s.theta_deg) << " deg\n";
    if (k > 0) o << "unfix grav\n";
    o << "fix grav flow gravity " << num(d.gravity) << " vector " << num(std::sin(t)) << " 0 " << num(-std::cos(t)) << "\n";
    if (s.dump_every > 0 && !dumping) {
      o << "dump atoms all custom " << s.dump_every
        << " dump.lammpstrj id type x y z ix iy iz vx vy vz omegax omegay omegaz radius mass\n";
      o << "dump_modify atoms sort id\n";
      dumping = true;
    } else if (s.dump_every == 0 && dumping) {
      o << "undump atoms\n";
      dumping = false;
    }
    o << "run " << s.steps << "\n";
  }
  return o.str();
}

// Writes DIR/data.grains and DIR/in.run (each whole or not at all: io/atomic_file.hpp) after
// validating the deck; DIR must exist. Throws OutputError on a failed write.
inline void write_lammps_deck(const LammpsDeck& d, const std::filesystem::path& dir) {
  validate(d);
  const std::string script = lammps_script(d);  // (before any file: nothing written if it throws)
  write_file_atomic(dir / "data.grains", lammps_data(d));
  write_file_atomic(dir / "in.run", script);
}

}  // namespace rheodem::io
