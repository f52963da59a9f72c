#pragma once
// Command-line options of the incline example: parsing, defaults and validation. Every value is
// checked before anything is written; errors name the flag, the value and the allowed range.
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cmath>
#include <climits>
#include <cstdint>
#include <filesystem>
#include <map>
#include <set>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "../common/cli.hpp"
#include "rheodem/core/error.hpp"
#include "rheodem/setup/protocol.hpp"

namespace incline {

struct Options {
  rheodem::setup::GrainParams grains;
  rheodem::setup::Geometry geometry{20, 20, 10};
  rheodem::setup::ProtocolParams protocol;
  std::string friction = "frictional";  // or "frictionless"
  std::string contact = "liggghts";     // or "consistent" (sim/presets.hpp)
  double measure = 1.0;                 // s of averaging in the steady state
  double dt = 0;                        // s; 0 = default (the 10 % Rayleigh-time guideline)
  std::string dt_warning;               // set when dt is above the guideline (printed by main)
  double max_overlap = 0.3;             // stop when an overlap exceeds this fraction of the smaller radius
  double sample_every = 0.005;          // s between profile samples
  double base_size = 1.0;               // diameter of the glued grains relative to the flowing ones
  double corr_every = 0.0005;           // s between MSD / velocity-correlation samples
  double dump_every = 0.0;              // s between dump frames during measurement (0: final frame only)
  double bin_width_d = 1.0;             // slab width in d
  int blocks = 5;                       // blocks of the measurement for the error bars
  std::uint64_t seed = 1;
  std::string out = "out/incline";
  int threads = 1;
  bool quiet = false;
  bool plots = true;
  bool overwrite = false;
  bool help = false;
  bool version = false;
  double checkpoint_every = 300;        // s of wall time between checkpoints (0: only on a signal)
  std::string restart;                  // checkpoint file to continue from
  std::string continue_from;            // a finished run's state.ckpt to start this run from
  bool keep_state = false;              // keep DIR/state.ckpt when the run is finished
  std::string export_liggghts;          // write a LIGGGHTS deck of the settled layer here, then stop
  std::string export_lammps;            // write a LAMMPS deck of the settled layer here, then stop
  std::uint64_t stop_at_step = UINT64_MAX;  // stop (as if interrupted) once this many steps are done
  std::vector<std::string> args;        // the arguments parsed, run file included (stored in checkpoints)
  std::set<std::string> given;          // the flags given (on the command line or in the run file)
};

// The options, one entry each: the parser, --help, the run file and the Python module's keywords
// all come from this table.
inline const std::vector<cli::Flag<Options>>& flags() {
  using namespace cli;
  using O = Options;
  const std::string geo = "geometry and protocol", grains = "grains (defaults: the paper's glass beads)",
                    num = "numerics and output";
  const auto path = [](const char* flag, const char* what) {
    return [=](const std::string& v) {
      if (v.empty()) throw rheodem::ParameterError(flag, "''", what);
    };
  };
  const auto one_of = [](const char* flag, std::vector<std::string> choices) {
    return [=](const std::string& v) {
      if (std::find(choices.begin(), choices.end(), v) == choices.end())
        throw rheodem::ParameterError(flag, "'" + v + "'", choices[0] + " or " + choices[1]);
    };
  };
  static const std::vector<Flag<O>> table = {
      real<O>("--theta", geo, "DEG", "held inclination angle, [0, 90) deg (default 24)", [](auto& o) -> auto& { return o.protocol.theta_deg; }),
      real<O>("--H", geo, "D", "initial layer thickness H_i, in grain diameters (default 10)", [](auto& o) -> auto& { return o.geometry.h_i_d; }),
      real<O>("--lx", geo, "D", "base length, in grain diameters, >= 4 (default 20)", [](auto& o) -> auto& { return o.geometry.lx_d; }),
      real<O>("--ly", geo, "D", "base width, in grain diameters, >= 4 (default 20)", [](auto& o) -> auto& { return o.geometry.ly_d; }),
      real<O>("--tilt-angle", geo, "DEG", "start-up angle, deg (default 30)", [](auto& o) -> auto& { return o.protocol.tilt_deg; }),
      real<O>("--tilt-duration", geo, "S", "time at the start-up angle, s (default 0.3)", [](auto& o) -> auto& { return o.protocol.tilt_duration; }),
      real<O>("--max-transient", geo, "S", "give up waiting for a steady state after S s, (0, 1e5] (default 20)",
              [](auto& o) -> auto& { return o.protocol.max_transient; }),
      real<O>("--measure", geo, "S", "averaging time once steady, s, (0, 1e5] (default 1)", [](auto& o) -> auto& { return o.measure; }),
      text<O>("--friction", grains, "MODE", "frictional (Hertz + history + cdt) | frictionless (default frictional)",
              [](auto& o) -> auto& { return o.friction; }, one_of("--friction", {"frictional", "frictionless"})),
      text<O>("--contact", grains, "LAW",
              "liggghts: LIGGGHTS 3.8's Hertz-Mindlin, exactly | consistent: F_n clamped\n"
              "at zero, |F_t| <= mu_s F_n always, lever arm R (docs/contact-models.md)\n(default liggghts)",
              [](auto& o) -> auto& { return o.contact; }, one_of("--contact", {"liggghts", "consistent"})),
      real<O>("--mu-s", grains, "X", "sliding friction coefficient, [0, 10] (default 0.5; 0 if frictionless)",
              [](auto& o) -> auto& { return o.grains.mu_s; }),
      real<O>("--mu-r", grains, "X", "rolling friction coefficient, [0, 1] (default 0.01; 0 if frictionless)",
              [](auto& o) -> auto& { return o.grains.mu_r; }),
      real<O>("--E", grains, "PA", "Young's modulus, Pa, > 0 (default 1e6)", [](auto& o) -> auto& { return o.grains.youngs_modulus; }),
      real<O>("--nu", grains, "X", "Poisson ratio, [0, 0.5] (default 0.3)", [](auto& o) -> auto& { return o.grains.poisson_ratio; }),
      real<O>("--restitution", grains, "X", "restitution coefficient, (0.05, 1] (default 0.5)",
              [](auto& o) -> auto& { return o.grains.restitution; }),
      real<O>("--diameter", grains, "M", "grain diameter, m, > 0 (default 1e-3)", [](auto& o) -> auto& { return o.grains.diameter; }),
      real<O>("--density", grains, "KG_M3", "grain density, kg/m^3, > 0 (default 2500)", [](auto& o) -> auto& { return o.grains.density; }),
      real<O>("--polydispersity", grains, "X",
              "relative radius spread: half-width (uniform, [0, 0.3]) or sigma\n(gaussian, [0, 0.12], truncated at 2.5 sigma) (default 0)",
              [](auto& o) -> auto& { return o.grains.polydispersity; }),
      Flag<O>{"--polydispersity-shape", grains, "SHAPE", "uniform | gaussian (default uniform)",
              [check = one_of("--polydispersity-shape", {"uniform", "gaussian"})](O& o, const std::string& v) {
                check(v);
                o.grains.gaussian = v == "gaussian";
              },
              [](const O& o) { return std::vector<std::string>{o.grains.gaussian ? "gaussian" : "uniform"}; }, true},
      real<O>("--base-size", grains, "X", "diameter of the glued base grains / grain diameter, [0.5, 3] (default 1)",
              [](auto& o) -> auto& { return o.base_size; }),
      real<O>("--dt", num, "S",
              "time step, s (default: 10 % of the Rayleigh/Hertz time, the guideline); above\n"
              "it runs with a warning; refused above 20 %, where a collision's restitution is\n"
              "off by more than 5 % (docs/timestep.md)",
              [](auto& o) -> auto& { return o.dt; }),
      real<O>("--max-overlap", num, "X",
              "stop the run when two grains (or a grain and the plate) overlap by more than X\n"
              "of the smaller radius, (0, 1] (default 0.3); the default grains (e = 0.5) hitting\n"
              "a glued grain head on reach 0.18 at 1 m/s, 0.31 at 2 m/s (docs/incline.md)",
              [](auto& o) -> auto& { return o.max_overlap; }),
      integer<O>("--seed", num, "N", "random seed (base, insertion), >= 0 (default 1)", [](auto& o) -> auto& { return o.seed; }, 0,
                 LLONG_MAX, ">= 0"),
      real<O>("--sample-every", num, "S", "time between profile samples, s, > 0 and at most --measure (default 0.005)",
              [](auto& o) -> auto& { return o.sample_every; }),
      real<O>("--bin-width", num, "D", "profile slab width, in d, [0.05, 10] (default 1)", [](auto& o) -> auto& { return o.bin_width_d; }),
      integer<O>("--blocks", num, "N",
                 "split the measurement into N blocks for the error bars (the standard error\n"
                 "of the block values) in summary.json, [2, 100] (default 5)",
                 [](auto& o) -> auto& { return o.blocks; }, 2, 100, "[2, 100]"),
      real<O>("--corr-every", num, "S",
              "time between MSD and velocity-autocorrelation samples, s (default 0.0005);\n"
              "multiple-tau correlators: lags up to ~15 s of samples, memory ~6 kB/grain",
              [](auto& o) -> auto& { return o.corr_every; }),
      real<O>("--dump-every", num, "S", "dump a frame every S s while measuring (0: final frame only) (default 0)",
              [](auto& o) -> auto& { return o.dump_every; }),
      text<O>("--out", num, "DIR", "output directory (default out/incline)", [](auto& o) -> auto& { return o.out; },
              path("--out", "a directory path")),
      toggle<O>("--overwrite", num, "allow writing into a DIR that already holds results", [](auto& o) -> auto& { return o.overwrite; }),
      integer<O>("--threads", num, "N",
                 "pair-loop threads (OpenMP), [1, 1024] (default 1); the results are\n"
                 "bit-identical for any N; at most the cores this process may use: more are\n"
                 "reduced to that, with a warning",
                 [](auto& o) -> auto& { return o.threads; }, 1, 1024, "[1, 1024]"),
      real<O>("--checkpoint-every", num, "S",
              "write DIR/checkpoint.ckpt every S s of wall time, and on SIGINT/SIGTERM\n(0: only on a signal) (default 300)",
              [](auto& o) -> auto& { return o.checkpoint_every; }),
      text<O>("--restart", num, "FILE",
              "continue the run saved in FILE, bit-identically; only --quiet, --no-plots,\n"
              "--threads, --checkpoint-every and --stop-at-step may be given with it",
              [](auto& o) -> auto& { return o.restart; }, path("--restart", "the path of a checkpoint file")),
      [] {  // (not set: no stop)
        auto f = integer<O>("--stop-at-step", "numerics and output", "N",
                            "stop after N steps in total, as if interrupted (writes a checkpoint), >= 0;\n"
                            "0: before the first step (a continued run counts its parent's steps)",
                            [](auto& o) -> auto& { return o.stop_at_step; }, 0, LLONG_MAX, ">= 0");
        f.get = [](const O& o) { return o.stop_at_step == UINT64_MAX ? std::vector<std::string>{} : text_of(o.stop_at_step); };
        return f;
      }(),
      toggle<O>("--keep-state", num, "keep the finished run's state in DIR/state.ckpt, to continue from",
                [](auto& o) -> auto& { return o.keep_state; }),
      text<O>("--continue-from", num, "FILE",
              "start from the state.ckpt of a finished run of the same grains and\n"
              "geometry (--friction, --contact, grain flags, --lx, --ly, --H, --base-size,\n"
              "--seed equal), at the angle of --theta here; no fill, settling or start-up\n"
              "tilt, straight to the transient (docs/incline.md)",
              [](auto& o) -> auto& { return o.continue_from; }, path("--continue-from", "the path of a finished run's state.ckpt")),
      text<O>("--export-liggghts", num, "DIR",
              "write a LIGGGHTS deck (DIR/in.run, DIR/data.grains) of the settled layer\n"
              "and stop there; the deck runs the tilt, --max-transient and --measure at\n"
              "fixed times (mpirun -np N liggghts -in in.run; docs/export.md)",
              [](auto& o) -> auto& { return o.export_liggghts; }, path("--export-liggghts", "a directory path")),
      text<O>("--export-lammps", num, "DIR",
              "write a LAMMPS deck (DIR/in.run, DIR/data.grains; pair_style granular) of\n"
              "the settled layer into a new or empty DIR and stop there; the deck runs the\n"
              "tilt, --max-transient and --measure at fixed times (mpirun -np N lmp -in\n"
              "in.run; docs/export.md)",
              [](auto& o) -> auto& { return o.export_lammps; }, path("--export-lammps", "a directory path")),
      toggle<O>("--no-plots", num, "do not call the plotting script", [](auto& o) -> auto& { return o.plots; }, true),
      toggle<O>("--quiet", num, "no progress bar", [](auto& o) -> auto& { return o.quiet; }),
  };
  return table;
}

inline std::string usage() {
  return cli::help_text<Options>(
      "incline", "incline: a granular layer flowing down a rough inclined plane (Dumont et al. protocol)",
      "outputs in DIR: config.toml (every option's value: incline --config DIR/config.toml --out OTHER reruns it),\n"
      "profiles.csv, summary.json, dump.lammpstrj (OVITO), frames.pvd + frames/*.vtu (ParaView), base.csv,\n"
      "timeseries.csv, msd.csv, vacf.csv, slabs_microscopic.csv, and plots as PNG and PDF (snapshot,\n"
      "profiles, timeseries, msd_vacf) when python3 or /usr/bin/python3 has matplotlib.\n\n"
      "exit codes: 0 done, 1 failed writing, 2 bad input (nothing written), 3 the simulation stopped\n"
      "(the last good checkpoint is kept, the outputs up to the fault written: summary.json's\n"
      "protocol.fault), 130 interrupted by SIGINT, SIGTERM or --stop-at-step N,\n"
      "with a checkpoint to --restart from",
      flags());
}

namespace detail {
using cli::parse_double;
using cli::parse_int;
// The library names a parameter by its meaning ("youngs_modulus"); the user knows its flag.
template <class F>
void with_flag_names(F&& validate) {
  static const std::map<std::string, std::string> flag = {
      {"diameter", "--diameter"}, {"density", "--density"}, {"youngs_modulus", "--E"}, {"poisson_ratio", "--nu"},
      {"restitution", "--restitution"}, {"mu_s", "--mu-s"}, {"mu_r", "--mu-r"}, {"polydispersity", "--polydispersity"},
      {"lx", "--lx"}, {"ly", "--ly"}, {"H_i", "--H"}, {"theta", "--theta"}, {"tilt angle", "--tilt-angle"},
      {"tilt duration", "--tilt-duration"}, {"max transient", "--max-transient"}, {"dt", "--dt"}};
  cli::renaming_parameters(flag, validate);
}

// Values within their own ranges can still make a run absurd together: a grain mass that
// underflows, more steps than any machine can do (or than an integer counts), or more grains than
// this machine's memory holds. Each is refused with the flags that cause it.
inline void check_run_size(const Options& o) {
  using rheodem::ParameterError;
  using rheodem::detail::format_real;
  const auto& g = o.grains;
  if (!std::isnormal(g.mass()) || !std::isnormal(0.1 * g.mass() * g.radius() * g.radius()))
    throw ParameterError("--diameter", format_real(g.diameter) + " m (with --density " + format_real(g.density) + ")",
                         "a diameter and density whose grain mass and moment of inertia are normal doubles");
  constexpr double kMaxSteps = 1e12;
  const double seconds = 2.0 + 0.05 * o.geometry.h_i_d  // the settle phase's longest
                         + o.protocol.tilt_duration + o.protocol.max_transient + o.measure;
  const double min_dt = seconds / kMaxSteps;  // tested as printed, so the printed value passes
  if (!(o.dt >= min_dt)) {
    const bool given = o.given.count("--dt") > 0;
    throw ParameterError(given ? "--dt" : "the time step set by --E, --diameter and --density", format_real(o.dt) + " s",
                         ">= " + format_real(min_dt) + " s, so that the run's " + format_real(seconds) +
                             " s take at most 1e12 steps");
  }
  // about 1 kB per grain in the simulator and 6 kB in the correlators (--corr-every)
  const double grains = 0.6 * o.geometry.lx_d * o.geometry.ly_d * o.geometry.h_i_d / (M_PI / 6.0) +
                        2.0 * o.geometry.lx_d * o.geometry.ly_d;
  const double memory = static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGE_SIZE));
  if (memory > 0 && grains * 8e3 > memory)
    throw ParameterError("--lx x --ly x --H",
                         format_real(o.geometry.lx_d) + " x " + format_real(o.geometry.ly_d) + " x " +
                             format_real(o.geometry.h_i_d) + " d (about " + rheodem::detail::format_short(grains) + " grains)",
                         "a layer of at most " + rheodem::detail::format_short(memory / 8e3) +
                             " grains, which this machine's memory holds at about 8 kB per grain");
}
}  // namespace detail

// --export-liggghts DIR, --export-lammps DIR: a directory that can be made or written, for a run
// whose model the other code has and whose settling this run does. A LIGGGHTS DIR may not hold a
// deck, a LAMMPS DIR may hold nothing, unless --overwrite (then a deck there is replaced).
inline void check_export_dir(const Options& o, bool lammps) {
  using rheodem::ParameterError;
  namespace fs = std::filesystem;
  const std::string flag = lammps ? "--export-lammps" : "--export-liggghts";
  const std::string code = lammps ? "LAMMPS" : "LIGGGHTS";
  const fs::path dir = lammps ? o.export_lammps : o.export_liggghts;
  if (dir.empty()) throw ParameterError(flag, "''", "a directory path");
  if (lammps && o.given.count("--export-liggghts"))
    throw ParameterError(flag, "given with --export-liggghts", "one deck per run: the two decks are written by two runs");
  if (o.contact != "liggghts")
    throw ParameterError(flag, "given with --contact " + o.contact,
                         "--contact liggghts (the law the " + code + " deck reproduces; docs/export.md)");
  if (!o.continue_from.empty())
    throw ParameterError(flag, "given with --continue-from", "a fresh run: the deck is the layer this run settles");
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw ParameterError(flag, "'" + dir.string() + "' (not a directory)", "a directory, new or existing");
  if (!lammps && !o.overwrite && (fs::exists(dir / "in.run", ec) || fs::exists(dir / "data.grains", ec)))
    throw ParameterError(flag, "'" + dir.string() + "' (holds a deck: in.run)", "a directory without one, or pass --overwrite");
  if (lammps && !o.overwrite && fs::is_directory(dir, ec) && !fs::is_empty(dir, ec))
    throw ParameterError(flag, "'" + dir.string() + "' (not empty)", "a new or empty directory, or pass --overwrite");
  fs::path up = fs::absolute(dir, ec);  // the nearest existing folder must take new entries
  while (!up.empty() && !fs::exists(up, ec) && up != up.parent_path()) up = up.parent_path();
  if (!fs::is_directory(up, ec) || ::access(up.c_str(), W_OK | X_OK) != 0)
    throw ParameterError(flag, "'" + dir.string() + "' (" + up.string() + " is not a writable directory)",
                         "a path under a writable directory");
}

// The checks of the values together, and the defaults that depend on other values.
inline void check(Options& o) {
  using rheodem::ParameterError;
  using rheodem::require_range;
  if (o.friction == "frictionless") {
    if (!o.given.count("--mu-s")) o.grains.mu_s = 0;
    if (!o.given.count("--mu-r")) o.grains.mu_r = 0;
    if (o.grains.mu_s != 0 || o.grains.mu_r != 0)
      throw ParameterError("--mu-s/--mu-r", "non-zero with --friction frictionless", "0, or use --friction frictional");
  }
  detail::with_flag_names([&] {
    o.grains.validate();
    o.geometry.validate();
    o.protocol.validate();
  });
  require_range("--measure", o.measure, 0.0, 1e5, true, false, "s");
  require_range("--max-transient", o.protocol.max_transient, 0.0, 1e5, true, false, "s");
  require_range("--sample-every", o.sample_every, 0.0, o.measure, true, false, "s (at most --measure)");
  require_range("--bin-width", o.bin_width_d, 0.05, 10.0, false, false, "d");
  require_range("--base-size", o.base_size, 0.5, 3.0, false, false, "(ratio)");
  require_range("--corr-every", o.corr_every, 0.0, o.measure, true, false, "s (at most --measure)");
  require_range("--dump-every", o.dump_every, 0.0, 1e5, false, false, "s");
  require_range("--dt", o.dt, 0.0, 1.0, false, false, "s");
  require_range("--max-overlap", o.max_overlap, 0.0, 1.0, true, false, "(a fraction of the smaller radius)");
  require_range("--checkpoint-every", o.checkpoint_every, 0.0, 1e7, false, false, "s");
  if (o.out.empty()) throw ParameterError("--out", "''", "a directory path");
  if (o.given.count("--export-liggghts")) check_export_dir(o, false);
  if (o.given.count("--export-lammps")) check_export_dir(o, true);
  if (!o.restart.empty() && !o.continue_from.empty())
    throw ParameterError("--continue-from", "given with --restart", "one of them: --restart continues a run, --continue-from starts one");
  // the time step against the stable limit, at the largest speed expected (a free fall through
  // the layer thickness); checked here so a bad --dt is refused before anything is written
  const double v_max = std::sqrt(2 * rheodem::setup::standard_gravity * o.geometry.h_i_d * o.grains.diameter) + 1.0;
  detail::with_flag_names([&] {
    const rheodem::setup::TimeStep ts = rheodem::setup::check_time_step(o.grains, o.dt, v_max);
    o.dt = ts.dt;
    o.dt_warning = ts.warning;
  });
  detail::check_run_size(o);
  // every block needs a profile sample: at most one block per sample (the step counts as incline_run.hpp's)
  // (in double: a tiny --dt must not overflow an integer)
  const auto steps = [&](double t) { return std::floor(t / o.dt + 0.5); };
  const double samples = std::floor(steps(o.measure) / std::max(1.0, steps(o.sample_every)));
  if (o.blocks > samples)
    throw ParameterError("--blocks", std::to_string(o.blocks),
                         "[2, " + rheodem::detail::format_real(std::min(100.0, samples)) + "] (at most the " +
                             rheodem::detail::format_real(samples) + " profile samples of --measure / --sample-every)");
}

// Parses argv (and the run file of --config); throws rheodem::ParameterError on any unknown flag,
// missing value or bad value.
inline Options parse(const std::vector<std::string>& args) {
  using rheodem::ParameterError;
  using rheodem::require_range;
  Options o;
  const cli::Parsed p = cli::parse(o, flags(), args, "incline");
  o.args = p.args;
  o.given = p.given;
  o.help = p.help;
  o.version = p.version;
  if (o.version) return o;
  cli::naming_the_run_file(p, [&] { check(o); });
  return o;
}


}  // namespace incline

namespace incline {
// With --restart, the run's own arguments come from the checkpoint; only these may be added.
// Where --dt's value is in parsed arguments (each flag once, "--flag value"), or npos.
inline std::size_t dt_value_at(const std::vector<std::string>& args) {
  const auto at = std::find(args.begin(), args.end(), "--dt");
  return at == args.end() || at + 1 == args.end() ? std::string::npos : static_cast<std::size_t>(at - args.begin()) + 1;
}
// Whether parsed arguments name the time step (a --dt of 0 asks for the default: it names none).
inline bool names_dt(const std::vector<std::string>& args) {
  const std::size_t k = dt_value_at(args);
  return k != std::string::npos && std::strtod(args[k].c_str(), nullptr) != 0;
}
// The arguments a checkpoint stores: the run's own, with the time step it runs at made explicit
// (exact to the bit), so that a restart runs at that dt whatever the program's default is then.
inline std::vector<std::string> stored_arguments(std::vector<std::string> args, double dt) {
  if (names_dt(args)) return args;
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", dt);
  if (const std::size_t k = dt_value_at(args); k != std::string::npos)
    args[k] = text;
  else
    args.insert(args.end(), {"--dt", text});
  return args;
}
inline Options merge_restart(const Options& stored, const Options& now) {
  static const std::set<std::string> allowed = {"--quiet", "--no-plots", "--threads", "--checkpoint-every", "--stop-at-step",
                                                "--restart"};
  for (const std::string& a : now.given)
    if (!allowed.count(a))
      throw rheodem::ParameterError(a, "given with --restart",
                                    "only --quiet, --no-plots, --threads, --checkpoint-every, --stop-at-step (the run's "
                                    "parameters come from the checkpoint)");
  Options o = stored;
  o.quiet = now.quiet;
  o.plots = now.plots && stored.plots;
  o.threads = now.threads;
  o.checkpoint_every = now.checkpoint_every;
  o.stop_at_step = now.stop_at_step;
  o.restart = now.restart;
  return o;
}
}  // namespace incline
