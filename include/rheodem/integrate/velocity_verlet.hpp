#pragma once
// Velocity Verlet for translation and rotation of spheres, as LIGGGHTS `fix nve/sphere`
// (src/fix_nve_sphere.cpp): half kick, drift, [forces], half kick, with I = 0.4 m R^2.
// Works on the mobile range [0, n_mobile) only (integrate/concepts.hpp states the contract).
#include "rheodem/integrate/concepts.hpp"

namespace rheodem::integrate {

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
