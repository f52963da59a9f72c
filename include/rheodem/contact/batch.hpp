#pragma once
// Batched contact kernels: the pair loop hands the contact stages a fixed-size block of contacts
// in structure-of-arrays form, so that a law or friction model that provides a batch kernel is
// compiled into SIMD code (the scalar kernels are latency-bound on their square roots and
// divisions: about 17 ns per contact). A policy without a batch kernel keeps working through the
// scalar path; the simulator picks the batched path only when every stage has one.
//
// The block always has `capacity` lanes. Lanes past `size` hold a benign dummy contact and their
// results are ignored: the loops then have a constant trip count (no scalar remainder whose
// rounding could differ from the vector body), so a contact's force does not depend on where it
// falls in a block, nor on the thread count.
//
// Conventions are those of ContactGeometry / NormalForce / PairForce (contact/geometry.hpp).
#include <concepts>
#include <cstdint>

#include "rheodem/contact/concepts.hpp"

namespace rheodem::contact {

template <std::size_t H>
struct ContactBatch {
  static constexpr std::size_t capacity = 32;
  static constexpr std::size_t history_size = H;
  std::size_t size = 0;  // real contacts in lanes [0, size)
  real dt = 0;
  bool update_history = false;
  // geometry (filled by the simulator)
  alignas(64) std::uint32_t tp[capacity];  // type-pair index into the parameter tables
  alignas(64) real nx[capacity], ny[capacity], nz[capacity];
  alignas(64) real overlap[capacity], r_eff[capacity], m_eff[capacity], c_i[capacity], c_j[capacity];
  alignas(64) real v_n[capacity], vtx[capacity], vty[capacity], vtz[capacity];
  alignas(64) real wx[capacity], wy[capacity], wz[capacity];  // omega_i - omega_j
  // normal stage
  alignas(64) real fn[capacity], fn_el[capacity], kn[capacity], kt[capacity], gamma_n[capacity], gamma_t[capacity];
  // friction stages: tangential force on i, torques on i and j (accumulated; zeroed by the simulator)
  alignas(64) real fx[capacity], fy[capacity], fz[capacity];
  alignas(64) real tix[capacity], tiy[capacity], tiz[capacity], tjx[capacity], tjy[capacity], tjz[capacity];
  // contact history, one row per history component (rows [h0, h0 + model's size) per model)
  alignas(64) real hist[H > 0 ? H : 1][capacity];
};

// Parameters of lane c. The simulator passes UniformParams when there is one grain type (the
// parameters are then loop-invariant) and a per-lane table lookup otherwise.
template <class P>
struct UniformParams {
  const P* p;
  const P& operator()(std::size_t) const { return *p; }
};

template <class L, std::size_t H>
concept BatchedLaw = ContactLaw<L> && requires(const L& law, UniformParams<typename L::Params> po, ContactBatch<H>& b) {
  { law.normal_batch(po, b) } -> std::same_as<void>;
};

template <class F, std::size_t H>
concept BatchedFriction =
    FrictionModel<F> && requires(const F& f, UniformParams<typename F::Params> po, ContactBatch<H>& b, std::size_t h0) {
      { f.apply_batch(po, b, h0) } -> std::same_as<void>;
    };

}  // namespace rheodem::contact
