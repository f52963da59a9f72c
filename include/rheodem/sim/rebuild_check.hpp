#pragma once
// RebuildCheck: whether the neighbour list must be rebuilt before this step's forces, decided
// by the threads of a parallel region together (or by one caller). Each thread takes the
// displacements of its own grains since the last rebuild; the lab-frame rule ("a grain moved
// more than skin/2") decides, unless it fires and the relative rule may apply: then the
// displacements relative to the local mean flow decide (neighbor/displacement_check.hpp).
// Every thread reaches the same findings, in the same bits for any number of threads.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <vector>

#include "rheodem/core/config.hpp"
#include "rheodem/neighbor/displacement_check.hpp"
#include "rheodem/particles/particle_store.hpp"
#include "rheodem/sim/phase_times.hpp"
#include "rheodem/threads/cache_line.hpp"
#include "rheodem/threads/spin_barrier.hpp"

namespace rheodem {

class RebuildCheck {
 public:
  // Beyond this many skins in the lab frame a rebuild is forced even under the relative rule
  // (keeps the periodic wrap regular); so no grain moves farther than that between rebuilds.
  static constexpr real kMaxLabSkins = 20;

  // The rules of one check: the list's skin, whether the relative rule may apply, whether a
  // rebuild was asked for (positions edited: no fault for a large jump then), and whether frozen
  // grains move (a rigid group, sim/rigid_group.hpp: thread 0 then takes their displacements too).
  struct Rules {
    real skin = 0;
    bool relative = true;
    bool forced = false;
    bool frozen_move = false;
    real limit2() const { return 0.25 * skin * skin; }
  };
  // What the check found; every thread of the check's region reaches the same findings.
  struct Findings {
    bool rebuild = false, non_finite = false, relative = false;  // lab rule; a NaN; the relative rule applies
    real worst = 0;                                               // largest squared displacement
    std::size_t worst_i = 0;                                      // and its grain
  };

  // After a list build of interaction range `range`: the reference positions are the current
  // ones (copy_reference, split over `threads`), then the relative rule's slabs (reset_nodes).
  void copy_reference(const ParticleStore& s, [[maybe_unused]] int threads) {
    x_ref_.resize(s.size());
    const std::size_t n = s.size();
#pragma omp parallel for num_threads(threads) if (threads > 1) schedule(static)
    for (std::size_t i = 0; i < n; ++i) x_ref_[i] = s.x[i];
  }
  void reset_nodes(real range) {
    range_ = range;
    disp_check_.reset(x_ref_, range_);
  }
  // Positions at the last rebuild (for checkpoints; call reset_nodes after replacing them).
  std::vector<Vec3>& reference() { return x_ref_; }
  const std::vector<Vec3>& reference() const { return x_ref_; }
  real range() const { return range_; }

  // Before a region that runs scan, with nthreads threads, over n grains.
  void prepare(std::size_t n, int nthreads) {
    disp_.resize(n, Vec3::Zero());  // frozen grains keep d = 0 unless they move (Rules::frozen_move)
    scratch_.resize(static_cast<std::size_t>(nthreads));
  }

  // Thread t of the nt threads of a parallel region (or the caller alone: 0 of 1), over its
  // mobile grains [i0, i1): their displacements, and the findings of all threads; when the
  // relative rule applies, also the largest deviation of its grains (largest_deviation2()).
  // times (several threads): the thread's time since `start` is added to check_grains, its
  // waits at the barrier to check_wait.
  Findings scan(std::size_t t, std::size_t nt, std::size_t i0, std::size_t i1, const ParticleStore& s, const Rules& rules,
                PhaseTimes* times, double start) {
    const std::size_t n = s.size(), nm = s.n_mobile(), nodes = disp_check_.node_count();
    const real lim2 = rules.limit2();
    // This thread's share of the per-node sums of d, which the relative rule needs. It applies
    // once the lab rule has fired, and then at every check until the rebuild: the sums are
    // taken in this pass when the last check's lab rule fired (one pass over the grains less),
    // and otherwise in a pass of their own should it fire now (once per rebuild). Integer sums:
    // the same bits either way.
    Scratch& mine = scratch_[t];
    auto& sums = mine.v;
    sums.assign(nodes, neighbor::DisplacementCheck::FixedSum{});
    const bool sum_in_pass = sums_with_scan_;
    bool rb = false, nf = false;
    real w = 0;
    std::size_t wi = 0;
    // raw pointers: the stores of d would otherwise make the compiler reload every array's
    // address at every grain
    const Vec3* const x = s.x.data();
    const Vec3* const x_ref = x_ref_.data();
    Vec3* const disp = disp_.data();
    const std::uint32_t* const home = disp_check_.homes();
    const real inv_q = disp_check_.inv_quantum();
    auto pass = [&]<bool kSums>(std::size_t a, std::size_t b) {
      for (std::size_t i = a; i < b; ++i) {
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
    const bool frozen_here = rules.frozen_move && t == 0;  // the moving frozen grains: thread 0's
    if (sum_in_pass) {
      pass.template operator()<true>(i0, i1);
      if (frozen_here) pass.template operator()<true>(nm, n);
    } else {
      pass.template operator()<false>(i0, i1);
      if (frozen_here) pass.template operator()<false>(nm, n);
    }
    mine.rebuild = rb, mine.non_finite = nf, mine.worst = w, mine.worst_i = wi, mine.deviation2 = 0;
    auto wait_all = [&] {
      const double w0 = times ? now_s() : 0;
      barrier_.wait(nt);
      if (times) times->check_wait[t] += now_s() - w0;
    };
    if (times) times->check_grains[t] += now_s() - start;
    if (nt > 1) wait_all();
    // every thread reduces the threads' findings in thread order, so all reach the same
    // decision without another barrier
    Findings f;
    for (std::size_t u = 0; u < nt; ++u) {
      const Scratch& o = scratch_[u];
      f.rebuild |= o.rebuild, f.non_finite |= o.non_finite;
      if (o.worst > f.worst) f.worst = o.worst, f.worst_i = o.worst_i;  // the lowest thread's on a tie
    }
    f.relative = relative_needed(f, rules);
    if (f.relative) {
      if (!sum_in_pass) {  // the lab rule fired first at this check: the sums now
        for (std::size_t i = i0; i < i1; ++i) neighbor::DisplacementCheck::accumulate(sums[home[i]], disp[i], inv_q);
        if (frozen_here)
          for (std::size_t i = nm; i < n; ++i) neighbor::DisplacementCheck::accumulate(sums[home[i]], disp[i], inv_q);
        if (nt > 1) wait_all();
      }
      if (t == 0) {
        auto& u = disp_check_.node_sums();  // the threads' shares (integers: any order gives the same sum)
        u.assign(nodes, neighbor::DisplacementCheck::FixedSum{});
        for (std::size_t p = 0; p < nt; ++p)
          for (std::size_t q = 0; q < nodes; ++q)
            for (int k = 0; k < 3; ++k) u[q][k] += scratch_[p].v[q][k];
        disp_check_.nodes_from_sums();
      }
      if (nt > 1) wait_all();
      real e = disp_check_.max_deviation2(disp_, i0, i1);
      if (t == 0) e = std::max(e, disp_check_.max_deviation2(disp_, nm, n));  // the frozen grains (d = 0 unless they move)
      mine.deviation2 = e;
    }
    return f;
  }
  // The threads' barrier inside the check's region (a caller that needs every thread's
  // deviation written waits on it before largest_deviation2()).
  void wait_for_all(std::size_t nt) { barrier_.wait(nt); }
  // The largest deviation the threads found (0 unless the relative rule applied); read after
  // every thread's scan.
  real largest_deviation2() const {
    real e2 = 0;
    for (const Scratch& c : scratch_) e2 = std::max(e2, c.deviation2);
    return e2;
  }

  // Whether the findings are a fault: a NaN, or a grain that moved absurdly far in one step
  // (50 skins; not when a rebuild was asked for, after positions were edited). Before this step
  // every grain had moved less than kMaxLabSkins skins since the last rebuild.
  static bool is_fault(const Findings& f, const Rules& rules) {
    return f.non_finite || (!rules.forced && diverged(f.worst, rules.limit2()));
  }
  // Whether the findings ask for a rebuild, without changing anything (any thread may ask).
  bool wants_rebuild(const Findings& f, real e2, const Rules& rules) const {
    if (!f.relative) return rules.forced || f.rebuild;
    return disp_check_.margin_of(e2, rules.skin, range_) > 0;
  }
  // After a check that found no fault: whether to rebuild (and what the next check sums).
  bool conclude(const Findings& f, real e2, const Rules& rules) {
    const bool rebuild = f.relative ? disp_check_.margin_from_deviation(e2, rules.skin, range_) > 0 : rules.forced || f.rebuild;
    sums_with_scan_ = f.rebuild && !rebuild;  // the lab rule keeps firing until the rebuild (scan)
    return rebuild;
  }

  std::size_t memory_bytes() const {
    std::size_t b = disp_check_.memory_bytes() + detail::capacity_bytes(x_ref_, disp_);
    for (const auto& p : scratch_) b += detail::capacity_bytes(p.v);
    return b;
  }

 private:
  // What one thread of the check's region finds about its grains (each on its own lines).
  struct alignas(threads::kFalseSharingSpan) Scratch {
    std::vector<neighbor::DisplacementCheck::FixedSum, threads::LineAllocator<neighbor::DisplacementCheck::FixedSum>> v;  // sums of disp_ per node
    bool rebuild = false, non_finite = false;  // a grain beyond skin/2 in the lab frame; a non-finite displacement
    real worst = 0;                            // the largest squared displacement, of grain worst_i
    std::size_t worst_i = 0;
    real deviation2 = 0;                       // the relative rule's largest squared deviation
  };

  static bool diverged(real worst, real lim2) { return worst > 1e4 * lim2 + 1e-30; }
  // Whether the relative rule decides; otherwise (unless it is a fault) the check rebuilds when
  // asked to or when the lab-frame rule says so.
  static bool relative_needed(const Findings& f, const Rules& rules) {
    if (f.non_finite || rules.forced || diverged(f.worst, rules.limit2())) return false;  // a fault, or asked to
    if (!rules.relative || !f.rebuild) return false;  // lab rule only; nobody moved skin/2 in the lab frame
    // far beyond the skin in the lab frame: rebuild (keeps the periodic wrap regular)
    return !(f.worst > kMaxLabSkins * kMaxLabSkins * rules.skin * rules.skin);
  }
  static double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

  std::vector<Vec3> x_ref_, disp_;  // positions at the last rebuild, displacements since
  std::vector<Scratch> scratch_;    // per thread of the check's region
  bool sums_with_scan_ = false;     // the next check takes the node sums in its pass (scan)
  neighbor::DisplacementCheck disp_check_;
  threads::SpinBarrier barrier_;
  real range_ = 0;                  // 2 R_max + skin of the last list build
};

}  // namespace rheodem
