#pragma once
// Velocity Verlet for translation and rotation of spheres, as LIGGGHTS `fix nve/sphere`
// (src/fix_nve_sphere.cpp): half kick, drift, [forces], half kick, with I = 0.4 m R^2.
// Works on the mobile range [0, n_mobile) only: frozen grains are never integrated.
#include <concepts>

#include "rheodem/particles/particle_store.hpp"

namespace rheodem::integrate {

template <class I>
concept Integrator = requires(I& it, ParticleStore& s, real dt) {
  { it.kick_drift(s, dt) } -> std::same_as<void>;  // before forces
  { it.kick(s, dt) } -> std::same_as<void>;        // after forces
};

// An integrator whose steps can run over a range of grains [i0, i1) (grains independent), so
// the simulator can split them over threads.
template <class I>
concept RangeIntegrator = Integrator<I> && requires(I& it, ParticleStore& s, real dt, std::size_t a) {
  { it.kick_drift(s, dt, a, a) } -> std::same_as<void>;
  { it.kick(s, dt, a, a) } -> std::same_as<void>;
};

struct VelocityVerlet {
  void kick_drift(ParticleStore& s, real dt, std::size_t i0, std::size_t i1) const {
    const real h = 0.5 * dt;
    for (std::size_t i = i0; i < i1; ++i) {
      s.v[i] += (h * s.inv_mass[i]) * s.force[i];
      s.omega[i] += (h * s.inv_inertia[i]) * s.torque[i];
      s.x[i] += dt * s.v[i];
    }
  }
  void kick(ParticleStore& s, real dt, std::size_t i0, std::size_t i1) const {
    const real h = 0.5 * dt;
    for (std::size_t i = i0; i < i1; ++i) {
      s.v[i] += (h * s.inv_mass[i]) * s.force[i];
      s.omega[i] += (h * s.inv_inertia[i]) * s.torque[i];
    }
  }
  void kick_drift(ParticleStore& s, real dt) const { kick_drift(s, dt, 0, s.n_mobile()); }
  void kick(ParticleStore& s, real dt) const { kick(s, dt, 0, s.n_mobile()); }
};

static_assert(RangeIntegrator<VelocityVerlet>);

}  // namespace rheodem::integrate
