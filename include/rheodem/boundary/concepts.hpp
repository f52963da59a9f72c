#pragma once
// Boundary concept: minimum-image convention, wrapping, body forces and the domain the cell grid
// spans. Flat walls are an optional extra, detected by HasWalls.
#include <concepts>
#include <vector>

#include "rheodem/core/vec.hpp"
#include "rheodem/particles/particle_store.hpp"

namespace rheodem::boundary {

struct Box {
  Vec3 lo = Vec3::Zero();
  Vec3 hi = Vec3::Zero();
  std::array<bool, 3> periodic{true, true, false};
  Vec3 length() const { return hi - lo; }
};

// A flat wall z = z0 facing +z (normal_sign = +1: grains live above it) or -z (-1: below it).
struct FlatWall {
  real z0 = 0.0;
  int normal_sign = +1;
  std::uint32_t type = 0;  // material type of the wall, mixed with the grain's like any pair
};

template <class B>
concept Boundary = requires(const B& b, B& mb, Vec3& d, ParticleStore& s, real t) {
  { b.min_image(d) } -> std::same_as<void>;
  { b.wrap(s) } -> std::same_as<void>;
  { b.add_body_forces(s, t) } -> std::same_as<void>;
  { b.domain() } -> std::same_as<Box>;
};

// Body forces that can be added over a range of grains [i0, i1) (so threads split them).
template <class B>
concept HasRangeBodyForces = Boundary<B> && requires(const B& b, ParticleStore& s, real t, std::size_t a) {
  { b.add_body_forces(s, t, a, a) } -> std::same_as<void>;
};

template <class B>
concept HasWalls = Boundary<B> && requires(const B& b) {
  { b.walls() } -> std::convertible_to<const std::vector<FlatWall>&>;
};

}  // namespace rheodem::boundary
