#pragma once
// Command-line options of plane_shear: parsing, defaults and validation, all here. Every value is
// checked before anything is written; errors name the flag, the value and the allowed range.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "../common/cli.hpp"
#include "rheodem/core/error.hpp"
#include "rheodem/setup/grains.hpp"
#include "rheodem/setup/time_step.hpp"

namespace plane_shear {

struct Options {
  rheodem::setup::GrainParams grains;
  double pressure = 1000;         // P, Pa
  double velocity = 0.5;          // V of the top wall, m/s
  double lx_d = 10, ly_d = 10;    // box, d
  double layers = 12;             // grains for a layer this many d thick at phi = 0.6
  double transient_strain = 10;   // shear strain before the measurement
  double measure_strain = 20;     // shear strain measured
  int samples = 200;              // profile samples over the measurement
  double dt = 0;                  // s; 0 = the default (setup/time_step.hpp)
  std::uint64_t seed = 1;
  int threads = 1;
  std::string out = "out/plane_shear";
  bool overwrite = false, quiet = false, help = false;
};

inline const char* usage() {
  return R"(plane_shear: grains sheared between two rough walls at imposed pressure (docs/plane-shear.md)

usage: plane_shear [options]

  --P PA               pressure on the top wall, (0, 1e7] Pa                 (default 1000)
  --V M_S              top wall velocity along x, (0, 100] m/s               (default 0.5)
  --lx D, --ly D       box size, in grain diameters, [4, 1000]              (default 10 x 10)
  --H D                layer thickness at phi = 0.6 (sets the grain count), [3, 1000] d (default 12)
  --transient-strain X shear strain V t / gap before measuring, [0, 1e4]    (default 10)
  --measure-strain X   shear strain measured, (0, 1e4]                      (default 20)
  --samples N          profile samples over the measurement, [1, 1e6]       (default 200)
  --mu-s X             sliding friction coefficient, [0, 10]                (default 0.5)
  --mu-r X             rolling friction coefficient, [0, 1]                 (default 0.01)
  --E PA               Young's modulus, Pa                                  (default 1e6)
  --restitution X      restitution coefficient, (0.05, 1]                  (default 0.5)
  --dt S               time step, s (default: 10 % of the Rayleigh/Hertz time; refused above 20 %)
  --seed N             random seed (walls, insertion)                       (default 1)
  --threads N          pair-loop threads (OpenMP), [1, 1024]                (default 1)
  --out DIR            output directory                                     (default out/plane_shear)
  --overwrite          allow writing into a DIR that already holds results
  --quiet              no progress bar
  --help               this text

outputs in DIR: profiles.csv (slab profiles between the walls), summary.json (bulk mu = tau/P,
phi, I, shear rate, the wall's force and the slip at both walls).
)";
}

// Runs validate(), naming in its errors the flags rather than the library's parameters.
template <class F>
void with_flag_names(F&& validate) {
  static const std::map<std::string, std::string> flag = {
      {"mu_s", "--mu-s"}, {"mu_r", "--mu-r"}, {"youngs_modulus", "--E"}, {"restitution", "--restitution"}, {"dt", "--dt"}};
  try {
    validate();
  } catch (const rheodem::ParameterError& e) {
    const auto it = flag.find(e.parameter());
    if (it == flag.end()) throw;
    throw e.renamed(it->second);
  }
}

inline Options parse(const std::vector<std::string>& args) {
  using cli::parse_double;
  using rheodem::ParameterError;
  using rheodem::require_range;
  Options o;
  cli::FlagWalk walk(args);
  for (; !walk.done(); walk.advance()) {
    const std::string& a = walk.flag();
    auto num = [&] { return parse_double(a, walk.value()); };
    auto integer = [&](long long lo, long long hi) {
      const long long v = cli::parse_int(a, walk.value());
      if (v < lo || v > hi) throw ParameterError(a, std::to_string(v), "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
      return v;
    };
    if (a == "--help" || a == "-h") o.help = true;
    else if (a == "--quiet") o.quiet = true;
    else if (a == "--overwrite") o.overwrite = true;
    else if (a == "--P") o.pressure = num();
    else if (a == "--V") o.velocity = num();
    else if (a == "--lx") o.lx_d = num();
    else if (a == "--ly") o.ly_d = num();
    else if (a == "--H") o.layers = num();
    else if (a == "--transient-strain") o.transient_strain = num();
    else if (a == "--measure-strain") o.measure_strain = num();
    else if (a == "--samples") o.samples = static_cast<int>(integer(1, 1000000));
    else if (a == "--mu-s") o.grains.mu_s = num();
    else if (a == "--mu-r") o.grains.mu_r = num();
    else if (a == "--E") o.grains.youngs_modulus = num();
    else if (a == "--restitution") o.grains.restitution = num();
    else if (a == "--dt") o.dt = num();
    else if (a == "--seed") o.seed = static_cast<std::uint64_t>(integer(0, INT64_MAX));
    else if (a == "--threads") o.threads = static_cast<int>(integer(1, 1024));
    else if (a == "--out") {
      o.out = walk.value();
      if (o.out.empty()) throw ParameterError(a, "''", "a directory path");
    } else throw ParameterError("option", "'" + a + "'", "one of the flags listed by --help");
  }
  require_range("--P", o.pressure, 0.0, 1e7, true, false, "Pa");
  require_range("--V", o.velocity, 0.0, 100.0, true, false, "m/s");
  require_range("--lx", o.lx_d, 4.0, 1000.0, false, false, "d");
  require_range("--ly", o.ly_d, 4.0, 1000.0, false, false, "d");
  require_range("--H", o.layers, 3.0, 1000.0, false, false, "d");
  require_range("--transient-strain", o.transient_strain, 0.0, 1e4, false, false);
  require_range("--measure-strain", o.measure_strain, 0.0, 1e4, true, false);
  with_flag_names([&] {
    o.grains.validate();
    o.dt = rheodem::setup::checked_time_step(o.grains, o.dt, o.velocity);
  });
  return o;
}

}  // namespace plane_shear
