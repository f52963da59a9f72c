#pragma once
// Simulator<Law, Friction, Boundary, Integrator>: a DEM engine composed at compile time from
// policies (C++20 concepts; no virtual call in the inner loop). One step is, as in LIGGGHTS:
//   half kick + drift (integrator) -> neighbour rebuild if a contact could otherwise be missed
//   (neighbor/displacement_check.hpp: displacements relative to the mean flow, or the classic
//   "some grain moved more than skin/2") -> forces (pairs, walls, body forces) -> half kick.
// Pair forces are computed in two passes: the overlapping pairs are first gathered into a
// compact list, then their forces are computed in one loop without the per-pair overlap branch.
// The forces of step n therefore see positions x(n) and half-step velocities v(n - 1/2).
// Frozen ("glued") grains take part in contacts but are never integrated.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <span>
#include <tuple>
#include <type_traits>
#include <vector>

#include "rheodem/boundary/concepts.hpp"
#include "rheodem/contact/batch.hpp"
#include "rheodem/contact/concepts.hpp"
#include "rheodem/contact/lever_arm.hpp"
#include "rheodem/core/error.hpp"
#include "rheodem/core/material.hpp"
#include "rheodem/contact/friction/stack.hpp"
#include "rheodem/integrate/velocity_verlet.hpp"
#include "rheodem/io/checkpoint.hpp"
#include "rheodem/neighbor/cell_grid.hpp"
#include "rheodem/neighbor/displacement_check.hpp"
#include "rheodem/neighbor/verlet_list.hpp"
#include "rheodem/particles/particle_store.hpp"
#include "rheodem/sim/contact_record.hpp"
#include "rheodem/sim/fault.hpp"
#include "rheodem/sim/options.hpp"
#include "rheodem/sim/phase_times.hpp"
#include "rheodem/threads/cache_line.hpp"
#include "rheodem/threads/force_records.hpp"
#include "rheodem/threads/owner_split.hpp"
#include "rheodem/threads/spin_barrier.hpp"
#include "rheodem/threads/team.hpp"

#ifdef RHEODEM_HAVE_OPENMP
#include <omp.h>
#endif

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
  static constexpr real lever_share = contact::lever_overlap_share<Friction>;
  // Whether the pair forces can take the batched (SIMD) path: every contact stage has a kernel.
  static constexpr bool batched = contact::BatchedLaw<Law, H> && contact::BatchedFriction<Friction, H>;

  Simulator(ParticleStore particles, MaterialTable materials, Bnd boundary, SimulatorOptions options,
            Law law = {}, Friction friction = {}, Integ integrator = {})
      : s_(std::move(particles)),
        materials_(std::move(materials)),
        boundary_(std::move(boundary)),
        opt_(options),
        law_(law),
        friction_(friction),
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
    law_params_.resize(nt * nt);
    fric_params_.resize(nt * nt);
    for (std::size_t a = 0; a < nt; ++a)
      for (std::size_t b = 0; b < nt; ++b) {
        law_params_[a * nt + b] = law_.mix(materials_.material(a), materials_.material(b), materials_.pair(a, b));
        fric_params_[a * nt + b] =
            friction_.mix(materials_.material(a), materials_.material(b), materials_.pair(a, b));
      }
    if constexpr (boundary::HasWalls<Bnd>)
      for (const auto& w : boundary_.walls())
        if (w.type >= nt) throw ParameterError("wall type", std::to_string(w.type), "< ntypes");
    const boundary::Box box = boundary_.domain();
    image_shift_ = neighbor::VerletList<H>::image_shifts(box.length());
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
  void write_state(io::ByteWriter& w) const {
    if (!set_up_) throw std::logic_error("Simulator::write_state before setup(): call setup() or step() first");
    w.put<std::uint64_t>(s_.size());
    w.put<std::uint64_t>(s_.n_mobile());
    w.put_vector(s_.x); w.put_vector(s_.v); w.put_vector(s_.omega); w.put_vector(s_.force); w.put_vector(s_.torque);
    w.put_vector(s_.radius); w.put_vector(s_.mass); w.put_vector(s_.inv_mass); w.put_vector(s_.inv_inertia);
    w.put_vector(s_.id); w.put_vector(s_.type); w.put_vector(s_.image);
    w.put_vector(list_.offset); w.put_vector(list_.partner); w.put_vector(list_.hist);
    w.put_vector(x_ref_); w.put_vector(wall_hist_); w.put_vector(index_of_id_);
    w.put(time_); w.put(steps_); w.put(rebuilds_);
    w.put<std::uint8_t>(set_up_); w.put<std::uint8_t>(force_rebuild_);
    w.put(boundary_.gravity());
  }
  void read_state(io::ByteReader& r) {
    const auto n = r.get<std::uint64_t>();
    const auto nm = r.get<std::uint64_t>();
    if (n != s_.size() || nm != s_.n_mobile())
      throw io::CheckpointError("checkpoint holds " + std::to_string(n) + " grains (" + std::to_string(nm) +
                                " mobile), this simulator " + std::to_string(s_.size()) + " (" +
                                std::to_string(s_.n_mobile()) + ")");
    ParticleStore& p = s_;
    auto same = [&](auto v, std::size_t want, const char* what) {
      if (v.size() != want) throw io::CheckpointError(std::string("checkpoint field ") + what + " has the wrong size");
      return v;
    };
    p.x = same(r.get_vector<Vec3>(n), n, "x"); p.v = same(r.get_vector<Vec3>(n), n, "v");
    p.omega = same(r.get_vector<Vec3>(n), n, "omega"); p.force = same(r.get_vector<Vec3>(n), n, "force");
    p.torque = same(r.get_vector<Vec3>(n), n, "torque"); p.radius = same(r.get_vector<real>(n), n, "radius");
    p.mass = same(r.get_vector<real>(n), n, "mass"); p.inv_mass = same(r.get_vector<real>(n), n, "inv_mass");
    p.inv_inertia = same(r.get_vector<real>(n), n, "inv_inertia");
    p.id = same(r.get_vector<std::uint32_t>(n), n, "id"); p.type = same(r.get_vector<std::uint32_t>(n), n, "type");
    p.image = same(r.get_vector<Vec3i>(n), n, "image");
    list_.offset = same(r.get_vector<std::uint32_t>(n + 1), n + 1, "neighbour offsets");
    list_.partner = r.get_vector<std::uint32_t>();
    list_.hist = same(r.get_vector<real>(), list_.partner.size() * H, "contact history");
    x_ref_ = same(r.get_vector<Vec3>(n), n, "reference positions");
    wall_hist_ = r.get_vector<real>();
    index_of_id_ = r.get_vector<std::uint32_t>();
    time_ = r.get<real>(); steps_ = r.get<std::uint64_t>(); rebuilds_ = r.get<std::uint64_t>();
    set_up_ = r.get<std::uint8_t>() != 0; force_rebuild_ = r.get<std::uint8_t>() != 0;
    try {
      boundary_.set_gravity(r.get<Vec3>());
    } catch (const ParameterError&) {
      throw io::CheckpointError("checkpoint: non-finite gravity");
    }
    list_range_ = range();
    disp_check_.reset(x_ref_, list_range_);  // derived from the reference positions only
    find_uniform();                      // derived from the radii and masses just read
    wall_cand_nw_ = SIZE_MAX;
    split_.invalidate();
    ++pair_epoch_;
    // Validate values and indices so a corrupted file cannot cause UB or out-of-bounds access later.
    const boundary::Box box = boundary_.domain();
    auto finite = [](const Vec3& a) { return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]); };
    for (std::size_t i = 0; i < n; ++i) {
      if (!finite(p.x[i]) || !finite(p.v[i]) || !finite(p.omega[i]) || !finite(p.force[i]) || !finite(p.torque[i]) ||
          !finite(x_ref_[i]))
        throw io::CheckpointError("checkpoint: non-finite grain state");
      if (!(p.radius[i] > 0) || !(p.mass[i] > 0) || !(p.inv_mass[i] > 0) || !(p.inv_inertia[i] > 0) ||
          !std::isfinite(p.inv_mass[i]) || !std::isfinite(p.inv_inertia[i]) || !std::isfinite(p.radius[i]))
        throw io::CheckpointError("checkpoint: invalid grain radius or mass");
      for (int k = 0; k < 3; ++k)
        if (box.periodic[k] && (p.x[i][k] < box.lo[k] - box.length()[k] || p.x[i][k] > box.hi[k] + box.length()[k]))
          throw io::CheckpointError("checkpoint: grain outside the periodic box");
    }
    if (!std::isfinite(time_)) throw io::CheckpointError("checkpoint: non-finite time");
    for (std::size_t i = 0; i < n; ++i) {
      if (p.type[i] >= materials_.ntypes()) throw io::CheckpointError("checkpoint: grain type out of range");
      if (list_.offset[i] > list_.offset[i + 1]) throw io::CheckpointError("checkpoint: neighbour offsets not monotonic");
    }
    if (list_.offset[0] != 0 || list_.offset[n] != list_.partner.size())
      throw io::CheckpointError("checkpoint: neighbour offsets inconsistent with the partner list");
    for (auto j : list_.partner)
      if (j >= n) throw io::CheckpointError("checkpoint: neighbour index out of range");
    for (auto id : p.id)
      if (id >= index_of_id_.size() || index_of_id_[id] >= n) throw io::CheckpointError("checkpoint: id table inconsistent");
    if constexpr (boundary::HasWalls<Bnd>)
      if (!wall_hist_.empty() && wall_hist_.size() != nm * boundary_.walls().size() * H)
        throw io::CheckpointError("checkpoint: wall history has the wrong size");
    try {
      list_.find_images(s_, boundary_);  // derived: the images the pairs use now
    } catch (const ParameterError&) {
      throw io::CheckpointError("checkpoint: a listed pair spans more than one box length");
    }
  }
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
    std::size_t b = s_.memory_bytes() + grid_.memory_bytes() + list_.memory_bytes() + disp_check_.memory_bytes();
    for (const auto& p : check_scratch_) b += detail::capacity_bytes(p.v);
    b += detail::capacity_bytes(x_ref_, disp_, perm_, count_, index_of_id_, wall_hist_, wall_scratch_, contacts_,
                                law_params_, fric_params_, v_saved_, omega_saved_);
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
    const real lim2 = check_limit2();
    [[maybe_unused]] const int nthreads = thread_count();
    prepare_check(nthreads);
    CheckFindings found;
    double drift_time = 0;
#pragma omp parallel num_threads(nthreads) if (nthreads > 1)
    {
      std::size_t t = 0, nt = 1;
#ifdef RHEODEM_HAVE_OPENMP
      t = static_cast<std::size_t>(omp_get_thread_num()), nt = static_cast<std::size_t>(omp_get_num_threads());
#endif
      const CheckFindings f = check_grains(t, nt, drift, lim2, drift_time);
      if (t == 0) found = f;
    }
    times_.integrate += drift_time;
    times_.rebuild_check -= drift_time;
    return conclude_check(found, largest_deviation2(), lim2);
  }

  // What the rebuild check found; every thread of the check's region reaches the same findings.
  struct CheckFindings {
    bool rebuild = false, non_finite = false, relative = false;  // lab rule; a NaN; the relative rule applies
    real worst = 0;                                               // largest squared displacement
    std::size_t worst_i = 0;                                      // and its grain
  };
  real check_limit2() const { return 0.25 * opt_.skin * opt_.skin; }
  // Before a region that runs check_grains.
  void prepare_check(int nthreads) {
    disp_.resize(s_.size(), Vec3::Zero());  // frozen grains keep d = 0
    check_scratch_.resize(static_cast<std::size_t>(nthreads));
  }
  // Thread t of the nt threads of a parallel region (or the caller alone: 0 of 1): the first
  // half step of its grains when drift (thread 0 adds its duration to drift_time), their
  // displacements, and the findings of all threads; when the relative rule applies, also the
  // largest deviation of its grains (CheckScratch::deviation2).
  CheckFindings check_grains(std::size_t t, std::size_t nt, [[maybe_unused]] bool drift, real lim2, double& drift_time) {
    const std::size_t n = s_.size(), nm = s_.n_mobile(), nodes = disp_check_.node_count();
    const auto range = grain_range(static_cast<int>(nt));
    const std::size_t i0 = range.first, i1 = range.second;  // (not a structured binding: older clang cannot capture one)
    const bool timing = opt_.time_phases && nt > 1 && t < PhaseTimes::kMaxThreads;
    const double a = opt_.time_phases ? now_s() : 0;
    if constexpr (integrate::RangeIntegrator<Integ>)
      if (drift) {
        integrator_.kick_drift(s_, opt_.dt, i0, i1);
        if (opt_.time_phases && t == 0) drift_time = now_s() - a;  // thread 0's share, for phase_times()
      }
    // This thread's share of the per-node sums of d, which the relative rule needs. It applies
    // once the lab rule has fired, and then at every check until the rebuild: the sums are
    // taken in this pass when the last check's lab rule fired (one pass over the grains less),
    // and otherwise in a pass of their own should it fire now (once per rebuild). Integer sums:
    // the same bits either way.
    CheckScratch& mine = check_scratch_[t];
    auto& sums = mine.v;
    sums.assign(nodes, neighbor::DisplacementCheck::FixedSum{});
    const bool sum_in_pass = sums_with_scan_;
    bool rb = false, nf = false;
    real w = 0;
    std::size_t wi = 0;
    // raw pointers: the stores of d would otherwise make the compiler reload every array's
    // address at every grain
    const Vec3* const x = s_.x.data();
    const Vec3* const x_ref = x_ref_.data();
    Vec3* const disp = disp_.data();
    const std::uint32_t* const home = disp_check_.homes();
    const real inv_q = disp_check_.inv_quantum();
    auto scan = [&]<bool kSums>() {
      for (std::size_t i = i0; i < i1; ++i) {
        // Positions are wrapped only at rebuilds, so this is the true displacement (no image).
        const Vec3 d = x[i] - x_ref[i];
        const real raw2 = d.squaredNorm();
        disp[i] = d;
        if constexpr (kSums) neighbor::DisplacementCheck::accumulate(sums[home[i]], d, inv_q);
        rb |= raw2 > lim2;
        nf |= !std::isfinite(raw2);
        if (raw2 > w) w = raw2, wi = i;
      }
    };
    if (sum_in_pass) scan.template operator()<true>();
    else scan.template operator()<false>();
    mine.rebuild = rb, mine.non_finite = nf, mine.worst = w, mine.worst_i = wi, mine.deviation2 = 0;
    // the check's barriers (their waits count as check_wait)
    auto wait_all = [&] {
      const double w0 = timing ? now_s() : 0;
      region_barrier_.wait(nt);
      if (timing) times_.check_wait[t] += now_s() - w0;
    };
    if (timing) times_.check_grains[t] += now_s() - a;
    if (nt > 1) wait_all();
    // every thread reduces the threads' findings in thread order, so all reach the same
    // decision without another barrier
    CheckFindings f;
    for (std::size_t u = 0; u < nt; ++u) {
      const CheckScratch& o = check_scratch_[u];
      f.rebuild |= o.rebuild, f.non_finite |= o.non_finite;
      if (o.worst > f.worst) f.worst = o.worst, f.worst_i = o.worst_i;  // the lowest thread's on a tie
    }
    f.relative = relative_check_needed(f.rebuild, f.non_finite, f.worst, lim2);
    if (f.relative) {
      if (!sum_in_pass) {  // the lab rule fired first at this check: the sums now
        for (std::size_t i = i0; i < i1; ++i) neighbor::DisplacementCheck::accumulate(sums[home[i]], disp[i], inv_q);
        if (nt > 1) wait_all();
      }
      if (t == 0) {
        auto& u = disp_check_.node_sums();  // the threads' shares (integers: any order gives the same sum)
        u.assign(nodes, neighbor::DisplacementCheck::FixedSum{});
        for (std::size_t p = 0; p < nt; ++p)
          for (std::size_t q = 0; q < nodes; ++q)
            for (int k = 0; k < 3; ++k) u[q][k] += check_scratch_[p].v[q][k];
        disp_check_.nodes_from_sums();
      }
      if (nt > 1) wait_all();
      real e = disp_check_.max_deviation2(disp_, i0, i1);
      if (t == 0) e = std::max(e, disp_check_.max_deviation2(disp_, nm, n));  // the frozen grains (d = 0)
      mine.deviation2 = e;
    }
    return f;
  }
  // The largest deviation the threads found (0 unless the relative rule applied); read after
  // every thread's check_grains.
  real largest_deviation2() const {
    real e2 = 0;
    for (const CheckScratch& c : check_scratch_) e2 = std::max(e2, c.deviation2);
    return e2;
  }
  // Whether the force region must first choose the grains that can reach a wall (after a rebuild,
  // or a change of the walls): it does so from the positions after the first half step, so that
  // step's check then runs in a region of its own.
  bool wall_candidates_due() const {
    if constexpr (boundary::HasWalls<Bnd>)
      return !record_ && !boundary_.walls().empty() && wall_cand_nw_ != boundary_.walls().size();
    return false;
  }
  // Whether the findings are a fault (a NaN, or a grain that moved absurdly far in one step;
  // not after invalidate(), when positions were edited).
  bool check_fault(const CheckFindings& f, real lim2) const { return f.non_finite || (!force_rebuild_ && diverged(f.worst, lim2)); }
  // 50 skins in one step (worst: the largest squared displacement since the rebuild)
  static bool diverged(real worst, real lim2) { return worst > 1e4 * lim2 + 1e-30; }
  // Whether the findings ask for a rebuild, without changing anything (any thread may ask).
  bool check_wants_rebuild(const CheckFindings& f, real e2) const {
    if (!f.relative) return force_rebuild_ || f.rebuild;
    return disp_check_.margin_of(e2, opt_.skin, list_range_) > 0;
  }
  // After the check: reports a fault, or returns whether to rebuild (and keeps the relative
  // rule's last deviation for last_deviation()).
  bool conclude_check(const CheckFindings& f, real e2, real lim2) {
    if (f.non_finite)
      for (std::size_t i = 0; i < s_.n_mobile(); ++i)
        if (!std::isfinite((s_.x[i] - x_ref_[i]).squaredNorm())) fault_nan(i);
    // Before this step every grain had moved less than kMaxLabSkins skins since the last rebuild
    // (a rebuild is forced there, which also keeps the periodic wrap regular); 50 skins now means
    // one step moved a grain absurdly far: the integration has diverged.
    if (check_fault(f, lim2))
      throw SimulationFault("grain " + std::to_string(s_.id[f.worst_i]) + " moved " + detail::format_short(std::sqrt(f.worst)) +
                                " m in one step at step " + std::to_string(steps_) +
                                ": the integration diverged; " + fault_advice(false),
                            steps_, time_, s_.id[f.worst_i]);
    const bool rebuild = f.relative ? disp_check_.margin_from_deviation(e2, opt_.skin, list_range_) > 0 : force_rebuild_ || f.rebuild;
    sums_with_scan_ = f.rebuild && !rebuild;  // the lab rule keeps firing until the rebuild (check_grains)
    return rebuild;
  }
  // Whether needs_rebuild decides by the relative rule; otherwise (unless it reports a fault) it
  // rebuilds when asked to (invalidate()) or when the lab-frame rule says so.
  bool relative_check_needed(bool lab_rebuild, bool non_finite, real worst, real lim2) const {
    if (non_finite || force_rebuild_ || diverged(worst, lim2)) return false;  // a fault, or asked to
    if (!opt_.relative_rebuild || !lab_rebuild) return false;  // lab rule only; nobody moved skin/2 in the lab frame
    // far beyond the skin in the lab frame: rebuild (keeps the periodic wrap regular)
    return !(worst > kMaxLabSkins * kMaxLabSkins * opt_.skin * opt_.skin);
  }
  static constexpr real kMaxLabSkins = 20;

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

  // The likely cause of a fault, for its message. A diverging integration grows an overlap or
  // a jump before any value turns non-finite, so a NaN or inf is most likely an input. A fault
  // in setup() itself, before any step, is the input too (grains placed overlapping or beyond a
  // wall); in the first step, absurd input speeds or the time step; later, the time step.
  std::string fault_advice(bool non_finite) const {
    const std::string dt = "dt (now " + detail::format_short(opt_.dt) + " s)";
    if (non_finite)
      return "most likely a non-finite input (a position, velocity, radius, force or gravity set to NaN or inf); "
             "if none was, reduce " + dt;
    if (steps_ == steps_at_setup_ && !set_up_)
      return "before the first step, so the input: grains placed overlapping or beyond a wall (check the positions "
             "and radii)";
    if (steps_ == steps_at_setup_ + 1)
      return "in the first step: reduce " + dt + ", or check the initial velocities for absurd speeds";
    return "reduce " + dt + ", or raise the stiffness, or lower the impact speeds";
  }
  [[noreturn]] void fault_nan(std::size_t i) const {
    throw SimulationFault("grain " + std::to_string(s_.id[i]) + " has a non-finite position at step " +
                              std::to_string(steps_) + " (t = " + detail::format_short(time_) +
                              " s): " + fault_advice(true),
                          steps_, time_, s_.id[i]);
  }
  // Called after the forces: an overlap beyond max_overlap_fraction of the smaller radius means
  // the contact law is far outside its regime, almost always a too large time step.
  void check_overlaps() const {
    if (worst_.ratio <= opt_.max_overlap_fraction) return;
    throw SimulationFault("overlap of grains " + std::to_string(s_.id[worst_.i]) + " and " +
                              (worst_.j == UINT32_MAX ? std::string("a wall") : std::to_string(s_.id[worst_.j])) +
                              " reached " + detail::format_short(100 * worst_.ratio) + " % of the smaller radius at step " +
                              std::to_string(steps_) + " (t = " + detail::format_short(time_) +
                              " s), above the limit of " + detail::format_short(100 * opt_.max_overlap_fraction) +
                              " %: " + fault_advice(false),
                          steps_, time_, s_.id[worst_.i]);
  }

  void rebuild() {
    boundary_.wrap(s_);
    const real range = 2.0 * s_.max_radius() + opt_.skin;
    list_range_ = range;  // the check's (radii change only with a rebuild: particles())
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
    x_ref_.resize(s_.size());
    find_uniform();
    {
      [[maybe_unused]] const int nthreads = thread_count();
      const std::size_t n = s_.size();
#pragma omp parallel for num_threads(nthreads) if (nthreads > 1) schedule(static)
      for (std::size_t i = 0; i < n; ++i) x_ref_[i] = s_.x[i];
    }
    wall_cand_nw_ = SIZE_MAX;
    force_rebuild_ = false;
    split_.invalidate();
    ++pair_epoch_;
    ++rebuilds_;
    // Two serial tasks that do not depend on each other: with several threads, one thread resets
    // the displacement check while another indexes the ids and splits the grains for the pair
    // loop (which compute_forces would do next), so the rebuild's serial part takes the longer of
    // the two instead of their sum
    const int T = thread_count();
    if (T > 1) {
#pragma omp parallel sections num_threads(2)
      {
#pragma omp section
        disp_check_.reset(x_ref_, range);
#pragma omp section
        {
          index_ids();
          split_threads(static_cast<std::size_t>(T));
        }
      }
    } else {
      index_ids();
      disp_check_.reset(x_ref_, range);
    }
  }
  void index_ids() {
    index_of_id_.assign(s_.size(), 0);
    for (std::size_t i = 0; i < s_.size(); ++i) {
      if (s_.id[i] >= index_of_id_.size()) index_of_id_.resize(s_.id[i] + 1);
      index_of_id_[s_.id[i]] = static_cast<std::uint32_t>(i);
    }
  }

  // Whether every grain, glued ones included, has the same radius and mass (monodisperse
  // layers: the paper's case); the pair passes then use constants instead of loading them per
  // pair. Decided at each rebuild: radii and masses change only with one (particles()).
  void find_uniform() {
    const std::size_t n = s_.size();
    uniform_ = {};
    if (n == 0) return;
    const real r = s_.radius[0], m = s_.mass[0];
    bool same = std::isfinite(r) && std::isfinite(m) && r > 0 && m > 0;
    for (std::size_t i = 1; i < n && same; ++i) same = s_.radius[i] == r && s_.mass[i] == m;
    if (same) uniform_ = {true, r, m, r * r / (r + r), m * m / (m + m)};  // as ri rj / (ri + rj) and mi mj / (mi + mj)
  }
  struct UniformGrains {
    bool on = false;
    real r = 0, m = 0, r_eff = 0, m_eff = 0;
  };

  // Counting sort by cell, separately over the mobile and frozen ranges (keeps the partition).
  void sort_by_cell() {
    const std::size_t n = s_.size(), nm = s_.n_mobile(), nc = grid_.cell_count();
    perm_.resize(n);
    auto sort_range = [&](std::size_t a, std::size_t b) {
      count_.assign(nc + 1, 0);
      for (std::size_t i = a; i < b; ++i) ++count_[grid_.cell_of(i) + 1];
      for (std::size_t c = 0; c < nc; ++c) count_[c + 1] += count_[c];
      for (std::size_t i = a; i < b; ++i) perm_[a + count_[grid_.cell_of(i)]++] = static_cast<std::uint32_t>(i);
    };
    sort_range(0, nm);
    sort_range(nm, n);
    s_.permute(perm_, thread_count());
    if constexpr (boundary::HasWalls<Bnd>) {
      const std::size_t nw = boundary_.walls().size();
      if (nw > 0 && H > 0) {
        wall_hist_.resize(nm * nw * H, 0.0);
        wall_scratch_.resize(wall_hist_.size());
        for (std::size_t k = 0; k < nm; ++k)
          std::copy_n(wall_hist_.begin() + perm_[k] * nw * H, nw * H, wall_scratch_.begin() + k * nw * H);
        wall_hist_.swap(wall_scratch_);
      }
    }
  }

  contact::ContactGeometry geometry_base(std::size_t i, bool update) const {
    contact::ContactGeometry g;
    g.dt = opt_.dt;
    g.update_history = update;
    g.m_i = s_.mass[i];
    g.r_i = s_.radius[i];
    return g;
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
      timed(times_.gather[0], [&] { m = gather_contacts(0, nm, ts.cp); });
      timed(times_.contacts[0], [&] {
        worst_ = contact_forces(ts.cp, 0, m, update_history, threads::ForceScatter{s_.force.data(), s_.torque.data(), 0, n, n, nullptr},
                                record_ ? &contacts_ : nullptr, ts.blk);
      });
    } else {
#ifdef RHEODEM_HAVE_OPENMP
      const auto T = static_cast<std::size_t>(nthreads);
      bool walls_here = false, walls_later = false;
      if constexpr (boundary::HasWalls<Bnd>) {
        walls_here = !record_ && !boundary_.walls().empty();
        walls_later = record_ && !boundary_.walls().empty();
        if (walls_here && wall_cand_nw_ != boundary_.walls().size()) choose_wall_candidates();
      }
      // gravity after the walls, as with one thread
      const bool body_here = boundary::HasRangeBodyForces<Bnd> && !walls_later;
      kicked = kick && integrate::RangeIntegrator<Integ> && body_here;  // after the walls and gravity
      double kick_time = 0;
      if (split_.due(T)) split_threads(T);
      split_.count_region();
      const std::uint64_t epoch = ++region_epoch_;
      const real lim2 = check_limit2();
      CheckFindings found;
      real found_e2 = 0;
      double drift_time = 0, check_time = 0;
      bool forces_skipped = false;
      if (check) prepare_check(nthreads);
      const double fork_time = now_s();
      // thread t's force phase, from start (its time since then counts as its pair pass: threads/owner_split.hpp)
      auto force_phase = [&](const std::size_t t, const double start) {
        // own grains: the owner range; thread 0 also owns the frozen grains (cell order puts the
        // grains that touch a glued base first, so their base contacts need no hand-over)
        const std::size_t g0 = split_.bounds()[t], g1 = split_.bounds()[t + 1], frozen0 = t == 0 ? nm : n;
        for (std::size_t i = g0; i < g1; ++i) {
          s_.force[i].setZero();
          s_.torque[i].setZero();
        }
        for (std::size_t i = frozen0; i < n; ++i) {
          s_.force[i].setZero();
          s_.torque[i].setZero();
        }
        ThreadScratch& ts = scratch_[t];
        ts.foreign.clear();
        ts.deferred.clear();
        ts.records.clear();
        ts.beyond_wall = SIZE_MAX;  // set by wall_faults_of below, if the walls are done here
        const bool timing = opt_.time_phases && t < PhaseTimes::kMaxThreads;
        const double t0 = timing ? now_s() : 0;
        const std::size_t m = gather_contacts(g0, g1, ts.cp);
        const double t1 = timing ? now_s() : 0;
        threads::OwnerSplit::Part& part = split_.part(t);
        threads::ForceScatter out{s_.force.data(), s_.torque.data(), g0, g1, frozen0, &ts.foreign,
                                  t > 0 ? split_.receives() : nullptr, &ts.deferred, part.direct_lo, part.direct_hi};
        if (!part.sum_grains.empty()) {
          std::fill(part.sum_f.begin(), part.sum_f.end(), Vec3::Zero());
          std::fill(part.sum_tq.begin(), part.sum_tq.end(), Vec3::Zero());
          out.first_sender = split_.receives(), out.me = static_cast<std::uint8_t>(t + 1), out.nm = nm;
          out.slot = split_.sum_slots(), out.sum_f = part.sum_f.data(), out.sum_tq = part.sum_tq.data();
        }
        ts.worst = contact_forces(ts.cp, 0, m, update_history, out, record_ ? &ts.records : nullptr, ts.blk);
        // my grains' wall faults and overlaps now, so that after the barrier every thread knows
        // whether any found a fault (the kick below needs no second barrier); the wall forces
        // come after the records, in one thread's order
        if constexpr (boundary::HasWalls<Bnd>)
          if (walls_here) std::tie(ts.beyond_wall, ts.which_wall) = wall_faults_of(g0, g1, ts.worst);
        const double t2 = now_s();
        if (timing) times_.gather[t] += t1 - t0, times_.contacts[t] += t2 - t1;
        pair_done_.arrive(t, epoch);  // my forces, records and faults are written
        // The per-grain phases (walls, gravity, last half step) need no other thread's pair pass
        // for my grains past the last one that gets records, [late0, g1) (thread 0: all of its
        // grains, since rows list only higher partners): those come first, while the lower
        // threads may still be in their pair passes. (Not also the grains between the receiving
        // ones: they share cache lines with them, which a lower thread's pass is reading, and
        // writing those lines early makes that pass fetch them again.)
        // The kick must not be applied if any thread found a fault; before all have arrived it
        // saves the velocities it overwrites, and they are put back after the region if one did
        // (the run stops with the state before the kick).
        const std::size_t late0 = part.late0;
        auto all_arrived = [&] {
          for (std::size_t u = 0; u < T; ++u)
            if (!pair_done_.arrived(u, epoch)) return false;
          return true;
        };
        auto finish = [&](std::size_t a, std::size_t b) {  // walls, gravity, kick of [a, b)
          if (a >= b) return;
          // walls after the records, in one thread's order; their faults and overlaps are in ts already (wall_faults_of)
          if constexpr (boundary::HasWalls<Bnd>)
            if (walls_here) {
              WorstOverlap seen = ts.worst;
              walls_of(a, b, update_history, seen);
            }
          // gravity here, not in a serial loop that would pull every thread's force lines into one cache
          if constexpr (boundary::HasRangeBodyForces<Bnd>)
            if (body_here) boundary_.add_body_forces(s_, time_, a, b);
          if constexpr (integrate::RangeIntegrator<Integ>)
            if (kicked) {
              const double t5 = opt_.time_phases && t == 0 ? now_s() : 0;
              // in chunks, so that the saving stops once every thread has arrived
              for (std::size_t c0 = a; c0 < b; c0 += kKickChunk) {
                const std::size_t c1 = std::min(b, c0 + kKickChunk);
                const bool known = all_arrived();
                if (known && pair_region_fault()) break;  // no kick: the run stops at this step
                if (!known) {
                  std::copy(s_.v.begin() + c0, s_.v.begin() + c1, v_saved_.begin() + c0);
                  std::copy(s_.omega.begin() + c0, s_.omega.begin() + c1, omega_saved_.begin() + c0);
                  ts.saved0 = std::min(ts.saved0, c0), ts.saved1 = std::max(ts.saved1, c1);
                }
                integrator_.kick(s_, opt_.dt, c0, c1);
              }
              if (opt_.time_phases && t == 0) kick_time += now_s() - t5;
            }
        };
        ts.saved0 = SIZE_MAX, ts.saved1 = 0;
        finish(late0, g1);
        const double t3 = now_s();
        double t4 = t3;
        if (late0 > g0) {
          // the grains that get records: wait for the threads that send them (and, for their
          // kick, for every thread's faults)
          for (std::size_t u = 0; u < T; ++u)
            if (u != t) pair_done_.wait(u, epoch);
          t4 = now_s();
          // their records in list order: the lower threads' rows, then mine (no higher row
          // lists a lower partner; the frozen grains' records are added after the region). A
          // grain's first sender summed its records (ForceScatter::add): that sum comes first.
          for (std::size_t u = 0; u < t; ++u) {
            const threads::OwnerSplit::Part& o = split_.part(u);
            for (std::size_t q = 0; q < o.sum_grains.size(); ++q)
              if (out.own(o.sum_grains[q])) {
                s_.force[o.sum_grains[q]] += o.sum_f[q];
                s_.torque[o.sum_grains[q]] += o.sum_tq[q];
              }
          }
          for (std::size_t u = 0; u < t; ++u)
            for (const threads::ForceRecord& r : scratch_[u].foreign)
              if (out.own(r.g)) {
                s_.force[r.g] += r.f;
                s_.torque[r.g] += r.tq;
              }
          for (const threads::ForceRecord& r : ts.deferred) {
            s_.force[r.g] += r.f;
            s_.torque[r.g] += r.tq;
          }
          finish(g0, late0);
        }
        ts.end_time = now_s();
        // what the split balances
        part.busy += t2 - start, part.early_busy += t3 - t2, part.late_busy += ts.end_time - t4;
        part.work += ts.cp.touching.size();
        if (timing) times_.pair_wait[t] += t4 - t3, times_.grains[t] += (t3 - t2) + (ts.end_time - t4);
      };
#pragma omp parallel num_threads(nthreads)
      {
        const auto t = static_cast<std::size_t>(omp_get_thread_num());
        double start = fork_time;
        bool go = true;
        if (check) {
          const CheckFindings f = check_grains(t, T, true, lim2, drift_time);
          real e2 = 0;
          if (f.relative) {
            region_barrier_.wait(T);  // every thread's deviation is written
            e2 = largest_deviation2();
          }
          go = !check_fault(f, lim2) && !check_wants_rebuild(f, e2);  // the same for every thread
          start = now_s();
          if (t == 0) found = f, found_e2 = e2, forces_skipped = !go, check_time = start - fork_time;
        }
        if (go) force_phase(t, start);
      }
      if (check) {
        if (opt_.time_phases) {  // the check's time and its half step as needs_rebuild counts them (step() times this call as forces)
          times_.integrate += drift_time;
          times_.rebuild_check += check_time - drift_time;
          times_.forces -= check_time;
        }
        *check = conclude_check(found, found_e2, lim2);  // throws a fault; false when the forces were computed
        if (forces_skipped) return false;
      }
      if (opt_.time_phases) {
        const double joined = now_s();
        for (std::size_t t = 0; t < T && t < PhaseTimes::kMaxThreads; ++t) times_.grain_wait[t] += joined - scratch_[t].end_time;
      }
      if (opt_.time_phases) times_.integrate += kick_time, times_.forces -= kick_time;
      // the frozen grains' records, in thread order after thread 0's own contributions
      for (std::size_t u = 1; u < T; ++u)
        for (const threads::ForceRecord& r : scratch_[u].foreign)
          if (r.g >= nm) {
            s_.force[r.g] += r.f;
            s_.torque[r.g] += r.tq;
          }
      if (pair_region_fault())  // undo the kicks done before all threads' faults were known
        for (const auto& ts : scratch_)
          for (std::size_t i = ts.saved0; i < ts.saved1; ++i) s_.v[i] = v_saved_[i], s_.omega[i] = omega_saved_[i];
      kicked = kicked && !pair_region_fault();
      body_done = body_here;
      walls_done = walls_here;
      if (record_)
        for (const auto& ts : scratch_) contacts_.insert(contacts_.end(), ts.records.begin(), ts.records.end());
      for (const auto& ts : scratch_)
        if (ts.worst.ratio > worst_.ratio) worst_ = ts.worst;
      if (walls_here)
        for (const auto& ts : scratch_)  // the lowest such grain: the one threads are ordered by
          if (ts.beyond_wall != SIZE_MAX) fault_through_wall(ts.beyond_wall, ts.which_wall);
#endif
    }
    if constexpr (boundary::HasWalls<Bnd>)
      if (!walls_done) timed(times_.walls, [&] { compute_wall_forces(update_history); });
    if (!body_done) timed(times_.body, [&] { boundary_.add_body_forces(s_, time_); });
    check_overlaps();
    return kicked;
  }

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

  struct WorstOverlap {
    real ratio = 0;  // overlap / smaller radius
    std::uint32_t i = 0, j = 0;
  };

  // The overlapping pairs of one thread's owner range (pass 1 of the pair loop).
  struct CompactPairs {
    std::uint32_t k0 = 0;                // list slot of the range's first pair
    std::uint64_t epoch = UINT64_MAX;    // pair_epoch_ of the flags
    std::vector<std::uint8_t, threads::LineAllocator<std::uint8_t>> touching, prev;  // per listed pair: overlap flag, now and at the last step
    std::vector<std::uint32_t, threads::LineAllocator<std::uint32_t>> l;   // contacts [0, m): local slot (list slot k = k0 + l)
    std::size_t m = 0;
    bool have_prev = false;              // prev holds the last step's flags of the same pairs (gather_begin)
    std::size_t memory_bytes() const { return detail::capacity_bytes(touching, prev, l); }
  };

  // Scratch of the batched pass 2, per thread: the policies' block plus the gathered grain data.
  struct PairBlock {
    using Batch = contact::ContactBatch<H>;
    static constexpr std::size_t cap = Batch::capacity;
    Batch b;
    alignas(64) real dx[cap], dy[cap], dz[cap], vx[cap], vy[cap], vz[cap];
    alignas(64) real wix[cap], wiy[cap], wiz[cap], wjx[cap], wjy[cap], wjz[cap];
    alignas(64) real ri[cap], rj[cap], mi[cap], mj[cap], mobile_mass[cap], ratio[cap];
  };

  // Everything one thread writes in the pair region, in one block that shares no cache line
  // with another thread's (core/cache_line.hpp): when the threads' blocks were adjacent
  // objects, the second thread's contact pass ran 30-60 % slower than alone.
  struct alignas(threads::kFalseSharingSpan) ThreadScratch {
    CompactPairs cp;
    threads::ForceRecords foreign;   // forces on other threads' grains
    threads::ForceRecords deferred;  // forces on my grains that get records
    double end_time = 0;                                    // when the thread left the force region (time_phases)
    std::size_t saved0 = SIZE_MAX, saved1 = 0;              // grains whose velocities I saved before a kick (compute_forces)
    std::vector<ContactRecord> records;                     // record_contacts(true) only
    WorstOverlap worst;
    std::size_t beyond_wall = SIZE_MAX, which_wall = 0;     // first own grain found beyond a wall
    PairBlock blk;                                          // batched path
    alignas(threads::kFalseSharingSpan) char tail_pad[threads::kFalseSharingSpan];  // blk's last lines stay ours
  };

  // Pass 1 of the pair loop over the pairs owned by grains [i0, i1): gathers the overlapping
  // pairs into cp without branching on the overlap (a listed pair overlaps about half the time:
  // a branch there is mispredicted constantly) and clears the history of the others. Returns
  // the number of contacts (cp.m). Only a listed pair that touched at the last step can hold a
  // history, so when cp still holds the last step's flags for the same pairs (same list, same
  // split: pair_epoch_) only the contacts that just ended are cleared (a rare, well predicted
  // branch), and the histories of the others are not even read.
  std::size_t gather_contacts(std::size_t i0, std::size_t i1, CompactPairs& cp) {
    gather_begin(i0, i1, cp);
    gather_flags(cp);
    return gather_compact(cp);
  }
  // gather_contacts' three steps: the list's rows for this range, the overlap flags (positions
  // only), and the compaction, which also clears ended contacts' histories.
  void gather_begin(std::size_t i0, std::size_t i1, CompactPairs& cp) {
    const std::size_t listed = list_.offset[i1] - list_.offset[i0];
    cp.have_prev = cp.epoch == pair_epoch_ && cp.k0 == list_.offset[i0] && cp.touching.size() == listed;
    cp.touching.swap(cp.prev);  // the last step's flags
    cp.k0 = list_.offset[i0];
    cp.epoch = pair_epoch_;
    cp.l.resize(listed);
    cp.touching.resize(listed);
  }
  // (a) separations and overlap flags of the listed pairs, flat over the pairs: iterations are
  // independent (uniform grains: one contact distance, and no loads of the radii)
  void gather_flags(CompactPairs& cp) {
    std::uint8_t* const ct = cp.touching.data();
    // raw pointers: the stores below cannot alias the vectors' bookkeeping, the loads stay hoisted
    const Vec3* const x = s_.x.data();
    const real* const rad = s_.radius.data();
    const std::uint32_t* const partner = list_.partner.data();
    const std::uint32_t* const owner = list_.owner.data();
    const std::uint8_t* const image = list_.image.data();
    const Vec3* const shift = image_shift_.data();
    const std::uint32_t k0 = cp.k0;
    const std::size_t listed = cp.touching.size();
    auto flags = [&](auto uniform) {
      const real radsum0 = uniform_.r + uniform_.r;
      for (std::size_t l = 0; l < listed; ++l) {
        const std::uint32_t k = k0 + static_cast<std::uint32_t>(l), i = owner[k], j = partner[k];
        const Vec3 d = separation(x[i], x[j], shift[image[k]]);
        const real radsum = uniform ? radsum0 : rad[i] + rad[j];
        ct[l] = d.squaredNorm() < radsum * radsum ? 1 : 0;
      }
    };
    if (uniform_.on)
      flags(std::true_type{});
    else
      flags(std::false_type{});
  }
  // (b) compaction: only the running count links iterations (not the
  // flag's arithmetic). Two loops, not one testing have_prev inside: merged, pass 1 took 10 %
  // longer (g++ 12 did not split it).
  std::size_t gather_compact(CompactPairs& cp) {
    const std::size_t listed = cp.touching.size();
    std::uint32_t* const cl = cp.l.data();
    const std::uint8_t* const ct = cp.touching.data();
    const std::uint8_t* const prev = cp.prev.data();
    [[maybe_unused]] real* const hist = list_.hist.data();
    [[maybe_unused]] const std::uint32_t k0 = cp.k0;
    std::size_t m = 0;
    if (H == 0 || cp.have_prev) {
      for (std::size_t l = 0; l < listed; ++l) {
        const bool touching = ct[l] != 0;
        cl[m] = static_cast<std::uint32_t>(l);
        m += touching ? 1 : 0;
        if constexpr (H > 0)
          if (prev[l] > ct[l]) std::fill_n(hist + (std::size_t{k0} + l) * H, H, 0.0);  // contact just ended
      }
    } else {  // new list or split: clear every history of a pair that does not touch
      for (std::size_t l = 0; l < listed; ++l) {
        const bool touching = ct[l] != 0;
        cl[m] = static_cast<std::uint32_t>(l);
        m += touching ? 1 : 0;
        if constexpr (H > 0) {
          real* h = hist + (std::size_t{k0} + l) * H;
          for (std::size_t q = 0; q < H; ++q) h[q] = touching ? h[q] : 0.0;
        }
      }
    }
    cp.m = m;
    return m;
  }

  // x_i - x_j in the pair's periodic image (= the boundary's min_image, without rounding). Pass 1
  // and pass 2 both compute it here, so they get the same bits; pass 2 recomputes it rather than
  // reading a stored copy (the grains' positions are in cache then, and a copy would cost 24
  // bytes per listed pair written and read each step).
  static Vec3 separation(const Vec3& xi, const Vec3& xj, const Vec3& image_shift) {
    Vec3 d = xi - xj;
    d += image_shift;
    return d;
  }
  Vec3 separation(std::uint32_t k) const {
    return separation(s_.x[list_.owner[k]], s_.x[list_.partner[k]], image_shift_[list_.image[k]]);
  }

  // Pass 2: forces of the contacts [c0, c1) of cp, accumulated into f_out and tq_out; returns
  // the largest relative overlap seen.
  WorstOverlap contact_forces(const CompactPairs& cp, std::size_t c0, std::size_t c1, bool update_history,
                              const threads::ForceScatter& out, std::vector<ContactRecord>* record, PairBlock& blk) {
    if constexpr (batched)
      if (opt_.batch_kernels) return batched_forces(cp, c0, c1, update_history, out, record, blk);
    const std::size_t nm = s_.n_mobile(), nt = materials_.ntypes();
    const bool two_body = opt_.frozen_mass == FrozenMass::two_body;
    const std::uint32_t* const partner = list_.partner.data();
    WorstOverlap worst;
    for (std::size_t c = c0; c < c1; ++c) {
      const std::uint32_t l = cp.l[c], k = cp.k0 + l, i = list_.owner[k], j = partner[k];
      const Vec3 d = separation(k);
      const real ri = s_.radius[i], rj = s_.radius[j], mi = s_.mass[i], mj = s_.mass[j];
      const real radsum = ri + rj;
      const real r = std::sqrt(d.squaredNorm());
      contact::ContactGeometry g = geometry_base(i, update_history);
      g.n = d / r;
      g.overlap = radsum - r;
      g.r_eff = ri * rj / radsum;
      g.m_eff = (j >= nm && !two_body) ? mi : mi * mj / (mi + mj);
      g.m_j = mj;
      g.r_j = rj;
      g.c_i = ri - lever_share * g.overlap;
      g.c_j = rj - lever_share * g.overlap;
      g.is_wall = false;
      const real ratio = g.overlap / std::min(ri, rj);
      if (ratio > worst.ratio) worst = {ratio, i, j};
      const Vec3 wi = s_.omega[i], wj = s_.omega[j];
      const Vec3 vr = s_.v[i] - s_.v[j];
      g.v_n = vr.dot(g.n);
      g.v_tr = (vr - g.v_n * g.n) - (g.c_i * wi + g.c_j * wj).cross(g.n);
      g.omega_rel = wi - wj;
      const std::size_t tp = s_.type[i] * nt + s_.type[j];
      const contact::NormalForce nf = law_.normal(law_params_[tp], g);
      contact::PairForce pf;
      friction_.apply(fric_params_[tp], g, nf, std::span<real>(list_.hist.data() + std::size_t{k} * H, H), pf);
      const Vec3 f = nf.fn * g.n + pf.force;
      out.add(i, f, pf.torque_i);
      out.add(j, -f, pf.torque_j);
      if (record) record->push_back({i, j, d, f});
    }
    return worst;
  }

  // Pass 2 of the pair loop on the batched path: blocks of `capacity` contacts go through a
  // scalar gather (grain data by index), a SIMD geometry loop, the policies' SIMD kernels, and a
  // scalar scatter of forces, torques and history.
  WorstOverlap batched_forces(const CompactPairs& cp, std::size_t c_begin, std::size_t c_end, bool update_history,
                              const threads::ForceScatter& out, std::vector<ContactRecord>* record, PairBlock& blk) {
    constexpr std::size_t cap = PairBlock::cap;
    const std::size_t nm = s_.n_mobile(), nt = materials_.ntypes();
    const bool two_body = opt_.frozen_mass == FrozenMass::two_body;
    const std::uint32_t* const partner = list_.partner.data();
    const std::uint32_t* const owner = list_.owner.data();
    real* const hist = list_.hist.data();
    auto& b = blk.b;
    b.dt = opt_.dt;
    b.update_history = update_history;
    WorstOverlap worst;
    for (std::size_t c0 = c_begin; c0 < c_end; c0 += cap) {
      const std::size_t nb = std::min(cap, c_end - c0);
      b.size = nb;
      // whether every force of the block goes straight into the store (always with one thread;
      // contacts are in row order): then the scatter tests no force on its own
      const bool all_direct = !out.foreign || (owner[cp.k0 + cp.l[c0]] >= out.direct_lo &&
                                               owner[cp.k0 + cp.l[c0 + nb - 1]] < out.direct_hi);
      for (std::size_t c = 0; c < nb; ++c) {  // gather
        const std::uint32_t l = cp.l[c0 + c], k = cp.k0 + l, i = owner[k], j = partner[k];
        const Vec3 d = separation(k);
        const Vec3 &vi = s_.v[i], &vj = s_.v[j], &wi = s_.omega[i], &wj = s_.omega[j];
        blk.dx[c] = d[0], blk.dy[c] = d[1], blk.dz[c] = d[2];
        blk.vx[c] = vi[0] - vj[0], blk.vy[c] = vi[1] - vj[1], blk.vz[c] = vi[2] - vj[2];
        blk.wix[c] = wi[0], blk.wiy[c] = wi[1], blk.wiz[c] = wi[2];
        blk.wjx[c] = wj[0], blk.wjy[c] = wj[1], blk.wjz[c] = wj[2];
        if (!uniform_.on) {  // (uniform: the geometry loop below takes the constants)
          blk.ri[c] = s_.radius[i], blk.rj[c] = s_.radius[j];
          blk.mi[c] = s_.mass[i], blk.mj[c] = s_.mass[j];
        }
        blk.mobile_mass[c] = (j >= nm && !two_body) ? 1.0 : 0.0;
        b.tp[c] = nt == 1 ? 0u : static_cast<std::uint32_t>(s_.type[i] * nt + s_.type[j]);
        for (std::size_t q = 0; q < H; ++q) b.hist[q][c] = hist[std::size_t{k} * H + q];
      }
      for (std::size_t c = nb; c < cap; ++c) {  // lanes past nb: a benign dummy contact (zero overlap)
        blk.dx[c] = blk.dy[c] = 0, blk.dz[c] = uniform_.on ? 2.0 * uniform_.r : 1.0;
        blk.vx[c] = blk.vy[c] = blk.vz[c] = 0;
        blk.wix[c] = blk.wiy[c] = blk.wiz[c] = blk.wjx[c] = blk.wjy[c] = blk.wjz[c] = 0;
        blk.ri[c] = blk.rj[c] = 0.5, blk.mi[c] = blk.mj[c] = 1.0, blk.mobile_mass[c] = 0;
        b.tp[c] = 0;
        for (std::size_t q = 0; q < H; ++q) b.hist[q][c] = 0;
      }
      if (uniform_.on)
        block_geometry<true>(blk);
      else
        block_geometry<false>(blk);
      if (nt == 1) {
        law_.normal_batch(contact::UniformParams<typename Law::Params>{law_params_.data()}, b);
        friction_.apply_batch(contact::UniformParams<typename Friction::Params>{fric_params_.data()}, b, 0);
      } else {
        const auto* lp = law_params_.data();
        const auto* fp = fric_params_.data();
        law_.normal_batch([&](std::size_t c) -> const typename Law::Params& { return lp[b.tp[c]]; }, b);
        friction_.apply_batch([&](std::size_t c) -> const typename Friction::Params& { return fp[b.tp[c]]; }, b, 0);
      }
      for (std::size_t c = 0; c < nb; ++c) {  // scatter
        const std::uint32_t k = cp.k0 + cp.l[c0 + c], i = owner[k], j = partner[k];
        const real fn = b.fn[c];
        const Vec3 f(fn * b.nx[c] + b.fx[c], fn * b.ny[c] + b.fy[c], fn * b.nz[c] + b.fz[c]);
        if (all_direct) {  // (most blocks: only those at a thread's seam hand forces over)
          out.f[i] += f, out.tq[i] += Vec3(b.tix[c], b.tiy[c], b.tiz[c]);
          out.f[j] += -f, out.tq[j] += Vec3(b.tjx[c], b.tjy[c], b.tjz[c]);
        } else {
          out.add(i, f, Vec3(b.tix[c], b.tiy[c], b.tiz[c]));
          out.add(j, -f, Vec3(b.tjx[c], b.tjy[c], b.tjz[c]));
        }
        for (std::size_t q = 0; q < H; ++q) hist[std::size_t{k} * H + q] = b.hist[q][c];
        if (blk.ratio[c] > worst.ratio) worst = {blk.ratio[c], i, j};
        if (record) record->push_back({i, j, Vec3(blk.dx[c], blk.dy[c], blk.dz[c]), f});
      }
    }
    return worst;
  }

  // The geometry of one block, as ContactGeometry in the scalar path. Uniform: every grain has
  // the radius and mass of uniform_, so the loads of pass 2's gather and two divisions per
  // contact are saved; the constants are computed with the same operations as here, so the
  // forces keep their bits.
  template <bool Uniform>
  void block_geometry(PairBlock& blk) const {
    constexpr std::size_t cap = PairBlock::cap;
    auto& b = blk.b;
    [[maybe_unused]] const real r0 = uniform_.r, reff0 = uniform_.r_eff, m0 = uniform_.m, meff0 = uniform_.m_eff;
#pragma omp simd
    for (std::size_t c = 0; c < cap; ++c) {
      const real dx = blk.dx[c], dy = blk.dy[c], dz = blk.dz[c];
      const real ri = Uniform ? r0 : blk.ri[c], rj = Uniform ? r0 : blk.rj[c], radsum = ri + rj;
      const real r = std::sqrt(dx * dx + dy * dy + dz * dz);
      const real nx = dx / r, ny = dy / r, nz = dz / r;
      const real overlap = radsum - r;
      b.nx[c] = nx, b.ny[c] = ny, b.nz[c] = nz;
      b.overlap[c] = overlap;
      if constexpr (Uniform) {
        b.r_eff[c] = reff0;
        b.m_eff[c] = blk.mobile_mass[c] > 0 ? m0 : meff0;
      } else {
        b.r_eff[c] = ri * rj / radsum;
        const real mi = blk.mi[c], mj = blk.mj[c];
        b.m_eff[c] = blk.mobile_mass[c] > 0 ? mi : mi * mj / (mi + mj);
      }
      const real ci = ri - lever_share * overlap, cj = rj - lever_share * overlap;
      b.c_i[c] = ci, b.c_j[c] = cj;
      blk.ratio[c] = overlap / std::min(ri, rj);
      const real vn = blk.vx[c] * nx + blk.vy[c] * ny + blk.vz[c] * nz;
      b.v_n[c] = vn;
      // v_tr = (v_r - v_n n) - (c_i w_i + c_j w_j) x n
      const real sx = ci * blk.wix[c] + cj * blk.wjx[c], sy = ci * blk.wiy[c] + cj * blk.wjy[c],
                 sz = ci * blk.wiz[c] + cj * blk.wjz[c];
      b.vtx[c] = (blk.vx[c] - vn * nx) - (sy * nz - sz * ny);
      b.vty[c] = (blk.vy[c] - vn * ny) - (sz * nx - sx * nz);
      b.vtz[c] = (blk.vz[c] - vn * nz) - (sx * ny - sy * nx);
      b.wx[c] = blk.wix[c] - blk.wjx[c], b.wy[c] = blk.wiy[c] - blk.wjy[c], b.wz[c] = blk.wiz[c] - blk.wjz[c];
      b.fx[c] = b.fy[c] = b.fz[c] = 0;
      b.tix[c] = b.tiy[c] = b.tiz[c] = b.tjx[c] = b.tjy[c] = b.tjz[c] = 0;
    }
  }

  // The grains that can touch a wall before the next rebuild. Since the last rebuild every
  // grain has moved less than kMaxLabSkins skins in the lab frame (needs_rebuild forces a
  // rebuild there), so a grain whose reference position is farther than that from every wall
  // cannot reach one: it is skipped, and its wall history stays zero. Chosen from the reference
  // positions, so any moment between rebuilds is fine (after a restart, after add_wall).
  void choose_wall_candidates() {
    const auto& walls = boundary_.walls();
    const std::size_t nw = walls.size(), nm = s_.n_mobile();
    if constexpr (H > 0) {  // walls added since the last call: move the histories to the new layout
      const std::size_t old_nw = nm > 0 ? wall_hist_.size() / (nm * H) : 0;
      if (old_nw != nw || wall_hist_.size() != nm * old_nw * H) {
        wall_scratch_.assign(nm * nw * H, 0.0);
        if (wall_hist_.size() == nm * old_nw * H)
          for (std::size_t i = 0; i < nm; ++i)
            for (std::size_t k = 0; k < std::min(nw, old_nw); ++k)
              std::copy_n(wall_hist_.begin() + (i * old_nw + k) * H, H, wall_scratch_.begin() + (i * nw + k) * H);
        wall_hist_.swap(wall_scratch_);
      }
    }
    const real reach = (kMaxLabSkins + 1) * opt_.skin;
    wall_cand_.clear();
    for (std::size_t i = 0; i < nm; ++i)
      for (const auto& w : walls)
        if (w.normal_sign * (x_ref_[i][2] - w.z0) < s_.radius[i] + reach) {
          wall_cand_.push_back(static_cast<std::uint32_t>(i));
          break;
        }
    wall_cand_nw_ = nw;
  }

  // Wall contacts of the candidate grains in [i0, i1), worst overlap into w; returns the first
  // grain found beyond a wall and the wall (SIZE_MAX: none).
  std::pair<std::size_t, std::size_t> walls_of(std::size_t i0, std::size_t i1, bool update_history, WorstOverlap& w) {
    const std::size_t nw = boundary_.walls().size();
    std::size_t bad = SIZE_MAX, bad_wall = 0;
    const auto a = std::lower_bound(wall_cand_.begin(), wall_cand_.end(), i0);
    const auto b = std::lower_bound(a, wall_cand_.end(), i1);
    for (auto it = a; it != b; ++it)
      for (std::size_t k = 0; k < nw; ++k)
        if (!wall_contact(*it, k, update_history, w) && *it < bad) bad = *it, bad_wall = k;
    return {bad, bad_wall};
  }

  // What walls_of finds for [i0, i1) as faults, without the forces: the first grain beyond a
  // wall and the wall (SIZE_MAX: none), and the largest wall overlap into w, with the same tests
  // in the same order as wall_contact.
  std::pair<std::size_t, std::size_t> wall_faults_of(std::size_t i0, std::size_t i1, WorstOverlap& w) const {
    const auto& walls = boundary_.walls();
    std::size_t bad = SIZE_MAX, bad_wall = 0;
    const auto a = std::lower_bound(wall_cand_.begin(), wall_cand_.end(), i0);
    const auto b = std::lower_bound(a, wall_cand_.end(), i1);
    for (auto it = a; it != b; ++it)
      for (std::size_t k = 0; k < walls.size(); ++k) {
        const std::size_t i = *it;
        const real dist = walls[k].normal_sign * (s_.x[i][2] - walls[k].z0);
        const real overlap = s_.radius[i] - dist;
        if (dist < 0) {
          if (i < bad) bad = i, bad_wall = k;
        } else if (overlap > 0 && overlap / s_.radius[i] > w.ratio) {
          w = {overlap / s_.radius[i], static_cast<std::uint32_t>(i), UINT32_MAX};
        }
      }
    return {bad, bad_wall};
  }

  [[noreturn]] void fault_through_wall(std::size_t i, std::size_t wall) const {
    throw SimulationFault("grain " + std::to_string(s_.id[i]) + " passed through the wall z = " +
                              detail::format_short(boundary_.walls()[wall].z0) + " m at step " + std::to_string(steps_) +
                              ": " + fault_advice(false),
                          steps_, time_, s_.id[i]);
  }

  // Wall contacts of the candidate grains; grains are independent, so threads split them (the
  // threaded pair region does its own grains' walls itself, see compute_forces).
  void compute_wall_forces(bool update_history) {
    const std::size_t nw = boundary_.walls().size();
    if (nw == 0) return;
    if (wall_cand_nw_ != nw) choose_wall_candidates();
    [[maybe_unused]] const int nthreads = record_ ? 1 : thread_count();  // records are appended in order
    std::size_t through = SIZE_MAX;  // first grain found beyond a wall
    std::size_t through_wall = 0;
#pragma omp parallel num_threads(nthreads) if (nthreads > 1)
    {
      WorstOverlap w = worst_;
      const auto [i0, i1] = grain_range(nthreads);
      const auto [bad, bad_wall] = walls_of(i0, i1, update_history, w);
#pragma omp critical(rheodem_walls)
      {
        if (w.ratio > worst_.ratio || (w.ratio == worst_.ratio && w.i < worst_.i)) worst_ = w;
        if (bad < through) through = bad, through_wall = bad_wall;
      }
    }
    if (through != SIZE_MAX) fault_through_wall(through, through_wall);
  }

  // Contact of grain i with wall w; false when the grain is beyond the wall (a fault).
  bool wall_contact(std::size_t i, std::size_t w, bool update_history, WorstOverlap& worst) {
    const auto& wall = boundary_.walls()[w];
    const std::size_t nw = boundary_.walls().size(), nt = materials_.ntypes();
    const real dist = wall.normal_sign * (s_.x[i][2] - wall.z0);
    const real overlap = s_.radius[i] - dist;
    real* h = wall_hist_.data() + (i * nw + w) * H;
    if (dist < 0) return false;
    if (overlap <= 0) {  // the common case: no division, no contact
      if constexpr (H > 0) std::fill_n(h, H, 0.0);
      return true;
    }
    if (overlap / s_.radius[i] > worst.ratio) worst = {overlap / s_.radius[i], static_cast<std::uint32_t>(i), UINT32_MAX};
    contact::ContactGeometry g = geometry_base(i, update_history);
    g.n = Vec3(0, 0, wall.normal_sign);
    g.overlap = overlap;
    g.r_eff = s_.radius[i];
    g.m_eff = s_.mass[i];
    g.m_j = 0;
    g.r_j = 0;
    g.c_i = s_.radius[i] - lever_share * overlap;
    g.c_j = 0;
    g.is_wall = true;
    const Vec3 vr = s_.v[i];
    g.v_n = vr.dot(g.n);
    g.v_tr = (vr - g.v_n * g.n) - (g.c_i * s_.omega[i]).cross(g.n);
    // LIGGGHTS passes a wall's rolling models w_i scaled by (R - d/2)/(R - d) (its wr for walls
    // is c_i w_i / r with r the centre-wall distance); kept for force-for-force agreement. cdt
    // only uses the direction; epsd sees a relative difference of order overlap/(2R).
    g.omega_rel = (g.c_i / dist) * s_.omega[i];
    const std::size_t tp = s_.type[i] * nt + wall.type;
    const contact::NormalForce nf = law_.normal(law_params_[tp], g);
    contact::PairForce pf;
    friction_.apply(fric_params_[tp], g, nf, std::span<real>(h, H), pf);
    const Vec3 f = nf.fn * g.n + pf.force;
    s_.force[i] += f;
    s_.torque[i] += pf.torque_i;
    if (record_) contacts_.push_back({static_cast<std::uint32_t>(i), UINT32_MAX, dist * g.n, f});
    return true;
  }

  ParticleStore s_;
  MaterialTable materials_;
  Bnd boundary_;
  SimulatorOptions opt_;
  Law law_;
  Friction friction_;
  Integ integrator_;
  std::vector<typename Law::Params> law_params_;
  std::vector<typename Friction::Params> fric_params_;
  neighbor::CellGrid grid_;
  neighbor::VerletList<H> list_;
  std::vector<Vec3> x_ref_, disp_;  // positions at the last rebuild, displacements since
  // What one thread of the check's region finds about its grains (each on its own lines).
  struct alignas(threads::kFalseSharingSpan) CheckScratch {
    std::vector<neighbor::DisplacementCheck::FixedSum, threads::LineAllocator<neighbor::DisplacementCheck::FixedSum>> v;  // sums of disp_ per node of disp_check_
    bool rebuild = false, non_finite = false;  // a grain beyond skin/2 in the lab frame; a non-finite displacement
    real worst = 0;                            // the largest squared displacement, of grain worst_i
    std::size_t worst_i = 0;
    real deviation2 = 0;                       // the relative rule's largest squared deviation
  };
  std::vector<CheckScratch> check_scratch_;  // per thread of the check's region
  bool sums_with_scan_ = false;              // the next check takes the node sums in its scan (check_grains)
  threads::SpinBarrier region_barrier_;               // the threads' barrier inside the check's region
  threads::SpinFlags pair_done_;                      // per thread of the force region: its pair pass is done
  std::uint64_t region_epoch_ = 0;           // force regions so far (pair_done_'s epoch)
  std::vector<Vec3> v_saved_, omega_saved_;  // velocities before a kick that may have to be undone (compute_forces)
  neighbor::DisplacementCheck disp_check_;
  std::array<Vec3, 27> image_shift_{};  // per image code of the neighbour list
  std::vector<ThreadScratch> scratch_;  // per thread of the pair loop
  std::vector<std::uint32_t> perm_, count_, index_of_id_;
  std::vector<real> wall_hist_, wall_scratch_;
  std::vector<std::uint32_t> wall_cand_;  // mobile grains that can reach a wall before the next rebuild
  std::size_t wall_cand_nw_ = SIZE_MAX;   // wall count wall_cand_ was chosen for (SIZE_MAX: choose again)
  std::vector<ContactRecord> contacts_;
  threads::OwnerSplit split_;           // which thread owns which grains in the pair region
  UniformGrains uniform_;             // set at each rebuild (find_uniform)
  std::uint64_t pair_epoch_ = 0;        // changes with the list and with the split (CompactPairs::epoch)
  WorstOverlap worst_;
  PhaseTimes times_;
  real time_ = 0;
  std::uint64_t steps_ = 0, rebuilds_ = 0, steps_at_setup_ = 0;
  real list_range_ = 0;                 // 2 R_max + skin of the last list build (the rebuild check's)
  bool set_up_ = false, force_rebuild_ = false, record_ = false;
};

}  // namespace rheodem
