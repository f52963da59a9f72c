#pragma once
// Where a thread's pair forces go: straight into the store for grains of its own range, as a
// record for the owning thread otherwise (partners across the range boundary; grains are
// cell-sorted, so these are few). No per-thread copy of the force arrays, no O(N) reduction,
// and no cache line written by two threads in the same phase.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "rheodem/core/vec.hpp"
#include "rheodem/threads/cache_line.hpp"

namespace rheodem::threads {

// A force and torque on a grain that another thread owns (or that waits for such records).
struct ForceRecord {
  std::uint32_t g;
  Vec3 f, tq;
};
using ForceRecords = std::vector<ForceRecord, LineAllocator<ForceRecord>>;

// One thread's destination for the forces of its pair pass.
struct ForceScatter {
  Vec3* f;
  Vec3* tq;
  std::size_t g0, g1;     // own mobile grains
  std::size_t frozen0;    // own frozen grains: [frozen0, n) (n: none)
  ForceRecords* foreign;  // nullptr: every grain is own (one thread)
  const std::uint8_t* defer = nullptr;  // per mobile grain: nonzero (the first sender + 1) = own, but gets records from lower threads
  ForceRecords* deferred = nullptr;     // my contributions to those
  // rows [direct_lo, direct_hi) add every force of their pairs straight into the store
  std::size_t direct_lo = 0, direct_hi = SIZE_MAX;
  // Another thread's mobile grain whose first records come from me (first_sender[g] == me,
  // g < nm) gets my contributions summed into sum_f/sum_tq[slot[g]]: its force starts at zero
  // and takes my records first, so their sum in my order is what one thread adds, bit for bit,
  // and one sum crosses to its owner instead of a record per contact.
  const std::uint8_t* first_sender = nullptr;
  std::uint8_t me = 0;
  std::size_t nm = 0;
  const std::uint32_t* slot = nullptr;
  Vec3* sum_f = nullptr;
  Vec3* sum_tq = nullptr;

  bool own(std::size_t g) const { return (g >= g0 && g < g1) || g >= frozen0; }
  // whether add(g, ...) writes straight into the store (no record)
  bool direct(std::size_t g) const { return !foreign || (own(g) && !(defer && defer[g])); }
  void add(std::uint32_t g, const Vec3& df, const Vec3& dtq) const {
    if (direct(g)) {
      f[g] += df;
      tq[g] += dtq;
    } else if (own(g)) {
      deferred->push_back({g, df, dtq});
    } else if (first_sender && g < nm && first_sender[g] == me) {
      sum_f[slot[g]] += df;
      sum_tq[slot[g]] += dtq;
    } else {
      foreign->push_back({g, df, dtq});
    }
  }
};

}  // namespace rheodem::threads
