#pragma once
// WallForces<H>: the contacts of mobile grains with the boundary's walls (boundary/concepts.hpp:
// any Wall type), their tangential histories (H reals per grain and wall, in store order), and
// the grains that can reach a wall before the next neighbour rebuild.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "rheodem/boundary/concepts.hpp"
#include "rheodem/contact/geometry.hpp"
#include "rheodem/core/config.hpp"
#include "rheodem/particles/particle_store.hpp"
#include "rheodem/sim/contact_record.hpp"
#include "rheodem/sim/fault.hpp"

namespace rheodem {

template <std::size_t H>
class WallForces {
 public:
  // Whether the candidates must be chosen (again) for nw walls: after a rebuild, a restart or a
  // change of the walls.
  bool due(std::size_t nw) const { return cand_nw_ != nw; }
  void invalidate() { cand_nw_ = SIZE_MAX; }

  // The grains that can touch a wall before the next rebuild. Since the last rebuild every
  // grain has moved less than `reach` in the lab frame (the rebuild check forces a rebuild
  // before that), so a grain whose reference position x_ref is farther than its radius plus
  // reach from every wall cannot reach one: it is skipped, and its wall history stays zero.
  // Chosen from the reference positions, so any moment between rebuilds is fine. Walls added
  // since the last call keep the histories of the old ones.
  template <boundary::Wall W>
  void choose_candidates(const std::vector<W>& walls, const ParticleStore& s, const std::vector<Vec3>& x_ref, real reach) {
    const std::size_t nw = walls.size(), nm = s.n_mobile();
    if constexpr (H > 0) {
      const std::size_t old_nw = nm > 0 ? hist_.size() / (nm * H) : 0;
      if (old_nw != nw || hist_.size() != nm * old_nw * H) {
        scratch_.assign(nm * nw * H, 0.0);
        if (hist_.size() == nm * old_nw * H)
          for (std::size_t i = 0; i < nm; ++i)
            for (std::size_t k = 0; k < std::min(nw, old_nw); ++k)
              std::copy_n(hist_.begin() + (i * old_nw + k) * H, H, scratch_.begin() + (i * nw + k) * H);
        hist_.swap(scratch_);
      }
    }
    cand_.clear();
    for (std::size_t i = 0; i < nm; ++i)
      for (const auto& w : walls)
        if (w.distance(x_ref[i]) < s.radius[i] + reach) {
          cand_.push_back(static_cast<std::uint32_t>(i));
          break;
        }
    cand_nw_ = nw;
  }

  // The store was permuted (perm over the nm mobile grains first): the histories follow.
  void permute(const std::vector<std::uint32_t>& perm, std::size_t nm, std::size_t nw) {
    if (nw == 0 || H == 0) return;
    hist_.resize(nm * nw * H, 0.0);
    scratch_.resize(hist_.size());
    for (std::size_t k = 0; k < nm; ++k)
      std::copy_n(hist_.begin() + perm[k] * nw * H, nw * H, scratch_.begin() + k * nw * H);
    hist_.swap(scratch_);
  }

  // Adds the wall contacts of the candidate grains in [i0, i1) to their forces and torques
  // (model: ContactModel), the worst overlap into w, and each contact to record if given.
  // Returns the first grain found beyond a wall and the wall (SIZE_MAX: none).
  template <boundary::Wall W, class Model>
  std::pair<std::size_t, std::size_t> add_forces(std::size_t i0, std::size_t i1, const std::vector<W>& walls, ParticleStore& s,
                                                 const Model& model, real dt, bool update_history, WorstOverlap& w,
                                                 std::vector<ContactRecord>* record) {
    std::size_t bad = SIZE_MAX, bad_wall = 0;
    const auto [a, b] = candidates_in(i0, i1);
    for (auto it = a; it != b; ++it)
      for (std::size_t k = 0; k < walls.size(); ++k)
        if (!contact(*it, k, walls, s, model, dt, update_history, w, record) && *it < bad) bad = *it, bad_wall = k;
    return {bad, bad_wall};
  }

  // What add_forces finds for [i0, i1) as faults, without the forces: the first grain beyond a
  // wall and the wall (SIZE_MAX: none), and the largest wall overlap into w, with the same tests
  // in the same order.
  template <boundary::Wall W>
  std::pair<std::size_t, std::size_t> faults(std::size_t i0, std::size_t i1, const std::vector<W>& walls,
                                             const ParticleStore& s, WorstOverlap& w) const {
    std::size_t bad = SIZE_MAX, bad_wall = 0;
    const auto [a, b] = candidates_in(i0, i1);
    for (auto it = a; it != b; ++it)
      for (std::size_t k = 0; k < walls.size(); ++k) {
        const std::size_t i = *it;
        const real dist = walls[k].distance(s.x[i]);
        const real overlap = s.radius[i] - dist;
        if (dist < 0) {
          if (i < bad) bad = i, bad_wall = k;
        } else if (overlap > 0 && overlap / s.radius[i] > w.ratio) {
          w = {overlap / s.radius[i], static_cast<std::uint32_t>(i), UINT32_MAX};
        }
      }
    return {bad, bad_wall};
  }

  // The histories, for checkpoints: empty, or H reals per mobile grain and wall.
  std::vector<real>& history() { return hist_; }
  const std::vector<real>& history() const { return hist_; }
  std::size_t memory_bytes() const { return detail::capacity_bytes(hist_, scratch_, cand_); }

 private:
  auto candidates_in(std::size_t i0, std::size_t i1) const {
    const auto a = std::lower_bound(cand_.begin(), cand_.end(), i0);
    return std::pair{a, std::lower_bound(a, cand_.end(), i1)};
  }

  // Contact of grain i with wall k; false when the grain is beyond the wall (a fault).
  template <boundary::Wall W, class Model>
  bool contact(std::size_t i, std::size_t k, const std::vector<W>& walls, ParticleStore& s, const Model& model, real dt,
               bool update_history, WorstOverlap& worst, std::vector<ContactRecord>* record) {
    const W& wall = walls[k];
    const real dist = wall.distance(s.x[i]);
    const real overlap = s.radius[i] - dist;
    real* h = hist_.data() + (i * walls.size() + k) * H;
    if (dist < 0) return false;
    if (overlap <= 0) {  // the common case: no division, no contact
      if constexpr (H > 0) std::fill_n(h, H, 0.0);
      return true;
    }
    if (overlap / s.radius[i] > worst.ratio) worst = {overlap / s.radius[i], static_cast<std::uint32_t>(i), UINT32_MAX};
    contact::ContactGeometry g;
    g.dt = dt;
    g.update_history = update_history;
    g.m_i = s.mass[i];
    g.r_i = s.radius[i];
    g.n = wall.normal(s.x[i]);
    g.overlap = overlap;
    g.r_eff = s.radius[i];
    g.m_eff = s.mass[i];
    g.m_j = 0;
    g.r_j = 0;
    g.c_i = s.radius[i] - Model::lever_share * overlap;
    g.c_j = 0;
    g.is_wall = true;
    const Vec3 vr = s.v[i] - wall.velocity(s.x[i]);
    g.v_n = vr.dot(g.n);
    g.v_tr = (vr - g.v_n * g.n) - (g.c_i * s.omega[i]).cross(g.n);
    // LIGGGHTS passes a wall's rolling models w_i scaled by (R - d/2)/(R - d) (its wr for walls
    // is c_i w_i / r with r the centre-wall distance); kept for force-for-force agreement. cdt
    // only uses the direction; epsd sees a relative difference of order overlap/(2R).
    g.omega_rel = (g.c_i / dist) * s.omega[i];
    contact::PairForce pf;
    const Vec3 f = model.force(model.pair_type(s.type[i], wall.type), g, h, pf);
    s.force[i] += f;
    s.torque[i] += pf.torque_i;
    if (record) record->push_back({static_cast<std::uint32_t>(i), UINT32_MAX, dist * g.n, f});
    return true;
  }

  std::vector<real> hist_, scratch_;
  std::vector<std::uint32_t> cand_;  // mobile grains that can reach a wall before the next rebuild
  std::size_t cand_nw_ = SIZE_MAX;   // wall count cand_ was chosen for (SIZE_MAX: choose again)
};

}  // namespace rheodem
