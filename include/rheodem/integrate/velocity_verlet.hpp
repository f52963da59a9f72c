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

struct VelocityVerlet {
  void kick_drift(ParticleStore& s, real dt) const {
    const real h = 0.5 * dt;
    const std::size_t n = s.n_mobile();
    for (std::size_t i = 0; i < n; ++i) {
      s.v[i] += (h * s.inv_mass[i]) * s.force[i];
      s.omega[i] += (h * s.inv_inertia[i]) * s.torque[i];
      s.x[i] += dt * s.v[i];
    }
  }
  void kick(ParticleStore& s, real dt) const {
    const real h = 0.5 * dt;
    const std::size_t n = s.n_mobile();
    for (std::size_t i = 0; i < n; ++i) {
      s.v[i] += (h * s.inv_mass[i]) * s.force[i];
      s.omega[i] += (h * s.inv_inertia[i]) * s.torque[i];
    }
  }
};

static_assert(Integrator<VelocityVerlet>);

}  // namespace rheodem::integrate
