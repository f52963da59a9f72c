#pragma once
// DisplacementCheck: decides when a Verlet list built with skin s must be rebuilt, from the
// displacements relative to the local mean flow rather than in the lab frame.
//
// The classic rule rebuilds when some grain moved more than s/2 since the last build. In a
// flowing layer every grain moves with the mean flow, so that rule rebuilds every few steps
// although neighbours barely move relative to each other. Here the displacements d_i since the
// build are compared with u(z), the mean displacement of the grains in slabs of the reference
// height z (piecewise linear between slab centres, with largest slope G):
//   |d_i - d_j| <= |d_i - u(z_i)| + |d_j - u(z_j)| + G |z_i - z_j|.
// A pair that was not listed had |s_ij| >= r_i + r_j + s, so with e = max_i |d_i - u(z_i)| its
// distance is now at least (r_i + r_j + s)(1 - G) - 2e, which stays >= r_i + r_j while
//   2 e + G (2 R_max + s) <= s.
// The list is rebuilt as soon as that fails: no contact is ever missed, exactly as with the
// classic rule (which is the special case u = 0). Frozen grains take part with their
// displacement: 0, unless a rigid group moves them (sim/rigid_group.hpp).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "rheodem/core/vec.hpp"
#include "rheodem/particles/particle_store.hpp"

namespace rheodem::neighbor {

class DisplacementCheck {
 public:
  // After a rebuild: slabs of width `width` over the reference heights; the nodes of u(z) sit at
  // the mean reference height of each non-empty slab (so a linear shear is followed exactly).
  void reset(const std::vector<Vec3>& x_ref, real width) {
    const std::size_t n = x_ref.size();
    real z0 = INFINITY, z1 = -INFINITY;
    for (const Vec3& x : x_ref) z0 = std::min(z0, x[2]), z1 = std::max(z1, x[2]);
    if (n == 0) z0 = z1 = 0;
    // at most one slab per grain (and never a cast of an absurd extent): wider slabs only make
    // the bound more conservative
    const real max_bins = static_cast<real>(std::max<std::size_t>(1, n));
    if (!((z1 - z0) / width < max_bins)) width = (z1 - z0) / max_bins * (1.0 + 1e-12) + 1e-300;
    quantum_ = width / kUnitsPerWidth;
    inv_quantum_ = kUnitsPerWidth / width;
    const std::size_t nbins =
        std::min<std::size_t>(std::max<std::size_t>(1, n), static_cast<std::size_t>((z1 - z0) / width) + 1);
    // scratch kept as members: a rebuild allocates nothing once the sizes have settled
    std::vector<real>& zsum = zsum_;
    std::vector<std::uint32_t>& cnt = bin_count_;
    std::vector<std::uint32_t>& node_of_bin = node_of_bin_;
    zsum.assign(nbins, 0.0);
    cnt.assign(nbins, 0);
    home_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto b = std::min(nbins - 1, static_cast<std::size_t>(std::max(0.0, (x_ref[i][2] - z0) / width)));
      home_[i] = static_cast<std::uint32_t>(b);
      zsum[b] += x_ref[i][2];
      ++cnt[b];
    }
    // one node per non-empty slab, in z order; home_ becomes the node index
    node_of_bin.assign(nbins, 0);
    node_z_.clear();
    for (std::size_t b = 0; b < nbins; ++b)
      if (cnt[b] > 0) {
        node_of_bin[b] = static_cast<std::uint32_t>(node_z_.size());
        node_z_.push_back(zsum[b] / cnt[b]);
      }
    node_count_.assign(node_z_.size(), 0);
    lower_.resize(n);
    frac_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t a = node_of_bin[home_[i]];
      home_[i] = a;
      ++node_count_[a];
      // interpolation interval: the node below and the node above the grain's reference height
      const real z = x_ref[i][2];
      std::uint32_t lo = (z < node_z_[a] && a > 0) ? a - 1 : a;
      if (lo + 1 >= node_z_.size()) {  // above the top node (or a single node): constant
        lower_[i] = static_cast<std::uint32_t>(node_z_.size() - 1);
        frac_[i] = 0;
        continue;
      }
      lower_[i] = lo;
      frac_[i] = std::clamp((z - node_z_[lo]) / (node_z_[lo + 1] - node_z_[lo]), 0.0, 1.0);
    }
  }

  // Sums of displacements per node are kept in fixed point, in units of width / 2^32 (width:
  // the slab width of reset(), at least the skin): integer sums do not depend on the order of
  // the additions, so the rebuild decision, and with it the trajectory, is the same whatever
  // the number of threads and however the grains are split between them. The rounding (1e-10
  // of a slab) only shifts the reference flow u(z), and the bound holds for any u.
  using FixedSum = std::array<std::int64_t, 3>;
  static constexpr real kUnitsPerWidth = 4294967296.0;  // 2^32
  // Adds d to a node sum. A component beyond 256 slab widths (more than kMaxLabSkins skins: the
  // caller rebuilds then without looking at the sums, or reports a diverged run) counts as 0, so
  // that 8 million grains per node cannot overflow.
  void accumulate(FixedSum& sum, const Vec3& d) const { accumulate(sum, d, inv_quantum_); }
  // The same with the unit's inverse (inv_quantum()) in the caller's hands: a loop that also
  // stores doubles would otherwise reload it at every grain (the store might alias it).
  static void accumulate(FixedSum& sum, const Vec3& d, real inv_quantum) {
    constexpr real lim = 256.0 * kUnitsPerWidth;
    for (int k = 0; k < 3; ++k) {
      const real q = d[k] * inv_quantum;
      sum[k] += static_cast<std::int64_t>(std::fabs(q) < lim ? q : 0.0);  // NaN: 0 (branch-free)
    }
  }
  real inv_quantum() const { return inv_quantum_; }

  // The displacements d[i] (minimum image) since the build, one per grain of the reset; returns
  // the rebuild test's left side minus its right side: > 0 means rebuild. range = 2 R_max + skin.
  real margin(const std::vector<Vec3>& d, real skin, real range, int threads = 1) {
    sums_.assign(node_z_.size(), FixedSum{});
    for (std::size_t i = 0; i < d.size(); ++i) accumulate(sums_[home_[i]], d[i]);
    return margin_from_sums(d, skin, range, threads);
  }
  // The same, with the per-node sums of d already in node_sums() (filled by the caller, e.g.
  // while it computed d: accumulate(node_sums()[homes()[i]], d[i])), which saves a pass over d.
  std::vector<FixedSum>& node_sums() { return sums_; }
  std::size_t node_count() const { return node_z_.size(); }
  const std::uint32_t* homes() const { return home_.data(); }  // the node of every grain of the reset
  real margin_from_sums(const std::vector<Vec3>& d, real skin, real range, [[maybe_unused]] int threads = 1) {
    nodes_from_sums();
    real e2 = 0;
#pragma omp parallel for num_threads(threads) if (threads > 1) schedule(static) reduction(max : e2)
    for (std::size_t i = 0; i < d.size(); ++i) e2 = std::max(e2, deviation2(d, i));
    return margin_from_deviation(e2, skin, range);
  }
  // margin_from_sums in three steps, for a caller that already runs threads over its own grain
  // ranges (no parallel region of its own, no grain read by another thread): the node means from
  // node_sums(), then the largest squared deviation of each range, then the margin from the
  // largest of those (a maximum: any split gives the same bits).
  void nodes_from_sums() {
    const std::size_t nn = node_z_.size();
    u_.resize(nn);
    for (std::size_t a = 0; a < nn; ++a)
      for (int k = 0; k < 3; ++k)
        u_[a][k] = static_cast<real>(sums_[a][k]) * quantum_ / static_cast<real>(node_count_[a]);
    real slope = 0;
    for (std::size_t a = 0; a + 1 < nn; ++a)
      slope = std::max(slope, (u_[a + 1] - u_[a]).norm() / (node_z_[a + 1] - node_z_[a]));
    last_slope_ = slope;
  }
  // |d_i - u(z_i)|^2, after nodes_from_sums()
  real deviation2(const std::vector<Vec3>& d, std::size_t i) const {
    const std::size_t nn = u_.size(), a = lower_[i];
    const Vec3 u = a + 1 < nn ? ((1.0 - frac_[i]) * u_[a] + frac_[i] * u_[a + 1]).eval() : u_[a];
    return (d[i] - u).squaredNorm();
  }
  real max_deviation2(const std::vector<Vec3>& d, std::size_t i0, std::size_t i1) const {
    real e2 = 0;
    for (std::size_t i = i0; i < i1; ++i) e2 = std::max(e2, deviation2(d, i));
    return e2;
  }
  // e2: the largest deviation2 over all grains of the reset
  real margin_from_deviation(real e2, real skin, real range) {
    last_e_ = std::sqrt(e2);
    return margin_of(e2, skin, range);
  }
  // The same margin without keeping e (for threads that each need the decision).
  real margin_of(real e2, real skin, real range) const { return 2.0 * std::sqrt(e2) + last_slope_ * range - skin; }

  real last_slope() const { return last_slope_; }  // G of the last check (strain since the build)
  real last_deviation() const { return last_e_; }  // e of the last check, m
  std::size_t memory_bytes() const {
    return detail::capacity_bytes(home_, lower_, frac_, node_z_, node_count_, u_, sums_, zsum_, bin_count_,
                                  node_of_bin_);
  }

 private:
  real last_slope_ = 0, last_e_ = 0;
  real quantum_ = 1, inv_quantum_ = 1;       // fixed-point unit of the node sums, m; its inverse
  std::vector<std::uint32_t> home_, lower_;  // node of the grain's slab; lower node of its interval
  std::vector<real> frac_;                   // position in that interval, 0 .. 1
  std::vector<real> node_z_;                 // mean reference height of each non-empty slab
  std::vector<std::uint32_t> node_count_;
  std::vector<Vec3> u_;                      // mean displacement at each node
  std::vector<FixedSum> sums_;               // summed displacement at each node, in quantum_
  std::vector<real> zsum_;                   // reset() scratch, per slab
  std::vector<std::uint32_t> bin_count_, node_of_bin_;
};

}  // namespace rheodem::neighbor
