#pragma once
// Command-line options of plane_shear: the option table (examples/common/cli.hpp, CLI11), defaults
// and validation, all here. Every value is checked before anything is written; errors name the
// flag, the value and the allowed range.
#include <algorithm>
#include <cstdint>
#include <climits>
#include <filesystem>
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
  double ramp_strain = 1;         // the wall's velocity rises to V over this much of the transient
  int samples = 200;              // profile samples over the measurement
  int blocks = 5;                 // blocks of the measurement for the error bars
  double dt = 0;                  // s as given; 0 = the default (setup/time_step.hpp)
  double dt_used = 0;             // s: the checked time step of the run
  std::uint64_t seed = 1;
  int threads = 1;
  std::string out = "out/plane_shear";
  std::uint64_t stop_at_step = UINT64_MAX;  // stop, writing a checkpoint, once this many steps are done
  std::string restart;                      // the checkpoint a run continues from
  double dump_every = 0;                    // s of simulated time between dump frames while measuring (0: final frame only)
  bool plots = true;                        // draw profiles.png and profiles.pdf
  bool overwrite = false, quiet = false, help = false, version = false;
};

// The options, one entry each: the parser, --help and the run file come from this table.
inline const std::vector<cli::Flag<Options>>& flags() {
  using namespace cli;
  using O = Options;
  using rheodem::ParameterError;
  const std::string cell = "cell and shear", grains = "grains (defaults: the paper's glass beads)", num = "numerics and output";
  static const std::vector<Flag<O>> table = {
      real<O>("--P", cell, "PA", "pressure on the top wall, (0, 1e7] Pa (default 1000)", [](auto& o) -> auto& { return o.pressure; }),
      real<O>("--V", cell, "M_S", "top wall velocity along x, (0, 100] m/s (default 0.5)", [](auto& o) -> auto& { return o.velocity; }),
      real<O>("--lx", cell, "D", "box length in x, in grain diameters, [4, 1000] (default 10)", [](auto& o) -> auto& { return o.lx_d; }),
      real<O>("--ly", cell, "D", "box length in y, in grain diameters, [4, 1000] (default 10)", [](auto& o) -> auto& { return o.ly_d; }),
      real<O>("--H", cell, "D", "layer thickness at phi = 0.6 (sets the grain count), [3, 1000] d (default 12)",
              [](auto& o) -> auto& { return o.layers; }),
      real<O>("--transient-strain", cell, "X", "shear strain V t / gap before measuring, [0, 1e4] (default 10)",
              [](auto& o) -> auto& { return o.transient_strain; }),
      real<O>("--ramp-strain", cell, "X",
              "the wall's velocity rises linearly to V over this part of the transient, [0, --transient-strain]\n"
              "(default 1, or all of a shorter transient; 0: V at once)",
              [](auto& o) -> auto& { return o.ramp_strain; }),
      real<O>("--measure-strain", cell, "X", "shear strain measured, (0, 1e4] (default 20)", [](auto& o) -> auto& { return o.measure_strain; }),
      integer<O>("--samples", cell, "N", "profile samples over the measurement, [1, 1e6] (default 200)",
                 [](auto& o) -> auto& { return o.samples; }, 1, 1000000, "[1, 1000000]"),
      integer<O>("--blocks", cell, "N",
                 "split the measurement into N blocks for the error bars (the standard error of the\n"
                 "block values), [2, 100], at most --samples (default 5)",
                 [](auto& o) -> auto& { return o.blocks; }, 2, 100, "[2, 100]"),
      real<O>("--mu-s", grains, "X", "sliding friction coefficient, [0, 10] (default 0.5)", [](auto& o) -> auto& { return o.grains.mu_s; }),
      real<O>("--mu-r", grains, "X", "rolling friction coefficient, [0, 1] (default 0.01)", [](auto& o) -> auto& { return o.grains.mu_r; }),
      real<O>("--polydispersity", grains, "X",
              "relative half-width of the uniform radius distribution of the grains and the walls' grains,\n"
              "[0, 0.3] (default 0: monodisperse)",
              [](auto& o) -> auto& { return o.grains.polydispersity; }),
      real<O>("--E", grains, "PA", "Young's modulus, Pa (default 1e6)", [](auto& o) -> auto& { return o.grains.youngs_modulus; }),
      real<O>("--restitution", grains, "X", "restitution coefficient, (0.05, 1] (default 0.5)",
              [](auto& o) -> auto& { return o.grains.restitution; }),
      real<O>("--dt", num, "S", "time step, s (default: 10 % of the Rayleigh/Hertz time; refused above 20 %)",
              [](auto& o) -> auto& { return o.dt; }),
      integer<O>("--seed", num, "N", "random seed (walls, insertion), >= 0 (default 1)", [](auto& o) -> auto& { return o.seed; }, 0,
                 INT64_MAX, ">= 0"),
      integer<O>("--threads", num, "N", "pair-loop threads (OpenMP), [1, 1024] (default 1)", [](auto& o) -> auto& { return o.threads; },
                 1, 1024, "[1, 1024]"),
      text<O>("--out", num, "DIR", "output directory (default out/plane_shear)", [](auto& o) -> auto& { return o.out; },
              [](const std::string& v) {
                if (v.empty()) throw ParameterError("--out", "''", "a directory path");
              }),
      [&num] {  // (not set: no stop)
        auto f = integer<O>("--stop-at-step", num, "N",
                            "stop at the first pause (every 2000 steps or fewer) at or after N steps in total,\n"
                            "writing DIR/checkpoint.ckpt, >= 0 (exit 130)",
                            [](auto& o) -> auto& { return o.stop_at_step; }, 0, LLONG_MAX, ">= 0");
        f.get = [](const O& o) { return o.stop_at_step == UINT64_MAX ? std::vector<std::string>{} : text_of(o.stop_at_step); };
        return f;
      }(),
      real<O>("--dump-every", num, "S",
              "append a frame to DIR/dump.lammpstrj every S s of simulated time while measuring, [0, 1e5]\n"
              "(default 0: the final frame only)",
              [](auto& o) -> auto& { return o.dump_every; }),
      text<O>("--restart", num, "FILE",
              "continue, bit-identically, the run whose DIR/checkpoint.ckpt FILE is, with the options of\n"
              "DIR/config.toml; only --quiet, --no-plots and --stop-at-step may be given with it",
              [](auto& o) -> auto& { return o.restart; },
              [](const std::string& v) {
                if (v.empty()) throw ParameterError("--restart", "''", "the path of a checkpoint file");
              }),
      toggle<O>("--overwrite", num, "allow writing into a DIR that already holds results", [](auto& o) -> auto& { return o.overwrite; }),
      toggle<O>("--quiet", num, "no progress bar", [](auto& o) -> auto& { return o.quiet; }),
      toggle<O>("--no-plots", num, "do not draw profiles.png and profiles.pdf", [](auto& o) -> auto& { return o.plots; }, true),
  };
  return table;
}

inline std::string usage() {
  return cli::help_text<Options>(
      "plane_shear",
      "plane_shear: grains sheared between two rough walls at imposed pressure (docs/plane-shear.md)\n"
      "usage: plane_shear [options]",
      "outputs in DIR: config.toml (every option's value: plane_shear --config DIR/config.toml --out OTHER reruns it),\n"
      "profiles.csv (slab profiles between the walls), summary.json (bulk mu = tau/P, phi, I, shear\n"
      "rate, the wall's force and the slip at both walls), dump.lammpstrj (the grains' final frame, and\n"
      "one every --dump-every while measuring; OVITO, rheodem-analyse), and profiles.png and .pdf (v_x, phi,\n"
      "mu and I across the gap) when python3 or /usr/bin/python3 has matplotlib.\n\n"
      "exit codes: 0 done, 1 failed writing or the run stopped, 2 bad input (nothing written) or a checkpoint refused,\n"
      "3 a fault of the simulation, 130 stopped by --stop-at-step (a checkpoint written)",
      flags());
}

// Runs validate(), naming in its errors the flags rather than the library's parameters.
template <class F>
void with_flag_names(F&& validate) {
  static const std::map<std::string, std::string> flag = {
      {"mu_s", "--mu-s"}, {"mu_r", "--mu-r"}, {"polydispersity", "--polydispersity"}, {"youngs_modulus", "--E"}, {"restitution", "--restitution"}, {"dt", "--dt"}};
  cli::renaming_parameters(flag, validate);
}

// Values within their own ranges can still make a run absurd together: a time step so short, for
// the strain at that wall velocity, that the run takes more steps than any machine can do (or
// than an integer counts). Refused with the flag that sets the time step and the bound.
inline void check_run_size(const Options& o) {
  using rheodem::detail::format_real;
  constexpr double kMaxSteps = 1e12;
  // compression at most 2 s; the shear strain over the gap, which compression makes smaller
  // than the inserted layer's (2 H d, at phi = 0.3)
  const double gap = 2.0 * o.layers * o.grains.diameter;
  const double seconds = 2.0 + (o.transient_strain + o.measure_strain) * gap / o.velocity;
  const double min_dt = seconds / kMaxSteps;  // tested as printed, so the printed value passes
  if (!(o.dt_used >= min_dt))
    throw rheodem::ParameterError(o.dt > 0 ? "--dt" : "the time step set by --E", format_real(o.dt_used) + " s",
                                  ">= " + format_real(min_dt) + " s, so that the run's " + format_real(seconds) +
                                      " s (2 s of compression, then --transient-strain + --measure-strain at --V " +
                                      format_real(o.velocity) + " m/s over a gap of at most 2 --H) take at most 1e12 steps");
}

// The options a checkpoint belongs to: those that change the run's trajectory (not --threads,
// bit-identical across thread counts, nor the output flags), and --dump-every, which sets the
// frames of the dump the checkpoint continues.
inline std::string run_key(const Options& o) {
  using rheodem::detail::format_real;
  const auto& g = o.grains;
  std::string k;
  for (double v : {o.pressure, o.velocity, o.lx_d, o.ly_d, o.layers, o.transient_strain, o.ramp_strain, o.measure_strain,
                   static_cast<double>(o.samples), static_cast<double>(o.blocks), g.mu_s, g.mu_r, g.youngs_modulus,
                   g.restitution, g.polydispersity, o.dt_used, o.dump_every})
    k += format_real(v) + " ";
  return k + std::to_string(o.seed);
}

// Parses argv (and the run file of --config); throws rheodem::ParameterError on any unknown
// flag, missing value or bad value.
inline Options parse(const std::vector<std::string>& args) {
  using rheodem::require_range;
  Options o;
  const cli::Parsed p = cli::parse(o, flags(), args, "plane_shear");
  o.help = p.help, o.version = p.version;
  if (o.help || o.version) return o;
  if (!o.restart.empty()) {  // the run's own options, from the run file beside its checkpoint
    for (const std::string& f : p.given)
      if (f != "--restart" && f != "--quiet" && f != "--no-plots" && f != "--stop-at-step")
        throw rheodem::ParameterError(f, "given with --restart",
                                      "only --quiet, --no-plots and --stop-at-step (the run's options are its config.toml's)");
    namespace fs = std::filesystem;
    const fs::path dir = fs::path(o.restart).parent_path().empty() ? fs::path(".") : fs::path(o.restart).parent_path();
    if (!fs::is_regular_file(o.restart))
      throw rheodem::ParameterError("--restart", "'" + o.restart + "'", "an existing checkpoint file");
    if (!fs::is_regular_file(dir / "config.toml"))
      throw rheodem::ParameterError("--restart", "'" + o.restart + "' (no config.toml beside it)",
                                    "the checkpoint.ckpt of a plane_shear run directory");
    Options r = parse({"--config", (dir / "config.toml").string()});
    r.restart = o.restart, r.quiet = r.quiet || o.quiet, r.plots = r.plots && o.plots;
    r.stop_at_step = o.stop_at_step, r.out = dir.string();
    return r;
  }
  cli::naming_the_run_file(p, [&] {
    require_range("--P", o.pressure, 0.0, 1e7, true, false, "Pa");
    require_range("--V", o.velocity, 0.0, 100.0, true, false, "m/s");
    require_range("--lx", o.lx_d, 4.0, 1000.0, false, false, "d");
    require_range("--ly", o.ly_d, 4.0, 1000.0, false, false, "d");
    require_range("--H", o.layers, 3.0, 1000.0, false, false, "d");
    require_range("--transient-strain", o.transient_strain, 0.0, 1e4, false, false);
    require_range("--measure-strain", o.measure_strain, 0.0, 1e4, true, false);
    require_range("--ramp-strain", o.ramp_strain, 0.0, 1e4, false, false);
    if (!p.given.count("--ramp-strain")) o.ramp_strain = std::min(o.ramp_strain, o.transient_strain);  // the default: at most the transient
    if (o.ramp_strain > o.transient_strain)
      throw rheodem::ParameterError("--ramp-strain", rheodem::detail::format_real(o.ramp_strain),
                                    "[0, " + rheodem::detail::format_real(o.transient_strain) + "] (at most --transient-strain)");
    require_range("--dt", o.dt, 0.0, 1.0, false, false, "s");  // 0: the default
    require_range("--dump-every", o.dump_every, 0.0, 1e5, false, false, "s");  // 0: the final frame only
    if (o.blocks > o.samples)
      throw rheodem::ParameterError("--blocks", std::to_string(o.blocks),
                                    "[2, " + std::to_string(std::min(100, o.samples)) + "] (at most --samples, one profile sample a block)");
    with_flag_names([&] {
      o.grains.validate();
      o.dt_used = rheodem::setup::checked_time_step(o.grains, o.dt, o.velocity);
    });
    check_run_size(o);
  });
  return o;
}

}  // namespace plane_shear
