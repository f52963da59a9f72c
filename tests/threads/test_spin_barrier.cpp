// SpinBarrier: no thread leaves a passage before all have arrived, and what each wrote before
// the barrier is what the others read after it, over many passages, with as many threads as
// cores and with more (the path that sleeps on a futex). SpinFlags: a thread that waits for another's arrival
// sees what that one wrote before arriving. scripts/tsan.sh runs this too, where the plain
// (non-atomic) slots make any missing synchronisation a reported race.
#include <doctest/doctest.h>

#include <algorithm>
#include <atomic>
#include <time.h>

#include <chrono>
#include <cstddef>
#include <thread>
#include <vector>

#include "rheodem/threads/spin_barrier.hpp"

namespace {

// Runs count(t) on threads t = 0 .. threads-1 at once and returns the sum of their counts.
template <class Count>
std::size_t sum_over_team(std::size_t threads, Count count) {
  std::atomic<std::size_t> total{0};
  std::vector<std::thread> team;
  for (std::size_t t = 0; t < threads; ++t) team.emplace_back([&, t] { total += count(t); });
  for (auto& th : team) th.join();
  return total.load();
}

// Each thread writes its passage number into its slot of one of two buffers (alternating, so
// that a thread going on to the next passage writes where nobody reads yet), waits, and then
// reads every slot of that buffer. Returns the number of slots that held the wrong passage.
std::size_t stale_reads(std::size_t threads, int passages) {
  rheodem::threads::SpinBarrier barrier;
  std::vector<int> slot[2] = {std::vector<int>(threads * 32, -1), std::vector<int>(threads * 32, -1)};  // 32 ints apart: own lines
  return sum_over_team(threads, [&](std::size_t t) {
    std::size_t stale = 0;
    for (int p = 0; p < passages; ++p) {
      std::vector<int>& buf = slot[p % 2];
      buf[t * 32] = p;
      barrier.wait(threads);
      for (std::size_t u = 0; u < threads; ++u) stale += buf[u * 32] != p;
    }
    return stale;
  });
}

}  // namespace

TEST_CASE("spin barrier: every thread sees every other thread's write of the same passage") {
  const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
  CHECK(stale_reads(2, 20000) == 0);
  CHECK(stale_reads(cores, 20000) == 0);
  CHECK(stale_reads(2 * cores + 1, 300) == 0);  // more threads than cores: waits end by sleeping
  CHECK(stale_reads(cores + 2, 1000) == 0);      // many sleeps and wakes: a lost wake-up would hang here
}

TEST_CASE("spin barrier: one thread passes at once; a copy is a fresh barrier") {
  rheodem::threads::SpinBarrier b;
  for (int i = 0; i < 3; ++i) b.wait(1);
  std::thread first([&] { b.wait(2); });  // arrives and spins
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  rheodem::threads::SpinBarrier c = b;  // (simulators are copyable): must not carry b's arrival
  c.wait(1);                   // would wait forever for a second thread if it did
  b.wait(2);                   // lets the first thread go
  first.join();
  CHECK(stale_reads(3, 1000) == 0);  // b and c both still work
}

namespace {

// A pipeline of threads over many epochs: in each, thread t waits for thread t-1 and reads its
// slot, which must hold this epoch's value, then (once thread t+1 has read its slot of the last
// epoch, which it says by arriving there) writes its own slot and arrives. The slots are plain
// ints, so under TSan a missing ordering is a reported race.
std::size_t stale_chain_reads(std::size_t threads, int epochs) {
  rheodem::threads::SpinFlags flags;
  flags.resize(threads);
  std::vector<int> slot(threads * 32, -1);  // 32 ints apart: own lines
  return sum_over_team(threads, [&](std::size_t t) {
    std::size_t stale = 0;
    for (int e = 1; e <= epochs; ++e) {
      const auto epoch = static_cast<std::uint64_t>(e);
      if (t > 0) {
        flags.wait(t - 1, epoch);
        stale += slot[(t - 1) * 32] != e;
      }
      if (t + 1 < threads && e > 1) flags.wait(t + 1, epoch - 1);
      slot[t * 32] = e;
      flags.arrive(t, epoch);
    }
    return stale;
  });
}

}  // namespace

TEST_CASE("spin flags: a thread waits for the one it needs and then sees its write of that epoch") {
  const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
  CHECK(stale_chain_reads(2, 20000) == 0);
  CHECK(stale_chain_reads(2 * cores + 1, 300) == 0);  // more threads than cores: waits end by yielding
}

TEST_CASE("spin flags: wait returns only after the arrival; copies keep the epochs") {
  rheodem::threads::SpinFlags f;
  f.resize(2);
  CHECK_FALSE(f.arrived(1, 1));
  f.arrive(1, 3);
  CHECK(f.arrived(1, 2));  // a later epoch counts for an earlier one
  CHECK(f.arrived(1, 3));
  CHECK_FALSE(f.arrived(1, 4));
  CHECK_FALSE(f.arrived(0, 1));
  const rheodem::threads::SpinFlags g = f;
  CHECK(g.arrived(1, 3));
  CHECK_FALSE(g.arrived(1, 4));
  std::atomic<bool> done{false};
  std::thread waiter([&] {
    f.wait(0, 1);
    done = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  CHECK_FALSE(done.load());  // still waiting: thread 0 has not arrived
  f.arrive(0, 1);
  waiter.join();
  CHECK(done.load());
}

namespace {
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

TEST_CASE("a team larger than the cores sleeps while it waits: the waiters leave the cores to the late thread") {
  // One thread arrives 300 ms late; the others wait at the barrier, then at its flag. Spinning
  // or yielding there would burn their whole wait on the cores the late thread needs; sleeping
  // costs the short spin only.
  const std::size_t team = rheodem::threads::usable_cores() + 1;
  rheodem::threads::SpinBarrier barrier;
  rheodem::threads::SpinFlags flags;
  flags.resize(team);
  std::vector<double> cpu(team, 0.0);
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < team; ++t)
    threads.emplace_back([&, t] {
      const double c0 = thread_cpu_seconds();
      if (t == 0) std::this_thread::sleep_for(std::chrono::milliseconds(300));
      barrier.wait(team);
      if (t == 0) {
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        flags.arrive(0, 1);
      } else {
        flags.wait(0, 1);
      }
      cpu[t] = thread_cpu_seconds() - c0;
    });
  for (auto& th : threads) th.join();
  for (std::size_t t = 1; t < team; ++t) {
    CAPTURE(t);
    CHECK(cpu[t] < 0.06);  // of 0.6 s waiting; the spins before sleeping take about 0.3 ms each
  }
}
