#pragma once
// The incline program as a function, incline::run(args): main.cpp calls it with the command line,
// the Python module (rheodem.incline.run) with arguments built from keywords. Errors are printed
// as the program prints them and kept in g_last_error for in-process callers.
// incline: the main job. A layer of grains on a rough base of glued grains, periodic in x and y,
// tilted briefly to 30 deg to start the flow, then held at theta until the flow is steady, then
// measured: depth profiles (phi, velocity, fluctuations, stress, mu, I), the layer thickness,
// the Bagnold fit, frames for OVITO (LAMMPS dump) and ParaView (.vtu/.pvd) and plots. See docs/incline.md.
//
// The run is a sequence of phases (settle, tilt, transient, measure). Its whole state (the
// simulator, the phase, the steady-state detector, the profile sums, the time series, the dump
// length) goes into DIR/checkpoint.ckpt every --checkpoint-every seconds and on SIGINT/SIGTERM;
// --restart continues bit-identically.
#include "continuation.hpp"
#include "outputs.hpp"

namespace incline {

// The error lines of the last run (empty when it succeeded).
inline std::string g_last_error;

// Prints an error line to stderr and keeps it in g_last_error.
__attribute__((format(printf, 1, 2))) inline void report(const char* fmt, ...) {
  char buf[1024];
  std::va_list ap;
  va_start(ap, fmt);
  const int n = std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  std::string text(buf);
  if (n >= static_cast<int>(sizeof buf)) {  // a long path: format again into a buffer of the size
    text.assign(static_cast<std::size_t>(n) + 1, '\0');
    va_start(ap, fmt);
    std::vsnprintf(text.data(), text.size(), fmt, ap);
    va_end(ap);
    text.resize(static_cast<std::size_t>(n));
  }
  std::fputs(text.c_str(), stderr);
  const auto b = text.find_first_not_of('\n'), e = text.find_last_not_of('\n');
  if (b == std::string::npos) return;
  if (!g_last_error.empty()) g_last_error += '\n';
  g_last_error += text.substr(b, e - b + 1);
}

constexpr int kExported = -1;  // execute's status when --export-liggghts or --export-lammps wrote the deck

template <class Sim>
int execute(const incline::Options& o, Sim& sim, RunState& st, const fs::path& out, io::ByteReader* restart) {
  InclineRun<Sim> run(o, sim, st, out);
  if (restart) run.load_rest(*restart);
  bool finished = false;
  try {
    finished = run.run();
    if (run.exported()) return kExported;
  } catch (const SimulationFault& e) {
    report("\nincline: run stopped: %s\n", e.what());
    if (e.kind() == SimulationFault::Kind::overlap)
      report("(the limit is --max-overlap, here %g: soft grains in a fast flow overlap that much with any dt; "
             "docs/incline.md)\n", o.max_overlap);
    if (fs::exists(out / "checkpoint.ckpt"))
      report("the last good checkpoint is kept: %s\n", (out / "checkpoint.ckpt").c_str());
    // what the run measured up to the fault (its time series shows e.g. a flow that accelerated);
    // a failed write of these does not hide the fault: the exit status stays 3
    run.set_fault(e.what());
    try {
      run.write_outputs();
      report("partial outputs up to the fault written (summary.json: protocol.fault)\n");
    } catch (const std::exception& w) {
      report("the partial outputs could not be written: %s\n", w.what());
    }
    return 3;
  }
  run.write_outputs();
  if (!finished) {
    report("interrupted at step %llu: checkpoint %s (continue with --restart %s); partial outputs written\n",
                 static_cast<unsigned long long>(sim.step_count()), (out / "checkpoint.ckpt").c_str(),
                 (out / "checkpoint.ckpt").c_str());
    return 130;
  }
  return 0;
}

// The simulator of a layer: periodic in x and y, gravity along -z, the plate under the glued grains.
template <class Sim>
Sim make_sim(const incline::Options& o, ParticleStore s) {
  boundary::PeriodicXY b(Vec3::Zero(), Vec3(o.geometry.lx_d * o.grains.diameter, o.geometry.ly_d * o.grains.diameter, 0));
  b.set_gravity(Vec3(0, 0, -setup::standard_gravity));
  b.add_wall({0.0, +1, 0});
  return Sim(std::move(s), MaterialTable(o.grains.material(), o.grains.pair()), b,
             SimulatorOptions{.dt = o.dt, .skin = 0.1 * o.grains.diameter, .threads = o.threads,
                              .max_overlap_fraction = o.max_overlap});
}

// What a checkpoint's own clock says of the time step it ran at: its simulated time over its steps
// (the time is a sum of the steps of dt; NaN at step 0), read by loading its state (r: after its
// arguments and grain counts) with options o; or why the state did not load.
struct CheckpointClock {
  double time_per_step = NAN;
  std::string error;
};
template <class Sim>
CheckpointClock checkpoint_clock(const incline::Options& o, io::ByteReader r, std::size_t n, std::size_t nm) {
  RunState st;
  Sim sim = make_sim<Sim>(o, ParticleStore::placeholder(n, nm));
  try {
    InclineRun<Sim>(o, sim, st, fs::path()).load_rest(r);
  } catch (const io::CheckpointError& e) {
    return {NAN, e.what()};
  }
  return {sim.step_count() > 0 ? sim.time() / static_cast<double>(sim.step_count()) : NAN, ""};
}

// saved: a checkpoint to continue (--restart), or with parent a finished run's state to start
// from (--continue-from), positioned after its stored arguments and grain counts n, nm.
template <class Sim>
int start(const incline::Options& o, const fs::path& out, io::ByteReader* saved, std::size_t n, std::size_t nm,
          const incline::Options* parent = nullptr) {
  const double lx = o.geometry.lx_d * o.grains.diameter, ly = o.geometry.ly_d * o.grains.diameter;
  RunState st;
  ParticleStore s;
  if (saved) {
    s = ParticleStore::placeholder(n, nm);
  } else {
    io::ProgressBar bar(o.quiet);
    setup::GrainParams base_grains = o.grains;  // --base-size: a rougher (or finer) glued layer
    base_grains.diameter *= o.base_size;
    bar.begin("base", 0, setup::rough_base_pour_count(base_grains, lx, ly));
    double pour_time = 0;
    st.base = setup::make_rough_base(base_grains, lx, ly, o.seed, o.dt, [&](std::uint64_t steps, double t) {
      pour_time = t;
      bar.update(steps, t, "pouring");
    });
    char note[96];
    std::snprintf(note, sizeof note, "%zu glued grains, coverage %.3f", st.base.grains.size(), st.base.coverage);
    bar.finish(pour_time, note);
    s = setup::make_layer(o.grains, o.geometry, st.base, o.seed);
  }
  Sim sim = make_sim<Sim>(o, std::move(s));
  if (parent) {
    InclineRun<Sim>(*parent, sim, st, out).load_rest(*saved);  // the parent's whole state, as its restart reads it
    begin_continuation(o, sim, st, fs::absolute(o.continue_from).lexically_normal().string());
    return execute(o, sim, st, out, nullptr);
  }
  return execute(o, sim, st, out, saved);
}

// The checkpoint kinds of the four compositions, in the order of composition_index.
inline const std::vector<std::string>& composition_kinds() {
  static const std::vector<std::string> kinds = {
      InclineRun<FrictionalSim>::kind(), InclineRun<FrictionlessSim>::kind(), InclineRun<ConsistentFrictionalSim>::kind(),
      InclineRun<ConsistentFrictionlessSim>::kind()};
  return kinds;
}
inline std::size_t composition_index(const incline::Options& o) {
  return (o.contact == "consistent" ? 2 : 0) + (o.friction == "frictional" ? 0 : 1);
}
inline CheckpointClock checkpoint_clock(const incline::Options& o, const io::ByteReader& r, std::size_t n, std::size_t nm) {
  switch (composition_index(o)) {
    case 0: return checkpoint_clock<FrictionalSim>(o, r, n, nm);
    case 1: return checkpoint_clock<FrictionlessSim>(o, r, n, nm);
    case 2: return checkpoint_clock<ConsistentFrictionalSim>(o, r, n, nm);
    default: return checkpoint_clock<ConsistentFrictionlessSim>(o, r, n, nm);
  }
}


// The first lines of DIR/config.toml.
inline std::string run_file_header() {
  return "# incline (rheodem " + std::string(rheodem::version) +
         ") run file: every option of the run in this directory, defaults included.\n"
         "# incline --config config.toml --out OTHER runs it again; flags given with --config override it.\n";
}

// A fresh run may not write over another run's results or its resumable checkpoint.
inline std::string refuse_fresh_run(const fs::path& out, bool overwrite) {
  if (overwrite) return "";
  if (fs::exists(out / "checkpoint.ckpt"))
    return out.string() + " holds a resumable run (checkpoint.ckpt): continue it with --restart " +
           (out / "checkpoint.ckpt").string() + ", or pass --overwrite to start afresh";
  if (fs::exists(out / "summary.json"))
    return out.string() + " already holds results (summary.json); choose another --out or pass --overwrite";
  return "";
}

// The program on its arguments (without the program name); returns its exit status: 0 done,
// 1 failed writing, 2 bad input, 3 the simulation stopped, 130 interrupted with a checkpoint.
inline int run(const std::vector<std::string>& args) {
  g_interrupted = false;
  g_last_error.clear();
  g_last_profiles.clear();
  incline::Options o;
  std::vector<std::uint8_t> payload;
  std::optional<io::ByteReader> reader;
  std::optional<incline::Options> parent;  // --continue-from: the parent run's options
  std::size_t n = 0, nm = 0, written_by = 0;
  fs::path out;
  incline::Options run_config;  // the run's own options, as DIR/config.toml holds them
  try {
    o = incline::parse(args);
    if (o.version) {
      std::printf("incline (rheodem) %s\n", std::string(rheodem::version).c_str());
      return 0;
    }
    if (o.help) {
      std::fputs(incline::usage().c_str(), stdout);
      return 0;
    }
    // Everything in a saved file is untrusted input: the stored arguments go through the same
    // parser and checks as a command line, and every count is bounded by the bytes present.
    auto open_saved = [&](const std::string& path) {
      const auto file = io::read_file_bytes(path);
      // any composition may have written it; the stored arguments say which
      payload = io::unframe_checkpoint(file, composition_kinds(), path, &written_by);
      reader.emplace(payload.data(), payload.size(), path);
      const auto nargs = reader->get<std::uint64_t>();
      if (nargs > 1000 || nargs > reader->remaining() / sizeof(std::uint64_t))
        throw io::CheckpointError(path + ": corrupted argument list");
      std::vector<std::string> stored;
      for (std::uint64_t k = 0; k < nargs; ++k) stored.push_back(reader->get_string());
      return stored;
    };
    // the stored arguments must name the composition the state was written by (they are
    // checksummed with it, but a checksum is no seal)
    auto check_composition = [&](const incline::Options& saved, const std::string& path) {
      if (composition_index(saved) != written_by)
        throw io::CheckpointError(path + ": its arguments ask for --friction " + saved.friction + " --contact " +
                                  saved.contact + ", but its state was written by '" + composition_kinds()[written_by] +
                                  "' (an edited checkpoint)");
      n = reader->get<std::uint64_t>();
      nm = reader->get<std::uint64_t>();
      // every grain takes far more than 64 bytes of the payload: a larger count is a forgery
      if (nm > n || n > reader->remaining() / 64)
        throw io::CheckpointError(path + ": corrupted grain counts (" + std::to_string(n) + " grains in " +
                                  std::to_string(reader->remaining()) + " bytes)");
    };
    if (!o.restart.empty()) {
      const incline::Options given = o;
      const auto saved = open_saved(o.restart);
      auto resume_at = [&](double dt) {  // the run's options from its checkpoint, its dt explicit
        const auto stored = incline::stored_arguments(saved, dt);
        run_config = incline::parse(stored);
        o = incline::merge_restart(run_config, given);
        o.args = stored;
      };
      const double default_dt = incline::parse(saved).dt;  // the stored --dt, or this version's default
      resume_at(default_dt);
      check_composition(o, o.restart);
      if (!incline::names_dt(saved)) {
        // written by a version that did not store its dt, whose default was 10 % or 5 % of the
        // limiting time: the checkpoint's own clock says which (the two differ by a factor 2)
        const double five = 0.5 * default_dt;  // (halving is exact: the same double as that version's)
        double loaded_at = default_dt;
        CheckpointClock clock = checkpoint_clock(o, *reader, n, nm);
        if (!clock.error.empty()) {  // (a state that loads only with the accumulators of 5 %)
          resume_at(loaded_at = five);
          clock = checkpoint_clock(o, *reader, n, nm);
        }
        if (!clock.error.empty()) throw io::CheckpointError(clock.error);
        const double c = clock.time_per_step;
        const double dt = !std::isfinite(c) ? loaded_at : std::abs(c / five - 1) < std::abs(c / default_dt - 1) ? five : default_dt;
        if (std::isfinite(c) && std::abs(c / dt - 1) > 1e-3)
          throw io::CheckpointError(o.restart + ": its arguments have no --dt (an older version's), and its clock (" +
                                    rheodem::detail::format_real(c) + " s per step) matches neither default such "
                                    "versions had (" + rheodem::detail::format_real(five) + " or " +
                                    rheodem::detail::format_real(default_dt) + " s)");
        resume_at(dt);
        if (std::isfinite(c))
          std::fprintf(stderr, "incline: note: %s stores no --dt (an older version's); its clock says dt = %.9g s\n",
                       o.restart.c_str(), dt);
        else  // at step 0 nothing ran yet: the clock cannot tell, and either dt starts the run
          std::fprintf(stderr, "incline: note: %s stores no --dt (an older version's) and was written at step 0, where "
                       "its clock cannot tell the dt: it runs at %.9g s, a dt its state loads with\n", o.restart.c_str(), dt);
      }
      // the run continues next to its checkpoint, whatever directory it was started from or
      // the stored --out says: its dump and outputs are there
      const fs::path ckpt = fs::weakly_canonical(fs::absolute(o.restart));
      out = ckpt.parent_path();
      // the run saves and finally removes DIR/checkpoint.ckpt: a checkpoint under another name
      // would continue over whatever run owns that file
      if (ckpt.filename() != "checkpoint.ckpt")
        throw io::CheckpointError(o.restart + ": a run continues only from the checkpoint.ckpt in its own directory (it "
                                  "writes and removes that file and appends to the dump there); move it to " +
                                  (out / "checkpoint.ckpt").string() + " if it belongs with the outputs there");
    } else {
      if (!o.continue_from.empty()) {
        parent.emplace(incline::parse(open_saved(o.continue_from)));
        check_continuation(*parent, o, o.continue_from);
        check_composition(*parent, o.continue_from);
        RunState first;  // a finished run's state only: an unfinished one is continued with --restart
        io::ByteReader peek = *reader;
        first.read(peek);
        if (first.phase != Phase::done)
          throw io::CheckpointError(o.continue_from + ": the state of a run stopped in its " + phase_name(first.phase) +
                                    " phase, not of a finished run (continue that run with --restart; a finished run "
                                    "keeps its state with --keep-state)");
      }
      out = o.out;  // (checked for another run's results under the lock, below)
      run_config = o;
      if (!o.continue_from.empty()) run_config.continue_from = fs::absolute(o.continue_from).lexically_normal().string();
    }
  } catch (const io::CheckpointError& e) {
    report("incline: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    report("incline: error: %s\n(see incline --help)\n", e.what());
    return 2;
  }
  if (!o.dt_warning.empty()) std::fprintf(stderr, "incline: warning: %s\n", o.dt_warning.c_str());
  // More threads than cores only take turns on them, waiting for each other at every step; the
  // results are the same bits with any thread count, so the extra threads are simply dropped.
  if (const int cores = static_cast<int>(rheodem::threads::usable_cores()); o.threads > cores) {
    std::fprintf(stderr, "incline: warning: --threads %d is more than the %d cores this process may use: running with %d\n",
                 o.threads, cores, cores);
    o.threads = cores;
  }
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    report("incline: error: cannot create --out %s: %s\n", out.c_str(), ec.message().c_str());
    return 2;
  }
  std::optional<io::DirectoryLock> lock;
  try {
    lock.emplace(out);
  } catch (const io::OutputError& e) {
    report("incline: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    report("incline: error: %s\n", e.what());
    return 2;
  }
  if (o.restart.empty()) {
    // under the lock, so no other run can write here between the check and this run's writes;
    // a directory refused here already existed, and only its (empty) lock file was touched
    if (const std::string why = refuse_fresh_run(out, o.overwrite); !why.empty()) {
      report("incline: error: %s\n", why.c_str());
      return 2;
    }
    // an overwritten run's checkpoint, summary and frames go first: none may pass for this run's
    fs::remove_all(out / "frames", ec);  // (a link named frames is removed, not followed)
    if (ec) {
      report("incline: error: cannot remove the previous %s: %s\n", (out / "frames").c_str(), ec.message().c_str());
      return 1;
    }
    for (const char* f : {"checkpoint.ckpt", "state.ckpt", "summary.json", "frames.pvd"})
      if (!fs::remove(out / f, ec) && ec) {
        report("incline: error: cannot remove the previous %s: %s\n", (out / f).c_str(), ec.message().c_str());
        return 1;
      }
  }
  fs::remove(out / "checkpoint.ckpt.tmp", ec);  // left by a write that was killed; never a valid checkpoint
  try {
    io::write_file_atomic(out / "config.toml", cli::run_file(run_config, incline::flags(), run_file_header()));
  } catch (const std::exception& e) {
    report("incline: error: %s\n", e.what());
    return 1;
  }
  // restored on return, so an in-process caller (the Python module) keeps its own handlers
  struct SignalGuard {
    void (*old_int)(int) = std::signal(SIGINT, on_signal);
    void (*old_term)(int) = std::signal(SIGTERM, on_signal);
    ~SignalGuard() {
      std::signal(SIGINT, old_int);
      std::signal(SIGTERM, old_term);
    }
  } signal_guard;
  int rc = 0;
  try {
    io::ByteReader* r = reader ? &*reader : nullptr;
    const incline::Options* p = parent ? &*parent : nullptr;
    switch (composition_index(o)) {
      case 0: rc = start<FrictionalSim>(o, out, r, n, nm, p); break;
      case 1: rc = start<FrictionlessSim>(o, out, r, n, nm, p); break;
      case 2: rc = start<ConsistentFrictionalSim>(o, out, r, n, nm, p); break;
      default: rc = start<ConsistentFrictionlessSim>(o, out, r, n, nm, p); break;
    }
  } catch (const io::CheckpointError& e) {  // a checkpoint (or its dump) that cannot be continued: bad input
    report("\nincline: error: %s\n", e.what());
    return 2;
  } catch (const SimulationFault& e) {  // while the layer was prepared (before the protocol's run)
    report("\nincline: run stopped while the layer was prepared (base and settling): %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    report("\nincline: error: %s\n", e.what());
    if (fs::exists(out / "checkpoint.ckpt"))
      report("the last good checkpoint is kept: %s\n", (out / "checkpoint.ckpt").c_str());
    return 1;
  }
  if (rc == kExported) {
    if (!fs::remove(out / "checkpoint.ckpt", ec) && ec)
      std::fprintf(stderr, "incline: warning: cannot remove %s: %s\n", (out / "checkpoint.ckpt").c_str(), ec.message().c_str());
    if (!o.export_lammps.empty()) {
      const fs::path deck = o.export_lammps;
      std::fprintf(stderr,
                   "LAMMPS deck of the settled layer in %s (in.run, data.grains); run it there with\n"
                   "  mpirun -np N lmp -in in.run\nand analyse it with\n"
                   "  rheodem-analyse --theta %g --glued-type 2 --dt %.9g %s\n",
                   deck.c_str(), o.protocol.theta_deg, o.dt, (deck / "dump.lammpstrj").c_str());
      return 0;
    }
    const fs::path deck = o.export_liggghts;
    std::fprintf(stderr,
                 "LIGGGHTS deck of the settled layer in %s (in.run, data.grains); run it there with\n"
                 "  mpirun -np N liggghts -in in.run\nand analyse it with\n"
                 "  rheodem-analyse --theta %g --glued-type 2 --dt %.9g --contacts '%s' %s\n",
                 deck.c_str(), o.protocol.theta_deg, o.dt, (deck / "pairs.*.dump").c_str(), (deck / "dump.lammpstrj").c_str());
    return 0;
  }
  if (rc != 0) return rc;
  // every output is on disk (a failed write threw above): the checkpoint is superseded, or kept
  // as the finished state that another run may start from (--continue-from)
  if (o.keep_state) {
    fs::rename(out / "checkpoint.ckpt", out / "state.ckpt", ec);
    if (ec) {
      report("incline: error: cannot keep the state as %s: %s\n", (out / "state.ckpt").c_str(), ec.message().c_str());
      return 1;
    }
  } else if (!fs::remove(out / "checkpoint.ckpt", ec) && ec) {
    std::fprintf(stderr, "incline: warning: cannot remove %s: %s\n", (out / "checkpoint.ckpt").c_str(), ec.message().c_str());
  }
  std::fprintf(stderr, "outputs in %s: profiles.csv summary.json dump.lammpstrj frames.pvd timeseries.csv base.csv\n", out.c_str());
  if (o.plots) plots::draw("incline", out);
  return 0;
}

}  // namespace incline
