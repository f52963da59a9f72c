#pragma once
// What a dump frame offers the analysis: the columns found in the first frame decide which
// quantities can be computed (heights are needed for everything; velocities for the velocity
// profiles and the w correlation; ids for following grains in time), and every later frame must
// still have them. Missing inputs that the options can replace (diameters, masses) are errors
// naming the flag; a missing column that nothing replaces is an error naming the column.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "options.hpp"
#include "rheodem/core/vec.hpp"
#include "rheodem/io/lammps_dump_reader.hpp"

namespace analyse {

using rheodem::Vec3;
using rheodem::io::DumpError;
using rheodem::io::DumpFrame;

// The columns the analysis uses, chosen from the first frame.
struct Layout {
  std::string z;                     // column of the heights (zu, zsu, z or zs)
  bool velocity = false;             // vx vy vz
  bool radius = false, mass = false; // radius or diameter; mass
  bool id = false, type = false, mobile = false;
  bool unwrapped[3] = {false, false, false};  // the axis's unwrapped position is known
  bool glued_by_type = false, glued_by_mobile = false;
};

// The first of the names the frame has, or "".
inline std::string first_of(const DumpFrame& f, std::initializer_list<const char*> names) {
  for (const char* n : names)
    if (f.has(n)) return n;
  return "";
}

// Unwrapped position along axis k: xu / xsu, else x + ix L, else x on an axis that is not
// periodic; "" when none.
inline std::string unwrapped_source(const DumpFrame& f, int k) {
  const std::string a(1, "xyz"[k]);
  if (f.has(a + "u") || f.has(a + "su")) return "unwrapped";
  if ((f.has(a) || f.has(a + "s")) && f.has("i" + a)) return "image";
  if ((f.has(a) || f.has(a + "s")) && !f.periodic[k]) return "wrapped";
  return "";
}

inline Layout inspect(const DumpFrame& f, const Options& o, const std::string& where) {
  Layout l;
  l.z = first_of(f, {"zu", "zsu", "z", "zs"});
  if (l.z.empty()) throw DumpError(where + ": no height column (z, zu, zs or zsu): every profile needs the grains' z");
  l.velocity = f.has("vx") && f.has("vy") && f.has("vz");
  l.radius = f.has("radius") || f.has("diameter");
  l.mass = f.has("mass");
  l.id = f.has("id");
  l.type = f.has("type");
  l.mobile = f.has("mobile");
  for (int k = 0; k < 3; ++k) l.unwrapped[k] = !unwrapped_source(f, k).empty();
  if (o.glued_type && !l.type)
    throw DumpError(where + ": --glued-type " + std::to_string(*o.glued_type) + " needs a type column, and the dump has none");
  l.glued_by_type = o.glued_type.has_value();
  l.glued_by_mobile = !l.glued_by_type && l.mobile;
  if (!l.radius && !o.diameter)
    throw rheodem::ParameterError("--diameter", "(missing)",
                                  "a grain diameter in m: the dump has no radius or diameter column");
  if (!l.mass && !o.density)
    throw rheodem::ParameterError("--density", "(missing)", "a grain density in kg/m^3: the dump has no mass column");
  return l;
}

// One frame's grains in the form the analysis uses; glued[i] marks the base.
struct Grains {
  std::vector<Vec3> x, v;  // x: NaN along an axis whose unwrapped position is unknown
  std::vector<double> radius, mass, z;
  std::vector<char> glued;
  std::vector<std::uint64_t> id;
};

inline const std::vector<double>& need(const DumpFrame& f, const std::string& name, const std::string& where) {
  const auto* c = f.column(name);
  if (!c) throw DumpError(where + ": column '" + name + "' is missing (the first frame has it)");
  return *c;
}

inline Grains grains_of(const DumpFrame& f, const Layout& l, const Options& o, const std::string& where) {
  Grains g;
  const std::size_t n = f.atoms;
  const auto& zc = need(f, l.z, where);
  const bool scaled = l.z == "zs" || l.z == "zsu";
  g.z.resize(n);
  for (std::size_t i = 0; i < n; ++i) g.z[i] = scaled ? f.lo[2] + zc[i] * (f.hi[2] - f.lo[2]) : zc[i];
  g.x.assign(n, Vec3::Constant(NAN));
  for (int k = 0; k < 3; ++k) {
    if (!l.unwrapped[k]) continue;
    const std::string a(1, "xyz"[k]), how = unwrapped_source(f, k);
    if (how.empty()) throw DumpError(where + ": the " + a + " positions of the first frame are missing");
    const std::string name = how == "unwrapped" ? (f.has(a + "u") ? a + "u" : a + "su") : (f.has(a) ? a : a + "s");
    const auto& c = *f.column(name);
    const bool s = name.size() > 1 && name[1] == 's';
    const double len = f.hi[k] - f.lo[k];
    const std::vector<double>* img = how == "image" ? f.column("i" + a) : nullptr;
    for (std::size_t i = 0; i < n; ++i) g.x[i][k] = (s ? f.lo[k] + c[i] * len : c[i]) + (img ? (*img)[i] * len : 0.0);
  }
  g.v.assign(n, Vec3::Zero());
  if (l.velocity) {
    const auto &vx = need(f, "vx", where), &vy = need(f, "vy", where), &vz = need(f, "vz", where);
    for (std::size_t i = 0; i < n; ++i) g.v[i] = Vec3(vx[i], vy[i], vz[i]);
  }
  if (l.radius) {
    g.radius = f.radii();
    if (g.radius.size() != n) throw DumpError(where + ": the radius or diameter column of the first frame is missing");
  } else {
    g.radius.assign(n, 0.5 * *o.diameter);
  }
  for (std::size_t i = 0; i < n; ++i)
    if (!(g.radius[i] > 0) || !std::isfinite(g.radius[i]))
      throw DumpError(where + ": atom " + std::to_string(i + 1) + " has radius " + std::to_string(g.radius[i]) +
                      " (a radius must be > 0)");
  if (l.mass) {
    g.mass = need(f, "mass", where);
  } else {
    g.mass.resize(n);
    for (std::size_t i = 0; i < n; ++i) g.mass[i] = 4.0 / 3.0 * std::numbers::pi * g.radius[i] * g.radius[i] * g.radius[i] * *o.density;  // as ParticleStore
  }
  g.glued.assign(n, 0);
  if (l.glued_by_type) {
    const auto& t = need(f, "type", where);
    for (std::size_t i = 0; i < n; ++i) g.glued[i] = t[i] == static_cast<double>(*o.glued_type);
  } else if (l.glued_by_mobile) {
    const auto& m = need(f, "mobile", where);
    for (std::size_t i = 0; i < n; ++i) g.glued[i] = m[i] == 0;
  }
  if (l.id) {
    const auto& id = need(f, "id", where);
    g.id.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      if (!(id[i] >= 0) || id[i] != std::floor(id[i]))
        throw DumpError(where + ": column 'id': atom " + std::to_string(i + 1) + " has id " + std::to_string(id[i]) +
                        " (ids are whole numbers >= 0)");
      g.id[i] = static_cast<std::uint64_t>(id[i]);
    }
  }
  return g;
}

}  // namespace analyse
