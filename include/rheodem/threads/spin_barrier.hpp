#pragma once
// Waiting by spinning, then sleeping, for the threads of one parallel region: a barrier
// (SpinBarrier), and per-thread flags by which a thread says it has passed a point and another
// waits only for the threads it needs (SpinFlags).
// libgomp's barrier makes a futex system call at every passage whether or not a thread sleeps
// (about 1 us each on this project's virtual machine, docs/performance.md), which is several
// percent of a two-thread step; these cost a few cache-line transfers when the threads are on
// their own cores. A team larger than the cores sleeps in the kernel after a short spin
// (spin_then_wait), so that the thread it waits for gets the core.
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <thread>
#include <vector>

#include "rheodem/threads/cache_line.hpp"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace rheodem::threads {

namespace detail {
inline void spin_pause() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}
// 2^14 pauses took 310-330 us on this project's EPYC (about 20 ns each): about one 2-thread step
// of the 9167-grain flow, longer than a balanced step's waits, short next to a time slice
inline constexpr std::size_t kSpinsBeforeYield = std::size_t{1} << 14;
inline constexpr std::size_t kMinSpins = 64;  // about 1.3 us
// The cores this process may run on (its affinity mask), read once.
inline std::size_t usable_cores() {
  static const std::size_t n = [] {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) != 0) return std::max(1u, std::thread::hardware_concurrency());
    return static_cast<unsigned>(std::max(1, CPU_COUNT(&set)));
  }();
  return n;
}
// The pauses a thread of a team larger than the cores spins before it sleeps. It adapts to how
// this thread's waits end: one that outlasts it (the awaited thread is off its core) shrinks it
// fourfold, one that ends within it doubles it, up to kSpinsBeforeYield.
inline std::size_t& spin_budget() {
  thread_local std::size_t budget = kSpinsBeforeYield;
  return budget;
}
// Returns once done() is true. `word` is the atomic whose change makes done() true; whoever
// changes it calls notify_all() on it after the change.
// A team no larger than the cores spins, then yields at each further check: each thread has a
// core, and a sleeping one wakes late (tens of us on a virtual machine), and, on a core shared
// with another program, gives that program its time slice. Measured beside a busy process, this
// kept 2 threads twice as fast as sleeping (docs/performance.md).
// A team larger than the cores sleeps in the kernel (std::atomic::wait, a futex) after its
// adaptive spin, so that the thread it waits for gets the core: spinning or yielding there holds
// the cores the others need. The sleep rechecks done() against the value of `word` read
// before it, so a change in between is never missed.
template <class Word, class Done>
void spin_then_wait(const std::atomic<Word>& word, std::size_t team, Done&& done) {
  if (team <= usable_cores()) {
    for (std::size_t spins = 0; !done(); ++spins) {
      if (spins < kSpinsBeforeYield)
        spin_pause();
      else
        std::this_thread::yield();
    }
    return;
  }
  std::size_t& budget = spin_budget();
  for (std::size_t spins = 0; spins < budget; ++spins) {
    if (done()) {
      budget = std::min(kSpinsBeforeYield, 2 * budget);
      return;
    }
    spin_pause();
  }
  budget = std::max(kMinSpins, budget / 4);
  for (;;) {
    const Word seen = word.load(std::memory_order_acquire);
    if (done()) return;
    word.wait(seen, std::memory_order_acquire);
  }
}
}  // namespace detail

using detail::usable_cores;  // the cores this process may run on

class SpinBarrier {
 public:
  SpinBarrier() = default;
  // A copy is a new barrier (no thread waits in it): a barrier's state lives within one region.
  SpinBarrier(const SpinBarrier&) noexcept {}
  SpinBarrier& operator=(const SpinBarrier&) noexcept { return *this; }
  // Blocks until `threads` threads (the same number at every call of one passage) have called it.
  // Everything a thread wrote before its call is visible to every thread after theirs.
  void wait(std::size_t threads) {
    const unsigned gen = generation_.load(std::memory_order_relaxed);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) + 1 == threads) {
      arrived_.store(0, std::memory_order_relaxed);  // before the release: the next passage starts at 0
      // seq_cst: notify_all skips the wake unless it sees a sleeper, and a release store may
      // still sit in the store buffer when it looks (a lost wake-up)
      generation_.store(gen + 1, std::memory_order_seq_cst);
      generation_.notify_all();  // (no system call unless a thread sleeps)
      return;
    }
    auto released = [&] { return generation_.load(std::memory_order_acquire) != gen; };
    detail::spin_then_wait(generation_, threads, released);
  }

 private:
  alignas(kFalseSharingSpan) std::atomic<std::size_t> arrived_{0};
  alignas(kFalseSharingSpan) std::atomic<unsigned> generation_{0};  // (the class's alignment pads its last line)
};

// One flag per thread, each on its own cache lines. In the region of a given epoch (a number the
// caller raises before each region), thread t calls arrive(t, epoch) once it has written what
// the others may need; wait(u, epoch) returns once thread u has arrived, and everything u wrote
// before arriving is then visible. Epochs only grow, so no reset between regions is needed.
class SpinFlags {
 public:
  // Not while a region uses the flags. New flags start at epoch 0 (not arrived for epoch 1 on).
  void resize(std::size_t threads) { flags_.resize(threads); }
  void arrive(std::size_t t, std::uint64_t epoch) {
    flags_[t].epoch.store(epoch, std::memory_order_seq_cst);  // (as in SpinBarrier: no lost wake-up)
    flags_[t].epoch.notify_all();  // (no system call unless a thread sleeps)
  }
  bool arrived(std::size_t u, std::uint64_t epoch) const {
    return flags_[u].epoch.load(std::memory_order_acquire) >= epoch;
  }
  void wait(std::size_t u, std::uint64_t epoch) const {
    detail::spin_then_wait(flags_[u].epoch, flags_.size(), [&] { return arrived(u, epoch); });
  }

 private:
  struct alignas(kFalseSharingSpan) Flag {
    std::atomic<std::uint64_t> epoch{0};
    Flag() = default;
    Flag(const Flag& o) noexcept : epoch(o.epoch.load(std::memory_order_relaxed)) {}  // (copied between regions)
    Flag& operator=(const Flag& o) noexcept {
      epoch.store(o.epoch.load(std::memory_order_relaxed), std::memory_order_relaxed);
      return *this;
    }
  };
  std::vector<Flag, LineAllocator<Flag>> flags_;
};

}  // namespace rheodem::threads
