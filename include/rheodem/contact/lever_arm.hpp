#pragma once
// Which lever arm a friction composition uses, from the grain centre to where the tangential
// force acts: the simulator computes the contact-point velocity v_tr and the torques with it.
//   LeverArm::reduced: c = R - overlap/2 (the midpoint of the overlap; LIGGGHTS)
//   LeverArm::radius:  c = R (rigid-body impact theory; angular momentum about the contact
//                      point is then conserved exactly by a sphere hitting a flat wall)
// A friction policy selects it with `static constexpr LeverArm lever_arm`; without one it is
// `reduced`, so every LIGGGHTS policy keeps its geometry.
#include <cstdint>

#include "rheodem/core/config.hpp"

namespace rheodem::contact {

enum class LeverArm : std::uint8_t { reduced, radius };

template <class F>
inline constexpr LeverArm lever_arm_of = [] {
  if constexpr (requires { F::lever_arm; })
    return F::lever_arm;
  else
    return LeverArm::reduced;
}();

// c = R - lever_overlap_share<F> * overlap: 0.5 for `reduced` (the same operations, and bits,
// as writing 0.5), 0 for `radius`.
template <class F>
inline constexpr real lever_overlap_share = lever_arm_of<F> == LeverArm::radius ? 0.0 : 0.5;

}  // namespace rheodem::contact
