#pragma once
// No friction: frictionless grains (the paper's mu_s = mu_r = 0 variant). No history, no spin work.
#include "rheodem/contact/batch.hpp"

namespace rheodem::contact::friction {

struct None {
  static constexpr std::string_view keyword = "off";
  static constexpr std::size_t history_size = 0;
  static constexpr std::array<std::int8_t, 0> history_parity{};
  struct Params {};
  Params mix(const Material&, const Material&, const PairProps&) const { return {}; }
  void apply(const Params&, const ContactGeometry&, const NormalForce&, std::span<real>, PairForce&) const {}
  template <class ParamOf, std::size_t H>
  void apply_batch(ParamOf&&, ContactBatch<H>&, std::size_t) const {}
};

static_assert(FrictionModel<None>);
static_assert(BatchedFriction<None, 0>);

}  // namespace rheodem::contact::friction
