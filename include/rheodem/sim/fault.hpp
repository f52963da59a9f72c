#pragma once
// The exception a simulation throws when it cannot go on.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "rheodem/core/vec.hpp"

namespace rheodem {

// A run that cannot continue: a NaN, an overlap far beyond the small-overlap regime of the
// contact laws, a grain through a wall. The message says which grain, when, and what to change.
class SimulationFault : public std::runtime_error {
 public:
  SimulationFault(const std::string& what, std::uint64_t step, real time, std::uint32_t grain_id)
      : std::runtime_error(what), step_(step), time_(time), grain_id_(grain_id) {}
  std::uint64_t step() const { return step_; }
  real time() const { return time_; }
  std::uint32_t grain_id() const { return grain_id_; }

 private:
  std::uint64_t step_;
  real time_;
  std::uint32_t grain_id_;
};

// The largest overlap relative to the smaller radius seen in a force computation, and its pair
// (j == UINT32_MAX: a wall), for the overlap limit (SimulatorOptions::max_overlap_fraction).
struct WorstOverlap {
  real ratio = 0;
  std::uint32_t i = 0, j = 0;
};

}  // namespace rheodem
