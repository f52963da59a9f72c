#pragma once
// Stack<First, Second>: two friction stages applied in order (e.g. sliding, then rolling) as one
// FrictionModel. Histories are concatenated [First | Second]; nest stacks for more stages.
#include <string>

#include "rheodem/contact/batch.hpp"
#include "rheodem/contact/lever_arm.hpp"

namespace rheodem::contact::friction {

template <FrictionModel First, FrictionModel Second>
struct Stack {
  First first{};
  Second second{};

  static constexpr std::size_t history_size = First::history_size + Second::history_size;
  static constexpr std::string_view keyword = "stack";
  // The lever arm of whichever stage names one (contact/lever_arm.hpp); both naming one must agree.
  static constexpr bool first_names_lever = requires { First::lever_arm; };
  static constexpr bool second_names_lever = requires { Second::lever_arm; };
  static_assert(!(first_names_lever && second_names_lever) || lever_arm_of<First> == lever_arm_of<Second>,
                "the stacked friction stages ask for different lever arms");
  static constexpr LeverArm lever_arm = first_names_lever ? lever_arm_of<First> : lever_arm_of<Second>;
  static constexpr std::array<std::int8_t, history_size> history_parity = [] {
    std::array<std::int8_t, history_size> a{};
    std::size_t k = 0;
    for (auto s : First::history_parity) a[k++] = s;
    for (auto s : Second::history_parity) a[k++] = s;
    return a;
  }();

  struct Params {
    typename First::Params first;
    typename Second::Params second;
  };

  Params mix(const Material& a, const Material& b, const PairProps& ab) const {
    return {first.mix(a, b, ab), second.mix(a, b, ab)};
  }

  void apply(const Params& p, const ContactGeometry& g, const NormalForce& nf, std::span<real> hist,
             PairForce& out) const {
    first.apply(p.first, g, nf, hist.first(First::history_size), out);
    second.apply(p.second, g, nf, hist.subspan(First::history_size, Second::history_size), out);
  }

  // Batched when both stages are (contact/batch.hpp); each stage sees its own parameters and
  // history rows.
  template <class ParamOf, std::size_t H>
    requires BatchedFriction<First, H> && BatchedFriction<Second, H>
  void apply_batch(ParamOf&& param_of, ContactBatch<H>& b, std::size_t h0) const {
    first.apply_batch([&](std::size_t c) -> const typename First::Params& { return param_of(c).first; }, b, h0);
    second.apply_batch([&](std::size_t c) -> const typename Second::Params& { return param_of(c).second; }, b,
                       h0 + First::history_size);
  }
};

}  // namespace rheodem::contact::friction

namespace rheodem {
// A readable name of a friction composition, e.g. "history+cdt" (checkpoints record it).
template <class F>
struct FrictionName {
  static std::string get() { return std::string(F::keyword); }
};
template <class A, class B>
struct FrictionName<contact::friction::Stack<A, B>> {
  static std::string get() { return FrictionName<A>::get() + "+" + FrictionName<B>::get(); }
};
}  // namespace rheodem
