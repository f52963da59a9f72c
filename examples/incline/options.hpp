#pragma once
// Command-line options of the incline example: parsing, defaults and validation. Every value is
// checked before anything is written; errors name the flag, the value and the allowed range.
#include <charconv>
#include <cstdint>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "rheodem/core/error.hpp"
#include "rheodem/setup/protocol.hpp"

namespace incline {

struct Options {
  rheodem::setup::GrainParams grains;
  rheodem::setup::Geometry geometry{20, 20, 10};
  rheodem::setup::ProtocolParams protocol;
  std::string friction = "frictional";  // or "frictionless"
  double measure = 1.0;                 // s of averaging in the steady state
  double dt = 0;                        // s; 0 = default (half the stable limit)
  double sample_every = 0.005;          // s between profile samples
  double base_size = 1.0;               // diameter of the glued grains relative to the flowing ones
  double corr_every = 0.0005;           // s between MSD / velocity-correlation samples
  double dump_every = 0.0;              // s between dump frames during measurement (0: final frame only)
  double bin_width_d = 1.0;             // slab width in d
  std::uint64_t seed = 1;
  std::string out = "out/incline";
  int threads = 1;
  bool quiet = false;
  bool plots = true;
  bool overwrite = false;
  bool help = false;
  double checkpoint_every = 300;        // s of wall time between checkpoints (0: only on a signal)
  std::string restart;                  // checkpoint file to continue from
  std::uint64_t stop_at_step = 0;       // stop (as if interrupted) after this many steps; 0: never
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
  --max-transient S    give up waiting for a steady state after S s         (default 20)
  --measure S          averaging time once steady, s                        (default 1)
grains (defaults: the paper's glass beads)
  --friction MODE      frictional (Hertz + history + cdt) | frictionless    (default frictional)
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
  --dt S               time step, s; refused above 10 % of the Rayleigh/Hertz time (default: half that limit)
  --seed N             random seed (base, insertion)                        (default 1)
  --sample-every S     time between profile samples, s                      (default 0.005)
  --bin-width D        profile slab width, in d                             (default 1)
  --corr-every S       time between MSD and velocity-autocorrelation samples, s (default 0.0005);
                       multiple-tau correlators: lags up to ~15 s of samples, memory ~6 kB/grain
  --dump-every S       dump a frame every S s while measuring (0: final frame only) (default 0)
  --out DIR            output directory                                     (default out/incline)
  --overwrite          allow writing into a DIR that already holds results
  --threads N          pair-loop threads (OpenMP), >= 1                      (default 1)
                       (the results are bit-identical for any N)
  --checkpoint-every S write DIR/checkpoint.ckpt every S s of wall time, and on SIGINT/SIGTERM
                       (0: only on a signal)                                (default 300)
  --restart FILE       continue the run saved in FILE, bit-identically; only --quiet, --no-plots,
                       --threads, --checkpoint-every and --stop-at-step may be given with it
  --stop-at-step N     stop after N steps in total, as if interrupted (writes a checkpoint)
  --no-plots           do not call the plotting script
  --quiet              no progress bar
  --help               this text

outputs in DIR: profiles.csv, summary.json, dump.lammpstrj (OVITO/ParaView), base.csv,
timeseries.csv, msd.csv, vacf.csv, slabs_microscopic.csv, and PNG plots (snapshot.png,
profiles.png, timeseries.png, msd_vacf.png) when /usr/bin/python3 has matplotlib.
)";
}

namespace detail {
inline double parse_double(const std::string& flag, const std::string& s) {
  double v = 0;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  auto [p, ec] = std::from_chars(b, e, v);
  if (ec != std::errc() || p != e || s.empty())
    throw rheodem::ParameterError(flag, "'" + s + "'", "a number");
  return v;
}
inline long long parse_int(const std::string& flag, const std::string& s) {
  long long v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size() || s.empty())
    throw rheodem::ParameterError(flag, "'" + s + "'", "an integer");
  return v;
}
}  // namespace detail

// Parses argv; throws rheodem::ParameterError on any unknown flag, missing value or bad value.
inline Options parse(const std::vector<std::string>& args) {
  using detail::parse_double;
  using rheodem::ParameterError;
  using rheodem::require_range;
  Options o;
  o.args = args;
  std::optional<double> mu_s, mu_r;
  for (std::size_t k = 0; k < args.size(); ++k) {
    const std::string& a = args[k];
    auto next = [&]() -> std::string {
      if (k + 1 >= args.size()) throw ParameterError(a, "(missing)", "a value after " + a);
      return args[++k];
    };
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
    else if (a == "--restart") o.restart = next();
    else if (a == "--stop-at-step") {
      const long long n = detail::parse_int(a, next());
      if (n < 1) throw ParameterError(a, std::to_string(n), ">= 1");
      o.stop_at_step = static_cast<std::uint64_t>(n);
    }
    else if (a == "--threads") {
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
  o.grains.validate();
  o.geometry.validate();
  o.protocol.validate();
  require_range("--measure", o.measure, 0.0, 1e5, true, false, "s");
  require_range("--sample-every", o.sample_every, 0.0, o.measure, true, false, "s (at most --measure)");
  require_range("--bin-width", o.bin_width_d, 0.05, 10.0, false, false, "d");
  require_range("--base-size", o.base_size, 0.5, 3.0, false, false, "(ratio)");
  require_range("--corr-every", o.corr_every, 0.0, o.measure, true, false, "s (at most --measure)");
  require_range("--dump-every", o.dump_every, 0.0, 1e5, false, false, "s");
  require_range("--dt", o.dt, 0.0, 1.0, false, false, "s");
  require_range("--checkpoint-every", o.checkpoint_every, 0.0, 1e7, false, false, "s");
  if (o.out.empty()) throw ParameterError("--out", "''", "a directory path");
  // the time step against the stable limit, at the largest speed expected (a free fall through
  // the layer thickness); checked here so a bad --dt is refused before anything is written
  const double v_max = std::sqrt(2 * rheodem::setup::standard_gravity * o.geometry.h_i_d * o.grains.diameter) + 1.0;
  o.dt = rheodem::setup::checked_time_step(o.grains, o.dt, v_max);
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
