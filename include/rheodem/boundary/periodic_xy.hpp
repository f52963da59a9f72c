#pragma once
// PeriodicXY: periodic in x and y with any box size (at least two interaction ranges, checked by
// the neighbour list), open in z (or periodic in z for bulk tests), gravity of any direction.
// The incline is modelled by tilting gravity, not the box: g = |g| (sin theta, 0, -cos theta).
// Optional flat walls (z-planes) for tests; the rough base of the paper is made of frozen grains
// instead, which need no boundary support.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "rheodem/boundary/concepts.hpp"
#include "rheodem/core/error.hpp"

namespace rheodem::boundary {

class PeriodicXY {
 public:
  PeriodicXY() = default;
  // lo/hi: x, y extents (periodic); z extents are used only when periodic_z is true.
  PeriodicXY(const Vec3& lo, const Vec3& hi, bool periodic_z = false) : box_{lo, hi, {true, true, periodic_z}} {
    for (int k = 0; k < (periodic_z ? 3 : 2); ++k)
      require_positive(std::string("box length ") + "xyz"[k], hi[k] - lo[k], "m");
    inv_len_ = box_.length().cwiseInverse();
  }

  void min_image(Vec3& d) const {
    for (int k = 0; k < 3; ++k)
      if (box_.periodic[k]) d[k] -= box_.length()[k] * std::nearbyint(d[k] * inv_len_[k]);
  }

  // Brings mobile grains back into [lo, hi) along periodic axes, counting image crossings.
  void wrap(ParticleStore& s) const {
    const Vec3 len = box_.length();
    for (std::size_t i = 0; i < s.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        if (!box_.periodic[k]) continue;
        const real shift = std::floor((s.x[i][k] - box_.lo[k]) * inv_len_[k]);
        if (!(std::abs(shift) < 1e9))  // also NaN: no image count can represent it
          throw std::range_error("grain " + std::to_string(s.id[i]) + " is " + detail::format_short(shift) +
                                 " box lengths outside the periodic box");
        if (shift != 0.0) {
          // image counts are int: a count pushed past its range (only a corrupt or absurd state
          // gets there) is an error, not a silent wrap-around of the unwrapped position
          const double count = static_cast<double>(s.image[i][k]) + shift;
          if (!(std::abs(count) < 2.0e9))
            throw std::range_error("grain " + std::to_string(s.id[i]) + ": periodic image count " +
                                   detail::format_short(count) + " along " + "xyz"[k] + " is out of range");
          s.x[i][k] -= shift * len[k];
          s.image[i][k] = static_cast<int>(count);
          if (s.x[i][k] >= box_.hi[k]) s.x[i][k] = box_.lo[k];  // rounding guard
        }
      }
  }

  void add_body_forces(ParticleStore& s, real t) const { add_body_forces(s, t, 0, s.n_mobile()); }
  void add_body_forces(ParticleStore& s, real /*t*/, std::size_t i0, std::size_t i1) const {
    if (gravity_.squaredNorm() == 0.0) return;
    for (std::size_t i = i0; i < std::min(i1, s.n_mobile()); ++i) s.force[i] += s.mass[i] * gravity_;
  }

  Box domain() const { return box_; }

  const Vec3& gravity() const { return gravity_; }
  void set_gravity(const Vec3& g) {
    if (!g.allFinite()) throw ParameterError("gravity", "non-finite", "finite components, m/s^2");
    gravity_ = g;
  }
  // Gravity of magnitude g tilted by theta about y: the flow goes along +x, z is the bed normal.
  void set_incline(real g, real theta_rad) {
    require_range("gravity magnitude", g, 0.0, INFINITY, false, true, "m/s^2");
    require_range("incline angle", theta_rad, -INFINITY, INFINITY, true, true, "rad");
    gravity_ = Vec3(g * std::sin(theta_rad), 0.0, -g * std::cos(theta_rad));
  }

  const std::vector<FlatWall>& walls() const { return walls_; }
  void add_wall(const FlatWall& w) {
    if (w.normal_sign != 1 && w.normal_sign != -1)
      throw ParameterError("wall.normal_sign", std::to_string(w.normal_sign), "+1 or -1");
    if (box_.periodic[2]) throw ParameterError("wall", "with periodic z", "walls need an open z axis");
    walls_.push_back(w);
  }

 private:
  Box box_;
  Vec3 inv_len_ = Vec3::Ones();
  Vec3 gravity_ = Vec3::Zero();
  std::vector<FlatWall> walls_;
};

static_assert(Boundary<PeriodicXY>);
static_assert(ValidWalls<PeriodicXY>);

}  // namespace rheodem::boundary
