#pragma once
// Hertz normal contact that never attracts, damped so that it returns the requested restitution.
//   S_n = 2 Y* sqrt(R* d),  k_n = 4/3 Y* sqrt(R* d),  k_t = S_t = 8 G* sqrt(R* d) = 8 G* a (Mindlin)
//   gamma_n = 2 sqrt(5/6) zeta sqrt(S_n m*),  gamma_t = 2 sqrt(5/6) zeta sqrt(S_t m*)
//   F_n = max(0, k_n d - gamma_n v_n)   (LIGGGHTS `limitForce on`, LAMMPS `limit_damping`)
// Stiffnesses and damping form are those of contact::Hertz; what differs is the clamp and zeta.
// With the clamp, Tsuji's zeta = -beta(e) (contact::Hertz) no longer returns e (it returns 0.55
// for e = 0.5): the grain leaves as soon as F_n reaches zero, before the overlap closes, and
// nothing pulls it back. In units of the impact (overlap d = v tau X, time tau s with
// tau^2 = m* / (K sqrt(v tau)), K = 4/3 Y* sqrt(R*)) every impact obeys
//   X'' = -max(0, X^{3/2} + sqrt(5) zeta X^{1/4} X'),  X(0) = 0, X'(0) = 1,
// and leaves with e = -X' where the bracket first vanishes on the way out: e depends on zeta
// alone, not on speed, size or stiffness. mix() inverts that curve (restitution_of_damping).
// e = 0 has no finite zeta: e(zeta) > 0 for every zeta (2.8e-4 at zeta = 30), so the law takes
// the same e in (0.05, 1] as every other (core/material.hpp).
#include <algorithm>
#include <cmath>

#include "rheodem/contact/batch.hpp"
#include "rheodem/contact/concepts.hpp"
#include "rheodem/contact/normal/hertz.hpp"

namespace rheodem::contact {

// Restitution of the clamped, damped Hertz impact above for damping ratio zeta >= 0 (RK4 in the
// impact's units, step 1e-3 of a contact lasting about 3.2: e to about 1e-6).
inline real clamped_hertz_restitution(real zeta) {
  if (zeta <= 0.0) return 1.0;
  const real a = std::sqrt(5.0) * zeta, h = 1e-3;
  auto force = [a](real x, real v) {  // the bracket, unclamped
    const real xp = x > 0.0 ? x : 0.0;
    const real s = std::sqrt(xp);
    return xp * s + a * std::sqrt(s) * v;
  };
  auto acc = [&](real x, real v) { return -std::max(0.0, force(x, v)); };
  real x = 0.0, v = 1.0;
  for (int n = 0; n < 1000000; ++n) {
    const real k1x = v, k1v = acc(x, v);
    const real k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const real k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const real k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
    x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    if (v < 0.0 && (x <= 0.0 || force(x, v) <= 0.0)) return -v;  // free flight from here on
  }
  return 0.0;  // (not reached for zeta <= 64)
}

// The zeta whose clamped impact returns e (bisection on the decreasing curve above).
inline real clamped_hertz_damping(real e) {
  require_range("restitution", e, 0.0, 1.0, true, false);
  if (e >= 1.0) return 0.0;
  real lo = 0.0, hi = 64.0;  // e(64) ~ 6e-5, below any e accepted
  for (int it = 0; it < 60; ++it) {
    const real mid = 0.5 * (lo + hi);
    (clamped_hertz_restitution(mid) > e ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

struct HertzClamped {
  static constexpr std::string_view keyword = "hertz/clamped";
  bool tangential_damping = true;

  struct Params {
    real y_eff;  // Pa
    real g_eff;  // Pa
    real zeta;   // >= 0, from the restitution coefficient (clamped_hertz_damping)
  };

  Params mix(const Material& a, const Material& b, const PairProps& ab) const {
    return {rheodem::y_eff(a, b), rheodem::g_eff(a, b), clamped_hertz_damping(ab.restitution)};
  }

  // One contact's normal stage: the arithmetic of both paths, normal() and normal_batch(), so
  // that they cannot drift apart. contact::Hertz's stiffnesses and damping form, with
  // gamma_t = gamma_n sqrt(S_t/S_n) = gamma_n sqrt(4 G*/Y*) (one square root fewer than
  // sqrt(S_t m*), and loop-invariant with one grain type), then the clamp.
  struct Terms {
    real kn, kt, gamma_n, gamma_t, fn_el, fn;
  };
  static Terms terms(const Params& p, real r_eff, real overlap, real m_eff, real v_n, real damp_t) {
    constexpr real sqrt_5_6 = 0.91287092917527685576;  // sqrt(5/6)
    const real sqrt_rd = std::sqrt(r_eff * overlap);
    const real sn = 2.0 * p.y_eff * sqrt_rd;
    Terms t;
    t.kn = 4.0 / 3.0 * p.y_eff * sqrt_rd;
    t.kt = 8.0 * p.g_eff * sqrt_rd;
    t.gamma_n = 2.0 * sqrt_5_6 * p.zeta * std::sqrt(sn * m_eff);
    t.gamma_t = damp_t * t.gamma_n * std::sqrt(4.0 * p.g_eff / p.y_eff);
    t.fn_el = t.kn * overlap;
    t.fn = std::max(0.0, t.fn_el - t.gamma_n * v_n);
    return t;
  }

  NormalForce normal(const Params& p, const ContactGeometry& g) const {
    const Terms t = terms(p, g.r_eff, g.overlap, g.m_eff, g.v_n, tangential_damping ? 1.0 : 0.0);
    NormalForce nf;
    nf.kn = t.kn, nf.kt = t.kt, nf.gamma_n = t.gamma_n, nf.gamma_t = t.gamma_t, nf.fn_elastic = t.fn_el, nf.fn = t.fn;
    return nf;
  }
  // The same over a block of contacts (contact/batch.hpp).
  template <class ParamOf, std::size_t H>
  void normal_batch(ParamOf&& param_of, ContactBatch<H>& b) const {
    const real damp_t = tangential_damping ? 1.0 : 0.0;
#pragma omp simd
    for (std::size_t c = 0; c < ContactBatch<H>::capacity; ++c) {
      const Terms t = terms(param_of(c), b.r_eff[c], b.overlap[c], b.m_eff[c], b.v_n[c], damp_t);
      b.kn[c] = t.kn, b.kt[c] = t.kt, b.gamma_n[c] = t.gamma_n, b.gamma_t[c] = t.gamma_t, b.fn_el[c] = t.fn_el, b.fn[c] = t.fn;
    }
  }

  // Undamped Hertz collision time (the time-step guard's), as contact::Hertz.
  real collision_time(const Params& p, real m_eff, real r_eff, real v) const {
    return hertz().collision_time({p.y_eff, p.g_eff, -p.zeta}, m_eff, r_eff, v);
  }

 private:
  Hertz hertz() const { return Hertz{.tangential_damping = tangential_damping}; }
};

static_assert(ContactLaw<HertzClamped>);
static_assert(BatchedLaw<HertzClamped, 3>);

}  // namespace rheodem::contact
