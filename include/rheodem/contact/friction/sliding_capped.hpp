#pragma once
// Coulomb friction on a tangential spring-dashpot whose whole force is capped at mu_s F_n:
// the friction of the consistent composition (sim/presets.hpp). Against SlidingHistory (LIGGGHTS
// `tangential history`) it differs in three ways, each a template or member option:
//   - the cap holds in both branches: |F_t| <= mu_s max(F_n, 0), dashpot included, so no step
//     exceeds Coulomb's bound and no friction acts while F_n <= 0;
//   - the lever arm is a template parameter (contact/lever_arm.hpp; R by default);
//   - the spring is incremental or total (TangentialSpring): k_t comes from the law
//     (8 G* a for Hertz, Mindlin's no-slip stiffness) and multiplies either each increment of
//     tangential displacement (dF_s = -k_t(d) v_tr dt, Mindlin's incremental form, history = F_s)
//     or the total displacement (F_s = -k_t(d) xi, LIGGGHTS's form, history = xi).
// Each step (incremental; the total form keeps xi and F_s = -k_t xi instead):
//   1. F_s is projected onto the tangent plane and given back its length, then F_s += -k_t v_tr dt
//   2. F_t = F_s - gamma_t v_tr
//   3. if |F_t| > mu_s max(F_n, 0): F_t *= cap/|F_t| and F_s = F_t (the spring holds the sliding force)
//   4. torque_i = -c_i n x F_t, torque_j = -c_j n x F_t
// History (3 reals) flips sign when (i, j) is swapped, and is zeroed when the pair separates.
#include <cmath>

#include "rheodem/contact/batch.hpp"
#include "rheodem/contact/concepts.hpp"
#include "rheodem/contact/lever_arm.hpp"

namespace rheodem::contact::friction {

enum class TangentialSpring : std::uint8_t { incremental, total };

template <LeverArm Lever = LeverArm::radius, TangentialSpring Spring = TangentialSpring::incremental>
struct SlidingCapped {
  static constexpr std::string_view keyword = "history/capped";
  static constexpr std::size_t history_size = 3;
  static constexpr std::array<std::int8_t, 3> history_parity{-1, -1, -1};
  static constexpr LeverArm lever_arm = Lever;

  struct Params {
    real mu_s;
  };
  Params mix(const Material&, const Material&, const PairProps& ab) const { return {ab.mu_s}; }

  void apply(const Params& p, const ContactGeometry& g, const NormalForce& nf, std::span<real> hist,
             PairForce& out) const {
    real fx, fy, fz;
    const Vec3& n = g.n;
    const Vec3& v = g.v_tr;
    if (g.update_history)
      step<true>(p.mu_s, g.dt, n[0], n[1], n[2], v[0], v[1], v[2], nf.kt, nf.gamma_t, nf.fn, hist[0], hist[1], hist[2], fx, fy, fz);
    else
      step<false>(p.mu_s, g.dt, n[0], n[1], n[2], v[0], v[1], v[2], nf.kt, nf.gamma_t, nf.fn, hist[0], hist[1], hist[2], fx, fy, fz);
    out.add_tangential(Vec3(fx, fy, fz), g.n, g.c_i, g.c_j);
  }

  // The same over a block of contacts (contact/batch.hpp): history rows [h0, h0 + 3).
  template <class ParamOf, std::size_t H>
  void apply_batch(ParamOf&& param_of, ContactBatch<H>& b, std::size_t h0) const {
    if (b.update_history)
      block<true>(param_of, b, h0);
    else
      block<false>(param_of, b, h0);
  }

 private:
  // One contact's steps 1-3 (the header's list), the arithmetic of both paths, branch-free and
  // on scalars so that the block's loop is SIMD code. h: the history (F_s or xi), in and out;
  // f: F_t.
  template <bool Update>
  static void step(real mu_s, real dt, real nx, real ny, real nz, real vx, real vy, real vz, real kt, real gt, real fn,
                   real& hx, real& hy, real& hz, real& fx, real& fy, real& fz) {
    real x = hx, y = hy, z = hz;
    if constexpr (Update) {
      // the stored part turns with the tangent plane, keeping its length
      const real len = std::sqrt(x * x + y * y + z * z);
      const real hn = x * nx + y * ny + z * nz;
      x -= hn * nx, y -= hn * ny, z -= hn * nz;
      const real turned = std::sqrt(x * x + y * y + z * z);
      const real keep = turned > 0.0 ? len / (turned > 0.0 ? turned : 1.0) : 1.0;
      const real k = (Spring == TangentialSpring::incremental ? -kt : 1.0) * dt;
      x = x * keep + k * vx, y = y * keep + k * vy, z = z * keep + k * vz;
    }
    const real s = Spring == TangentialSpring::incremental ? 1.0 : -kt;  // F_s = s h
    fx = s * x - gt * vx, fy = s * y - gt * vy, fz = s * z - gt * vz;
    const real cap = mu_s * std::max(fn, 0.0);
    const real mag = std::sqrt(fx * fx + fy * fy + fz * fz);
    const bool slide = mag > cap;  // implies mag > 0, as cap >= 0
    const real scale = slide ? cap / (slide ? mag : 1.0) : 1.0;
    fx *= scale, fy *= scale, fz *= scale;
    // sliding: the spring holds the sliding force (total: xi = -F_t / k_t)
    if constexpr (Spring == TangentialSpring::incremental) {
      hx = slide ? fx : x, hy = slide ? fy : y, hz = slide ? fz : z;
    } else {
      const bool stiff = kt > 0.0;
      const real k = stiff ? kt : 1.0;
      hx = slide ? (stiff ? -fx / k : 0.0) : x, hy = slide ? (stiff ? -fy / k : 0.0) : y, hz = slide ? (stiff ? -fz / k : 0.0) : z;
    }
  }

  template <bool Update, class ParamOf, std::size_t H>
  static void block(ParamOf& param_of, ContactBatch<H>& b, std::size_t h0) {
    real* const hx = b.hist[h0];
    real* const hy = b.hist[h0 + 1];
    real* const hz = b.hist[h0 + 2];
#pragma omp simd
    for (std::size_t c = 0; c < ContactBatch<H>::capacity; ++c) {
      const real nx = b.nx[c], ny = b.ny[c], nz = b.nz[c];
      real fx, fy, fz;
      step<Update>(param_of(c).mu_s, b.dt, nx, ny, nz, b.vtx[c], b.vty[c], b.vtz[c], b.kt[c], b.gamma_t[c], b.fn[c], hx[c], hy[c],
                   hz[c], fx, fy, fz);
      // F_t and its torques, as PairForce::add_tangential
      const real nxf_x = ny * fz - nz * fy, nxf_y = nz * fx - nx * fz, nxf_z = nx * fy - ny * fx;
      b.fx[c] += fx, b.fy[c] += fy, b.fz[c] += fz;
      b.tix[c] -= b.c_i[c] * nxf_x, b.tiy[c] -= b.c_i[c] * nxf_y, b.tiz[c] -= b.c_i[c] * nxf_z;
      b.tjx[c] -= b.c_j[c] * nxf_x, b.tjy[c] -= b.c_j[c] * nxf_y, b.tjz[c] -= b.c_j[c] * nxf_z;
    }
  }
};

static_assert(FrictionModel<SlidingCapped<>>);
static_assert(FrictionModel<SlidingCapped<LeverArm::reduced, TangentialSpring::total>>);
static_assert(BatchedFriction<SlidingCapped<>, 3>);

}  // namespace rheodem::contact::friction
