#pragma once
// The simulator's forces on several threads (members of Simulator, sim/simulator.hpp, which
// includes this file after the class). One parallel region per step: each thread runs this
// step's rebuild check with the first half step on its own grains (when the caller asks), then
// the pair pass over its owner range (threads/owner_split.hpp), handing forces on other threads'
// grains over as records (threads/force_records.hpp), then its grains' records, walls, gravity
// and last half step. A thread waits only for the threads whose records it needs
// (threads/spin_barrier.hpp: SpinFlags). Every grain's contributions are added in the order one
// thread adds them, so runs are bit-identical for any number of threads and any split.
#ifdef RHEODEM_HAVE_OPENMP
#include <algorithm>
#include <cstddef>
#include <tuple>

#include "rheodem/sim/simulator.hpp"  // (which includes this file after the class)

namespace rheodem {

// The force computation on several threads (compute_forces, sim/simulator.hpp).
template <contact::ContactLaw Law, contact::FrictionModel Friction, boundary::Boundary Bnd, integrate::Integrator Integ>
auto Simulator<Law, Friction, Bnd, Integ>::threaded_forces(bool update_history, bool kick, bool* check) -> RegionOutcome {
  const std::size_t n = s_.size(), nm = s_.n_mobile();
  const int nthreads = thread_count();
  const auto T = static_cast<std::size_t>(nthreads);
  RegionPlan plan;
  plan.T = T;
  plan.update_history = update_history;
  bool walls_later = false;
  if constexpr (boundary::HasWalls<Bnd>) {
    plan.walls_here = !record_ && !boundary_.walls().empty();
    walls_later = record_ && !boundary_.walls().empty();
    if (plan.walls_here && walls_.due(boundary_.walls().size())) choose_wall_candidates();
  }
  // gravity after the walls, as with one thread
  plan.body_here = boundary::HasRangeBodyForces<Bnd> && !walls_later;
  plan.kick = kick && integrate::RangeIntegrator<Integ> && plan.body_here;  // after the walls and gravity
  if (split_.due(T)) split_threads(T);
  split_.count_region();
  plan.epoch = ++region_epoch_;
  const RebuildCheck::Rules rules = check_rules();
  RebuildCheck::Findings found;
  real found_e2 = 0;
  double drift_time = 0, check_time = 0;
  bool forces_skipped = false;
  if (check) check_.prepare(n, nthreads);
  const double fork_time = now_s();
#pragma omp parallel num_threads(nthreads)
  {
    const std::size_t t = threads::thread_index();
    double start = fork_time;
    bool go = true;
    if (check) {
      const RebuildCheck::Findings f = check_grains(t, T, true, rules, drift_time);
      real e2 = 0;
      if (f.relative) {
        check_.wait_for_all(T);  // every thread's deviation is written
        e2 = check_.largest_deviation2();
      }
      go = !RebuildCheck::is_fault(f, rules) && !check_.wants_rebuild(f, e2, rules);  // the same for every thread
      start = now_s();
      if (t == 0) found = f, found_e2 = e2, forces_skipped = !go, check_time = start - fork_time;
    }
    if (go) force_phase(t, start, plan);
  }
  if (check) {
    if (opt_.time_phases) {  // the check's time and its half step as needs_rebuild counts them (step() times this call as forces)
      times_.integrate += drift_time;
      times_.rebuild_check += check_time - drift_time;
      times_.forces -= check_time;
    }
    *check = conclude_check(found, found_e2, rules);  // throws a fault; false when the forces were computed
    if (forces_skipped) return {.skipped = true};
  }
  if (opt_.time_phases) {
    const double joined = now_s();
    for (std::size_t t = 0; t < T && t < PhaseTimes::kMaxThreads; ++t) times_.grain_wait[t] += joined - scratch_[t].end_time;
  }
  if (opt_.time_phases) times_.integrate += scratch_[0].kick_time, times_.forces -= scratch_[0].kick_time;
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
  const RegionOutcome done{.kicked = plan.kick && !pair_region_fault(), .walls = plan.walls_here, .body = plan.body_here};
  if (record_)
    for (const auto& ts : scratch_) contacts_.insert(contacts_.end(), ts.records.begin(), ts.records.end());
  for (const auto& ts : scratch_)
    if (ts.worst.ratio > worst_.ratio) worst_ = ts.worst;
  if (plan.walls_here)
    for (const auto& ts : scratch_)  // the lowest such grain: the one threads are ordered by
      if (ts.beyond_wall != SIZE_MAX) fault_through_wall(ts.beyond_wall, ts.which_wall);
  return done;
}

// Thread t's part of the force region, from `start` (its time since then counts as its pair
// pass for the split): its pair pass, then the per-grain phases of its grains (records, walls,
// gravity, last half step).
template <contact::ContactLaw Law, contact::FrictionModel Friction, boundary::Boundary Bnd, integrate::Integrator Integ>
void Simulator<Law, Friction, Bnd, Integ>::force_phase(const std::size_t t, const double start, const RegionPlan& plan) {
  const std::size_t n = s_.size(), nm = s_.n_mobile();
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
  ts.beyond_wall = SIZE_MAX;  // set by the wall faults below, if the walls are done here
  const bool timing = opt_.time_phases && t < PhaseTimes::kMaxThreads;
  const double t0 = timing ? now_s() : 0;
  const std::size_t m = pairs_.gather(g0, g1, ts.cp, s_, list_, pair_epoch_);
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
  ts.worst = pairs_.forces(ts.cp, 0, m, plan.update_history, s_, list_, model_, out, record_ ? &ts.records : nullptr, ts.blk);
  // my grains' wall faults and overlaps now, so that after the barrier every thread knows
  // whether any found a fault (the kick below needs no second barrier); the wall forces
  // come after the records, in one thread's order
  if constexpr (boundary::HasWalls<Bnd>)
    if (plan.walls_here) std::tie(ts.beyond_wall, ts.which_wall) = walls_.faults(g0, g1, boundary_.walls(), s_, ts.worst);
  const double t2 = now_s();
  if (timing) times_.gather[t] += t1 - t0, times_.contacts[t] += t2 - t1;
  pair_done_.arrive(t, plan.epoch);  // my forces, records and faults are written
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
    for (std::size_t u = 0; u < plan.T; ++u)
      if (!pair_done_.arrived(u, plan.epoch)) return false;
    return true;
  };
  auto finish = [&](std::size_t a, std::size_t b) {  // walls, gravity, kick of [a, b)
    if (a >= b) return;
    // walls after the records, in one thread's order; their faults and overlaps are in ts already (walls_.faults)
    if constexpr (boundary::HasWalls<Bnd>)
      if (plan.walls_here) {
        WorstOverlap seen = ts.worst;
        walls_.add_forces(a, b, boundary_.walls(), s_, model_, opt_.dt, plan.update_history, seen, nullptr);
      }
    // gravity here, not in a serial loop that would pull every thread's force lines into one cache
    if constexpr (boundary::HasRangeBodyForces<Bnd>)
      if (plan.body_here) boundary_.add_body_forces(s_, time_, a, b);
    if constexpr (integrate::RangeIntegrator<Integ>)
      if (plan.kick) {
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
        if (opt_.time_phases && t == 0) ts.kick_time += now_s() - t5;
      }
  };
  ts.saved0 = SIZE_MAX, ts.saved1 = 0, ts.kick_time = 0;
  finish(late0, g1);
  const double t3 = now_s();
  double t4 = t3;
  if (late0 > g0) {
    // the grains that get records: wait for the threads that send them (and, for their
    // kick, for every thread's faults)
    for (std::size_t u = 0; u < plan.T; ++u)
      if (u != t) pair_done_.wait(u, plan.epoch);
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
}

}  // namespace rheodem
#endif
