#pragma once
// Rolling resistance as a constant directional torque: LIGGGHTS `rolling_friction cdt`
// (LIGGGHTS-PUBLIC 3.8.0 src/rolling_model_cdt.h; Ai et al. 2011 model A).
//   w_r = w_i - w_j (w_i for a wall);  if |w_r| > 0:
//   M = mu_r (k_n d) R* w_r/|w_r|, then M -= (M.n) n (no torsion torque);  torque_i -= M, torque_j += M.
// Uses the elastic normal force k_n d (no damping). No history. It chatters when w_r changes sign:
// it dissipates but cannot hold a static torque.
#include <cmath>

#include "rheodem/contact/batch.hpp"

namespace rheodem::contact::friction {

struct RollingCdt {
  static constexpr std::string_view keyword = "cdt";
  static constexpr std::size_t history_size = 0;
  static constexpr std::array<std::int8_t, 0> history_parity{};

  struct Params {
    real mu_r;
  };
  Params mix(const Material&, const Material&, const PairProps& ab) const { return {ab.mu_r}; }

  void apply(const Params& p, const ContactGeometry& g, const NormalForce& nf, std::span<real>,
             PairForce& out) const {
    const real w_mag = g.omega_rel.norm();
    if (w_mag > 0.0) {
      Vec3 m = (p.mu_r * nf.fn_elastic * g.r_eff / w_mag) * g.omega_rel;
      m -= m.dot(g.n) * g.n;
      out.torque_i -= m;
      out.torque_j += m;
    }
  }

  // The same torque over a block of contacts (contact/batch.hpp).
  template <class ParamOf, std::size_t H>
  void apply_batch(ParamOf&& param_of, ContactBatch<H>& b, std::size_t) const {
#pragma omp simd
    for (std::size_t c = 0; c < ContactBatch<H>::capacity; ++c) {
      const real wx = b.wx[c], wy = b.wy[c], wz = b.wz[c];
      const real w_mag = std::sqrt(wx * wx + wy * wy + wz * wz);
      const bool spin = w_mag > 0.0;
      const real mu_r = param_of(c).mu_r;
      const real s = spin ? mu_r * b.fn_el[c] * b.r_eff[c] / (spin ? w_mag : 1.0) : 0.0;
      real mx = s * wx, my = s * wy, mz = s * wz;
      const real mn = mx * b.nx[c] + my * b.ny[c] + mz * b.nz[c];
      mx -= mn * b.nx[c];
      my -= mn * b.ny[c];
      mz -= mn * b.nz[c];
      b.tix[c] -= mx;
      b.tiy[c] -= my;
      b.tiz[c] -= mz;
      b.tjx[c] += mx;
      b.tjy[c] += my;
      b.tjz[c] += mz;
    }
  }
};

static_assert(FrictionModel<RollingCdt>);
static_assert(BatchedFriction<RollingCdt, 3>);

}  // namespace rheodem::contact::friction
