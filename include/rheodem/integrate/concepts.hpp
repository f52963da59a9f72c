#pragma once
// What the simulator requires of an integrator (sim/simulator.hpp), and relies on.
//
// A step is kick_drift (before the forces) then kick (after them). The contract:
// - Only the mobile grains [0, n_mobile) are advanced; frozen grains are never touched.
// - kick_drift writes only x, v and omega, kick only v and omega, each from the grain's own
//   force, torque, inverse mass and inverse inertia: grains are independent, so a range
//   [i0, i1) can run on its own thread (RangeIntegrator) with the same bits as one pass.
// - No state of its own between steps: a checkpoint holds the grains, not the integrator, and
//   a restart continues bit-identically with a fresh one.
// - A fault found by the forces of a step must leave the state before that step's kick: the
//   simulator restores v and omega of the grains it kicked early, which is all kick changes.
#include <concepts>
#include <cstddef>

#include "rheodem/particles/particle_store.hpp"

namespace rheodem::integrate {

template <class I>
concept Integrator = requires(I& it, ParticleStore& s, real dt) {
  { it.kick_drift(s, dt) } -> std::same_as<void>;  // before forces
  { it.kick(s, dt) } -> std::same_as<void>;        // after forces
};

// An integrator whose steps can run over a range of grains [i0, i1), so the simulator can split
// them over threads.
template <class I>
concept RangeIntegrator = Integrator<I> && requires(I& it, ParticleStore& s, real dt, std::size_t a) {
  { it.kick_drift(s, dt, a, a) } -> std::same_as<void>;
  { it.kick(s, dt, a, a) } -> std::same_as<void>;
};

}  // namespace rheodem::integrate
