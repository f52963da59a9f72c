#pragma once
// Typed values passed between the contact stages (normal law, then friction models, in that
// fixed order, as LIGGGHTS's contact_models.h runs them). No shared blackboard: each stage
// reads the geometry and what the previous stage returned, nothing else.
//
// Conventions (LIGGGHTS-PUBLIC 3.8.0 src/surface_model_default.h):
//   n      = (x_i - x_j)/|x_i - x_j|, from j to i (for a wall: from the wall to i)
//   overlap= R_i + R_j - r > 0
//   v_n    = (v_i - v_j).n            (negative when approaching)
//   v_tr   = v_t - (c_i w_i + c_j w_j) x n, c = R - overlap/2   (relative velocity at the contact point;
//            c = R when the friction asks for it, contact/lever_arm.hpp)
//   force on i = F_n n + F_t; on j the opposite.
#include "rheodem/core/vec.hpp"

namespace rheodem::contact {

struct ContactGeometry {
  Vec3 n;              // unit normal, j -> i
  real overlap;        // m
  real r_eff;          // R* = R_i R_j/(R_i + R_j); R_i for a wall
  real m_eff;          // m* (see Simulator options for the frozen-grain convention)
  real m_i, m_j;       // actual masses (epsd rolling inertia); m_j = 0 for a wall
  real r_i, r_j;       // radii; r_j = 0 for a wall
  real c_i, c_j;       // lever arms R - overlap/2 (or R: contact/lever_arm.hpp); c_j = 0 for a wall
  real v_n;            // m/s, normal relative velocity
  Vec3 v_tr;           // m/s, tangential relative velocity at the contact point
  Vec3 omega_rel;      // rad/s, w_i - w_j (w_i for a wall)
  real dt;             // s
  bool update_history; // false during setup (LIGGGHTS shearupdate = 0)
  bool is_wall;
};

// Everything the normal stage computes that later stages may read.
struct NormalForce {
  real fn;          // total normal force (elastic + damping), N; may be slightly negative
  real fn_elastic;  // k_n * overlap, N (cdt rolling uses it)
  real kn, kt;      // N/m, normal and tangential stiffness at this overlap
  real gamma_n, gamma_t;  // kg/s, damping coefficients
};

// Tangential force and torques produced by the friction stages; the normal force is added by
// the simulator. Torques are about each grain's centre.
struct PairForce {
  Vec3 force = Vec3::Zero();     // on i (j receives -force)
  Vec3 torque_i = Vec3::Zero();
  Vec3 torque_j = Vec3::Zero();

  // A tangential force ft on i at the contact point: the force, and its torques about both
  // centres through the lever arms c_i, c_j along the normal n (from j to i).
  void add_tangential(const Vec3& ft, const Vec3& n, real c_i, real c_j) {
    const Vec3 nxf = n.cross(ft);
    force += ft;
    torque_i -= c_i * nxf;
    torque_j -= c_j * nxf;
  }
};

}  // namespace rheodem::contact
