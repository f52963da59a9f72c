// incline: the main job. A layer of grains on a rough base of glued grains, periodic in x and y,
// tilted briefly to 30 deg to start the flow, then held at theta until the flow is steady, then
// measured: depth profiles (phi, velocity, fluctuations, stress, mu, I), the layer thickness,
// the Bagnold fit, frames for OVITO (LAMMPS dump) and ParaView (.vtu/.pvd) and plots. See docs/incline.md.
//
// The run is a sequence of phases (settle, tilt, transient, measure). Its whole state (the
// simulator, the phase, the steady-state detector, the profile sums, the time series, the dump
// length) goes into DIR/checkpoint.ckpt every --checkpoint-every seconds and on SIGINT/SIGTERM;
// --restart continues bit-identically.
#include <sched.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <thread>

#include "../common/flow_outputs.hpp"
#include "../common/plots.hpp"
#include "options.hpp"
#include "rheodem/analysis/bagnold.hpp"
#include "rheodem/analysis/block_average.hpp"
#include "rheodem/analysis/cluster_length.hpp"
#include "rheodem/analysis/correlator.hpp"
#include "rheodem/analysis/kubo.hpp"
#include "rheodem/analysis/layering.hpp"
#include "rheodem/analysis/local_structure.hpp"
#include "rheodem/analysis/msd.hpp"
#include "rheodem/analysis/scaling_model.hpp"
#include "rheodem/analysis/profile_binning.hpp"
#include "rheodem/io/atomic_file.hpp"
#include "rheodem/io/checkpoint.hpp"
#include "rheodem/io/directory_lock.hpp"
#include "rheodem/io/json.hpp"
#include "rheodem/io/lammps_dump.hpp"
#include "rheodem/io/process.hpp"
#include "rheodem/io/progress.hpp"
#include "rheodem/io/vtu.hpp"
#include "rheodem/setup/protocol.hpp"

namespace fs = std::filesystem;
using namespace rheodem;

namespace {

std::atomic<bool> g_interrupted{false};
// The first Ctrl-C or SIGTERM asks for a checkpoint and a clean stop; a second one ends the
// process at once (the last checkpoint on disk is intact).
extern "C" void on_signal(int sig) {
  g_interrupted = true;
  std::signal(sig, SIG_DFL);
}

using FrictionalSim = Simulator<contact::Hertz, presets::FrictionalFriction, boundary::PeriodicXY>;
using FrictionlessSim = Simulator<contact::Hertz, contact::friction::None, boundary::PeriodicXY>;
using ConsistentFrictionalSim = presets::ConsistentHertz;
using ConsistentFrictionlessSim = Simulator<contact::HertzClamped, contact::friction::None, boundary::PeriodicXY>;

enum class Phase : std::int32_t { settle, tilt, transient, measure, done };
const char* phase_name(Phase p) {
  switch (p) {
    case Phase::settle: return "settle";
    case Phase::tilt: return "tilt";
    case Phase::transient: return "transient";
    case Phase::measure: return "measure";
    default: return "done";
  }
}

struct TsRow {
  double t;
  std::int32_t phase;
  double theta, vx, ke;
  std::int32_t state;
};

using flow::BulkValues;
using flow::bulk_values;

// Everything besides the simulator that a restart needs.
struct RunState {
  setup::RoughBase base;
  Phase phase = Phase::settle;
  std::uint64_t phase_steps = 0;
  double settled_top = 0, settle_time = 0, t_tilt_end = 0, t_steady = -1, t_measure_start = -1;
  setup::FlowState state = setup::FlowState::transient;
  double wall_before = 0;  // wall time of this run before its last restart, s
  int restarts = 0;        // times it was continued from a checkpoint
  std::vector<TsRow> timeseries;
  std::uint64_t dump_bytes = 0;
  // structure, summed over the frames analysed during the measurement (docs/structure.md)
  struct StructureSums {
    double q6 = 0, qbar6 = 0, crystal = 0, layering_upper = 0, crystal_upper = 0;
    std::int32_t frames = 0;
  } structure;

  void write(io::ByteWriter& w) const {
    w.put<std::uint64_t>(base.grains.size());
    for (const auto& [x, r] : base.grains) w.put(x), w.put(r);
    w.put(base.coverage), w.put(base.top_z), w.put(base.roughness_rms), w.put(base.mean_gap);
    w.put(static_cast<std::int32_t>(phase)), w.put(phase_steps);
    w.put(settled_top), w.put(settle_time), w.put(t_tilt_end), w.put(t_steady), w.put(t_measure_start);
    w.put(static_cast<std::int32_t>(state)), w.put(wall_before), w.put<std::int32_t>(restarts + 1);  // (stored: the processes so far)
    w.put_vector(timeseries);
    w.put(dump_bytes);
    w.put(structure);
  }
  void read(io::ByteReader& r) {
    const auto nb = r.get<std::uint64_t>();
    if (nb > r.remaining() / 32) throw io::CheckpointError("checkpoint: base grain count corrupted");
    base.grains.clear();
    for (std::uint64_t k = 0; k < nb; ++k) {
      const Vec3 x = r.get<Vec3>();
      base.grains.push_back({x, r.get<double>()});
    }
    base.coverage = r.get<double>(), base.top_z = r.get<double>(), base.roughness_rms = r.get<double>();
    base.mean_gap = r.get<double>();
    const auto ph = r.get<std::int32_t>();
    if (ph < 0 || ph > static_cast<std::int32_t>(Phase::done)) throw io::CheckpointError("checkpoint: unknown phase");
    phase = static_cast<Phase>(ph);
    phase_steps = r.get<std::uint64_t>();
    settled_top = r.get<double>(), settle_time = r.get<double>(), t_tilt_end = r.get<double>();
    t_steady = r.get<double>(), t_measure_start = r.get<double>();
    const auto st = r.get<std::int32_t>();
    if (st < 0 || st > static_cast<std::int32_t>(setup::FlowState::undetermined))
      throw io::CheckpointError("checkpoint: unknown flow state");
    state = static_cast<setup::FlowState>(st);
    wall_before = r.get<double>();
    restarts = r.get<std::int32_t>();  // the processes before this one
    timeseries = r.get_vector<TsRow>();
    dump_bytes = r.get<std::uint64_t>();
    structure = r.get<StructureSums>();
  }
};

double layer_top(const ParticleStore& p) {
  double z = 0;
  for (std::size_t i = 0; i < p.n_mobile(); ++i) z = std::max(z, p.x[i][2] + p.radius[i]);
  return z;
}

template <class Sim>
class InclineRun {
 public:
  InclineRun(const incline::Options& o, Sim& sim, RunState& st, const fs::path& out)
      : o_(o),
        sim_(sim),
        st_(st),
        out_(out),
        bar_(o.quiet),
        detector_(o.protocol),
        binner_(make_binner()),
        block_binners_(static_cast<std::size_t>(o.blocks), binner_),
        mobile_ids_(mobile_ids(sim)),
        msd_(mobile_ids_.size(), corr_interval(), analysis::msd_default_params, 8, micro_slabs()),
        vacf_(mobile_ids_.size(), corr_interval(), {}, 8, micro_slabs()) {}

  // the version counts layouts of the checkpoint: an older one is refused, not misread
  static std::string kind() { return "rheodem-incline/3/" + Sim::kind(); }

  void save_checkpoint() {
    sync_dump();
    io::ByteWriter w;
    w.put<std::uint64_t>(o_.args.size());
    for (const auto& a : o_.args) w.put_string(a);
    w.put<std::uint64_t>(sim_.particles().size());  // grain counts first: a restart sizes its store from them
    w.put<std::uint64_t>(sim_.particles().n_mobile());
    RunState copy = st_;
    copy.wall_before = st_.wall_before + wall_now();
    copy.write(w);
    detector_.write_state(w);
    binner_.write_state(w);
    msd_.write_state(w);
    vacf_.write_state(w);
    for (const auto& b : block_binners_) b.write_state(w);
    sim_.write_state(w);
    io::write_file_atomic(out_ / "checkpoint.ckpt", io::frame_checkpoint(kind(), w.bytes()));
    last_checkpoint_ = clock::now();
  }
  // Reads the part after the stored arguments and grain counts (which main() has consumed).
  void load_rest(io::ByteReader& r) {
    st_.read(r);
    detector_.read_state(r);
    remake_accumulators();  // their shapes depend on the settled height just read
    binner_.read_state(r);
    msd_.read_state(r);
    vacf_.read_state(r);
    for (auto& b : block_binners_) b.read_state(r);
    sim_.read_state(r);
    r.expect_end();
  }

  // Runs the remaining phases; returns false if interrupted (a checkpoint has been written).
  // A finished run writes a last checkpoint before its final outputs, so that a failed final
  // write can be finished later with --restart; main() removes it once every output is on disk.
  bool run() {
    if (!sim_.is_set_up()) sim_.setup();  // what the first step would do: a checkpoint before it is then complete
    open_dump();
    while (st_.phase != Phase::done) {
      if (stop_requested()) {
        bar_.finish(sim_.time(), "interrupted");
        save_checkpoint();
        return false;
      }
      switch (st_.phase) {
        case Phase::settle: settle_chunk(); break;
        case Phase::tilt: tilt_chunk(); break;
        case Phase::transient: transient_chunk(); break;
        case Phase::measure: measure_chunk(); break;
        default: break;
      }
      if (o_.checkpoint_every > 0 && st_.phase != Phase::done &&
          std::chrono::duration<double>(clock::now() - last_checkpoint_).count() > o_.checkpoint_every)
        save_checkpoint();
    }
    save_checkpoint();
    write_dump_frame(true);
    dump_.close();
    if (dump_.fail()) throw io::OutputError("cannot write " + dump_path().string() + ": close failed");
    io::fsync_file(dump_path());  // on disk before the checkpoint can go
    return true;
  }

  int write_outputs() const;
  double wall_now() const { return std::chrono::duration<double>(clock::now() - start_).count(); }

 private:
  using clock = std::chrono::steady_clock;

  void remake_accumulators() {
    binner_ = make_binner();
    block_binners_.assign(static_cast<std::size_t>(o_.blocks), binner_);
    msd_ = analysis::MsdAccumulator(mobile_ids_.size(), corr_interval(), analysis::msd_default_params, 8, micro_slabs());
    vacf_ = analysis::MultipleTauCorrelator(mobile_ids_.size(), corr_interval(), {}, 8, micro_slabs());
  }
  static constexpr std::uint64_t kSettleTestEvery = 200;  // steps between the settle phase's energy tests
  static constexpr int kStructureFrames = 5;  // frames of the measurement analysed for order

  analysis::StructureParams structure_params() const {
    const auto len = sim_.boundary().domain().length();
    analysis::StructureParams p;
    p.d = o_.grains.diameter, p.lx = len[0], p.ly = len[1], p.slab_width = o_.grains.diameter, p.z_lo = 0.0;
    return p;
  }
  analysis::LayeringParams layering_params() const {
    const auto len = sim_.boundary().domain().length();
    analysis::LayeringParams p;
    p.d = o_.grains.diameter, p.lx = len[0], p.ly = len[1], p.z_lo = 0.0, p.z_hi = binner_.params().z_hi;
    return p;
  }
  // Bond order of the mobile grains and the layering of phi(z) now; the ordered-flow rule is
  // applied between 5 d above the base and 2 d below the current free surface.
  void structure_frame() {
    const auto& p = sim_.particles();
    const std::span<const Vec3> xm(p.x.data(), p.n_mobile());
    const std::span<const real> rm(p.radius.data(), p.n_mobile());
    const analysis::LocalStructure ls = analysis::local_structure(xm, rm, structure_params());
    const analysis::StructureSummary sum = analysis::summarize(ls, xm, structure_params());
    const analysis::LayeringProfile lay = analysis::layering_profile(p.x, p.radius, layering_params());
    const double z_surface = binner_.snapshot().free_surface();
    analysis::OrderedFlowRule rule;
    rule.z_base = st_.base.top_z;
    rule.z_top = z_surface - 2 * o_.grains.diameter;
    const analysis::OrderVerdict v = analysis::classify_order(lay, ls, xm, rule);
    auto& a = st_.structure;
    a.q6 += sum.q6, a.qbar6 += sum.qbar6, a.crystal += sum.crystal_fraction;
    a.layering_upper += v.layering, a.crystal_upper += v.crystal_fraction;
    ++a.frames;
    io::AtomicTextFile f(out_ / "layering.csv");  // the latest frame's windows
    f << "# layering parameter L of phi(z) (docs/structure.md), frame at t = " << sim_.time()
      << " s\nz_window_centre_m,z_over_d_from_base,L,wavelength_over_d,phi_window\n";
    for (std::size_t k = 0; k < lay.windows(); ++k) {
      const double zc = 0.5 * (lay.window_lo[k] + lay.window_hi[k]);
      f << zc << ',' << (zc - st_.base.top_z) / o_.grains.diameter << ',' << lay.amplitude[k] << ','
        << lay.wavelength[k] / o_.grains.diameter << ',' << lay.window_phi[k] << '\n';
    }
    f.commit();
  }

  static std::vector<std::uint32_t> mobile_ids(const Sim& sim) {
    std::vector<std::uint32_t> ids;
    const auto& p = sim.particles();
    for (std::size_t i = 0; i < p.n_mobile(); ++i) ids.push_back(p.id[i]);
    std::sort(ids.begin(), ids.end());
    return ids;
  }
  // Slabs (1 d) for per-slab MSD and correlations, by the grain's height at the time origin.
  analysis::SlabBins micro_slabs() const {
    const double d = o_.grains.diameter;
    const double top = std::max(st_.settled_top, st_.base.top_z + o_.geometry.h_i_d * d) * 1.3 + 3 * d;
    return {st_.base.top_z, d, static_cast<std::size_t>(std::ceil((top - st_.base.top_z) / d))};
  }
  // One MSD / correlation sample: unwrapped positions and the normal velocity w, in id order.
  void micro_sample() {
    const auto& p = sim_.particles();
    const Vec3 len = sim_.boundary().domain().length();
    unwrapped_.resize(mobile_ids_.size());
    w_.resize(mobile_ids_.size());
    z_.resize(mobile_ids_.size());
    for (std::size_t k = 0; k < mobile_ids_.size(); ++k) {
      const std::size_t i = sim_.index_of(mobile_ids_[k]);
      unwrapped_[k] = p.x[i] + Vec3(p.image[i][0] * len[0], p.image[i][1] * len[1], 0.0);
      w_[k] = p.v[i][2];
      z_[k] = p.x[i][2];
    }
    msd_.add(unwrapped_);
    vacf_.add(w_, z_);
  }

  analysis::ProfileBinner<> make_binner() const {
    const auto box = sim_.boundary().domain();
    const double d = o_.grains.diameter;
    const double z_hi = std::max(st_.settled_top, st_.base.top_z + o_.geometry.h_i_d * d) * 1.3 + 3 * d;
    return analysis::ProfileBinner<>({.z_lo = 0.0, .z_hi = z_hi, .lx = box.length()[0], .ly = box.length()[1], .d = d,
                                      .width = o_.bin_width_d * d, .z_base = st_.base.top_z});
  }
  bool stop_requested() const {
    return g_interrupted || sim_.step_count() >= o_.stop_at_step;
  }
  // Advances one step unless a stop was requested; the phases call only this.
  bool step() {
    if (stop_requested()) return false;
    sim_.step();
    ++st_.phase_steps;
    return true;
  }
  void log_ts(double theta) {
    if (sim_.step_count() % ts_every() != 0) return;
    const auto [vx, ke] = setup::flow_observables(sim_);
    st_.timeseries.push_back({sim_.time(), static_cast<std::int32_t>(st_.phase), theta, vx, ke, static_cast<std::int32_t>(st_.state)});
  }
  std::uint64_t ts_every() const { return std::max<std::uint64_t>(1, static_cast<std::uint64_t>(0.01 / o_.dt)); }
  void enter(Phase p, std::uint64_t total) {
    st_.phase = p;
    st_.phase_steps = 0;
    begin_bar(total);
  }
  void begin_bar(std::uint64_t total) {
    bar_.begin(phase_name(st_.phase), total, sim_.particles().n_mobile(), st_.phase_steps);
  }
  std::uint64_t steps_of(double seconds) const { return static_cast<std::uint64_t>(seconds / o_.dt + 0.5); }
  // Steps between MSD/correlation samples, and the time they span: --corr-every rounded to whole
  // steps. The correlators' lag times are in this interval, not the requested one (they differ
  // by up to half a step: 1.4 % at 15 % of T_R).
  std::uint64_t corr_steps() const { return std::max<std::uint64_t>(1, steps_of(o_.corr_every)); }
  double corr_interval() const { return static_cast<double>(corr_steps()) * o_.dt; }

  void settle_chunk() {
    if (st_.phase_steps == 0 && !bar_started_) begin_bar(0);
    bar_started_ = true;
    const double threshold = 1e-5 * o_.grains.mass() * setup::standard_gravity * o_.grains.diameter;
    const std::uint64_t max_steps = steps_of(2.0 + 0.05 * o_.geometry.h_i_d);
    // the energy test falls on every 200th step of the phase, counted from its start, so a run
    // resumed from a checkpoint at any step tests at the same steps as one that never stopped
    do {
      if (!step()) return;
    } while (st_.phase_steps % kSettleTestEvery != 0);
    bar_.update(st_.phase_steps, sim_.time());
    const double ke = sim_.kinetic_energy() / static_cast<double>(std::max<std::size_t>(1, sim_.particles().n_mobile()));
    if (ke < threshold || st_.phase_steps >= max_steps) {
      st_.settle_time = sim_.time();
      st_.settled_top = layer_top(sim_.particles());
      remake_accumulators();  // the binned ranges depend on the settled height
      char note[64];
      std::snprintf(note, sizeof note, "H_i = %.2f d", (st_.settled_top - st_.base.top_z) / o_.grains.diameter);
      bar_.finish(sim_.time(), note);
      sim_.boundary().set_incline(setup::standard_gravity, setup::deg2rad(o_.protocol.tilt_deg));
      enter(Phase::tilt, steps_of(o_.protocol.tilt_duration));
    }
  }
  void tilt_chunk() {
    if (!bar_started_) begin_bar(steps_of(o_.protocol.tilt_duration));
    bar_started_ = true;
    const std::uint64_t total = steps_of(o_.protocol.tilt_duration);
    for (int k = 0; k < 200 && st_.phase_steps < total; ++k) {
      if (!step()) return;
      log_ts(o_.protocol.tilt_deg);
    }
    bar_.update(st_.phase_steps, sim_.time());
    if (st_.phase_steps >= total) {
      bar_.finish(sim_.time());
      st_.t_tilt_end = sim_.time();
      sim_.boundary().set_incline(setup::standard_gravity, setup::deg2rad(o_.protocol.theta_deg));
      enter(Phase::transient, steps_of(o_.protocol.max_transient));
    }
  }
  void transient_chunk() {
    const std::uint64_t total = steps_of(o_.protocol.max_transient);
    if (!bar_started_) begin_bar(total);
    bar_started_ = true;
    const std::uint64_t obs_every = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(0.002 / o_.dt));
    bool decided = false;
    for (int k = 0; k < 200 && st_.phase_steps < total; ++k) {
      if (!step()) return;
      log_ts(o_.protocol.theta_deg);
      if (st_.phase_steps % obs_every == 0) {
        const auto [vx, ke] = setup::flow_observables(sim_);
        st_.state = detector_.add(sim_.time(), vx, ke);
        if (st_.state == setup::FlowState::steady || st_.state == setup::FlowState::arrested) {
          decided = true;
          break;
        }
      }
    }
    char note[96];
    std::snprintf(note, sizeof note, "<vx> = %.4f m/s (%s)", detector_.last_window_velocity(), setup::to_string(st_.state).c_str());
    bar_.update(st_.phase_steps, sim_.time(), note);
    if (decided || st_.phase_steps >= total) {
      if (!decided) st_.state = detector_.verdict_after_timeout();
      st_.t_steady = st_.state == setup::FlowState::steady ? detector_.steady_since() : -1;
      bar_.finish(sim_.time(), setup::to_string(st_.state));
      st_.t_measure_start = sim_.time();
      enter(Phase::measure, steps_of(o_.measure));
    }
  }
  void measure_chunk() {
    const std::uint64_t total = steps_of(o_.measure);
    if (!bar_started_) begin_bar(total);
    bar_started_ = true;
    const auto sample_steps = std::max<std::uint64_t>(1, steps_of(o_.sample_every));
    const auto dump_steps = o_.dump_every > 0 ? std::max<std::uint64_t>(1, steps_of(o_.dump_every)) : 0;
    const std::uint64_t corr_every = corr_steps();
    for (int k = 0; k < 200 && st_.phase_steps < total; ++k) {
      const bool sample = (st_.phase_steps + 1) % sample_steps == 0;
      const bool frame = (dump_steps && (st_.phase_steps + 1) % dump_steps == 0) || st_.phase_steps + 1 == total;
      sim_.record_contacts(sample || frame);  // contacts only where the profiles or a frame use them
      if (!step()) return;
      if (sample || frame) contacts_step_ = sim_.step_count();
      if (sample) {
        const auto& p = sim_.particles();
        binner_.add_sample(p.x, p.v, p.radius, p.mass, sim_.contacts());
        block_binners_[analysis::block_index(st_.phase_steps - 1, total, block_binners_.size())].add_sample(
            p.x, p.v, p.radius, p.mass, sim_.contacts());
      }
      if (st_.phase_steps % corr_every == 0) micro_sample();
      if (st_.phase_steps % std::max<std::uint64_t>(1, total / kStructureFrames) == 0 &&
          st_.structure.frames < kStructureFrames)
        structure_frame();
      log_ts(o_.protocol.theta_deg);
      if (dump_steps && st_.phase_steps % dump_steps == 0) write_dump_frame(false);
    }
    sim_.record_contacts(false);
    bar_.update(st_.phase_steps, sim_.time());
    if (st_.phase_steps >= total) {
      bar_.finish(sim_.time());
      st_.phase = Phase::done;
    }
  }
  fs::path dump_path() const { return out_ / "dump.lammpstrj"; }
  // A fresh run starts an empty dump; a restart keeps the frames written before its checkpoint
  // and drops any written after it. A dump shorter than the checkpoint says (moved, truncated,
  // another directory) is refused: padding it would put zeros into the user's trajectory.
  void open_dump() {
    const fs::path path = dump_path();
    if (st_.dump_bytes > 0) {
      std::error_code ec;
      const auto size = fs::file_size(path, ec);
      if (ec || size < st_.dump_bytes)
        throw io::CheckpointError(path.string() + " holds " + (ec ? std::string("nothing") : std::to_string(size) + " bytes") +
                                  ", but the checkpoint continues a dump of " + std::to_string(st_.dump_bytes) +
                                  " bytes: restore the run's dump next to its checkpoint, or start the run afresh");
      fs::resize_file(path, st_.dump_bytes, ec);
      if (ec) throw io::OutputError("cannot truncate " + path.string() + " to its checkpointed length: " + ec.message());
      dump_.open(path, std::ios::in | std::ios::out);
    } else {
      dump_.open(path, std::ios::out | std::ios::trunc);
    }
    if (!dump_) throw io::OutputError("cannot open " + path.string() + " for writing");
    dump_.seekp(static_cast<std::streamoff>(st_.dump_bytes));
    if (!dump_) throw io::OutputError("cannot seek in " + path.string());
  }
  // Flushes the dump and records its length for the checkpoint; a length that cannot be known
  // is an error now, never a wrong length stored for the next restart.
  void sync_dump() {
    dump_.flush();
    const auto pos = dump_.tellp();
    if (!dump_ || pos < 0)
      throw io::OutputError("cannot write " + dump_path().string() + ": the write or its length failed (disk full?)");
    io::fsync_file(dump_path());  // the checkpoint about to record this length must find it after a crash
    st_.dump_bytes = static_cast<std::uint64_t>(pos);
  }
  // The frame of this step in the LAMMPS dump (OVITO) and as frames/step_N.vtu with the
  // frames.pvd collection (ParaView); final: the run's last frame.
  void write_dump_frame(bool final) {
    const double z_hi = binner_.params().z_hi;
    io::write_lammps_dump_frame(dump_, sim_.particles(), sim_.boundary().domain(), 0.0, z_hi,
                                static_cast<long>(sim_.step_count()), sim_.time(),
                                [&](std::uint32_t id) { return sim_.index_of(id); });
    if (!dump_) throw io::OutputError("cannot write " + dump_path().string() + " (disk full?)");
    std::error_code ec;
    fs::create_directories(out_ / "frames", ec);
    if (ec) throw io::OutputError("cannot create " + (out_ / "frames").string() + ": " + ec.message());
    const auto& p = sim_.particles();
    // the contacts of this step, where it recorded them (not in a frame written right after a
    // restart from the final checkpoint: that frame has no contact counts)
    const auto counts = contacts_step_ == sim_.step_count() ? io::contact_counts(p.size(), sim_.contacts())
                                                            : std::vector<std::int32_t>{};
    io::write_file_atomic(out_ / frame_name(sim_.step_count()), io::vtu_frame(p, sim_.time(), sim_.step_count(), counts));
    io::write_file_atomic(out_ / "frames.pvd", io::pvd_collection(frame_list(final)));
  }
  static std::string frame_name(std::uint64_t step) { return "frames/step_" + std::to_string(step) + ".vtu"; }
  // The frames written so far, (time, file), from the schedule alone (so a restarted run lists
  // the same): every dump_steps-th step of the measurement, and the last one for the final frame.
  // Their time in the collection is the measurement's start + its steps x dt.
  std::vector<std::pair<double, std::string>> frame_list(bool final) const {
    std::vector<std::pair<double, std::string>> f;
    if (st_.phase != Phase::measure && st_.phase != Phase::done) return f;
    const std::uint64_t start = sim_.step_count() - st_.phase_steps;
    const auto at = [&](std::uint64_t k) {
      return std::pair{st_.t_measure_start + static_cast<double>(k) * o_.dt, frame_name(start + k)};
    };
    if (o_.dump_every > 0) {
      const std::uint64_t every = std::max<std::uint64_t>(1, steps_of(o_.dump_every));
      for (std::uint64_t k = every; k <= st_.phase_steps; k += every) f.push_back(at(k));
    }
    if (final && (f.empty() || f.back().second != frame_name(sim_.step_count()))) f.push_back(at(st_.phase_steps));
    return f;
  }

  std::uint64_t contacts_step_ = UINT64_MAX;  // the step whose contacts sim_.contacts() holds

  const incline::Options& o_;
  Sim& sim_;
  RunState& st_;
  fs::path out_;
  io::ProgressBar bar_;
  setup::SteadyStateDetector detector_;
  analysis::ProfileBinner<> binner_;
  std::vector<analysis::ProfileBinner<>> block_binners_;  // the same sums, one per block of the measurement
  std::vector<std::uint32_t> mobile_ids_;
  analysis::MsdAccumulator msd_;
  analysis::MultipleTauCorrelator vacf_;
  std::vector<Vec3> unwrapped_;
  std::vector<double> w_, z_;
  std::fstream dump_;
  bool bar_started_ = false;
  clock::time_point start_ = clock::now(), last_checkpoint_ = clock::now();
};

template <class Sim>
int InclineRun<Sim>::write_outputs() const {
  const auto& g = o_.grains;
  const analysis::ProfileSnapshot prof = binner_.snapshot();
  const double z_surface = prof.free_surface();
  const double h = z_surface - st_.base.top_z;
  const double theta = setup::deg2rad(o_.protocol.theta_deg);
  const std::vector<double> p_hyd = flow::hydrostatic_pressure(prof, g.density, setup::standard_gravity, theta);
  std::vector<double> z_over_d(prof.size());
  for (std::size_t k = 0; k < prof.size(); ++k) z_over_d[k] = (prof.z[k] - st_.base.top_z) / g.diameter;
  {
    io::AtomicTextFile csv(out_ / "profiles.csv");
    csv << "# rheodem " << version << " incline profiles; z from the plate, base top at z_base = " << st_.base.top_z
        << " m; slab width " << prof.width << " m; " << prof.samples << " samples over " << o_.measure << " s\n";
    prof.write_csv(csv, {{"z_over_d_from_base", z_over_d}, {"P_hydrostatic_Pa", p_hyd}});
    csv.commit();
  }
  {
    io::AtomicTextFile b(out_ / "base.csv");
    b << "x_m,y_m,z_m,radius_m\n";
    for (const auto& [x, r] : st_.base.grains) b << x[0] << ',' << x[1] << ',' << x[2] << ',' << r << '\n';
    b.commit();
  }
  {
    io::AtomicTextFile ts(out_ / "timeseries.csv");
    ts << "t_s,phase,theta_deg,mean_vx_m_per_s,ke_per_grain_J,state\n";
    ts.precision(10);
    for (const auto& r : st_.timeseries)
      ts << r.t << ',' << phase_name(static_cast<Phase>(r.phase)) << ',' << r.theta << ',' << r.vx << ',' << r.ke << ','
         << setup::to_string(static_cast<setup::FlowState>(r.state)) << '\n';
    ts.commit();
  }
  const flow::BagnoldResult bagnold = flow::bagnold_of(prof, st_.base.top_z, h);
  const analysis::BagnoldFit& bag = bagnold.fit;
  const BulkValues whole = bulk_values(prof);
  const double phi_bulk = whole.phi, mu_bulk = whole.mu, i_bulk = whole.i, gd_bulk = whole.gammadot;
  const double dv2_bulk = whole.dvx2, v_surface = whole.v_surface;
  // the same numbers per block of the measurement; their scatter gives the error bars
  std::vector<BulkValues> blocks;
  std::vector<double> block_samples;
  for (const auto& b : block_binners_) {
    const analysis::ProfileSnapshot s = b.snapshot();
    blocks.push_back(bulk_values(s));
    block_samples.push_back(static_cast<double>(s.samples));
  }
  auto block_column = [&](double BulkValues::*m) {
    std::vector<double> v;
    for (const auto& b : blocks) v.push_back(b.*m);
    return v;
  };
  auto block_error = [&](double BulkValues::*m) { return analysis::block_estimate(block_column(m)).error; };
  std::vector<double> block_dv;  // sqrt(dvx2) per block
  for (const auto& b : blocks) block_dv.push_back(std::sqrt(b.dvx2));
  const double dv_error = analysis::block_estimate(block_dv).error;
  // Microscopic analysis: MSD along z and D_z, velocity autocorrelation of w, tau, Kubo, l_c
  const analysis::MsdResult msd = msd_.result();
  const analysis::CorrelationResult vacf = vacf_.result();
  const flow::Microscopic micro = flow::microscopic_of(msd, vacf);
  const analysis::ClusterLengthProfile lc = analysis::cluster_length(prof, z_surface, 2 * g.diameter);
  // the model's tau needs a measured l_c and shear rate (not available for an unfinished run)
  const double tau_predicted = std::isfinite(lc.ratio_of_averages) && lc.ratio_of_averages > 0 && gd_bulk > 0
                                   ? analysis::predicted_correlation_time(lc.ratio_of_averages, gd_bulk)
                                   : NAN;
  flow::write_microscopic_csvs(out_, msd, vacf, micro.dz_slabs, prof, lc, st_.base.top_z, g.diameter, corr_interval());
  const std::size_t nm = sim_.particles().n_mobile();
  const double wall = st_.wall_before + wall_now();
  const double mobile_steps = static_cast<double>(nm) * static_cast<double>(sim_.step_count());
  io::AtomicTextFile js(out_ / "summary.json");
  io::JsonWriter w(js);
  w.begin_object();
  w.value("program", "rheodem incline").value("version", std::string(version));
  w.begin_object("parameters");
  w.value("theta_deg", o_.protocol.theta_deg).value("H_i_requested_d", o_.geometry.h_i_d);
  w.value("lx_d", o_.geometry.lx_d).value("ly_d", o_.geometry.ly_d).value("friction", o_.friction).value("contact", o_.contact);
  w.value("diameter_m", g.diameter).value("density_kg_per_m3", g.density).value("youngs_modulus_Pa", g.youngs_modulus);
  w.value("poisson_ratio", g.poisson_ratio).value("restitution", g.restitution).value("mu_s", g.mu_s).value("mu_r", g.mu_r);
  w.value("polydispersity", g.polydispersity).value("polydispersity_shape", g.gaussian ? "gaussian" : "uniform");
  w.value("base_size", o_.base_size);
  w.value("tilt_deg", o_.protocol.tilt_deg).value("tilt_duration_s", o_.protocol.tilt_duration);
  w.value("max_transient_s", o_.protocol.max_transient);
  w.value("measure_s", o_.measure).value("dt_s", o_.dt).value("seed", static_cast<long long>(o_.seed));
  w.value("sample_every_s", o_.sample_every).value("corr_every_s", o_.corr_every).value("bin_width_d", o_.bin_width_d).value("blocks", o_.blocks);
  w.value("threads", o_.threads);
  w.end_object();
  w.begin_object("system");
  w.value("mobile_grains", nm).value("base_grains", st_.base.grains.size());
  w.value("base_coverage", st_.base.coverage).value("base_top_m", st_.base.top_z);
  w.value("base_mean_gap_d", st_.base.mean_gap / g.diameter);
  w.value("H_i_settled_d", (st_.settled_top - st_.base.top_z) / g.diameter).value("settle_time_s", st_.settle_time);
  w.end_object();
  w.begin_object("protocol");
  w.value("state", setup::to_string(st_.state)).value("interrupted", st_.phase != Phase::done);
  w.value("tilt_end_s", st_.t_tilt_end).value("steady_since_s", st_.t_steady);
  w.value("measure_start_s", st_.t_measure_start).value("end_s", sim_.time()).value("restarts", st_.restarts);
  w.end_object();
  w.begin_object("results");
  // each <key>_error is the standard error of the mean of the block values (results.blocks)
  w.value("H_d", h / g.diameter).value("H_d_error", block_error(&BulkValues::h) / g.diameter);
  w.value("phi_bulk", phi_bulk).value("phi_bulk_error", block_error(&BulkValues::phi));
  w.value("I_bulk", i_bulk).value("I_bulk_error", block_error(&BulkValues::i));
  w.value("mu_bulk", mu_bulk).value("mu_bulk_error", block_error(&BulkValues::mu)).value("tan_theta", std::tan(theta));
  w.value("gammadot_bulk_per_s", gd_bulk).value("gammadot_bulk_per_s_error", block_error(&BulkValues::gammadot));
  w.value("dvx2_bulk_m2_per_s2", dv2_bulk).value("dvx2_bulk_m2_per_s2_error", block_error(&BulkValues::dvx2));
  w.value("v_surface_m_per_s", v_surface).value("v_surface_m_per_s_error", block_error(&BulkValues::v_surface));
  w.value("profile_samples", prof.samples);
  {
    w.begin_object("blocks");
    w.value("count", blocks.size()).array("profile_samples", block_samples);
    std::vector<double> h_d = block_column(&BulkValues::h);
    for (auto& x : h_d) x /= g.diameter;
    w.array("H_d", h_d).array("phi_bulk", block_column(&BulkValues::phi)).array("I_bulk", block_column(&BulkValues::i));
    w.array("mu_bulk", block_column(&BulkValues::mu)).array("gammadot_bulk_per_s", block_column(&BulkValues::gammadot));
    w.array("dvx2_bulk_m2_per_s2", block_column(&BulkValues::dvx2));
    w.array("v_surface_m_per_s", block_column(&BulkValues::v_surface));
    w.array("dv_over_gammadot_d", block_column(&BulkValues::dv_over_gammadot_d));
    w.end_object();
  }
  flow::write_bagnold_json(w, bagnold, g.diameter);
  w.end_object();
  {
    const auto& a = st_.structure;
    const double n = std::max(1, a.frames);
    const double lay = a.layering_upper / n, cf = a.crystal_upper / n;
    const analysis::OrderedFlowRule rule;
    w.begin_object("structure");
    w.value("frames", static_cast<int>(a.frames));
    w.value("q6_mean", a.q6 / n).value("qbar6_mean", a.qbar6 / n).value("crystal_fraction", a.crystal / n);
    w.value("layering_above_5d", lay).value("crystal_fraction_above_5d", cf);
    w.value("ordered", a.frames > 0 && lay >= rule.min_layering && cf >= rule.min_crystal_fraction);
    // the keys keep their names; a layer thinner than about 11.5 d is judged on its thin-layer range
    analysis::OrderedFlowRule judged = rule;
    judged.z_top = h - 2.0 * g.diameter;  // heights from the base here
    const analysis::LayeringParams lp = analysis::detail::resolved(layering_params());
    const double from = analysis::judged_from(judged, g.diameter, lp.window + lp.window_step);
    w.value("thin_layer", from != rule.min_height * g.diameter).value("range_from_base_d", from / g.diameter);
    w.value("rule", "ordered if, from 5 d above the base to 2 d below the surface (a thinner layer: the 4.5 d below "
                    "that top), layering L >= 0.1 and crystal fraction >= 0.2");
    w.end_object();
  }
  w.begin_object("microscopic");
  w.value("samples", msd.samples).value("sample_every_s", corr_interval());
  const double lc_error = block_error(&BulkValues::dv_over_gammadot_d);
  w.value("lc_over_d", lc.ratio_of_averages).value("lc_over_d_error", lc_error);
  w.value("lc_over_d_average_of_slabs", lc.average_of_ratios);
  w.value("dv_over_gammadot_d", lc.ratio_of_averages).value("dv_over_gammadot_d_error", lc_error);
  w.value("dv_bulk_m_per_s", std::sqrt(dv2_bulk)).value("dv_bulk_m_per_s_error", dv_error);
  flow::write_microscopic_json(w, micro);
  w.value("tau_predicted_0.26_d_over_lc_gammadot_s", tau_predicted);
  w.end_object();
  w.begin_object("performance");
  w.value("steps", static_cast<long long>(sim_.step_count())).value("wall_time_s", wall);
  w.value("mobile_particle_steps_per_s", mobile_steps / std::max(1e-9, wall));
  w.value("neighbor_rebuilds", static_cast<long long>(sim_.rebuild_count()));
  w.end_object();
  w.end_object();
  js.commit();  // last: a summary describes the outputs beside it
  std::fprintf(stderr,
               "%s: H = %.2f d, phi = %.4f, I = %.4f, mu = %.4f (tan theta = %.4f), Bagnold A = %.4g +- %.2g (rel. residual %.3f)\n",
               setup::to_string(st_.state).c_str(), h / g.diameter, phi_bulk, i_bulk, mu_bulk, std::tan(theta), bag.a,
               bag.a_error, bag.relative_residual);
  return 0;
}

template <class Sim>
int execute(const incline::Options& o, Sim& sim, RunState& st, const fs::path& out, io::ByteReader* restart) {
  InclineRun<Sim> run(o, sim, st, out);
  if (restart) run.load_rest(*restart);
  bool finished = false;
  try {
    finished = run.run();
  } catch (const SimulationFault& e) {
    std::fprintf(stderr, "\nincline: run stopped: %s\n", e.what());
    if (fs::exists(out / "checkpoint.ckpt"))
      std::fprintf(stderr, "the last good checkpoint is kept: %s\n", (out / "checkpoint.ckpt").c_str());
    return 3;
  }
  run.write_outputs();
  if (!finished) {
    std::fprintf(stderr, "interrupted at step %llu: checkpoint %s (continue with --restart %s); partial outputs written\n",
                 static_cast<unsigned long long>(sim.step_count()), (out / "checkpoint.ckpt").c_str(),
                 (out / "checkpoint.ckpt").c_str());
    return 130;
  }
  return 0;
}

template <class Sim>
int start(const incline::Options& o, const fs::path& out, io::ByteReader* restart, std::size_t n, std::size_t nm) {
  const double lx = o.geometry.lx_d * o.grains.diameter, ly = o.geometry.ly_d * o.grains.diameter;
  RunState st;
  ParticleStore s;
  if (restart) {
    s = ParticleStore::placeholder(n, nm);
  } else {
    io::ProgressBar bar(o.quiet);
    bar.begin("base", 0, 0);
    setup::GrainParams base_grains = o.grains;  // --base-size: a rougher (or finer) glued layer
    base_grains.diameter *= o.base_size;
    st.base = setup::make_rough_base(base_grains, lx, ly, o.seed, o.dt);
    char note[96];
    std::snprintf(note, sizeof note, "%zu glued grains, coverage %.3f", st.base.grains.size(), st.base.coverage);
    bar.finish(0, note);
    s = setup::make_layer(o.grains, o.geometry, st.base, o.seed);
  }
  boundary::PeriodicXY b(Vec3::Zero(), Vec3(lx, ly, 0));
  b.set_gravity(Vec3(0, 0, -setup::standard_gravity));
  b.add_wall({0.0, +1, 0});  // the plate under the glued grains
  Sim sim(std::move(s), MaterialTable(o.grains.material(), o.grains.pair()), b,
          SimulatorOptions{.dt = o.dt, .skin = 0.1 * o.grains.diameter, .threads = o.threads});
  return execute(o, sim, st, out, restart);
}

}  // namespace

namespace {
using plots::plot_script;
using plots::plotting_python;

// The checkpoint kinds of the four compositions, in the order of composition_index.
const std::vector<std::string>& composition_kinds() {
  static const std::vector<std::string> kinds = {
      InclineRun<FrictionalSim>::kind(), InclineRun<FrictionlessSim>::kind(), InclineRun<ConsistentFrictionalSim>::kind(),
      InclineRun<ConsistentFrictionlessSim>::kind()};
  return kinds;
}
std::size_t composition_index(const incline::Options& o) {
  return (o.contact == "consistent" ? 2 : 0) + (o.friction == "frictional" ? 0 : 1);
}

// A fresh run may not write over another run's results or its resumable checkpoint.
std::string refuse_fresh_run(const fs::path& out, bool overwrite) {
  if (overwrite) return "";
  if (fs::exists(out / "checkpoint.ckpt"))
    return out.string() + " holds a resumable run (checkpoint.ckpt): continue it with --restart " +
           (out / "checkpoint.ckpt").string() + ", or pass --overwrite to start afresh";
  if (fs::exists(out / "summary.json"))
    return out.string() + " already holds results (summary.json); choose another --out or pass --overwrite";
  return "";
}
}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  incline::Options o;
  std::vector<std::uint8_t> payload;
  std::optional<io::ByteReader> reader;
  std::size_t n = 0, nm = 0, written_by = 0;
  fs::path out;
  try {
    o = incline::parse(args);
    if (o.help) {
      std::fputs(incline::usage(), stdout);
      return 0;
    }
    if (!o.restart.empty()) {
      // Everything in the file is untrusted input: the stored arguments go through the same
      // parser and checks as a command line, and every count is bounded by the bytes present.
      const auto file = io::read_file_bytes(o.restart);
      // any composition may have written it; the stored arguments say which
      payload = io::unframe_checkpoint(file, composition_kinds(), o.restart, &written_by);
      reader.emplace(payload.data(), payload.size(), o.restart);
      const auto nargs = reader->get<std::uint64_t>();
      if (nargs > 1000 || nargs > reader->remaining() / sizeof(std::uint64_t))
        throw io::CheckpointError(o.restart + ": corrupted argument list");
      std::vector<std::string> stored;
      for (std::uint64_t k = 0; k < nargs; ++k) stored.push_back(reader->get_string());
      o = incline::merge_restart(incline::parse(stored), o, args);
      o.args = stored;
      // the stored arguments must name the composition the state was written by (they are
      // checksummed with it, but a checksum is no seal)
      if (composition_index(o) != written_by)
        throw io::CheckpointError(o.restart + ": its arguments ask for --friction " + o.friction + " --contact " +
                                  o.contact + ", but its state was written by '" + composition_kinds()[written_by] +
                                  "' (an edited checkpoint)");
      n = reader->get<std::uint64_t>();
      nm = reader->get<std::uint64_t>();
      // every grain takes far more than 64 bytes of the payload: a larger count is a forgery
      if (nm > n || n > reader->remaining() / 64)
        throw io::CheckpointError(o.restart + ": corrupted grain counts (" + std::to_string(n) + " grains in " +
                                  std::to_string(reader->remaining()) + " bytes)");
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
      out = o.out;  // (checked for another run's results under the lock, below)
    }
  } catch (const io::CheckpointError& e) {
    std::fprintf(stderr, "incline: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "incline: error: %s\n(see incline --help)\n", e.what());
    return 2;
  }
  if (!o.dt_warning.empty()) std::fprintf(stderr, "incline: warning: %s\n", o.dt_warning.c_str());
  // More threads than cores only take turns on them, waiting for each other at every step; the
  // results are the same bits with any thread count, so the extra threads are simply dropped.
  if (const int cores = static_cast<int>(detail::usable_cores()); o.threads > cores) {
    std::fprintf(stderr, "incline: warning: --threads %d is more than the %d cores this process may use: running with %d\n",
                 o.threads, cores, cores);
    o.threads = cores;
  }
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    std::fprintf(stderr, "incline: error: cannot create --out %s: %s\n", out.c_str(), ec.message().c_str());
    return 2;
  }
  std::optional<io::DirectoryLock> lock;
  try {
    lock.emplace(out);
  } catch (const io::OutputError& e) {
    std::fprintf(stderr, "incline: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "incline: error: %s\n", e.what());
    return 2;
  }
  if (o.restart.empty()) {
    // under the lock, so no other run can write here between the check and this run's writes;
    // a directory refused here already existed, and only its (empty) lock file was touched
    if (const std::string why = refuse_fresh_run(out, o.overwrite); !why.empty()) {
      std::fprintf(stderr, "incline: error: %s\n", why.c_str());
      return 2;
    }
    // an overwritten run's checkpoint, summary and frames go first: none may pass for this run's
    fs::remove_all(out / "frames", ec);  // (a link named frames is removed, not followed)
    if (ec) {
      std::fprintf(stderr, "incline: error: cannot remove the previous %s: %s\n", (out / "frames").c_str(), ec.message().c_str());
      return 1;
    }
    for (const char* f : {"checkpoint.ckpt", "summary.json", "frames.pvd"})
      if (!fs::remove(out / f, ec) && ec) {
        std::fprintf(stderr, "incline: error: cannot remove the previous %s: %s\n", (out / f).c_str(), ec.message().c_str());
        return 1;
      }
  }
  fs::remove(out / "checkpoint.ckpt.tmp", ec);  // left by a write that was killed; never a valid checkpoint
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  int rc = 0;
  try {
    io::ByteReader* r = reader ? &*reader : nullptr;
    switch (composition_index(o)) {
      case 0: rc = start<FrictionalSim>(o, out, r, n, nm); break;
      case 1: rc = start<FrictionlessSim>(o, out, r, n, nm); break;
      case 2: rc = start<ConsistentFrictionalSim>(o, out, r, n, nm); break;
      default: rc = start<ConsistentFrictionlessSim>(o, out, r, n, nm); break;
    }
  } catch (const io::CheckpointError& e) {  // a checkpoint (or its dump) that cannot be continued: bad input
    std::fprintf(stderr, "\nincline: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\nincline: error: %s\n", e.what());
    if (fs::exists(out / "checkpoint.ckpt"))
      std::fprintf(stderr, "the last good checkpoint is kept: %s\n", (out / "checkpoint.ckpt").c_str());
    return 1;
  }
  if (rc != 0) return rc;
  // every output is on disk (a failed write threw above): the checkpoint is superseded
  if (!fs::remove(out / "checkpoint.ckpt", ec) && ec)
    std::fprintf(stderr, "incline: warning: cannot remove %s: %s\n", (out / "checkpoint.ckpt").c_str(), ec.message().c_str());
  std::fprintf(stderr, "outputs in %s: profiles.csv summary.json dump.lammpstrj frames.pvd timeseries.csv base.csv\n", out.c_str());
  if (o.plots) {
    const fs::path script = plot_script();
    const std::string py = plotting_python();
    if (script.empty())
      std::fprintf(stderr, "plots skipped: plot_incline.py is neither installed beside this program nor in its source tree\n");
    else if (py.empty())
      std::fprintf(stderr, "plots skipped: no python3 with numpy and matplotlib (apt-get install python3-matplotlib)\n");
    else if (const auto p = io::run_program({py, script.string(), out.string()}); p.exit_code != 0)
      std::fprintf(stderr, "incline: warning: the plot script exited with status %d; the other outputs are complete\n",
                   p.exit_code);
  }
  return 0;
}
