#pragma once
// The policy concepts for contact stages. See docs/concepts.md for the semantics of each
// expression. Each policy header ends with a static_assert against its concept, so a broken
// policy fails in its own header with the requirement named.
#include <array>
#include <concepts>
#include <cstdint>
#include <span>
#include <string_view>

#include "rheodem/contact/geometry.hpp"
#include "rheodem/core/material.hpp"

namespace rheodem::contact {

// A normal contact law: per-type-pair parameters (mixed once, from materials, the same call for
// walls), the normal force at a contact, and a collision time for the time-step guard.
template <class L>
concept ContactLaw = requires(const L& law, const typename L::Params& p, const ContactGeometry& g,
                              const Material& a, const Material& b, const PairProps& ab, real v) {
  typename L::Params;
  requires std::is_trivially_copyable_v<typename L::Params>;
  { L::keyword } -> std::convertible_to<std::string_view>;  // LIGGGHTS spelling: "hertz", "hooke"
  { law.mix(a, b, ab) } -> std::same_as<typename L::Params>;
  { law.normal(p, g) } -> std::same_as<NormalForce>;
  // Duration of a binary collision at impact speed v (s); used by the time-step guard and tests.
  { law.collision_time(p, g.m_eff, g.r_eff, v) } -> std::convertible_to<real>;
};

// A friction stage: tangential and/or rolling resistance, with `history_size` reals of per-contact
// memory. `history_parity[k]` is the sign history k takes when the pair's order (i, j) is swapped.
template <class F>
concept FrictionModel = requires(const F& f, const typename F::Params& p, const Material& a, const Material& b,
                                 const PairProps& ab, const ContactGeometry& g, const NormalForce& nf,
                                 std::span<real> hist, PairForce& out) {
  typename F::Params;
  requires std::is_trivially_copyable_v<typename F::Params>;
  { F::history_size } -> std::convertible_to<std::size_t>;
  { F::history_parity } -> std::convertible_to<std::array<std::int8_t, F::history_size>>;
  { F::keyword } -> std::convertible_to<std::string_view>;
  { f.mix(a, b, ab) } -> std::same_as<typename F::Params>;
  { f.apply(p, g, nf, hist, out) } -> std::same_as<void>;
};

}  // namespace rheodem::contact
