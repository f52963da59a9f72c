#pragma once
// RigidGroup: frozen (glued) grains that move together as one rigid body without rotating, such
// as the rough top wall of a plane-shear cell (docs/plane-shear.md). Along x and y the group
// moves at an imposed velocity. Along z it moves at an imposed velocity too, or, when a pressure
// is set, it is one degree of freedom pushed towards -z by P A:
//   M dw/dt = F_z - P A - c w,
// with F_z the z-sum of the contact forces on the members, M its mass and c its damping. The
// simulator advances it at the start of each step from the forces of the last force computation,
// as the grains are advanced (leapfrog: w(n+1/2) = w(n-1/2) + dt (F_z(n) - P A - c w(n-1/2)) / M,
// then x += dt v), and gives every member the group's velocity, which its contacts see. Its
// members move, so the rebuild check takes their displacements (sim/rebuild_check.hpp).
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "rheodem/core/error.hpp"
#include "rheodem/core/vec.hpp"
#include "rheodem/particles/particle_store.hpp"

namespace rheodem {

struct PressureControl {
  real pressure = 0;  // P, Pa: pushes the group towards -z (a top wall)
  real area = 0;      // A, m^2 (the periodic box's Lx Ly)
  real mass = 0;      // M, kg
  real damping = 0;   // c, kg/s: against the group's z velocity in the lab frame
};

class RigidGroup {
 public:
  RigidGroup() = default;
  // members: ids of frozen grains; velocity: imposed (its z part is the initial w under pressure).
  RigidGroup(std::vector<std::uint32_t> members, const Vec3& velocity, std::optional<PressureControl> control = {})
      : members_(std::move(members)), velocity_(velocity), control_(control) {
    if (!velocity_.allFinite()) throw ParameterError("rigid group velocity", "non-finite", "finite components, m/s");
    if (control_) {
      require_range("rigid group pressure", control_->pressure, 0.0, INFINITY, false, true, "Pa");
      require_positive("rigid group area", control_->area, "m^2");
      require_positive("rigid group mass", control_->mass, "kg");
      require_range("rigid group damping", control_->damping, 0.0, INFINITY, false, true, "kg/s");
    }
  }

  bool empty() const { return members_.empty(); }
  const std::vector<std::uint32_t>& members() const { return members_; }
  const Vec3& velocity() const { return velocity_; }
  // A new imposed velocity (its z part is ignored under pressure control).
  void set_velocity(const Vec3& v) {
    if (!v.allFinite()) throw ParameterError("rigid group velocity", "non-finite", "finite components, m/s");
    velocity_[0] = v[0], velocity_[1] = v[1];
    if (!control_) velocity_[2] = v[2];
  }
  const std::optional<PressureControl>& control() const { return control_; }
  void set_pressure(real p) {
    if (!control_) throw ParameterError("rigid group pressure", "set on a group without pressure control", "a group made with a PressureControl");
    require_range("rigid group pressure", p, 0.0, INFINITY, false, true, "Pa");
    control_->pressure = p;
  }
  // The contact forces on the members at the last step's force computation, summed, N.
  const Vec3& force() const { return force_; }
  // The group's displacement since it was set, m.
  const Vec3& displacement() const { return displacement_; }

  // The group's changing state (velocity, last force, displacement) for a checkpoint; the
  // members and the control are the setup's, made again by a restarted run. W, R:
  // io::ByteWriter, io::ByteReader.
  template <class W>
  void write_state(W& w) const {
    w.put(velocity_), w.put(force_), w.put(displacement_);
  }
  template <class R>
  void read_state(R& r) {
    const Vec3 v = r.template get<Vec3>(), f = r.template get<Vec3>(), d = r.template get<Vec3>();
    if (!v.allFinite() || !f.allFinite() || !d.allFinite())
      throw ParameterError("rigid group state", "non-finite", "finite velocity, force and displacement");
    velocity_ = v, force_ = f, displacement_ = d;
  }

  // Checks that every member is a frozen grain, once (index_of: store index by id).
  void check_members(const ParticleStore& s, std::span<const std::uint32_t> index_of) const {
    for (const std::uint32_t id : members_)
      if (id >= index_of.size() || !s.is_frozen(index_of[id]))
        throw ParameterError("rigid group member", std::to_string(id), "ids of frozen grains");
  }

  // One step of dt: the force on the members from the last force computation, the velocity,
  // then the members' positions and velocities (index_of: store index by id).
  void advance(ParticleStore& s, std::span<const std::uint32_t> index_of, real dt) {
    Vec3 f = Vec3::Zero();
    for (const std::uint32_t id : members_) f += s.force[index_of[id]];
    force_ = f;
    if (control_) {
      const PressureControl& c = *control_;
      velocity_[2] += dt * (f[2] - c.pressure * c.area - c.damping * velocity_[2]) / c.mass;
    }
    const Vec3 step = dt * velocity_;
    for (const std::uint32_t id : members_) {
      const std::uint32_t i = index_of[id];
      s.x[i] += step;
      s.v[i] = velocity_;
    }
    displacement_ += step;
  }

 private:
  std::vector<std::uint32_t> members_;
  Vec3 velocity_ = Vec3::Zero();
  std::optional<PressureControl> control_;
  Vec3 force_ = Vec3::Zero();
  Vec3 displacement_ = Vec3::Zero();
};

}  // namespace rheodem
