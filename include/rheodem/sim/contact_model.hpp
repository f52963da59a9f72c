#pragma once
// ContactModel<Law, Friction>: the two contact stages with their parameters mixed once per pair
// of material types (the same table serves grain pairs and walls, whose type is a material too),
// and the force of one contact from its geometry, as the scalar pair pass and the wall pass use it.
#include <cstddef>
#include <span>
#include <vector>

#include "rheodem/contact/concepts.hpp"
#include "rheodem/contact/lever_arm.hpp"
#include "rheodem/core/config.hpp"
#include "rheodem/core/material.hpp"

namespace rheodem {

template <contact::ContactLaw Law, contact::FrictionModel Friction>
struct ContactModel {
  static constexpr std::size_t H = Friction::history_size;
  // Lever arms c = R - lever_share * overlap (contact/lever_arm.hpp: 0.5 unless the friction picks R).
  static constexpr real lever_share = contact::lever_overlap_share<Friction>;

  Law law;
  Friction friction;
  std::size_t ntypes = 0;
  std::vector<typename Law::Params> law_params;        // per type pair a * ntypes + b
  std::vector<typename Friction::Params> fric_params;

  ContactModel(const MaterialTable& m, Law l, Friction f) : law(l), friction(f), ntypes(m.ntypes()) {
    law_params.resize(ntypes * ntypes);
    fric_params.resize(ntypes * ntypes);
    for (std::size_t a = 0; a < ntypes; ++a)
      for (std::size_t b = 0; b < ntypes; ++b) {
        law_params[a * ntypes + b] = law.mix(m.material(a), m.material(b), m.pair(a, b));
        fric_params[a * ntypes + b] = friction.mix(m.material(a), m.material(b), m.pair(a, b));
      }
  }

  std::size_t pair_type(std::uint32_t a, std::uint32_t b) const { return a * ntypes + b; }

  // The force on grain i of a contact between types tp = pair_type(i's, j's); its torques in pf.
  Vec3 force(std::size_t tp, const contact::ContactGeometry& g, real* hist, contact::PairForce& pf) const {
    const contact::NormalForce nf = law.normal(law_params[tp], g);
    friction.apply(fric_params[tp], g, nf, std::span<real>(hist, H), pf);
    return nf.fn * g.n + pf.force;
  }

  std::size_t memory_bytes() const { return detail::capacity_bytes(law_params, fric_params); }
};

}  // namespace rheodem
