#pragma once
// Command-line options of rheodem-analyse: parsing and validation, all before anything is read
// or written; errors name the flag, the value and the allowed range (as the incline's do).
#include <algorithm>
#include <climits>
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
  bool overwrite = false, quiet = false, plots = true, help = false, version = false;
};

// The names of --contact-columns L, each once, the eleven needed among them.
inline std::vector<std::string> contact_columns(const std::string& list) {
  using rheodem::ParameterError;
  const std::string a = "--contact-columns";
  std::vector<std::string> columns;
  std::string name;
  for (std::size_t p = 0; p <= list.size(); ++p)
    if (p == list.size() || list[p] == ',') {
      if (name.empty()) throw ParameterError(a, "'" + list + "'", "comma-separated column names, none empty");
      for (const auto& n : columns)
        if (n == name) throw ParameterError(a, "'" + list + "'", "each name once ('" + name + "' twice)");
      columns.push_back(name);
      name.clear();
    } else {
      name += list[p];
    }
  for (const char* need : {"x1", "y1", "z1", "x2", "y2", "z2", "id1", "id2", "fx", "fy", "fz"})
    if (std::find(columns.begin(), columns.end(), need) == columns.end())
      throw ParameterError(a, "'" + list + "'", std::string("a list naming x1 y1 z1 x2 y2 z2 id1 id2 fx fy fz (") + need + " is missing)");
  return columns;
}

// The options, one entry each: the parser, --help and the run file come from this table.
inline const std::vector<cli::Flag<Options>>& flags() {
  using namespace cli;
  using O = Options;
  using rheodem::ParameterError;
  const std::string in = "input", out = "output";
  static const std::vector<Flag<O>> table = {
      Flag<O>{"dumps", in, "DUMP...",
              "dump files, in time order; a name may hold a pattern (*, ?, [..]) in its\n"
              "last component, expanded in natural order (dump.2000 before dump.10000);\n"
              "files ending in .gz are read through zlib where the build has it",
              [](O& o, const std::string& v) {
                if (v.empty()) throw ParameterError("DUMP", "''", "the path of a dump file");
                o.dumps.push_back(v);
              },
              [](const O& o) { return o.dumps; }, true},
      real<O>("--theta", in, "DEG", "inclination of the flow, [0, 90) deg (required)", [](auto& o) -> auto& { return o.theta_deg; }),
      real<O>("--diameter", in, "M",
              "grain diameter, m, (0, 1]; default: the mean diameter of the flowing\n"
              "grains of the first frame (its radius or diameter column)",
              [](auto& o) -> auto& { return o.diameter; }),
      real<O>("--density", in, "KG_M3", "grain density, kg/m^3, (0, 1e5]; required unless the dump has a mass column",
              [](auto& o) -> auto& { return o.density; }),
      integer<O>("--glued-type", in, "N",
                 "grains of type N are the glued base, >= 0: binned with the packing,\n"
                 "left out of the MSD and correlations, their mean top is the base height;\n"
                 "without it a rheodem dump's mobile column says which grains are glued",
                 [](auto& o) -> auto& { return o.glued_type; }, 0, LLONG_MAX, ">= 0 (a LAMMPS atom type)"),
      real<O>("--z-base", in, "M", "base height, m (default: the glued grains' mean top, else the box bottom)",
              [](auto& o) -> auto& { return o.z_base; }),
      real<O>("--dt", in, "S", "time per timestep, s, (0, 1], for dumps without ITEM: TIME", [](auto& o) -> auto& { return o.dt; }),
      text<O>("--contacts", in, "DUMP",
              "pair dump(s) of the same run, a path or a pattern (LIGGGHTS: compute\n"
              "pair/gran/local pos id force + dump local), at the atom dumps' timesteps:\n"
              "the contact stress is binned, giving P, mu and I",
              [](auto& o) -> auto& { return o.contacts; },
              [](const std::string& v) {
                if (v.empty()) throw ParameterError("--contacts", "''", "the path or pattern of a pair dump");
              }),
      Flag<O>{"--contact-columns", in, "L",
              "names of the pair dump's ENTRIES columns, in order, comma-separated; must\n"
              "include x1 y1 z1 x2 y2 z2 id1 id2 fx fy fz (the force on id1)\n"
              "(default x1,y1,z1,x2,y2,z2,id1,id2,periodic,fx,fy,fz: LIGGGHTS's order)",
              [](O& o, const std::string& list) { o.contact_columns = contact_columns(list); },
              [](const O& o) {
                std::string list;
                for (const auto& n : o.contact_columns) list += (list.empty() ? "" : ",") + n;
                return std::vector<std::string>{list};
              },
              true},
      real<O>("--bin-width", out, "D", "profile slab width, in d, [0.05, 10] (default 1)", [](auto& o) -> auto& { return o.bin_width_d; }),
      integer<O>("--blocks", out, "N", "blocks of the frames for the error bars, [2, 100] (default 5)",
                 [](auto& o) -> auto& { return o.blocks; }, 2, 100, "[2, 100]"),
      text<O>("--out", out, "DIR", "output directory (required)", [](auto& o) -> auto& { return o.out; },
              [](const std::string& v) {
                if (v.empty()) throw ParameterError("--out", "''", "a directory path");
              }),
      toggle<O>("--overwrite", out, "allow writing into a DIR that already holds results", [](auto& o) -> auto& { return o.overwrite; }),
      toggle<O>("--no-plots", out, "do not call the plotting script", [](auto& o) -> auto& { return o.plots; }, true),
      toggle<O>("--quiet", out, "no progress bar", [](auto& o) -> auto& { return o.quiet; }),
  };
  return table;
}

inline std::string usage() {
  return cli::help_text<Options>(
      "rheodem-analyse",
      "rheodem-analyse: depth profiles, rheology and diffusion of a flow down an incline, from\n"
      "LAMMPS/LIGGGHTS dumps (dump custom/atom; rheodem's own dump.lammpstrj)\n"
      "usage: rheodem-analyse --theta DEG --out DIR [options] DUMP...",
      "outputs in DIR: config.toml (every option's value: rheodem-analyse --config DIR/config.toml\n"
      "--out OTHER reruns it), profiles.csv, summary.json, msd.csv, vacf.csv, slabs_microscopic.csv, and\n"
      "plots as PNG and PDF (profiles, msd_vacf) when python3 has matplotlib. What the input cannot give\n"
      "(contact stress without contact data, diffusion from too few frames) is null in summary.json\n"
      "with its reason under \"unavailable\", and said on stderr.\n\n"
      "exit codes: 0 done, 1 failed writing, 2 bad input (nothing written)",
      flags());
}

// Parses argv (and the run file of --config); throws rheodem::ParameterError on any unknown
// flag, missing value or bad value.
inline Options parse(const std::vector<std::string>& args) {
  using rheodem::ParameterError;
  using rheodem::require_range;
  Options o;
  const cli::Parsed p = cli::parse(o, flags(), args, "rheodem-analyse");
  o.help = p.help;
  o.version = p.version;
  if (o.help || o.version) return o;
  cli::naming_the_run_file(p, [&] {
    if (!p.given.count("--theta")) throw ParameterError("--theta", "(missing)", "the inclination, [0, 90) deg");
    require_range("--theta", o.theta_deg, 0.0, 90.0, false, true, "deg");
    if (o.diameter) require_range("--diameter", *o.diameter, 0.0, 1.0, true, false, "m");
    if (o.density) require_range("--density", *o.density, 0.0, 1e5, true, false, "kg/m^3");
    if (o.dt) require_range("--dt", *o.dt, 0.0, 1.0, true, false, "s");
    if (o.z_base && !std::isfinite(*o.z_base)) throw ParameterError("--z-base", "non-finite", "a height in m");
    require_range("--bin-width", o.bin_width_d, 0.05, 10.0, false, false, "d");
    if (o.out.empty()) throw ParameterError("--out", "(missing)", "a directory path");
    if (o.dumps.empty()) throw ParameterError("DUMP", "(none given)", "one or more dump files or patterns");
  });
  return o;
}

}  // namespace analyse
