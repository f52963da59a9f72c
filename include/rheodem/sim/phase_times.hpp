#pragma once
// Where a simulation's wall-clock time goes, phase by phase and thread by thread.
#include <array>
#include <cstddef>

namespace rheodem {

// Wall-clock seconds spent in each phase of the steps so far (SimulatorOptions::time_phases).
// The arrays are per thread (index = thread), so an imbalance shows: gather and contacts are the
// pair passes; with several threads, pair_wait is the wait for the other threads' pair passes
// (their records and faults), grains the force region's per-grain phases (records, walls,
// gravity and last half step), grain_wait the wait for the other threads at that region's end,
// check_grains the check region's per-grain phases (first half step and displacements) and
// check_wait the wait at its barrier.
struct PhaseTimes {
  static constexpr std::size_t kMaxThreads = 64;
  double integrate = 0, rebuild_check = 0, rebuild = 0;
  double forces = 0;            // the whole force computation: pairs, thread reduction, walls, body forces
  double walls = 0, body = 0;   // parts of forces
  std::array<double, kMaxThreads> gather{}, contacts{};
  std::array<double, kMaxThreads> pair_wait{}, grains{}, grain_wait{};  // several threads only
  std::array<double, kMaxThreads> check_grains{}, check_wait{};          // several threads only
};

}  // namespace rheodem
