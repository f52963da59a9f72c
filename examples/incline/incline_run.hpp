#pragma once
// InclineRun: one run of the incline program on a simulator composition, phase by phase
// (settle, tilt, transient, measure), with its checkpoints; its outputs are in outputs.hpp.
#include "export.hpp"
#include "run_state.hpp"

namespace incline {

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
  static std::string kind() { return "rheodem-incline/4/" + Sim::kind(); }

  void save_checkpoint() {
    sync_dump();
    io::ByteWriter w;
    const std::vector<std::string> args = incline::stored_arguments(o_.args, o_.dt);
    w.put<std::uint64_t>(args.size());
    for (const auto& a : args) w.put_string(a);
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
  // Reads the part after the stored arguments and grain counts (which incline::run has consumed).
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
  // write can be finished later with --restart; incline::run removes it once every output is on disk.
  bool run() {
    if (!sim_.is_set_up()) sim_.setup();  // what the first step would do: a checkpoint before it is then complete
    open_dump();
    while (st_.phase != Phase::done && !exported_) {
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
    if (exported_) {  // the deck runs the rest: no frame, no outputs here
      dump_.close();
      std::error_code ec;
      fs::remove(dump_path(), ec);
      return true;
    }
    save_checkpoint();
    write_dump_frame(true);
    dump_.close();
    if (dump_.fail()) throw io::OutputError("cannot write " + dump_path().string() + ": close failed");
    io::fsync_file(dump_path());  // on disk before the checkpoint can go
    return true;
  }

  int write_outputs() const;
  bool exported() const { return exported_; }
  // the message of the fault that stopped the run: its partial outputs say so (protocol.fault)
  void set_fault(std::string message) { fault_ = std::move(message); }
  double wall_now() const { return std::chrono::duration<double>(clock::now() - start_).count(); }

 private:
  using clock = std::chrono::steady_clock;

  void remake_accumulators() {
    binner_ = make_binner();
    block_binners_.assign(static_cast<std::size_t>(o_.blocks), binner_);
    msd_ = analysis::MsdAccumulator(mobile_ids_.size(), corr_interval(), analysis::msd_default_params, 8, micro_slabs());
    vacf_ = analysis::MultipleTauCorrelator(mobile_ids_.size(), corr_interval(), {}, 8, micro_slabs());
  }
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
    const double threshold = setup::settle_energy_threshold(o_.grains, 1e-5);
    const std::uint64_t max_steps = steps_of(2.0 + 0.05 * o_.geometry.h_i_d);
    // the energy test falls on every settle_test_steps-th step of the phase, counted from its
    // start, so a run resumed from a checkpoint at any step tests at the same steps as one that
    // never stopped
    const std::uint64_t test_every = setup::settle_test_steps(o_.grains.diameter, o_.dt);
    do {
      if (!step()) return;
    } while (st_.phase_steps % test_every != 0);
    bar_.update(st_.phase_steps, sim_.time());
    const double ke = sim_.kinetic_energy() / static_cast<double>(std::max<std::size_t>(1, sim_.particles().n_mobile()));
    if (ke < threshold || st_.phase_steps >= max_steps) {
      st_.settle_time = sim_.time();
      st_.settled_top = layer_top(sim_.particles());
      remake_accumulators();  // the binned ranges depend on the settled height
      char note[64];
      std::snprintf(note, sizeof note, "H_i = %.2f d", (st_.settled_top - st_.base.top_z) / o_.grains.diameter);
      bar_.finish(sim_.time(), note);
      if (!o_.export_liggghts.empty() || !o_.export_lammps.empty()) {
        export_deck(o_, sim_);
        exported_ = true;
        return;
      }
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
    // a measurement that ends on a step of the --dump-every schedule has its final frame in the
    // dump already (measure_chunk): the same step is not appended twice
    const std::uint64_t every = o_.dump_every > 0 ? std::max<std::uint64_t>(1, steps_of(o_.dump_every)) : 0;
    const bool in_dump = final && every > 0 && st_.phase == Phase::done && st_.phase_steps > 0 && st_.phase_steps % every == 0;
    if (!in_dump) {
      const double z_hi = binner_.params().z_hi;
      io::write_lammps_dump_frame(dump_, sim_.particles(), sim_.boundary().domain(), 0.0, z_hi,
                                  static_cast<long>(sim_.step_count()), sim_.time(),
                                  [&](std::uint32_t id) { return sim_.index_of(id); });
    }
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
  bool exported_ = false;  // --export-liggghts, --export-lammps: the deck is written, the run ends
  std::string fault_;      // empty unless a fault stopped the run
  clock::time_point start_ = clock::now(), last_checkpoint_ = clock::now();
};

}  // namespace incline
