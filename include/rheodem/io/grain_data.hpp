#pragma once
// The `read_data` file of a granular layer, as LIGGGHTS (`atom_style granular`) and LAMMPS
// (`atom_style sphere`) both read it: the same sections and columns in both codes. Atoms:
// id type diameter density x y z (positions wrapped into the periodic x, y box); Velocities:
// id vx vy vz omegax omegay omegaz. Types: 1 mobile grains, 2 glued grains. Used by the deck
// writers io/liggghts_deck.hpp and io/lammps_deck.hpp.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "rheodem/core/error.hpp"
#include "rheodem/core/vec.hpp"

namespace rheodem::io {

struct DeckGrain {
  Vec3 x = Vec3::Zero(), v = Vec3::Zero(), omega = Vec3::Zero();
  double radius = 0, density = 0;
  bool glued = false;
};

// One `run` of a deck at a fixed inclination; dump_every > 0 writes frames every so many steps.
struct DeckStage {
  std::string name;  // for the script's comments
  double theta_deg = 0;
  std::uint64_t steps = 0;
  std::uint64_t dump_every = 0;
};

namespace deck_detail {
inline std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
}  // namespace deck_detail

// The checks the grains and the box must pass before a deck is written (values either code would
// refuse or misread); `what` names the deck in the ParameterError ("liggghts deck", ...).
inline void validate_grain_data(const std::string& what, const Vec3& lo, const Vec3& hi, const std::vector<DeckGrain>& grains) {
  if (grains.empty()) throw ParameterError(what + " grains", "none", "at least one grain");
  for (int k = 0; k < 2; ++k)
    if (!(hi[k] > lo[k])) throw ParameterError(what + " box", "empty along x or y", "hi > lo");
  for (const auto& g : grains)
    if (!(g.radius > 0) || !(g.density > 0) || !g.x.allFinite() || !g.v.allFinite() || !g.omega.allFinite())
      throw ParameterError(what + " grain", "a radius, density, position or velocity that is not finite and positive",
                           "finite values, radius and density > 0");
}

// The data file; z bounds below the lowest grain (and the plate) and above the highest grain.
inline std::string grain_data(const std::string& title, const Vec3& lo, const Vec3& hi, double plate_z,
                              const std::vector<DeckGrain>& grains) {
  using deck_detail::num;
  double zlo = plate_z, zhi = plate_z;
  for (const auto& g : grains) zlo = std::min(zlo, g.x[2] - g.radius), zhi = std::max(zhi, g.x[2] + g.radius);
  const double margin = 0.5 * (zhi - zlo) + 1e-3;  // (the top is shrink-wrapped in the run; room for the first steps)
  std::ostringstream o;
  o << "# " << title << "\n\n" << grains.size() << " atoms\n2 atom types\n\n";
  o << num(lo[0]) << ' ' << num(hi[0]) << " xlo xhi\n" << num(lo[1]) << ' ' << num(hi[1]) << " ylo yhi\n";
  o << num(zlo - 0.01 * (zhi - zlo)) << ' ' << num(zhi + margin) << " zlo zhi\n\nAtoms\n\n";
  for (std::size_t k = 0; k < grains.size(); ++k) {
    const auto& g = grains[k];
    Vec3 x = g.x;
    for (int a = 0; a < 2; ++a) {
      const double len = hi[a] - lo[a];
      x[a] -= len * std::floor((x[a] - lo[a]) / len);
      if (x[a] >= hi[a]) x[a] = lo[a];  // (a rounding at the upper edge)
    }
    o << k + 1 << ' ' << (g.glued ? 2 : 1) << ' ' << num(2 * g.radius) << ' ' << num(g.density) << ' ' << num(x[0]) << ' '
      << num(x[1]) << ' ' << num(x[2]) << '\n';
  }
  o << "\nVelocities\n\n";
  for (std::size_t k = 0; k < grains.size(); ++k) {
    const auto& g = grains[k];
    o << k + 1 << ' ' << num(g.v[0]) << ' ' << num(g.v[1]) << ' ' << num(g.v[2]) << ' ' << num(g.omega[0]) << ' '
      << num(g.omega[1]) << ' ' << num(g.omega[2]) << '\n';
  }
  return o.str();
}

}  // namespace rheodem::io
