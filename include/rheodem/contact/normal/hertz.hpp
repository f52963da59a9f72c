#pragma once
// Hertz normal contact with Tsuji-type damping: LIGGGHTS `model hertz`
// (LIGGGHTS-PUBLIC 3.8.0 src/normal_model_hertz.h).
//   S_n = 2 Y* sqrt(R* d),  S_t = 8 G* sqrt(R* d)
//   k_n = 4/3 Y* sqrt(R* d), k_t = S_t
//   gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*),  gamma_t = -2 sqrt(5/6) beta sqrt(S_t m*)
//   F_n = k_n d - gamma_n v_n        (elastic part 4/3 Y* sqrt(R*) d^{3/2})
// No history. Valid for small overlaps (d << R); F_n may turn slightly negative at the end of a
// collision (LIGGGHTS default limitForce off), which is kept for force-for-force agreement.
#include <cmath>
#include <numbers>

#include "rheodem/contact/batch.hpp"

namespace rheodem::contact {

struct Hertz {
  static constexpr std::string_view keyword = "hertz";
  bool tangential_damping = true;  // LIGGGHTS `tangential_damping on` (default)

  struct Params {
    real y_eff;  // Pa
    real g_eff;  // Pa
    real beta;   // <= 0, from the restitution coefficient
  };

  Params mix(const Material& a, const Material& b, const PairProps& ab) const {
    return {rheodem::y_eff(a, b), rheodem::g_eff(a, b), beta_from_restitution(ab.restitution)};
  }

  NormalForce normal(const Params& p, const ContactGeometry& g) const {
    constexpr real sqrt_5_6 = 0.91287092917527685576;  // sqrt(5/6)
    const real sqrt_rd = std::sqrt(g.r_eff * g.overlap);
    const real sn = 2.0 * p.y_eff * sqrt_rd;
    const real st = 8.0 * p.g_eff * sqrt_rd;
    NormalForce nf;
    nf.kn = 4.0 / 3.0 * p.y_eff * sqrt_rd;
    nf.kt = st;
    nf.gamma_n = -2.0 * sqrt_5_6 * p.beta * std::sqrt(sn * g.m_eff);
    nf.gamma_t = tangential_damping ? -2.0 * sqrt_5_6 * p.beta * std::sqrt(st * g.m_eff) : 0.0;
    nf.fn_elastic = nf.kn * g.overlap;
    nf.fn = nf.fn_elastic - nf.gamma_n * g.v_n;
    return nf;
  }

  // The same law over a block of contacts (contact/batch.hpp); one square root fewer per contact:
  // gamma_t = gamma_n sqrt(st/sn) = gamma_n sqrt(4 G*/Y*), the square root taken once per block.
  template <class ParamOf, std::size_t H>
  void normal_batch(ParamOf&& param_of, ContactBatch<H>& b) const {
    constexpr real sqrt_5_6 = 0.91287092917527685576;
    const real damp_t = tangential_damping ? 1.0 : 0.0;
#pragma omp simd
    for (std::size_t c = 0; c < ContactBatch<H>::capacity; ++c) {
      const Params& p = param_of(c);
      const real sqrt_rd = std::sqrt(b.r_eff[c] * b.overlap[c]);
      const real sn = 2.0 * p.y_eff * sqrt_rd;
      b.kn[c] = 4.0 / 3.0 * p.y_eff * sqrt_rd;
      b.kt[c] = 8.0 * p.g_eff * sqrt_rd;
      const real gn = -2.0 * sqrt_5_6 * p.beta * std::sqrt(sn * b.m_eff[c]);
      b.gamma_n[c] = gn;
      b.gamma_t[c] = damp_t * gn * std::sqrt(4.0 * p.g_eff / p.y_eff);
      b.fn_el[c] = b.kn[c] * b.overlap[c];
      b.fn[c] = b.fn_el[c] - gn * b.v_n[c];
    }
  }

  // Undamped Hertz collision time for impact speed v: F = K d^{3/2}, K = 4/3 Y* sqrt(R*);
  // d_max = (5 m* v^2 / (4 K))^{2/5}, t_c = 2.9432 d_max / v (e.g. Johnson, Contact Mechanics, 11.2).
  real collision_time(const Params& p, real m_eff, real r_eff, real v) const {
    const real k = 4.0 / 3.0 * p.y_eff * std::sqrt(r_eff);
    const real d_max = std::pow(5.0 * m_eff * v * v / (4.0 * k), 0.4);
    return 2.9432 * d_max / v;
  }
};

static_assert(ContactLaw<Hertz>);
static_assert(BatchedLaw<Hertz, 3>);

}  // namespace rheodem::contact
