#pragma once
// Command-line options of rheodem-analyse: parsing and validation, all before anything is read
// or written; errors name the flag, the value and the allowed range (as the incline's do).
#include <algorithm>
#include <cmath>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "../common/cli.hpp"
#include "rheodem/core/error.hpp"

namespace analyse {

struct Options {
  std::vector<std::string> dumps;      // paths or patterns, in the order given
  double theta_deg = NAN;              // inclination (required)
  std::optional<double> diameter;      // m; default: the mean diameter of the dump's flowing grains
  std::optional<double> density;       // kg/m^3; needed unless the dump has a mass column
  std::optional<long long> glued_type; // grains of this type are the glued base
  std::optional<double> z_base;        // m; default: the glued grains' mean top
  std::optional<double> dt;            // s per timestep, for dumps without ITEM: TIME
  std::string contacts;                // pair dump(s): a path or pattern; "" for none
  std::vector<std::string> contact_columns = {"x1", "y1", "z1", "x2", "y2", "z2", "id1", "id2", "periodic", "fx", "fy", "fz"};
  double bin_width_d = 1.0;
  int blocks = 5;
  std::string out;
  bool overwrite = false, quiet = false, plots = true, help = false;
};

inline const char* usage() {
  return R"(rheodem-analyse: depth profiles, rheology and diffusion of a flow down an incline, from
LAMMPS/LIGGGHTS dumps (dump custom/atom; rheodem's own dump.lammpstrj)

usage: rheodem-analyse --theta DEG --out DIR [options] DUMP...

  DUMP...              dump files, in time order; a name may hold a pattern (*, ?, [..]) in its
                       last component, expanded in natural order (dump.2000 before dump.10000);
                       files ending in .gz are read through zlib where the build has it
  --theta DEG          inclination of the flow, [0, 90) deg (required)
  --diameter M         grain diameter, m, (0, 1]; default: the mean diameter of the flowing
                       grains of the first frame (its radius or diameter column)
  --density KG_M3      grain density, kg/m^3, (0, 1e5]; required unless the dump has a mass column
  --glued-type N       grains of type N are the glued base, >= 0: binned with the packing,
                       left out of the MSD and correlations, their mean top is the base height;
                       without it a rheodem dump's mobile column says which grains are glued
  --z-base M           base height, m (default: the glued grains' mean top, else the box bottom)
  --dt S               time per timestep, s, (0, 1], for dumps without ITEM: TIME
  --contacts DUMP      pair dump(s) of the same run, a path or a pattern (LIGGGHTS: compute
                       pair/gran/local pos id force + dump local), at the atom dumps' timesteps:
                       the contact stress is binned, giving P, mu and I
  --contact-columns L  names of the pair dump's ENTRIES columns, in order, comma-separated; must
                       include x1 y1 z1 x2 y2 z2 id1 id2 fx fy fz (the force on id1)
                       (default x1,y1,z1,x2,y2,z2,id1,id2,periodic,fx,fy,fz: LIGGGHTS's order)
  --bin-width D        profile slab width, in d, [0.05, 10]                 (default 1)
  --blocks N           blocks of the frames for the error bars, [2, 100]   (default 5)
  --out DIR            output directory (required)
  --overwrite          allow writing into a DIR that already holds results
  --no-plots           do not call the plotting script
  --quiet              no progress bar
  --help               this text

outputs in DIR: profiles.csv, summary.json, msd.csv, vacf.csv, slabs_microscopic.csv, and plots
as PNG and PDF (profiles, msd_vacf) when python3 has matplotlib. What the input cannot give
(contact stress without contact data, diffusion from too few frames) is null in summary.json
with its reason under "unavailable", and said on stderr.
)";
}

// Throws rheodem::ParameterError on any unknown flag, missing value or bad value.
inline Options parse(const std::vector<std::string>& args) {
  using cli::parse_double;
  using rheodem::ParameterError;
  using rheodem::require_range;
  Options o;
  bool theta_given = false;
  cli::FlagWalk walk(args);
  for (; !walk.done(); walk.advance()) {
    const std::string& a = walk.flag();
    auto next = [&]() -> std::string { return walk.value(); };
    if (a == "--help" || a == "-h") o.help = true;
    else if (a == "--quiet") o.quiet = true;
    else if (a == "--no-plots") o.plots = false;
    else if (a == "--overwrite") o.overwrite = true;
    else if (a == "--theta") o.theta_deg = parse_double(a, next()), theta_given = true;
    else if (a == "--diameter") o.diameter = parse_double(a, next());
    else if (a == "--density") o.density = parse_double(a, next());
    else if (a == "--z-base") o.z_base = parse_double(a, next());
    else if (a == "--dt") o.dt = parse_double(a, next());
    else if (a == "--bin-width") o.bin_width_d = parse_double(a, next());
    else if (a == "--out") o.out = next();
    else if (a == "--contacts") {
      o.contacts = next();
      if (o.contacts.empty()) throw ParameterError(a, "''", "the path or pattern of a pair dump");
    } else if (a == "--contact-columns") {
      o.contact_columns.clear();
      std::string list = next(), name;
      for (std::size_t p = 0; p <= list.size(); ++p)
        if (p == list.size() || list[p] == ',') {
          if (name.empty()) throw ParameterError(a, "'" + list + "'", "comma-separated column names, none empty");
          for (const auto& n : o.contact_columns)
            if (n == name) throw ParameterError(a, "'" + list + "'", "each name once ('" + name + "' twice)");
          o.contact_columns.push_back(name);
          name.clear();
        } else {
          name += list[p];
        }
      for (const char* need : {"x1", "y1", "z1", "x2", "y2", "z2", "id1", "id2", "fx", "fy", "fz"})
        if (std::find(o.contact_columns.begin(), o.contact_columns.end(), need) == o.contact_columns.end())
          throw ParameterError(a, "'" + list + "'", std::string("a list naming x1 y1 z1 x2 y2 z2 id1 id2 fx fy fz (") + need + " is missing)");
    }
    else if (a == "--glued-type") {
      o.glued_type = cli::parse_int(a, next());
      if (*o.glued_type < 0) throw ParameterError(a, std::to_string(*o.glued_type), ">= 0 (a LAMMPS atom type)");
    } else if (a == "--blocks") {
      const long long b = cli::parse_int(a, next());
      if (b < 2 || b > 100) throw ParameterError(a, std::to_string(b), "[2, 100]");
      o.blocks = static_cast<int>(b);
    } else if (a.rfind("-", 0) == 0 && a.size() > 1) {
      throw ParameterError("option", "'" + a + "'", "one of the flags listed by --help");
    } else {
      if (a.empty()) throw ParameterError("DUMP", "''", "the path of a dump file");
      o.dumps.push_back(a);
    }
  }
  if (o.help) return o;
  if (!theta_given) throw ParameterError("--theta", "(missing)", "the inclination, [0, 90) deg");
  require_range("--theta", o.theta_deg, 0.0, 90.0, false, true, "deg");
  if (o.diameter) require_range("--diameter", *o.diameter, 0.0, 1.0, true, false, "m");
  if (o.density) require_range("--density", *o.density, 0.0, 1e5, true, false, "kg/m^3");
  if (o.dt) require_range("--dt", *o.dt, 0.0, 1.0, true, false, "s");
  if (o.z_base && !std::isfinite(*o.z_base)) throw ParameterError("--z-base", "non-finite", "a height in m");
  require_range("--bin-width", o.bin_width_d, 0.05, 10.0, false, false, "d");
  if (o.out.empty()) throw ParameterError("--out", "(missing)", "a directory path");
  if (o.dumps.empty()) throw ParameterError("DUMP", "(none given)", "one or more dump files or patterns");
  return o;
}

}  // namespace analyse
