#pragma once
// Boundary concept: minimum-image convention, wrapping, body forces and the domain the cell grid
// spans. Walls are an optional extra, detected by HasWalls: the boundary owns their geometry
// (a Wall says how far a point is from it, its normal and its surface velocity there), and the
// simulator's wall pass (sim/wall_forces.hpp) needs nothing else, so a moving or inclined wall
// is a new wall type, not an edit of the simulator.
#include <concepts>
#include <ranges>
#include <type_traits>
#include <utility>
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

// A wall: `type` (its material, mixed with the grain's like any pair), and at a point x the
// signed distance from its surface (positive on the grains' side; a true distance, which grows by
// at most |dx| when x moves by dx), the unit normal pointing to that side, and the surface's
// velocity. The wall pass considers only the grains whose position at the last neighbour
// rebuild was within their radius plus about 20 skins of a wall, and chooses them again only at
// a rebuild: a wall that moves must have the simulator rebuild (Simulator::invalidate()) before
// it has moved that far.
template <class W>
concept Wall = requires(const W& w, const Vec3& x) {
  { w.type } -> std::convertible_to<std::uint32_t>;
  { w.distance(x) } -> std::convertible_to<real>;
  { w.normal(x) } -> std::convertible_to<Vec3>;
  { w.velocity(x) } -> std::convertible_to<Vec3>;
};

// A still, flat wall z = z0 facing +z (normal_sign = +1: grains live above it) or -z (-1: below it).
struct FlatWall {
  real z0 = 0.0;
  int normal_sign = +1;
  std::uint32_t type = 0;  // material type of the wall, mixed with the grain's like any pair

  real distance(const Vec3& x) const { return normal_sign * (x[2] - z0); }
  Vec3 normal(const Vec3&) const { return Vec3(0, 0, normal_sign); }
  Vec3 velocity(const Vec3&) const { return Vec3::Zero(); }
};
static_assert(Wall<FlatWall>);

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

// Walls: b.walls() lists them. Any boundary with walls() has walls; whether they are valid
// walls (a std::vector of one Wall type) is checked where they are used (ValidWalls), so that a
// wrong wall type is a compile error, never walls silently ignored.
template <class B>
concept HasWalls = Boundary<B> && requires(const B& b) { b.walls(); };

template <HasWalls B>
using wall_type_t = std::ranges::range_value_t<std::remove_cvref_t<decltype(std::declval<const B&>().walls())>>;

template <class B>
concept ValidWalls = HasWalls<B> && Wall<wall_type_t<B>> && requires(const B& b) {
  { b.walls() } -> std::convertible_to<const std::vector<wall_type_t<B>>&>;
};

}  // namespace rheodem::boundary
