#pragma once
// A barrier for the threads of one parallel region that waits by spinning on a shared word.
// libgomp's barrier makes a futex system call at every passage whether or not a thread sleeps
// (about 1 us each on this project's virtual machine, docs/performance.md), which is several
// percent of a two-thread step; this one costs two cache-line transfers when the threads are on
// their own cores. A thread that has spun a while yields its core at each further check, so more
// threads than cores still make progress, only slower.
#include <atomic>
#include <cstddef>
#include <thread>

#include "rheodem/core/cache_line.hpp"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace rheodem {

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
      generation_.store(gen + 1, std::memory_order_release);
      return;
    }
    for (std::size_t spins = 0; generation_.load(std::memory_order_acquire) == gen; ++spins) {
      if (spins < kSpinsBeforeYield)
        pause();
      else
        std::this_thread::yield();
    }
  }

 private:
  static void pause() {
#if defined(__x86_64__) || defined(__i386__)
    _mm_pause();
#endif
  }
  // 2^14 pauses took 310-330 us on this project's EPYC (about 20 ns each): about one 2-thread step
  // of the 9167-grain flow, longer than a balanced step's waits, short next to a time slice
  static constexpr std::size_t kSpinsBeforeYield = std::size_t{1} << 14;
  alignas(kFalseSharingSpan) std::atomic<std::size_t> arrived_{0};
  alignas(kFalseSharingSpan) std::atomic<unsigned> generation_{0};  // (the class's alignment pads its last line)
};

}  // namespace rheodem
