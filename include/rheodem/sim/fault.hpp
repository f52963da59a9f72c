#pragma once
// The exception a simulation throws when it cannot go on, and the messages that say which
// grain, when, the likely cause and what to change.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "rheodem/core/error.hpp"
#include "rheodem/core/vec.hpp"

namespace rheodem {

// A run that cannot continue: a NaN, an overlap far beyond the small-overlap regime of the
// contact laws, a grain through a wall. The message says which grain, when, and what to change.
class SimulationFault : public std::runtime_error {
 public:
  // which check stopped the run (an overlap may be physical for soft, fast grains: a caller can
  // raise SimulatorOptions::max_overlap_fraction; the others are not)
  enum class Kind { non_finite, diverged, overlap, through_wall };
  SimulationFault(Kind kind, const std::string& what, std::uint64_t step, real time, std::uint32_t grain_id)
      : std::runtime_error(what), kind_(kind), step_(step), time_(time), grain_id_(grain_id) {}
  Kind kind() const { return kind_; }
  std::uint64_t step() const { return step_; }
  real time() const { return time_; }
  std::uint32_t grain_id() const { return grain_id_; }

 private:
  Kind kind_;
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

// Where a run stood when a fault was found: the step (and the step count at setup(), and
// whether setup() had finished), the time and the time step.
struct FaultPoint {
  std::uint64_t step = 0, steps_at_setup = 0;
  bool set_up = false;
  real time = 0, dt = 0;

  // The likely cause, for the message. A diverging integration grows an overlap or a jump
  // before any value turns non-finite, so a NaN or inf is most likely an input. A fault in
  // setup() itself, before any step, is the input too (grains placed overlapping or beyond a
  // wall); in the first step, absurd input speeds or the time step; later, the time step.
  std::string advice(bool non_finite) const {
    const std::string dts = "dt (now " + detail::format_short(dt) + " s)";
    if (non_finite)
      return "most likely a non-finite input (a position, velocity, radius, force or gravity set to NaN or inf); "
             "if none was, reduce " + dts;
    if (step == steps_at_setup && !set_up)
      return "before the first step, so the input: grains placed overlapping or beyond a wall (check the positions "
             "and radii)";
    if (step == steps_at_setup + 1) return "in the first step: reduce " + dts + ", or check the initial velocities for absurd speeds";
    return "reduce " + dts + ", or raise the stiffness, or lower the impact speeds";
  }

  [[noreturn]] void non_finite(std::uint32_t id) const {
    throw SimulationFault(SimulationFault::Kind::non_finite,
                          "grain " + std::to_string(id) + " has a non-finite position at step " + std::to_string(step) +
                              " (t = " + detail::format_short(time) + " s): " + advice(true),
                          step, time, id);
  }
  // The integration diverged: a grain moved absurdly far in one step.
  [[noreturn]] void diverged(std::uint32_t id, real distance) const {
    throw SimulationFault(SimulationFault::Kind::diverged,
                          "grain " + std::to_string(id) + " moved " + detail::format_short(distance) + " m in one step at step " +
                              std::to_string(step) + ": the integration diverged; " + advice(false),
                          step, time, id);
  }
  // An overlap beyond the limit (a fraction of the smaller radius); partner: the other grain's id,
  // or "a wall".
  [[noreturn]] void overlap(std::uint32_t id_i, const std::string& partner, real ratio, real limit) const {
    throw SimulationFault(SimulationFault::Kind::overlap,
                          "overlap of grains " + std::to_string(id_i) + " and " + partner + " reached " +
                              detail::format_short(100 * ratio) + " % of the smaller radius at step " + std::to_string(step) +
                              " (t = " + detail::format_short(time) + " s), above the limit of " +
                              detail::format_short(100 * limit) + " %: " + advice(false),
                          step, time, id_i);
  }
  [[noreturn]] void through_wall(std::uint32_t id, std::size_t wall, real beyond) const {
    throw SimulationFault(SimulationFault::Kind::through_wall,
                          "grain " + std::to_string(id) + " passed through wall " + std::to_string(wall) + " (its centre is " +
                              detail::format_short(beyond) + " m beyond it) at step " + std::to_string(step) + ": " + advice(false),
                          step, time, id);
  }
};

}  // namespace rheodem
