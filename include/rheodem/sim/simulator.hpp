#pragma once
// Simulator<Law, Friction, Boundary, Integrator>: a DEM engine composed at compile time from
// policies (C++20 concepts; no virtual call in the inner loop). One step is, as in LIGGGHTS:
//   half kick + drift (the integrator)
//   -> neighbour rebuild, if a contact could otherwise be missed (sim/rebuild_check.hpp)
//   -> forces: pairs (sim/pair_forces.hpp), walls (sim/wall_forces.hpp; the walls themselves
//      belong to the boundary), body forces (the boundary)
//   -> half kick.
// The forces of step n see positions x(n) and half-step velocities v(n - 1/2). With several
// threads a step is one parallel region (sim/threaded_forces.hpp; the thread team, the owner
// split and the cross-thread force records are in threads/), bit-identical to one thread.
// Checkpoints: sim/state.hpp. Frozen ("glued") grains take part in contacts but are never
// integrated; those of a rigid group (sim/rigid_group.hpp) move with it.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <tuple>
#include <vector>

#include "rheodem/boundary/concepts.hpp"
#include "rheodem/contact/concepts.hpp"
#include "rheodem/core/error.hpp"
#include "rheodem/core/material.hpp"
#include "rheodem/contact/friction/stack.hpp"
#include "rheodem/integrate/velocity_verlet.hpp"
#include "rheodem/io/checkpoint.hpp"
#include "rheodem/neighbor/cell_grid.hpp"
#include "rheodem/neighbor/verlet_list.hpp"
#include "rheodem/particles/particle_store.hpp"
#include "rheodem/sim/contact_model.hpp"
#include "rheodem/sim/contact_record.hpp"
#include "rheodem/sim/fault.hpp"
#include "rheodem/sim/options.hpp"
#include "rheodem/sim/pair_forces.hpp"
#include "rheodem/sim/phase_times.hpp"
#include "rheodem/sim/rebuild_check.hpp"
#include "rheodem/sim/rigid_group.hpp"
#include "rheodem/sim/wall_forces.hpp"
#include "rheodem/threads/owner_split.hpp"
#include "rheodem/threads/spin_barrier.hpp"
#include "rheodem/threads/team.hpp"

namespace rheodem {

template <contact::ContactLaw Law, contact::FrictionModel Friction, boundary::Boundary Bnd,
          integrate::Integrator Integ = integrate::VelocityVerlet>
class Simulator {
 public:
  using law_type = Law;
  using friction_type = Friction;
  using boundary_type = Bnd;
  static constexpr std::size_t H = Friction::history_size;
  // Lever arms c = R - lever_share * overlap (contact/lever_arm.hpp: 0.5 unless the friction picks R).
  static constexpr real lever_share = ContactModel<Law, Friction>::lever_share;
  // Whether the pair forces can take the batched (SIMD) path: every contact stage has a kernel.
  static constexpr bool batched = PairForces<Law, Friction>::batched;
  // A boundary with walls() must give valid walls (boundary/concepts.hpp): never ignore them.
  static_assert(!boundary::HasWalls<Bnd> || boundary::ValidWalls<Bnd>,
                "the boundary's walls() must return a const std::vector<W>& of a type W satisfying boundary::Wall "
                "(type, distance(x), normal(x), velocity(x))");

  Simulator(ParticleStore particles, MaterialTable materials, Bnd boundary, SimulatorOptions options,
            Law law = {}, Friction friction = {}, Integ integrator = {})
      : s_(std::move(particles)),
        materials_(std::move(materials)),
        boundary_(std::move(boundary)),
        opt_(options),
        model_(materials_, law, friction),
        pairs_(boundary_.domain().length(), opt_),
        integrator_(integrator) {
    require_positive("dt", opt_.dt, "s");
    require_range("threads", opt_.threads, 0, 1024);
    require_range("max_overlap_fraction", opt_.max_overlap_fraction, 0.0, INFINITY, true, false);  // inf: no check
    require_range("skin", opt_.skin, 0.0, INFINITY, true, true, "m");
    for (std::size_t i = 0; i < s_.size(); ++i)
      if (s_.type[i] >= materials_.ntypes())
        throw ParameterError("grain type", std::to_string(s_.type[i]),
                             "[0, " + std::to_string(materials_.ntypes() - 1) + "]");
    const std::size_t nt = materials_.ntypes();
    if constexpr (boundary::HasWalls<Bnd>)
      for (const auto& w : boundary_.walls())
        if (w.type >= nt) throw ParameterError("wall type", std::to_string(w.type), "< ntypes");
    const boundary::Box box = boundary_.domain();
    const real range = 2.0 * s_.max_radius() + opt_.skin;
    for (int k = 0; k < 3; ++k)
      if (box.periodic[k] && box.length()[k] < 2.0 * range)
        throw ParameterError(std::string("box length ") + "xyz"[k], detail::format_real(box.length()[k]) + " m",
                             ">= 2 (2 R_max + skin) = " + detail::format_real(2.0 * range) + " m");
  }

  // --- running ---------------------------------------------------------------------------
  // Initial neighbour list and forces, without advancing contact history (LIGGGHTS `setup`).
  bool is_set_up() const { return set_up_; }
  void setup() {
    steps_at_setup_ = steps_;
    timed(times_.rebuild, [&] { rebuild(); });
    timed(times_.forces, [&] { compute_forces(false); });  // (its threads' phases are counted too)
    set_up_ = true;
  }

  // With several threads the first half step and the rebuild check run at the start of the
  // force region, and the last half step at its end (each thread on its own grains, while they
  // are in its cache): one parallel region per step, the same bits. A check that asks for a
  // rebuild (about one step in 60 in a dense flow) ends the region; the forces then come after
  // the rebuild, in a second one. (A fork and join of libgomp costs about 2.4 us and two system
  // calls on this project's machine: docs/performance.md.)
  void step() {
    if (!set_up_) setup();
    if (!rigid_.empty()) rigid_.advance(s_, index_of_id_, opt_.dt);  // from the last step's forces
    const bool fuse = fused_integration();
    bool kicked = false, rb = false, forces_done = false;
    if (fuse && !wall_candidates_due()) {
      timed(times_.forces, [&] { kicked = compute_forces(true, true, &rb); });
      forces_done = !rb;
    } else {
      if (!fuse) timed(times_.integrate, [&] { integrate(true); });
      timed(times_.rebuild_check, [&] { rb = needs_rebuild(fuse); });
    }
    if (rb) timed(times_.rebuild, [&] { rebuild(); });
    if (!forces_done) timed(times_.forces, [&] { kicked = compute_forces(true, fuse); });
    if (!kicked) timed(times_.integrate, [&] { integrate(false); });
    time_ += opt_.dt;
    ++steps_;
  }

  // Runs n steps, calling obs(*this) after each one (obs may be a no-op lambda).
  template <class Observer>
  void run(std::size_t n, Observer&& obs) {
    for (std::size_t k = 0; k < n; ++k) {
      step();
      obs(*this);
    }
  }
  void run(std::size_t n) {
    run(n, [](const Simulator&) {});
  }

  // Seconds per phase (all zero unless options().time_phases).
  const PhaseTimes& phase_times() const { return times_; }

  // --- state -------------------------------------------------------------------------------
  const ParticleStore& particles() const { return s_; }
  ParticleStore& particles() { return s_; }  // changing positions, radii or masses between steps: call invalidate()
  const Bnd& boundary() const { return boundary_; }
  Bnd& boundary() { return boundary_; }      // e.g. tilt gravity during a run
  const MaterialTable& materials() const { return materials_; }
  const SimulatorOptions& options() const { return opt_; }
  real time() const { return time_; }
  std::uint64_t step_count() const { return steps_; }
  std::uint64_t rebuild_count() const { return rebuilds_; }
  std::size_t pair_count() const { return list_.pair_count(); }
  const neighbor::VerletList<H>& neighbor_list() const { return list_; }
  // Store index of grain `id` (valid until the next rebuild).
  std::uint32_t index_of(std::uint32_t id) const { return index_of_id_.at(id); }
  // Forces a neighbour rebuild before the next force computation (after editing positions).
  void invalidate() { force_rebuild_ = true; }

  // Frozen grains that move as one rigid body (sim/rigid_group.hpp), e.g. a shear cell's top
  // wall (this sets the simulator up first if needed). Its state (velocity, displacement) is not
  // part of checkpoints.
  void set_rigid_group(RigidGroup g) {
    if (!set_up_) setup();
    g.check_members(s_, index_of_id_);
    rigid_ = std::move(g);
  }
  const RigidGroup& rigid_group() const { return rigid_; }
  RigidGroup& rigid_group() { return rigid_; }  // e.g. another velocity or pressure during a run

  // Contacts of the last force computation (filled only when record_contacts(true)).
  void record_contacts(bool on) { record_ = on; }
  const std::vector<ContactRecord>& contacts() const { return contacts_; }

  // --- checkpoints -----------------------------------------------------------------------
  // The composition, recorded in checkpoints so a file is never loaded into another physics.
  static std::string kind() {
    return "rheodem-simulator/" + std::string(Law::keyword) + "/" + FrictionName<Friction>::get() + "/h" +
           std::to_string(H);
  }
  // Everything needed to continue bit-identically: grains in their current storage order, the
  // neighbour list with its histories and reference positions, wall histories, time, counters
  // and gravity. Materials and options are not stored: the restarting program passes the same
  // ones (a restart with other parameters is the caller's choice, e.g. a new angle).
  // The whole dynamic state, after setup() (or a first step): before it there is no neighbour
  // list or reference state to save, and a file without them could not be read back.
  void write_state(io::ByteWriter& w) const;  // (sim/state.hpp)
  void read_state(io::ByteReader& r);
  void save_checkpoint(const std::filesystem::path& path) const {
    io::ByteWriter w;
    write_state(w);
    io::write_file_atomic(path, io::frame_checkpoint(kind(), w.bytes()));
  }
  void load_checkpoint(const std::filesystem::path& path) {
    const auto payload = io::unframe_checkpoint(io::read_file_bytes(path), kind(), path.string());
    io::ByteReader r(payload.data(), payload.size(), path.string());
    read_state(r);
    r.expect_end();
  }

  // Heap bytes held by the simulator: grains, cells, neighbour list with histories, and every
  // scratch and per-thread buffer (what a bytes-per-grain budget must count).
  std::size_t memory_bytes() const {
    std::size_t b = s_.memory_bytes() + grid_.memory_bytes() + list_.memory_bytes() + check_.memory_bytes();
    b += detail::capacity_bytes(perm_, index_of_id_, contacts_, v_saved_, omega_saved_);
    b += model_.memory_bytes() + walls_.memory_bytes();
    b += split_.memory_bytes();
    b += scratch_.capacity() * sizeof(ThreadScratch);
    for (const auto& t : scratch_) b += t.cp.memory_bytes() + detail::capacity_bytes(t.foreign, t.deferred, t.records);
    return b;
  }

  real kinetic_energy() const {
    real e = 0;
    for (std::size_t i = 0; i < s_.n_mobile(); ++i)
      e += 0.5 * s_.mass[i] * s_.v[i].squaredNorm() + 0.5 / s_.inv_inertia[i] * s_.omega[i].squaredNorm();
    return e;
  }
  Vec3 momentum() const {
    Vec3 p = Vec3::Zero();
    for (std::size_t i = 0; i < s_.n_mobile(); ++i) p += s_.mass[i] * s_.v[i];
    return p;
  }

 private:
  // Whether the half steps run inside the parallel regions of the check and the forces.
  bool fused_integration() const { return integrate::RangeIntegrator<Integ> && thread_count() > 1; }

  // drift: the threads first do the integrator's first half step on their grains (kick + drift).
  // One parallel region: each thread takes its own grains (the pair loop's owner ranges) through
  // the half step, the displacements and, when the relative rule is needed, their deviation from
  // the mean flow, so no grain's data moves to the other core.
  bool needs_rebuild(bool drift = false) {
    const RebuildCheck::Rules rules = check_rules();
    const int nthreads = thread_count();
    check_.prepare(s_.size(), nthreads);
    RebuildCheck::Findings found;
    double drift_time = 0;
#pragma omp parallel num_threads(nthreads) if (nthreads > 1)
    {
      const std::size_t t = threads::thread_index(), nt = static_cast<std::size_t>(nthreads);
      const RebuildCheck::Findings f = check_grains(t, nt, drift, rules, drift_time);
      if (t == 0) found = f;
    }
    times_.integrate += drift_time;
    times_.rebuild_check -= drift_time;
    return conclude_check(found, check_.largest_deviation2(), rules);
  }

  RebuildCheck::Rules check_rules() const { return {opt_.skin, opt_.relative_rebuild, force_rebuild_, !rigid_.empty()}; }
  // Thread t of the nt threads of a parallel region (or the caller alone: 0 of 1): the first
  // half step of its grains when drift (thread 0 adds its duration to drift_time), then the
  // rebuild check of its grains (RebuildCheck::scan).
  RebuildCheck::Findings check_grains(std::size_t t, std::size_t nt, [[maybe_unused]] bool drift, const RebuildCheck::Rules& rules,
                                      double& drift_time) {
    const auto [i0, i1] = grain_range(static_cast<int>(nt));
    const bool timing = opt_.time_phases && nt > 1 && t < PhaseTimes::kMaxThreads;
    const double a = opt_.time_phases ? now_s() : 0;
    if constexpr (integrate::RangeIntegrator<Integ>)
      if (drift) {
        integrator_.kick_drift(s_, opt_.dt, i0, i1);
        if (opt_.time_phases && t == 0) drift_time = now_s() - a;  // thread 0's share, for phase_times()
      }
    return check_.scan(t, nt, i0, i1, s_, rules, timing ? &times_ : nullptr, a);
  }
  // Whether the grains that can reach a wall must be chosen again (after a rebuild, a restart or
  // a change of the walls): such a step runs its rebuild check and its forces in two regions.
  bool wall_candidates_due() const {
    if constexpr (boundary::HasWalls<Bnd>)
      return !record_ && !boundary_.walls().empty() && walls_.due(boundary_.walls().size());
    return false;
  }
  // After the check: reports a fault, or returns whether to rebuild.
  bool conclude_check(const RebuildCheck::Findings& f, real e2, const RebuildCheck::Rules& rules) {
    if (f.non_finite)
      for (std::size_t i = 0; i < s_.n_mobile(); ++i)
        if (!std::isfinite((s_.x[i] - check_.reference()[i]).squaredNorm())) fault_point().non_finite(s_.id[i]);
    if (RebuildCheck::is_fault(f, rules)) fault_point().diverged(s_.id[f.worst_i], std::sqrt(f.worst));
    return check_.conclude(f, e2, rules);
  }

  // Runs f, adding its wall-clock duration to acc when phases are timed.
  template <class F>
  void timed(double& acc, F&& f) {
    if (!opt_.time_phases) return f();
    const auto t0 = std::chrono::steady_clock::now();
    f();
    acc += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  static double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

  // The mobile grains of the calling thread in a parallel region of T threads: the owner ranges
  // of the pair loop (split_), so that each thread integrates, checks and pushes off the walls
  // the grains whose pair forces it computes and whose data its cache holds; equal shares before
  // the first force computation.
  std::pair<std::size_t, std::size_t> grain_range(int T) const {
    if (T <= 1) return {0, s_.n_mobile()};
    return split_.range(threads::thread_index(), static_cast<std::size_t>(T), s_.n_mobile());
  }

  // The integrator's half steps (before the forces: kick and drift; after: kick), split over the
  // threads when it works on grain ranges (grains are independent: any split gives the same bits).
  void integrate(bool before_forces) {
    [[maybe_unused]] const int nthreads = thread_count();
    if constexpr (integrate::RangeIntegrator<Integ>) {
      if (nthreads > 1) {
#pragma omp parallel num_threads(nthreads)
        {
#ifdef RHEODEM_HAVE_OPENMP
          const auto [a, b] = grain_range(nthreads);
          if (before_forces)
            integrator_.kick_drift(s_, opt_.dt, a, b);
          else
            integrator_.kick(s_, opt_.dt, a, b);
#endif
        }
        return;
      }
    }
    if (before_forces)
      integrator_.kick_drift(s_, opt_.dt);
    else
      integrator_.kick(s_, opt_.dt);
  }

  real range() const { return 2.0 * s_.max_radius() + opt_.skin; }

  // Where the run stands, for a fault's message (sim/fault.hpp).
  FaultPoint fault_point() const { return {steps_, steps_at_setup_, set_up_, time_, opt_.dt}; }
  // Called after the forces: an overlap beyond max_overlap_fraction of the smaller radius means
  // the contact law is far outside its regime, almost always a too large time step.
  void check_overlaps() const {
    if (worst_.ratio <= opt_.max_overlap_fraction) return;
    fault_point().overlap(s_.id[worst_.i], worst_.j == UINT32_MAX ? std::string("a wall") : std::to_string(s_.id[worst_.j]),
                          worst_.ratio, opt_.max_overlap_fraction);
  }

  void rebuild() {
    boundary_.wrap(s_);
    const real range = 2.0 * s_.max_radius() + opt_.skin;
    list_.save_history(s_, Friction::history_parity, thread_count());
    grid_.build(s_, boundary_.domain(), range);
    if (opt_.sort_on_rebuild) {
      sort_by_cell();
      grid_.permute(perm_, s_.n_mobile());  // the grains keep their cells
    }
    // the rows split as the last pair loop's grains, which balances the threads' pair work (a
    // sort moves few grains far)
    const std::span<const std::size_t> split = split_.bounds();
    list_.build(s_, boundary_, grid_, opt_.skin, thread_count(), split);
    list_.restore_history(s_, Friction::history_parity, thread_count(), split);
    pairs_.find_uniform(s_);
    check_.copy_reference(s_, thread_count());
    walls_.invalidate();
    force_rebuild_ = false;
    split_.invalidate();
    ++pair_epoch_;
    ++rebuilds_;
    index_ids();
    check_.reset_nodes(range);  // (radii change only with a rebuild: particles())
  }
  void index_ids() {
    index_of_id_.assign(s_.size(), 0);
    for (std::size_t i = 0; i < s_.size(); ++i) {
      if (s_.id[i] >= index_of_id_.size()) index_of_id_.resize(s_.id[i] + 1);
      index_of_id_[s_.id[i]] = static_cast<std::uint32_t>(i);
    }
  }

  // Sorts the grains by cell (mobile and frozen ones apart, so the partition holds); the wall
  // histories follow them.
  void sort_by_cell() {
    grid_.cell_order(s_.n_mobile(), perm_);
    s_.permute(perm_, thread_count());
    if constexpr (boundary::HasWalls<Bnd>) walls_.permute(perm_, s_.n_mobile(), boundary_.walls().size());
  }

  // The threads of each parallel region (threads/team.hpp).
  int thread_count() const { return threads::team_size(opt_.threads); }

  // Pair forces with one thread writing straight into the store, or with T threads over owner
  // ranges of the grains (split_threads), each writing straight into the store for its own
  // grains and handing the forces on other threads' grains over as records. Every grain's
  // contributions are added in the order one thread would add them (list order: the rows of
  // lower grains first), then its walls, then gravity, so that the forces, and the whole run, are
  // bit-identical for any thread count and any split: a grain that gets records from a lower
  // thread keeps its own thread's contributions aside (deferred) and adds them after those.
  // kick: with several threads, each one then does the integrator's last half step on its grains,
  // unless a fault is found (the run stops with the state before the kick); returns whether it did.
  // check (several threads only): the region first runs this step's rebuild check with the first
  // half step (check_grains), one fork and join per step instead of two; when the check asks for
  // a rebuild, no force is computed and *check says so (the caller rebuilds and calls again);
  // a fault it finds is thrown as needs_rebuild throws it.
  bool compute_forces(bool update_history, [[maybe_unused]] bool kick = false, [[maybe_unused]] bool* check = nullptr) {
    const std::size_t n = s_.size(), nm = s_.n_mobile();
    const int nthreads = thread_count();
    if (record_) contacts_.clear();
    worst_ = {};
    bool body_done = false, walls_done = false, kicked = false;
    if (nthreads <= 1) {
      for (std::size_t i = 0; i < n; ++i) {
        s_.force[i].setZero();
        s_.torque[i].setZero();
      }
      scratch_.resize(1);
      ThreadScratch& ts = scratch_[0];
      std::size_t m = 0;
      timed(times_.gather[0], [&] { m = pairs_.gather(0, nm, ts.cp, s_, list_, pair_epoch_); });
      timed(times_.contacts[0], [&] {
        worst_ = pairs_.forces(ts.cp, 0, m, update_history, s_, list_, model_, threads::ForceScatter{s_.force.data(), s_.torque.data(), 0, n, n, nullptr},
                                record_ ? &contacts_ : nullptr, ts.blk);
      });
    } else {
#ifdef RHEODEM_HAVE_OPENMP
      const RegionOutcome r = threaded_forces(update_history, kick, check);
      if (r.skipped) return false;
      kicked = r.kicked, walls_done = r.walls, body_done = r.body;
#endif
    }
    if constexpr (boundary::HasWalls<Bnd>)
      if (!walls_done) timed(times_.walls, [&] { compute_wall_forces(update_history); });
    if (!body_done) timed(times_.body, [&] { boundary_.add_body_forces(s_, time_); });
    check_overlaps();
    return kicked;
  }

  // The threaded force region (sim/threaded_forces.hpp): what it is to do, and what it did.
  struct RegionPlan {
    std::size_t T = 1;       // threads
    std::uint64_t epoch = 0; // pair_done_'s epoch of this region
    bool update_history = false, walls_here = false, body_here = false, kick = false;
  };
  struct RegionOutcome {
    bool skipped = false;    // the check asked for a rebuild first: no forces
    bool kicked = false, walls = false, body = false;  // the last half step, walls and gravity done
  };
  RegionOutcome threaded_forces(bool update_history, bool kick, bool* check);
  void force_phase(std::size_t t, double start, const RegionPlan& plan);

  // Whether a thread of the pair region found an overlap beyond the limit or a grain beyond a
  // wall (the faults thrown after it).
  bool pair_region_fault() const {
    for (const auto& o : scratch_)
      if (!(o.worst.ratio <= opt_.max_overlap_fraction) || o.beyond_wall != SIZE_MAX) return true;
    return false;
  }

  // Splits the mobile grains over T threads for the pair region (threads/owner_split.hpp).
  void split_threads(std::size_t T) {
    const std::size_t nm = s_.n_mobile();
    scratch_.resize(T);
    if (!split_.choose(T, nm, s_.size(), list_.offset, list_.partner.data(), opt_.balance_threads)) return;
    pair_done_.resize(T);
    if constexpr (integrate::RangeIntegrator<Integ>) v_saved_.resize(nm), omega_saved_.resize(nm);  // (only kicks save)
    ++pair_epoch_;
  }
  static constexpr std::size_t kKickChunk = 256;  // grains kicked between looks at the other threads' arrival

  // Everything one thread writes in the pair region, in one block that shares no cache line
  // with another thread's (threads/cache_line.hpp): when the threads' blocks were adjacent
  // objects, the second thread's contact pass ran 30-60 % slower than alone.
  struct alignas(threads::kFalseSharingSpan) ThreadScratch {
    typename PairForces<Law, Friction>::CompactPairs cp;
    threads::ForceRecords foreign;   // forces on other threads' grains
    threads::ForceRecords deferred;  // forces on my grains that get records
    double end_time = 0;                        // when the thread left the force region (time_phases)
    std::size_t saved0 = SIZE_MAX, saved1 = 0;  // grains whose velocities I saved before a kick (force_phase)
    double kick_time = 0;                       // seconds of my last half step in this region (time_phases)
    std::vector<ContactRecord> records;         // record_contacts(true) only
    WorstOverlap worst;
    std::size_t beyond_wall = SIZE_MAX, which_wall = 0;     // first own grain found beyond a wall
    typename PairForces<Law, Friction>::Block blk;  // batched path
    alignas(threads::kFalseSharingSpan) char tail_pad[threads::kFalseSharingSpan];  // blk's last lines stay ours
  };

  // The grains that can touch a wall before the next rebuild: since the last rebuild every grain
  // has moved less than RebuildCheck::kMaxLabSkins skins in the lab frame.
  void choose_wall_candidates() {
    if constexpr (boundary::HasWalls<Bnd>) walls_.choose_candidates(boundary_.walls(), s_, check_.reference(), (RebuildCheck::kMaxLabSkins + 1) * opt_.skin);
  }

  [[noreturn]] void fault_through_wall(std::size_t i, std::size_t wall) const {
    fault_point().through_wall(s_.id[i], wall, -boundary_.walls()[wall].distance(s_.x[i]));
  }

  // Wall contacts of the candidate grains; grains are independent, so threads split them (the
  // threaded pair region does its own grains' walls itself: sim/threaded_forces.hpp).
  void compute_wall_forces(bool update_history) {
    const std::size_t nw = boundary_.walls().size();
    if (nw == 0) return;
    if (walls_.due(nw)) choose_wall_candidates();
    [[maybe_unused]] const int nthreads = record_ ? 1 : thread_count();  // records are appended in order
    std::size_t through = SIZE_MAX;  // first grain found beyond a wall
    std::size_t through_wall = 0;
#pragma omp parallel num_threads(nthreads) if (nthreads > 1)
    {
      WorstOverlap w = worst_;
      const auto [i0, i1] = grain_range(nthreads);
      const auto [bad, bad_wall] = walls_.add_forces(i0, i1, boundary_.walls(), s_, model_, opt_.dt, update_history, w, record_ ? &contacts_ : nullptr);
#pragma omp critical(rheodem_walls)
      {
        if (w.ratio > worst_.ratio || (w.ratio == worst_.ratio && w.i < worst_.i)) worst_ = w;
        if (bad < through) through = bad, through_wall = bad_wall;
      }
    }
    if (through != SIZE_MAX) fault_through_wall(through, through_wall);
  }

  ParticleStore s_;
  MaterialTable materials_;
  Bnd boundary_;
  SimulatorOptions opt_;
  ContactModel<Law, Friction> model_;
  PairForces<Law, Friction> pairs_;  // the pair pass
  Integ integrator_;
  neighbor::CellGrid grid_;
  neighbor::VerletList<H> list_;
  RebuildCheck check_;                       // whether the list must be rebuilt
  threads::SpinFlags pair_done_;                      // per thread of the force region: its pair pass is done
  std::uint64_t region_epoch_ = 0;           // force regions so far (pair_done_'s epoch)
  std::vector<Vec3> v_saved_, omega_saved_;  // velocities before a kick that may have to be undone (force_phase)
  std::vector<ThreadScratch> scratch_;  // per thread of the pair loop
  std::vector<std::uint32_t> perm_, index_of_id_;
  WallForces<H> walls_;                  // wall contacts, their histories and candidate grains
  RigidGroup rigid_;                     // frozen grains that move together (none by default)
  std::vector<ContactRecord> contacts_;
  threads::OwnerSplit split_;           // which thread owns which grains in the pair region
  std::uint64_t pair_epoch_ = 0;        // changes with the list and with the split (CompactPairs::epoch)
  WorstOverlap worst_;
  PhaseTimes times_;
  real time_ = 0;
  std::uint64_t steps_ = 0, rebuilds_ = 0, steps_at_setup_ = 0;
  bool set_up_ = false, force_rebuild_ = false, record_ = false;
};

}  // namespace rheodem

#include "rheodem/sim/state.hpp"
#include "rheodem/sim/threaded_forces.hpp"
