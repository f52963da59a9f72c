#pragma once
// OwnerSplit: which thread owns which mobile grains in the pair region. Each thread takes a
// contiguous range of rows of the neighbour list (its own grains' pairs), integrates and checks
// those grains, and hands forces on other threads' grains over as records (force_records.hpp).
// The split also marks the grains that get records from a lower thread, so that every grain
// sums its contributions in the order one thread would (results are the same bits for any
// split), and measures how fast each thread went, so that the next split follows the cores.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "rheodem/core/config.hpp"
#include "rheodem/core/vec.hpp"
#include "rheodem/threads/cache_line.hpp"

namespace rheodem::threads {

class OwnerSplit {
 public:
  // One thread's part of the split (each on cache lines of its own: its thread writes it in the
  // region).
  struct alignas(kFalseSharingSpan) Part {
    // measured since the split (what the next split balances)
    double busy = 0;                      // seconds of pair passes (from the region's start)
    double early_busy = 0, late_busy = 0; // and of the per-grain phases before and after the wait for records
    std::size_t work = 0;                 // listed pairs done in that time
    // chosen by the split
    std::size_t late0 = 0;                // own grains from here on get no records
    std::size_t direct_lo = 0, direct_hi = 0;  // rows whose forces all go straight into the store
    std::vector<std::uint32_t> sum_grains;     // other threads' grains whose first records are mine, summed
    std::vector<Vec3> sum_f, sum_tq;           // those sums (ForceScatter::add), per slot
  };

  static constexpr std::uint64_t kResplitSteps = 64;  // between rebuilds too: a static packing rarely rebuilds

  // The list changed (rebuild, restart): split again before the next pair region.
  void invalidate() { stale_ = true; }
  // Whether the next pair region of T threads must split first.
  bool due(std::size_t T) const { return stale_ || bounds_.size() != T + 1 || steps_since_ >= kResplitSteps; }
  // A pair region ran on this split.
  void count_region() { ++steps_since_; }
  // Thread t's mobile grains in a region of nt threads: its owner range, or equal shares before
  // the first split.
  std::pair<std::size_t, std::size_t> range(std::size_t t, std::size_t nt, std::size_t nm) const {
    if (bounds_.size() == nt + 1 && bounds_[nt] == nm) return {bounds_[t], bounds_[t + 1]};
    return {nm * t / nt, nm * (t + 1) / nt};
  }
  std::span<const std::size_t> bounds() const { return bounds_; }
  const std::uint8_t* receives() const { return receives_.data(); }
  const std::uint32_t* sum_slots() const { return sum_slot_.data(); }
  Part& part(std::size_t t) { return parts_[t]; }
  const Part& part(std::size_t t) const { return parts_[t]; }

  // Splits the nm mobile grains (n with the frozen ones) of a neighbour list of rows `offset`
  // and partners `partner` over T threads: contiguous ranges whose listed pairs are in
  // proportion to each thread's speed, measured as listed pairs per second of its part of the
  // force region since the last split (equal pair counts at first, or without balance).
  // A thread's part: its pair pass (from the region's start), then its per-grain phases; but
  // the next thread can do its grains that get records only after this one's pair pass, so
  // this one's part lasts at least its pair pass plus those grains' phases on the next thread
  // (the thread then waits at the region's end). Balanced so, the next thread has its records
  // when it needs them and both end together where they can.
  // The two cores of a small machine can differ by tens of percent, and differently from minute
  // to minute; the forces do not depend on the split, so the split may follow the clock.
  // Returns whether the ranges changed.
  bool choose(std::size_t T, std::size_t nm, std::size_t n, std::span<const std::uint32_t> offset,
              const std::uint32_t* partner, bool balance) {
    parts_.resize(T);
    if (share_.size() != T) share_.assign(T, 1.0 / static_cast<real>(T));
    if (balance) {
      auto part_time = [&](std::size_t t) {
        const Part& p = parts_[t];
        const double mine = p.early_busy + p.late_busy;
        return p.busy + (t + 1 < T ? std::max(mine, parts_[t + 1].late_busy) : mine);
      };
      auto speed = [&](std::size_t t) { return static_cast<real>(parts_[t].work) / part_time(t); };
      real total = 0;
      bool measured = true;
      for (std::size_t t = 0; t < T; ++t) {
        measured = measured && parts_[t].busy > 0 && parts_[t].work > 0;
        if (measured) total += speed(t);
      }
      if (measured && total > 0) {
        real sum = 0;
        for (std::size_t t = 0; t < T; ++t) {  // halfway to the measured optimum: timings are noisy
          share_[t] = std::max(0.5 * share_[t] + 0.5 * speed(t) / total, 0.25 / static_cast<real>(T));
          sum += share_[t];
        }
        for (auto& sh : share_) sh /= sum;
      }
    } else {
      std::fill(share_.begin(), share_.end(), 1.0 / static_cast<real>(T));
    }
    for (auto& p : parts_) p.busy = 0, p.early_busy = 0, p.late_busy = 0, p.work = 0;
    std::vector<std::size_t>& next = next_bounds_;
    next.assign(T + 1, nm);
    next[0] = 0;
    const std::size_t pairs = offset[nm];
    real cum = 0;
    for (std::size_t t = 1; t < T; ++t) {
      cum += share_[t - 1];
      const auto target = static_cast<std::uint32_t>(std::min<real>(static_cast<real>(pairs) * cum, static_cast<real>(pairs)));
      next[t] = std::max(next[t - 1], static_cast<std::size_t>(std::lower_bound(offset.begin(), offset.begin() + static_cast<std::ptrdiff_t>(nm), target) -
                                                              offset.begin()));
    }
    steps_since_ = 0;
    // Between rebuilds, a bound that would move by only a few rows stays: a new split costs the
    // scans below and a full gather of the pairs in the next pass, for a few rows' balance.
    if (!stale_ && bounds_.size() == T + 1 && bounds_[T] == nm) {
      const std::size_t tol = std::max<std::size_t>(16, nm / 512);
      bool same = true;
      for (std::size_t t = 1; t < T && same; ++t) same = (next[t] > bounds_[t] ? next[t] - bounds_[t] : bounds_[t] - next[t]) <= tol;
      if (same) return false;
    }
    bounds_.swap(next);
    mark_receivers(T, nm, offset, partner);
    find_direct_rows(T, nm, n, offset, partner);
    stale_ = false;
    return true;
  }

  std::size_t memory_bytes() const {
    std::size_t b = rheodem::detail::capacity_bytes(bounds_, next_bounds_, share_, receives_, sum_slot_);
    b += parts_.capacity() * sizeof(Part);
    for (const auto& p : parts_) b += rheodem::detail::capacity_bytes(p.sum_grains, p.sum_f, p.sum_tq);
    return b;
  }

 private:
  // A mobile grain listed in a lower thread's row gets records from it: receives_ holds the
  // first (lowest) such thread + 1, whose records on it are summed (ForceScatter::add; 255: none
  // summed, with 255 threads or more).
  void mark_receivers(std::size_t T, std::size_t nm, std::span<const std::uint32_t> offset, const std::uint32_t* partner) {
    receives_.assign(nm, 0);
    for (std::size_t u = 0; u + 1 < T; ++u) {
      const std::size_t end = bounds_[u + 1];
      const auto mark = static_cast<std::uint8_t>(std::min<std::size_t>(u + 1, 255));
      for (std::uint32_t k = offset[bounds_[u]]; k < offset[end]; ++k)
        if (partner[k] >= end && partner[k] < nm && receives_[partner[k]] == 0) receives_[partner[k]] = mark;
    }
    sum_slot_.resize(nm);
    for (auto& p : parts_) p.sum_grains.clear();
    for (std::size_t j = 0; j < nm; ++j)
      if (receives_[j] != 0 && receives_[j] != 255) {
        auto& mine = parts_[receives_[j] - 1u].sum_grains;
        sum_slot_[j] = static_cast<std::uint32_t>(mine.size());
        mine.push_back(static_cast<std::uint32_t>(j));
      }
    for (auto& p : parts_) p.sum_f.resize(p.sum_grains.size()), p.sum_tq.resize(p.sum_grains.size());
    for (std::size_t t = 0; t < T; ++t) {  // past the last grain that gets records
      std::size_t late0 = bounds_[t];
      for (std::size_t i = bounds_[t]; i < bounds_[t + 1]; ++i)
        if (receives_[i]) late0 = i + 1;
      parts_[t].late0 = late0;
    }
  }
  // Per thread, the longest run of rows whose grain and partners are all its own, none getting
  // records: their blocks of contacts scatter without a test per force. Thread 0 also owns the
  // frozen grains.
  void find_direct_rows(std::size_t T, std::size_t nm, std::size_t n, std::span<const std::uint32_t> offset,
                        const std::uint32_t* partner) {
    for (std::size_t t = 0; t < T; ++t) {
      const std::size_t g0 = bounds_[t], g1 = bounds_[t + 1], frozen0 = t == 0 ? nm : n;
      auto direct = [&](std::size_t g) {
        const bool own = (g >= g0 && g < g1) || g >= frozen0;
        return own && !(t > 0 && receives_[g]);
      };
      std::size_t best_lo = g0, best_hi = g0, lo = g0;
      for (std::size_t r = g0; r < g1; ++r) {
        bool ok = direct(r);
        for (std::uint32_t k = offset[r]; ok && k < offset[r + 1]; ++k) ok = direct(partner[k]);
        if (!ok) lo = r + 1;
        else if (r + 1 - lo > best_hi - best_lo) best_lo = lo, best_hi = r + 1;
      }
      parts_[t].direct_lo = best_lo, parts_[t].direct_hi = best_hi;
    }
  }

  std::vector<std::size_t> bounds_;       // owner ranges: thread t owns [bounds_[t], bounds_[t + 1])
  std::vector<std::size_t> next_bounds_;  // choose's scratch
  std::vector<real> share_;               // each thread's share of the listed pairs
  std::vector<std::uint8_t> receives_;    // per mobile grain: gets records from a lower thread (the first one + 1)
  std::vector<std::uint32_t> sum_slot_;   // per mobile grain that gets records: its slot in the first sender's sums
  std::vector<Part> parts_;
  bool stale_ = true;                     // the list changed since the split
  std::uint64_t steps_since_ = 0;
};

}  // namespace rheodem::threads
