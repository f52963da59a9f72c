#pragma once
// Coulomb sliding friction with an incremental tangential spring: LIGGGHTS `tangential history`
// (LIGGGHTS-PUBLIC 3.8.0 src/tangential_model_history.h).
// History: xi (3 reals), the accumulated tangential displacement of i relative to j at the contact;
// zeroed when the pair separates; sign flips when (i, j) is swapped.
// Each step:
//   1. xi += v_tr dt                 (only when the history may advance, i.e. not during setup)
//   2. xi -= (xi.n) n                (projection onto the tangent plane, no rescaling)
//   3. F_t = -k_t xi
//   4. if k_t|xi| > mu_s |F_n|: F_t *= mu_s|F_n| / (k_t|xi|), xi = -F_t/k_t, no dashpot (sliding)
//      else F_t -= gamma_t v_tr  (stick; |F_t| may exceed the cap for a step, as in LIGGGHTS)
//   5. torque_i = -c_i n x F_t, torque_j = -c_j n x F_t
#include <cmath>

#include "rheodem/contact/batch.hpp"

namespace rheodem::contact::friction {

struct SlidingHistory {
  static constexpr std::string_view keyword = "history";
  static constexpr std::size_t history_size = 3;
  static constexpr std::array<std::int8_t, 3> history_parity{-1, -1, -1};

  struct Params {
    real mu_s;
  };
  Params mix(const Material&, const Material&, const PairProps& ab) const { return {ab.mu_s}; }

  void apply(const Params& p, const ContactGeometry& g, const NormalForce& nf, std::span<real> hist,
             PairForce& out) const {
    Vec3 xi(hist[0], hist[1], hist[2]);
    if (g.update_history) {
      xi += g.v_tr * g.dt;
      xi -= xi.dot(g.n) * g.n;
    }
    const real xi_mag = xi.norm();
    Vec3 ft = -nf.kt * xi;
    const real ft_shear = nf.kt * xi_mag;
    const real ft_cap = p.mu_s * std::abs(nf.fn);
    if (ft_shear > ft_cap) {
      if (xi_mag != 0.0) {
        ft *= ft_cap / ft_shear;
        xi = -ft / nf.kt;
      } else {
        ft.setZero();
      }
    } else {
      ft -= nf.gamma_t * g.v_tr;
    }
    hist[0] = xi[0];
    hist[1] = xi[1];
    hist[2] = xi[2];
    out.add_tangential(ft, g.n, g.c_i, g.c_j);
  }

  // The same steps over a block of contacts (contact/batch.hpp), branch-free: history rows
  // [h0, h0 + 3) of the block hold xi.
  template <class ParamOf, std::size_t H>
  void apply_batch(ParamOf&& param_of, ContactBatch<H>& b, std::size_t h0) const {
    if (b.update_history)
      kernel<true>(param_of, b, h0);
    else
      kernel<false>(param_of, b, h0);
  }

 private:
  template <bool Update, class ParamOf, std::size_t H>
  static void kernel(ParamOf& param_of, ContactBatch<H>& b, std::size_t h0) {
    real* const hx = b.hist[h0];
    real* const hy = b.hist[h0 + 1];
    real* const hz = b.hist[h0 + 2];
    const real dt = b.dt;
#pragma omp simd
    for (std::size_t c = 0; c < ContactBatch<H>::capacity; ++c) {
      const real nx = b.nx[c], ny = b.ny[c], nz = b.nz[c];
      real x = hx[c], y = hy[c], z = hz[c];
      if constexpr (Update) {
        x += b.vtx[c] * dt;
        y += b.vty[c] * dt;
        z += b.vtz[c] * dt;
        const real xn = x * nx + y * ny + z * nz;
        x -= xn * nx;
        y -= xn * ny;
        z -= xn * nz;
      }
      const real kt = b.kt[c];
      const real xi_mag = std::sqrt(x * x + y * y + z * z);
      const real shear = kt * xi_mag;
      const real cap = param_of(c).mu_s * std::abs(b.fn[c]);
      const bool slide = shear > cap;  // implies xi_mag > 0, as cap >= 0
      const real scale = cap / (slide ? shear : 1.0);
      const real gt = b.gamma_t[c];
      const real fx = slide ? -kt * x * scale : -kt * x - gt * b.vtx[c];
      const real fy = slide ? -kt * y * scale : -kt * y - gt * b.vty[c];
      const real fz = slide ? -kt * z * scale : -kt * z - gt * b.vtz[c];
      hx[c] = slide ? -fx / kt : x;
      hy[c] = slide ? -fy / kt : y;
      hz[c] = slide ? -fz / kt : z;
      const real nxf_x = ny * fz - nz * fy, nxf_y = nz * fx - nx * fz, nxf_z = nx * fy - ny * fx;
      b.fx[c] += fx;
      b.fy[c] += fy;
      b.fz[c] += fz;
      b.tix[c] -= b.c_i[c] * nxf_x;
      b.tiy[c] -= b.c_i[c] * nxf_y;
      b.tiz[c] -= b.c_i[c] * nxf_z;
      b.tjx[c] -= b.c_j[c] * nxf_x;
      b.tjy[c] -= b.c_j[c] * nxf_y;
      b.tjz[c] -= b.c_j[c] * nxf_z;
    }
  }
};

static_assert(FrictionModel<SlidingHistory>);
static_assert(BatchedFriction<SlidingHistory, 3>);

}  // namespace rheodem::contact::friction
