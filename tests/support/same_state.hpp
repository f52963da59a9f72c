#pragma once
// Bit-for-bit comparison of two simulators' states (tests of restarts and of thread counts,
// where "the same run" means every double equal, not close).
#include <doctest/doctest.h>

#include <cstring>
#include <vector>

namespace rheodem_test {

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

// Storage order, positions, velocities, spins, forces, torques, contact histories and rebuild
// count, each as one CHECK so a failure says which differs.
template <class Sim>
void check_same_state(const Sim& one, const Sim& other) {
  const auto& a = one.particles();
  const auto& b = other.particles();
  CHECK(same_bits(a.id, b.id));
  CHECK(same_bits(a.x, b.x));
  CHECK(same_bits(a.v, b.v));
  CHECK(same_bits(a.omega, b.omega));
  CHECK(same_bits(a.force, b.force));
  CHECK(same_bits(a.torque, b.torque));
  CHECK(same_bits(one.neighbor_list().hist, other.neighbor_list().hist));
  CHECK(one.rebuild_count() == other.rebuild_count());
}

}  // namespace rheodem_test
