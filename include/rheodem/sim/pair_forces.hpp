#pragma once
// PairForces<Law, Friction>: the pair pass over the contacts of a neighbour list, in two passes.
// Pass 1 (gather) finds the listed pairs that overlap and compacts them, without a branch on
// the overlap, and clears the histories of the contacts that ended; pass 2 (forces) computes
// their forces in one loop without the per-pair overlap branch, scalar or in SIMD blocks (the
// contact stages' batch kernels: contact/batch.hpp), and hands them to a ForceScatter
// (threads/force_records.hpp), which writes them into the store or records them for the
// grain's owner thread. Forces see positions x(n) and half-step velocities v(n - 1/2).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "rheodem/contact/batch.hpp"
#include "rheodem/contact/concepts.hpp"
#include "rheodem/neighbor/verlet_list.hpp"
#include "rheodem/particles/particle_store.hpp"
#include "rheodem/sim/contact_model.hpp"
#include "rheodem/sim/contact_record.hpp"
#include "rheodem/sim/fault.hpp"
#include "rheodem/sim/options.hpp"
#include "rheodem/threads/cache_line.hpp"
#include "rheodem/threads/force_records.hpp"

namespace rheodem {

template <contact::ContactLaw Law, contact::FrictionModel Friction>
class PairForces {
 public:
  static constexpr std::size_t H = Friction::history_size;
  using Model = ContactModel<Law, Friction>;
  using List = neighbor::VerletList<H>;
  static constexpr real lever_share = Model::lever_share;
  // Whether pass 2 can take the batched (SIMD) path: every contact stage has a kernel.
  static constexpr bool batched = contact::BatchedLaw<Law, H> && contact::BatchedFriction<Friction, H>;

  // box: the domain's lengths (periodic images of the list's pairs).
  PairForces(const Vec3& box, const SimulatorOptions& o)
      : image_shift_(List::image_shifts(box)),
        dt_(o.dt),
        two_body_(o.frozen_mass == FrozenMass::two_body),
        batch_kernels_(o.batch_kernels) {}

  // The overlapping pairs of one thread's owner range (pass 1 of the pair loop).
  struct CompactPairs {
    std::uint32_t k0 = 0;                // list slot of the range's first pair
    std::uint64_t epoch = UINT64_MAX;    // epoch of the flags
    std::vector<std::uint8_t, threads::LineAllocator<std::uint8_t>> touching, prev;  // per listed pair: overlap flag, now and at the last step
    std::vector<std::uint32_t, threads::LineAllocator<std::uint32_t>> l;   // contacts [0, m): local slot (list slot k = k0 + l)
    std::size_t m = 0;
    bool have_prev = false;              // prev holds the last step's flags of the same pairs (gather_begin)
    std::size_t memory_bytes() const { return detail::capacity_bytes(touching, prev, l); }
  };

  // Scratch of the batched pass 2, per thread: the policies' block plus the gathered grain data.
  struct Block {
    using Batch = contact::ContactBatch<H>;
    static constexpr std::size_t cap = Batch::capacity;
    Batch b;
    alignas(64) real dx[cap], dy[cap], dz[cap], vx[cap], vy[cap], vz[cap];
    alignas(64) real wix[cap], wiy[cap], wiz[cap], wjx[cap], wjy[cap], wjz[cap];
    alignas(64) real ri[cap], rj[cap], mi[cap], mj[cap], mobile_mass[cap], ratio[cap];
  };

  // Whether every grain, glued ones included, has the same radius and mass (monodisperse
  // layers: the paper's case); the pair passes then use constants instead of loading them per
  // pair. Decided at each rebuild: radii and masses change only with one (particles()).
  void find_uniform(const ParticleStore& s) {
    const std::size_t n = s.size();
    uniform_ = {};
    if (n == 0) return;
    const real r = s.radius[0], m = s.mass[0];
    bool same = std::isfinite(r) && std::isfinite(m) && r > 0 && m > 0;
    for (std::size_t i = 1; i < n && same; ++i) same = s.radius[i] == r && s.mass[i] == m;
    if (same) uniform_ = {true, r, m, r * r / (r + r), m * m / (m + m)};  // as ri rj / (ri + rj) and mi mj / (mi + mj)
  }
  // Pass 1 of the pair loop over the pairs owned by grains [i0, i1): gathers the overlapping
  // pairs into cp without branching on the overlap (a listed pair overlaps about half the time:
  // a branch there is mispredicted constantly) and clears the history of the others. Returns
  // the number of contacts (cp.m). Only a listed pair that touched at the last step can hold a
  // history, so when cp still holds the last step's flags for the same pairs (same list, same
  // split: epoch) only the contacts that just ended are cleared (a rare, well predicted
  // branch), and the histories of the others are not even read.
  std::size_t gather(std::size_t i0, std::size_t i1, CompactPairs& cp, const ParticleStore& s, List& list, std::uint64_t epoch) const {
    gather_begin(i0, i1, cp, list, epoch);
    gather_flags(cp, s, list);
    return gather_compact(cp, list);
  }
 private:
  // gather's three steps: the list's rows for this range, the overlap flags (positions
  // only), and the compaction, which also clears ended contacts' histories.
  static void gather_begin(std::size_t i0, std::size_t i1, CompactPairs& cp, const List& list, std::uint64_t epoch) {
    const std::size_t listed = list.offset[i1] - list.offset[i0];
    cp.have_prev = cp.epoch == epoch && cp.k0 == list.offset[i0] && cp.touching.size() == listed;
    cp.touching.swap(cp.prev);  // the last step's flags
    cp.k0 = list.offset[i0];
    cp.epoch = epoch;
    cp.l.resize(listed);
    cp.touching.resize(listed);
  }
  // (a) separations and overlap flags of the listed pairs, flat over the pairs: iterations are
  // independent (uniform grains: one contact distance, and no loads of the radii)
  void gather_flags(CompactPairs& cp, const ParticleStore& s, const List& list) const {
    std::uint8_t* const ct = cp.touching.data();
    // raw pointers: the stores below cannot alias the vectors' bookkeeping, the loads stay hoisted
    const Vec3* const x = s.x.data();
    const real* const rad = s.radius.data();
    const std::uint32_t* const partner = list.partner.data();
    const std::uint32_t* const owner = list.owner.data();
    const std::uint8_t* const image = list.image.data();
    const Vec3* const shift = image_shift_.data();
    const std::uint32_t k0 = cp.k0;
    const std::size_t listed = cp.touching.size();
    auto flags = [&](auto uniform) {
      const real radsum0 = uniform_.r + uniform_.r;
      for (std::size_t l = 0; l < listed; ++l) {
        const std::uint32_t k = k0 + static_cast<std::uint32_t>(l), i = owner[k], j = partner[k];
        const Vec3 d = separation(x[i], x[j], shift[image[k]]);
        const real radsum = uniform ? radsum0 : rad[i] + rad[j];
        ct[l] = d.squaredNorm() < radsum * radsum ? 1 : 0;
      }
    };
    if (uniform_.on)
      flags(std::true_type{});
    else
      flags(std::false_type{});
  }
  // (b) compaction: only the running count links iterations (not the
  // flag's arithmetic). Two loops, not one testing have_prev inside: merged, pass 1 took 10 %
  // longer (g++ 12 did not split it).
  static std::size_t gather_compact(CompactPairs& cp, List& list) {
    const std::size_t listed = cp.touching.size();
    std::uint32_t* const cl = cp.l.data();
    const std::uint8_t* const ct = cp.touching.data();
    const std::uint8_t* const prev = cp.prev.data();
    [[maybe_unused]] real* const hist = list.hist.data();
    [[maybe_unused]] const std::uint32_t k0 = cp.k0;
    std::size_t m = 0;
    if (H == 0 || cp.have_prev) {
      for (std::size_t l = 0; l < listed; ++l) {
        const bool touching = ct[l] != 0;
        cl[m] = static_cast<std::uint32_t>(l);
        m += touching ? 1 : 0;
        if constexpr (H > 0)
          if (prev[l] > ct[l]) std::fill_n(hist + (std::size_t{k0} + l) * H, H, 0.0);  // contact just ended
      }
    } else {  // new list or split: clear every history of a pair that does not touch
      for (std::size_t l = 0; l < listed; ++l) {
        const bool touching = ct[l] != 0;
        cl[m] = static_cast<std::uint32_t>(l);
        m += touching ? 1 : 0;
        if constexpr (H > 0) {
          real* h = hist + (std::size_t{k0} + l) * H;
          for (std::size_t q = 0; q < H; ++q) h[q] = touching ? h[q] : 0.0;
        }
      }
    }
    cp.m = m;
    return m;
  }

  // x_i - x_j in the pair's periodic image (= the boundary's min_image, without rounding). Pass 1
  // and pass 2 both compute it here, so they get the same bits; pass 2 recomputes it rather than
  // reading a stored copy (the grains' positions are in cache then, and a copy would cost 24
  // bytes per listed pair written and read each step).
  static Vec3 separation(const Vec3& xi, const Vec3& xj, const Vec3& image_shift) {
    Vec3 d = xi - xj;
    d += image_shift;
    return d;
  }
  Vec3 separation(std::uint32_t k, const ParticleStore& s, const List& list) const {
    return separation(s.x[list.owner[k]], s.x[list.partner[k]], image_shift_[list.image[k]]);
  }

 public:
  // Pass 2: forces of the contacts [c0, c1) of cp, accumulated into f_out and tq_out; returns
  // the largest relative overlap seen.
  WorstOverlap forces(const CompactPairs& cp, std::size_t c0, std::size_t c1, bool update_history, const ParticleStore& s,
                      List& list, const Model& model, const threads::ForceScatter& out, std::vector<ContactRecord>* record,
                      Block& blk) const {
    if constexpr (batched)
      if (batch_kernels_) return batched_forces(cp, c0, c1, update_history, s, list, model, out, record, blk);
    const std::size_t nm = s.n_mobile(), nt = model.ntypes;
    const bool two_body = two_body_;
    const std::uint32_t* const partner = list.partner.data();
    WorstOverlap worst;
    for (std::size_t c = c0; c < c1; ++c) {
      const std::uint32_t l = cp.l[c], k = cp.k0 + l, i = list.owner[k], j = partner[k];
      const Vec3 d = separation(k, s, list);
      const real ri = s.radius[i], rj = s.radius[j], mi = s.mass[i], mj = s.mass[j];
      const real radsum = ri + rj;
      const real r = std::sqrt(d.squaredNorm());
      contact::ContactGeometry g;
      g.dt = dt_;
      g.update_history = update_history;
      g.m_i = s.mass[i];
      g.r_i = s.radius[i];
      g.n = d / r;
      g.overlap = radsum - r;
      g.r_eff = ri * rj / radsum;
      g.m_eff = (j >= nm && !two_body) ? mi : mi * mj / (mi + mj);
      g.m_j = mj;
      g.r_j = rj;
      g.c_i = ri - lever_share * g.overlap;
      g.c_j = rj - lever_share * g.overlap;
      g.is_wall = false;
      const real ratio = g.overlap / std::min(ri, rj);
      if (ratio > worst.ratio) worst = {ratio, i, j};
      const Vec3 wi = s.omega[i], wj = s.omega[j];
      const Vec3 vr = s.v[i] - s.v[j];
      g.v_n = vr.dot(g.n);
      g.v_tr = (vr - g.v_n * g.n) - (g.c_i * wi + g.c_j * wj).cross(g.n);
      g.omega_rel = wi - wj;
      const std::size_t tp = s.type[i] * nt + s.type[j];
      contact::PairForce pf;
      const Vec3 f = model.force(tp, g, list.hist.data() + std::size_t{k} * H, pf);
      out.add(i, f, pf.torque_i);
      out.add(j, -f, pf.torque_j);
      if (record) record->push_back({i, j, d, f});
    }
    return worst;
  }

 private:
  // Pass 2 of the pair loop on the batched path: blocks of `capacity` contacts go through a
  // scalar gather (grain data by index), a SIMD geometry loop, the policies' SIMD kernels, and a
  // scalar scatter of forces, torques and history.
  WorstOverlap batched_forces(const CompactPairs& cp, std::size_t c_begin, std::size_t c_end, bool update_history,
                              const ParticleStore& s, List& list, const Model& model, const threads::ForceScatter& out,
                              std::vector<ContactRecord>* record, Block& blk) const {
    constexpr std::size_t cap = Block::cap;
    const std::size_t nm = s.n_mobile(), nt = model.ntypes;
    const bool two_body = two_body_;
    const std::uint32_t* const partner = list.partner.data();
    const std::uint32_t* const owner = list.owner.data();
    real* const hist = list.hist.data();
    auto& b = blk.b;
    b.dt = dt_;
    b.update_history = update_history;
    WorstOverlap worst;
    for (std::size_t c0 = c_begin; c0 < c_end; c0 += cap) {
      const std::size_t nb = std::min(cap, c_end - c0);
      b.size = nb;
      // whether every force of the block goes straight into the store (always with one thread;
      // contacts are in row order): then the scatter tests no force on its own
      const bool all_direct = !out.foreign || (owner[cp.k0 + cp.l[c0]] >= out.direct_lo &&
                                               owner[cp.k0 + cp.l[c0 + nb - 1]] < out.direct_hi);
      for (std::size_t c = 0; c < nb; ++c) {  // gather
        const std::uint32_t l = cp.l[c0 + c], k = cp.k0 + l, i = owner[k], j = partner[k];
        const Vec3 d = separation(k, s, list);
        const Vec3 &vi = s.v[i], &vj = s.v[j], &wi = s.omega[i], &wj = s.omega[j];
        blk.dx[c] = d[0], blk.dy[c] = d[1], blk.dz[c] = d[2];
        blk.vx[c] = vi[0] - vj[0], blk.vy[c] = vi[1] - vj[1], blk.vz[c] = vi[2] - vj[2];
        blk.wix[c] = wi[0], blk.wiy[c] = wi[1], blk.wiz[c] = wi[2];
        blk.wjx[c] = wj[0], blk.wjy[c] = wj[1], blk.wjz[c] = wj[2];
        if (!uniform_.on) {  // (uniform: the geometry loop below takes the constants)
          blk.ri[c] = s.radius[i], blk.rj[c] = s.radius[j];
          blk.mi[c] = s.mass[i], blk.mj[c] = s.mass[j];
        }
        blk.mobile_mass[c] = (j >= nm && !two_body) ? 1.0 : 0.0;
        b.tp[c] = nt == 1 ? 0u : static_cast<std::uint32_t>(s.type[i] * nt + s.type[j]);
        for (std::size_t q = 0; q < H; ++q) b.hist[q][c] = hist[std::size_t{k} * H + q];
      }
      for (std::size_t c = nb; c < cap; ++c) {  // lanes past nb: a benign dummy contact (zero overlap)
        blk.dx[c] = blk.dy[c] = 0, blk.dz[c] = uniform_.on ? 2.0 * uniform_.r : 1.0;
        blk.vx[c] = blk.vy[c] = blk.vz[c] = 0;
        blk.wix[c] = blk.wiy[c] = blk.wiz[c] = blk.wjx[c] = blk.wjy[c] = blk.wjz[c] = 0;
        blk.ri[c] = blk.rj[c] = 0.5, blk.mi[c] = blk.mj[c] = 1.0, blk.mobile_mass[c] = 0;
        b.tp[c] = 0;
        for (std::size_t q = 0; q < H; ++q) b.hist[q][c] = 0;
      }
      if (uniform_.on)
        block_geometry<true>(blk);
      else
        block_geometry<false>(blk);
      if (nt == 1) {
        model.law.normal_batch(contact::UniformParams<typename Law::Params>{model.law_params.data()}, b);
        model.friction.apply_batch(contact::UniformParams<typename Friction::Params>{model.fric_params.data()}, b, 0);
      } else {
        const auto* lp = model.law_params.data();
        const auto* fp = model.fric_params.data();
        model.law.normal_batch([&](std::size_t c) -> const typename Law::Params& { return lp[b.tp[c]]; }, b);
        model.friction.apply_batch([&](std::size_t c) -> const typename Friction::Params& { return fp[b.tp[c]]; }, b, 0);
      }
      for (std::size_t c = 0; c < nb; ++c) {  // scatter
        const std::uint32_t k = cp.k0 + cp.l[c0 + c], i = owner[k], j = partner[k];
        const real fn = b.fn[c];
        const Vec3 f(fn * b.nx[c] + b.fx[c], fn * b.ny[c] + b.fy[c], fn * b.nz[c] + b.fz[c]);
        if (all_direct) {  // (most blocks: only those at a thread's seam hand forces over)
          out.f[i] += f, out.tq[i] += Vec3(b.tix[c], b.tiy[c], b.tiz[c]);
          out.f[j] += -f, out.tq[j] += Vec3(b.tjx[c], b.tjy[c], b.tjz[c]);
        } else {
          out.add(i, f, Vec3(b.tix[c], b.tiy[c], b.tiz[c]));
          out.add(j, -f, Vec3(b.tjx[c], b.tjy[c], b.tjz[c]));
        }
        for (std::size_t q = 0; q < H; ++q) hist[std::size_t{k} * H + q] = b.hist[q][c];
        if (blk.ratio[c] > worst.ratio) worst = {blk.ratio[c], i, j};
        if (record) record->push_back({i, j, Vec3(blk.dx[c], blk.dy[c], blk.dz[c]), f});
      }
    }
    return worst;
  }

  // The geometry of one block, as ContactGeometry in the scalar path. Uniform: every grain has
  // the radius and mass of uniform_, so the loads of pass 2's gather and two divisions per
  // contact are saved; the constants are computed with the same operations as here, so the
  // forces keep their bits.
  template <bool Uniform>
  void block_geometry(Block& blk) const {
    constexpr std::size_t cap = Block::cap;
    auto& b = blk.b;
    [[maybe_unused]] const real r0 = uniform_.r, reff0 = uniform_.r_eff, m0 = uniform_.m, meff0 = uniform_.m_eff;
#pragma omp simd
    for (std::size_t c = 0; c < cap; ++c) {
      const real dx = blk.dx[c], dy = blk.dy[c], dz = blk.dz[c];
      const real ri = Uniform ? r0 : blk.ri[c], rj = Uniform ? r0 : blk.rj[c], radsum = ri + rj;
      const real r = std::sqrt(dx * dx + dy * dy + dz * dz);
      const real nx = dx / r, ny = dy / r, nz = dz / r;
      const real overlap = radsum - r;
      b.nx[c] = nx, b.ny[c] = ny, b.nz[c] = nz;
      b.overlap[c] = overlap;
      if constexpr (Uniform) {
        b.r_eff[c] = reff0;
        b.m_eff[c] = blk.mobile_mass[c] > 0 ? m0 : meff0;
      } else {
        b.r_eff[c] = ri * rj / radsum;
        const real mi = blk.mi[c], mj = blk.mj[c];
        b.m_eff[c] = blk.mobile_mass[c] > 0 ? mi : mi * mj / (mi + mj);
      }
      const real ci = ri - lever_share * overlap, cj = rj - lever_share * overlap;
      b.c_i[c] = ci, b.c_j[c] = cj;
      blk.ratio[c] = overlap / std::min(ri, rj);
      const real vn = blk.vx[c] * nx + blk.vy[c] * ny + blk.vz[c] * nz;
      b.v_n[c] = vn;
      // v_tr = (v_r - v_n n) - (c_i w_i + c_j w_j) x n
      const real sx = ci * blk.wix[c] + cj * blk.wjx[c], sy = ci * blk.wiy[c] + cj * blk.wjy[c],
                 sz = ci * blk.wiz[c] + cj * blk.wjz[c];
      b.vtx[c] = (blk.vx[c] - vn * nx) - (sy * nz - sz * ny);
      b.vty[c] = (blk.vy[c] - vn * ny) - (sz * nx - sx * nz);
      b.vtz[c] = (blk.vz[c] - vn * nz) - (sx * ny - sy * nx);
      b.wx[c] = blk.wix[c] - blk.wjx[c], b.wy[c] = blk.wiy[c] - blk.wjy[c], b.wz[c] = blk.wiz[c] - blk.wjz[c];
      b.fx[c] = b.fy[c] = b.fz[c] = 0;
      b.tix[c] = b.tiy[c] = b.tiz[c] = b.tjx[c] = b.tjy[c] = b.tjz[c] = 0;
    }
  }


  struct UniformGrains {
    bool on = false;
    real r = 0, m = 0, r_eff = 0, m_eff = 0;
  };

  std::array<Vec3, 27> image_shift_{};  // per image code of the neighbour list
  UniformGrains uniform_;               // set at each rebuild (find_uniform)
  real dt_;
  bool two_body_, batch_kernels_;
};

}  // namespace rheodem
