// SpinBarrier: no thread leaves a passage before all have arrived, and what each wrote before
// the barrier is what the others read after it, over many passages, with as many threads as
// cores and with more (the yielding path). scripts/tsan.sh runs this too, where the plain
// (non-atomic) slots make any missing synchronisation a reported race.
#include <doctest/doctest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <thread>
#include <vector>

#include "rheodem/core/spin_barrier.hpp"

namespace {

// Each thread writes its passage number into its slot of one of two buffers (alternating, so
// that a thread going on to the next passage writes where nobody reads yet), waits, and then
// reads every slot of that buffer. Returns the number of slots that held the wrong passage.
std::size_t stale_reads(std::size_t threads, int passages) {
  rheodem::SpinBarrier barrier;
  std::vector<int> slot[2] = {std::vector<int>(threads * 32, -1), std::vector<int>(threads * 32, -1)};  // 32 ints apart: own lines
  std::atomic<std::size_t> stale{0};
  std::vector<std::thread> team;
  for (std::size_t t = 0; t < threads; ++t)
    team.emplace_back([&, t] {
      std::size_t mine = 0;
      for (int p = 0; p < passages; ++p) {
        std::vector<int>& buf = slot[p % 2];
        buf[t * 32] = p;
        barrier.wait(threads);
        for (std::size_t u = 0; u < threads; ++u) mine += buf[u * 32] != p;
      }
      stale += mine;
    });
  for (auto& th : team) th.join();
  return stale.load();
}

}  // namespace

TEST_CASE("spin barrier: every thread sees every other thread's write of the same passage") {
  const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
  CHECK(stale_reads(2, 20000) == 0);
  CHECK(stale_reads(cores, 20000) == 0);
  CHECK(stale_reads(2 * cores + 1, 300) == 0);  // more threads than cores: waits end by yielding
}

TEST_CASE("spin barrier: one thread passes at once; a copy is a fresh barrier") {
  rheodem::SpinBarrier b;
  for (int i = 0; i < 3; ++i) b.wait(1);
  std::thread first([&] { b.wait(2); });  // arrives and spins
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  rheodem::SpinBarrier c = b;  // (simulators are copyable): must not carry b's arrival
  c.wait(1);                   // would wait forever for a second thread if it did
  b.wait(2);                   // lets the first thread go
  first.join();
  CHECK(stale_reads(3, 1000) == 0);  // b and c both still work
}
