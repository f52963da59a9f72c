#pragma once
// Waiting by spinning, for the threads of one parallel region: a barrier (SpinBarrier), and
// per-thread flags by which a thread says it has passed a point and another waits only for the
// threads it needs (SpinFlags).
// libgomp's barrier makes a futex system call at every passage whether or not a thread sleeps
// (about 1 us each on this project's virtual machine, docs/performance.md), which is several
// percent of a two-thread step; these cost a few cache-line transfers when the threads are on
// their own cores. A thread that has spun a while yields its core at each further check, so more
// threads than cores still make progress, only slower.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <thread>
#include <vector>

#include "rheodem/core/cache_line.hpp"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace rheodem {

namespace detail {
inline void spin_pause() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}
// 2^14 pauses took 310-330 us on this project's EPYC (about 20 ns each): about one 2-thread step
// of the 9167-grain flow, longer than a balanced step's waits, short next to a time slice
inline constexpr std::size_t kSpinsBeforeYield = std::size_t{1} << 14;
// Returns once done() is true: spins, then yields at each further check.
template <class Done>
void spin_until(Done&& done) {
  for (std::size_t spins = 0; !done(); ++spins) {
    if (spins < kSpinsBeforeYield)
      spin_pause();
    else
      std::this_thread::yield();
  }
}
}  // namespace detail

class SpinBarrier {
 public:
  SpinBarrier() = default;
  // A copy is a new barrier (no thread waits in it): a barrier's state lives within one region.
  SpinBarrier(const SpinBarrier&) noexcept {}
  SpinBarrier& operator=(const SpinBarrier&) noexcept { return *this; }
  // Blocks until `threads` threads (the same number at every call of one passage) have called it.
  // Everything a thread wrote before its call is visible to every thread after theirs.
  void wait(std::size_t threads) {
    wait(threads, [] { return false; });
  }
  // The same, and while the others have not all arrived, calls idle() (work that needs nothing
  // from them, in small pieces) until it returns false: nothing left to do.
  template <class Idle>
  void wait(std::size_t threads, Idle&& idle) {
    const unsigned gen = generation_.load(std::memory_order_relaxed);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) + 1 == threads) {
      arrived_.store(0, std::memory_order_relaxed);  // before the release: the next passage starts at 0
      generation_.store(gen + 1, std::memory_order_release);
      return;
    }
    auto released = [&] { return generation_.load(std::memory_order_acquire) != gen; };
    while (!released())
      if (!idle()) break;
    detail::spin_until(released);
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
  void arrive(std::size_t t, std::uint64_t epoch) { flags_[t].epoch.store(epoch, std::memory_order_release); }
  bool arrived(std::size_t u, std::uint64_t epoch) const {
    return flags_[u].epoch.load(std::memory_order_acquire) >= epoch;
  }
  void wait(std::size_t u, std::uint64_t epoch) const {
    detail::spin_until([&] { return arrived(u, epoch); });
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

}  // namespace rheodem
