#pragma once
// Command-line options of the incline example: parsing, defaults and validation. Every value is
// checked before anything is written; errors name the flag, the value and the allowed range.
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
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
  double dt = 0;                        // s; 0 = default (half the 10 % Rayleigh-time guideline)
  std::string dt_warning;               // set when dt is above the guideline (printed by main)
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
  double checkpoint_every = 300;        // s of wall time between checkpoints (0: only on a signal)
  std::string restart;                  // checkpoint file to continue from
  std::string continue_from;            // a finished run's state.ckpt to start this run from
  bool keep_state = false;              // keep DIR/state.ckpt when the run is finished
  std::string export_liggghts;          // write a LIGGGHTS deck of the settled layer here, then stop
  std::uint64_t stop_at_step = UINT64_MAX;  // stop (as if interrupted) once this many steps are done
  std::vector<std::string> args;        // the arguments parsed (stored in checkpoints)
};

inline const char* usage() {
  return R"(incline: a granular layer flowing down a rough inclined plane (Dumont et al. protocol)

usage: incline [options]

geometry and protocol
  --theta DEG          held inclination angle, [0, 90) deg                 (default 24)
  --H D                initial layer thickness H_i, in grain diameters       (default 10)
  --lx D, --ly D       base size, in grain diameters, >= 4                  (default 20 x 20)
  --tilt-angle DEG     start-up angle                                       (default 30)
  --tilt-duration S    time at the start-up angle, s                        (default 0.3)
  --max-transient S    give up waiting for a steady state after S s, (0, 1e5] (default 20)
  --measure S          averaging time once steady, s                        (default 1)
grains (defaults: the paper's glass beads)
  --friction MODE      frictional (Hertz + history + cdt) | frictionless    (default frictional)
  --contact LAW        liggghts: LIGGGHTS 3.8's Hertz-Mindlin, exactly | consistent: F_n clamped
                       at zero, |F_t| <= mu_s F_n always, lever arm R (docs/contact-models.md)
                                                                            (default liggghts)
  --mu-s X             sliding friction coefficient, [0, 10]                (default 0.5; 0 if frictionless)
  --mu-r X             rolling friction coefficient, [0, 1]                 (default 0.01; 0 if frictionless)
  --E PA               Young's modulus, Pa                                  (default 1e6)
  --nu X               Poisson ratio, [0, 0.5]                              (default 0.3)
  --restitution X      restitution coefficient, (0.05, 1]                  (default 0.5)
  --diameter M         grain diameter, m                                    (default 1e-3)
  --density KG_M3      grain density, kg/m^3                                (default 2500)
  --polydispersity X   relative radius spread: half-width (uniform, [0, 0.3]) or sigma
                       (gaussian, [0, 0.12], truncated at 2.5 sigma)        (default 0)
  --polydispersity-shape uniform|gaussian                                   (default uniform)
  --base-size X        diameter of the glued base grains / grain diameter, [0.5, 3] (default 1)
numerics and output
  --dt S               time step, s (default: 10 % of the Rayleigh/Hertz time, the guideline); above
                       it runs with a warning; refused above 20 %, where a collision's restitution is
                       off by more than 5 % (docs/timestep.md)
  --seed N             random seed (base, insertion)                        (default 1)
  --sample-every S     time between profile samples, s                      (default 0.005)
  --bin-width D        profile slab width, in d                             (default 1)
  --blocks N           split the measurement into N blocks for the error bars (the standard error
                       of the block values) in summary.json, [2, 100]       (default 5)
  --corr-every S       time between MSD and velocity-autocorrelation samples, s (default 0.0005);
                       multiple-tau correlators: lags up to ~15 s of samples, memory ~6 kB/grain
  --dump-every S       dump a frame every S s while measuring (0: final frame only) (default 0)
  --out DIR            output directory                                     (default out/incline)
  --overwrite          allow writing into a DIR that already holds results
  --threads N          pair-loop threads (OpenMP), >= 1                      (default 1)
                       (the results are bit-identical for any N; at most the cores this
                       process may use: more are reduced to that, with a warning)
  --checkpoint-every S write DIR/checkpoint.ckpt every S s of wall time, and on SIGINT/SIGTERM
                       (0: only on a signal)                                (default 300)
  --restart FILE       continue the run saved in FILE, bit-identically; only --quiet, --no-plots,
                       --threads, --checkpoint-every and --stop-at-step may be given with it
  --stop-at-step N     stop after N steps in total, as if interrupted (writes a checkpoint);
                       0: before the first step (a continued run counts its parent's steps)
  --keep-state         keep the finished run's state in DIR/state.ckpt, to continue from
  --continue-from FILE start from the state.ckpt of a finished run of the same grains and
                       geometry (--friction, --contact, grain flags, --lx, --ly, --H, --base-size,
                       --seed equal), at the angle of --theta here; no fill, settling or start-up
                       tilt, straight to the transient (docs/incline.md)
  --export-liggghts DIR  write a LIGGGHTS deck (DIR/in.run, DIR/data.grains) of the settled layer
                       and stop there; the deck runs the tilt, --max-transient and --measure at
                       fixed times (mpirun -np N liggghts -in in.run; docs/export.md)
  --no-plots           do not call the plotting script
  --quiet              no progress bar
  --help               this text

outputs in DIR: profiles.csv, summary.json, dump.lammpstrj (OVITO), frames.pvd + frames/*.vtu (ParaView), base.csv,
timeseries.csv, msd.csv, vacf.csv, slabs_microscopic.csv, and PNG plots (snapshot.png,
profiles.png, timeseries.png, msd_vacf.png) when /usr/bin/python3 has matplotlib.
)";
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
  try {
    validate();
  } catch (const rheodem::ParameterError& e) {
    const auto it = flag.find(e.parameter());
    if (it == flag.end()) throw;
    throw e.renamed(it->second);
  }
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
    const bool given = std::find(o.args.begin(), o.args.end(), "--dt") != o.args.end();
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

// --export-liggghts DIR: a directory that can be made or written, without a deck in it unless
// --overwrite, for a run whose model LIGGGHTS has and whose settling this run does.
inline void check_export_dir(const Options& o) {
  using rheodem::ParameterError;
  namespace fs = std::filesystem;
  const std::string flag = "--export-liggghts";
  const fs::path dir = o.export_liggghts;
  if (dir.empty()) throw ParameterError(flag, "''", "a directory path");
  if (o.contact != "liggghts")
    throw ParameterError(flag, "given with --contact " + o.contact, "--contact liggghts (LIGGGHTS has only its own contact law)");
  if (!o.continue_from.empty())
    throw ParameterError(flag, "given with --continue-from", "a fresh run: the deck is the layer this run settles");
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw ParameterError(flag, "'" + dir.string() + "' (not a directory)", "a directory, new or existing");
  if (!o.overwrite && (fs::exists(dir / "in.run", ec) || fs::exists(dir / "data.grains", ec)))
    throw ParameterError(flag, "'" + dir.string() + "' (holds a deck: in.run)", "a directory without one, or pass --overwrite");
  fs::path up = fs::absolute(dir, ec);  // the nearest existing folder must take new entries
  while (!up.empty() && !fs::exists(up, ec) && up != up.parent_path()) up = up.parent_path();
  if (!fs::is_directory(up, ec) || ::access(up.c_str(), W_OK | X_OK) != 0)
    throw ParameterError(flag, "'" + dir.string() + "' (" + up.string() + " is not a writable directory)",
                         "a path under a writable directory");
}

// Parses argv; throws rheodem::ParameterError on any unknown flag, missing value or bad value.
inline Options parse(const std::vector<std::string>& args) {
  using detail::parse_double;
  using rheodem::ParameterError;
  using rheodem::require_range;
  Options o;
  o.args = args;
  std::optional<double> mu_s, mu_r;
  cli::FlagWalk walk(args);
  for (; !walk.done(); walk.advance()) {
    const std::string& a = walk.flag();
    auto next = [&]() -> std::string { return walk.value(); };
    if (a == "--help" || a == "-h") o.help = true;
    else if (a == "--quiet") o.quiet = true;
    else if (a == "--no-plots") o.plots = false;
    else if (a == "--overwrite") o.overwrite = true;
    else if (a == "--theta") o.protocol.theta_deg = parse_double(a, next());
    else if (a == "--H") o.geometry.h_i_d = parse_double(a, next());
    else if (a == "--lx") o.geometry.lx_d = parse_double(a, next());
    else if (a == "--ly") o.geometry.ly_d = parse_double(a, next());
    else if (a == "--tilt-angle") o.protocol.tilt_deg = parse_double(a, next());
    else if (a == "--tilt-duration") o.protocol.tilt_duration = parse_double(a, next());
    else if (a == "--max-transient") o.protocol.max_transient = parse_double(a, next());
    else if (a == "--measure") o.measure = parse_double(a, next());
    else if (a == "--friction") o.friction = next();
    else if (a == "--contact") {
      o.contact = next();
      if (o.contact != "liggghts" && o.contact != "consistent")
        throw ParameterError(a, "'" + o.contact + "'", "liggghts or consistent");
    }
    else if (a == "--mu-s") mu_s = parse_double(a, next());
    else if (a == "--mu-r") mu_r = parse_double(a, next());
    else if (a == "--E") o.grains.youngs_modulus = parse_double(a, next());
    else if (a == "--nu") o.grains.poisson_ratio = parse_double(a, next());
    else if (a == "--restitution") o.grains.restitution = parse_double(a, next());
    else if (a == "--diameter") o.grains.diameter = parse_double(a, next());
    else if (a == "--density") o.grains.density = parse_double(a, next());
    else if (a == "--polydispersity") o.grains.polydispersity = parse_double(a, next());
    else if (a == "--polydispersity-shape") {
      const std::string v = next();
      if (v != "uniform" && v != "gaussian") throw ParameterError(a, "'" + v + "'", "uniform or gaussian");
      o.grains.gaussian = v == "gaussian";
    } else if (a == "--base-size") o.base_size = parse_double(a, next());
    else if (a == "--dt") o.dt = parse_double(a, next());
    else if (a == "--seed") {
      const long long s = detail::parse_int(a, next());
      if (s < 0) throw ParameterError(a, std::to_string(s), ">= 0");
      o.seed = static_cast<std::uint64_t>(s);
    } else if (a == "--sample-every") o.sample_every = parse_double(a, next());
    else if (a == "--bin-width") o.bin_width_d = parse_double(a, next());
    else if (a == "--corr-every") o.corr_every = parse_double(a, next());
    else if (a == "--dump-every") o.dump_every = parse_double(a, next());
    else if (a == "--out") o.out = next();
    else if (a == "--checkpoint-every") o.checkpoint_every = parse_double(a, next());
    else if (a == "--restart") {
      o.restart = next();
      if (o.restart.empty()) throw ParameterError(a, "''", "the path of a checkpoint file");
    }
    else if (a == "--keep-state") o.keep_state = true;
    else if (a == "--export-liggghts") o.export_liggghts = next();
    else if (a == "--continue-from") {
      o.continue_from = next();
      if (o.continue_from.empty()) throw ParameterError(a, "''", "the path of a finished run's state.ckpt");
    }
    else if (a == "--stop-at-step") {
      const long long n = detail::parse_int(a, next());
      if (n < 0) throw ParameterError(a, std::to_string(n), ">= 0");
      o.stop_at_step = static_cast<std::uint64_t>(n);
    }
    else if (a == "--blocks") {
      const long long b = detail::parse_int(a, next());
      if (b < 2 || b > 100) throw ParameterError(a, std::to_string(b), "[2, 100]");
      o.blocks = static_cast<int>(b);
    } else if (a == "--threads") {
      const long long t = detail::parse_int(a, next());
      if (t < 1 || t > 1024) throw ParameterError(a, std::to_string(t), "[1, 1024]");
      o.threads = static_cast<int>(t);
    } else {
      throw ParameterError("option", "'" + a + "'", "one of the flags listed by --help");
    }
  }
  if (o.friction == "frictionless") {
    o.grains.mu_s = mu_s.value_or(0.0);
    o.grains.mu_r = mu_r.value_or(0.0);
    if (o.grains.mu_s != 0 || o.grains.mu_r != 0)
      throw ParameterError("--mu-s/--mu-r", "non-zero with --friction frictionless", "0, or use --friction frictional");
  } else if (o.friction == "frictional") {
    if (mu_s) o.grains.mu_s = *mu_s;
    if (mu_r) o.grains.mu_r = *mu_r;
  } else {
    throw ParameterError("--friction", "'" + o.friction + "'", "frictional or frictionless");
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
  require_range("--checkpoint-every", o.checkpoint_every, 0.0, 1e7, false, false, "s");
  if (o.out.empty()) throw ParameterError("--out", "''", "a directory path");
  if (!o.export_liggghts.empty() || std::find(args.begin(), args.end(), "--export-liggghts") != args.end())
    check_export_dir(o);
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
  return o;
}

}  // namespace incline

namespace incline {
// With --restart, the run's own arguments come from the checkpoint; only these may be added.
inline Options merge_restart(const Options& stored, const Options& now, const std::vector<std::string>& now_args) {
  static const char* allowed[] = {"--quiet", "--no-plots", "--threads", "--checkpoint-every", "--stop-at-step", "--restart"};
  for (std::size_t k = 0; k < now_args.size(); ++k) {
    const std::string& a = now_args[k];
    if (a.rfind("--", 0) != 0) continue;
    bool ok = false;
    for (const char* x : allowed) ok |= a == x;
    if (!ok)
      throw rheodem::ParameterError(a, "given with --restart",
                                    "only --quiet, --no-plots, --threads, --checkpoint-every, --stop-at-step (the run's "
                                    "parameters come from the checkpoint)");
  }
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
