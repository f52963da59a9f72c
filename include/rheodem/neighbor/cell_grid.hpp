#pragma once
// CellGrid: bins grains into cubic-ish cells at least `min_cell` wide (the largest interaction
// range: 2 R_max + skin), with a counting sort, so a neighbour search looks only at the 3x3x3
// block of cells around a grain. Along open (non-periodic) axes the grid spans the grains'
// current extent. The number of cells is capped at ~8 per grain so one far-flung grain (or a
// huge box) cannot blow up memory; the widest axis then gets fewer, larger cells.
#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "rheodem/boundary/concepts.hpp"
#include "rheodem/core/error.hpp"
#include "rheodem/particles/particle_store.hpp"

namespace rheodem::neighbor {

class CellGrid {
 public:
  void build(const ParticleStore& s, const boundary::Box& box, real min_cell) {
    const std::size_t n = s.size();
    lo_ = box.lo;
    Vec3 hi = box.hi;
    periodic_ = box.periodic;
    for (int k = 0; k < 3; ++k) {
      if (periodic_[k] || n == 0) continue;
      real a = INFINITY, b = -INFINITY;
      for (std::size_t i = 0; i < n; ++i) {
        a = std::min(a, s.x[i][k]);
        b = std::max(b, s.x[i][k]);
      }
      lo_[k] = a;
      hi[k] = b;
    }
    std::size_t total = 1;
    for (int k = 0; k < 3; ++k) {
      const real len = hi[k] - lo_[k];
      // clamp in floating point before the cast: a far-flung grain must not overflow int
      nc_[k] = static_cast<int>(std::clamp(std::floor(len / min_cell), 1.0, static_cast<real>(1 << 20)));
      total *= static_cast<std::size_t>(nc_[k]);
    }
    // at most ~8 cells per grain in all (huge periodic boxes): coarsen the widest axis
    while (total > std::max<std::size_t>(27, 8 * n)) {
      const int k = static_cast<int>(std::max_element(nc_.begin(), nc_.end()) - nc_.begin());
      total /= static_cast<std::size_t>(nc_[k]);
      nc_[k] = std::max(1, nc_[k] / 2);
      total *= static_cast<std::size_t>(nc_[k]);
    }
    for (int k = 0; k < 3; ++k) {
      const real len = hi[k] - lo_[k];
      inv_size_[k] = len > 0 ? nc_[k] / len : 0.0;
    }
    cell_of_.resize(n);
    for (std::size_t i = 0; i < n; ++i) cell_of_[i] = cell_index(s.x[i]);
    index_members(s.n_mobile(), total);
  }

  // The order that sorts the grains by cell (perm[k]: the grain that goes to index k), the
  // mobile grains [0, n_mobile) and the frozen ones each among themselves, so that a store
  // permuted by it keeps its partition; stable (a counting sort).
  void cell_order(std::size_t n_mobile, std::vector<std::uint32_t>& perm) {
    const std::size_t n = cell_of_.size(), nc = cell_count();
    perm.resize(n);
    auto sort_range = [&](std::size_t a, std::size_t b) {
      count_.assign(nc + 1, 0);
      for (std::size_t i = a; i < b; ++i) ++count_[cell_of_[i] + 1];
      for (std::size_t c = 0; c < nc; ++c) count_[c + 1] += count_[c];
      for (std::size_t i = a; i < b; ++i) perm[a + count_[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
    };
    sort_range(0, n_mobile);
    sort_range(n_mobile, n);
  }

  // After the store was permuted (grain k now is the grain perm[k] of the build), e.g. sorted
  // by cell: the same cells, without recomputing any grain's cell from its position.
  void permute(const std::vector<std::uint32_t>& perm, std::size_t n_mobile) {
    const std::size_t n = cell_of_.size();
    if (perm.size() != n)
      throw ParameterError("CellGrid::permute perm.size()", std::to_string(perm.size()),
                           "the grain count of the last build, " + std::to_string(n));
    fill_.resize(n);  // (fill_ is index_members' scratch: free until then)
    for (std::size_t k = 0; k < n; ++k) fill_[k] = cell_of_[perm[k]];
    cell_of_.swap(fill_);
    index_members(n_mobile, start_.size() - 1);
  }

  std::uint32_t cell_index(const Vec3& x) const {
    std::array<int, 3> c{};
    for (int k = 0; k < 3; ++k) {
      const real t = std::floor((x[k] - lo_[k]) * inv_size_[k]);
      // !(t > 0) also catches NaN (inf * 0 for absurd but finite coordinates): never cast NaN
      c[k] = !(t > 0) ? 0 : static_cast<int>(std::min(t, static_cast<real>(nc_[k] - 1)));
    }
    return static_cast<std::uint32_t>((c[2] * nc_[1] + c[1]) * nc_[0] + c[0]);
  }
  std::uint32_t cell_of(std::size_t i) const { return cell_of_[i]; }
  std::size_t cell_count() const { return start_.size() - 1; }
  const std::array<int, 3>& dims() const { return nc_; }

  // Grains of cell c, as indices into the store (ascending: mobile grains first).
  std::span<const std::uint32_t> members(std::uint32_t c) const {
    return {items_.data() + start_[c], items_.data() + start_[c + 1]};
  }
  // The frozen grains of cell c (the tail of members(c)).
  std::span<const std::uint32_t> frozen_members(std::uint32_t c) const {
    return {items_.data() + frozen_from_[c], items_.data() + start_[c + 1]};
  }
  // Whether the store is in cell order, the mobile and the frozen grains each (as the simulator
  // sorts it): then every mobile member of a cell with a lower index than c has a lower store
  // index than every mobile member of c, which lets a half-list build skip those cells' mobile
  // members without looking at them.
  bool cell_sorted() const { return cell_sorted_; }
  // In a cell-sorted store the mobile members of the cells [c0, c1) are the consecutive store
  // indices of mobile_range(c0, c1), and so are their frozen members: the ranges a list build
  // scans directly (meaningless when !cell_sorted()).
  std::pair<std::uint32_t, std::uint32_t> mobile_range(std::uint32_t c0, std::uint32_t c1) const {
    return {mobile_start_[c0], mobile_start_[c1]};
  }
  std::pair<std::uint32_t, std::uint32_t> frozen_range(std::uint32_t c0, std::uint32_t c1) const {
    return {frozen_start_[c0], frozen_start_[c1]};
  }
  std::pair<std::uint32_t, std::uint32_t> mobile_range(std::uint32_t c) const { return mobile_range(c, c + 1); }
  std::pair<std::uint32_t, std::uint32_t> frozen_range(std::uint32_t c) const { return frozen_range(c, c + 1); }

  // Calls fn(c2) once for each distinct cell in the 3x3x3 block around cell c (wrapping periodic
  // axes; with fewer than 3 cells along an axis the wrapped offsets coincide and are visited once).
  template <class Fn>
  void for_each_neighbor_cell(std::uint32_t c, Fn&& fn) const {
    const int cx = static_cast<int>(c % nc_[0]);
    const int cy = static_cast<int>((c / nc_[0]) % nc_[1]);
    const int cz = static_cast<int>(c / (nc_[0] * nc_[1]));
    std::array<std::array<int, 3>, 3> cand{};
    std::array<int, 3> count{};
    const std::array<int, 3> cc{cx, cy, cz};
    for (int k = 0; k < 3; ++k) {
      for (int o = -1; o <= 1; ++o) {
        int v = cc[k] + o;
        if (periodic_[k]) {
          v = (v % nc_[k] + nc_[k]) % nc_[k];
        } else if (v < 0 || v >= nc_[k]) {
          continue;
        }
        bool seen = false;
        for (int q = 0; q < count[k]; ++q) seen |= cand[k][q] == v;
        if (!seen) cand[k][count[k]++] = v;
      }
    }
    for (int a = 0; a < count[2]; ++a)
      for (int b = 0; b < count[1]; ++b)
        for (int d = 0; d < count[0]; ++d)
          fn(static_cast<std::uint32_t>((cand[2][a] * nc_[1] + cand[1][b]) * nc_[0] + cand[0][d]));
  }

  // Whether every periodic axis has at least 3 cells: the 27 neighbour cells are then distinct
  // and each has one periodic image, so for_each_neighbor_cell_imaged can name it.
  bool distinct_images() const {
    for (int k = 0; k < 3; ++k)
      if (periodic_[k] && nc_[k] < 3) return false;
    return true;
  }

  // The neighbour cells of cell c along each axis k: idx[k][0 .. cnt[k]) in the order of the
  // offsets -1, 0, +1, and img[k][..] the periodic image of each (-1 where the index wrapped below
  // 0, +1 above the last cell, else 0). Requires distinct_images().
  struct Stencil {
    int idx[3][3], img[3][3], cnt[3];
  };
  Stencil stencil_imaged(std::uint32_t c) const {
    const int cc[3] = {static_cast<int>(c % nc_[0]), static_cast<int>((c / nc_[0]) % nc_[1]),
                       static_cast<int>(c / (nc_[0] * nc_[1]))};
    Stencil st{};
    for (int k = 0; k < 3; ++k) {
      st.cnt[k] = 0;
      for (int o = -1; o <= 1; ++o) {
        int v = cc[k] + o, n = 0;
        if (v < 0 || v >= nc_[k]) {
          if (!periodic_[k]) continue;
          n = v < 0 ? -1 : 1;
          v -= n * nc_[k];
        }
        st.idx[k][st.cnt[k]] = v;
        st.img[k][st.cnt[k]++] = n;
      }
    }
    return st;
  }
  // The image code of the stencil's cell (d, b, a) along (x, y, z): (n_x+1) + 3 (n_y+1) + 9 (n_z+1).
  static std::uint8_t image_code(const Stencil& st, int d, int b, int a) {
    return static_cast<std::uint8_t>((st.img[0][d] + 1) + 3 * (st.img[1][b] + 1) + 9 * (st.img[2][a] + 1));
  }

  // Calls fn(cell, code) for the neighbour cells of cell c (itself included), where code is the
  // periodic image of that cell as seen from c (image_code), with the members' image at x_j + n L
  // (the pair separation x_i - x_j - n L needs no rounding). Requires distinct_images().
  template <class Fn>
  void for_each_neighbor_cell_imaged(std::uint32_t c, Fn&& fn) const {
    const Stencil st = stencil_imaged(c);
    for (int a = 0; a < st.cnt[2]; ++a)
      for (int b = 0; b < st.cnt[1]; ++b)
        for (int d = 0; d < st.cnt[0]; ++d)
          fn(static_cast<std::uint32_t>((st.idx[2][a] * nc_[1] + st.idx[1][b]) * nc_[0] + st.idx[0][d]),
             image_code(st, d, b, a));
  }

  std::size_t memory_bytes() const {
    return detail::capacity_bytes(cell_of_, start_, items_, fill_, frozen_from_, mobile_start_, frozen_start_, count_);
  }

 private:
  // The members of every cell from cell_of_ (a counting sort), mobile grains before frozen ones.
  void index_members(std::size_t nm, std::size_t total) {
    const std::size_t n = cell_of_.size();
    start_.assign(total + 1, 0);
    for (std::size_t i = 0; i < n; ++i) ++start_[cell_of_[i] + 1];
    for (std::size_t c = 0; c < total; ++c) start_[c + 1] += start_[c];
    items_.resize(n);
    fill_.assign(start_.begin(), start_.end() - 1);  // each cell's next free slot
    for (std::size_t i = 0; i < n; ++i) items_[fill_[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
    // members are in store order, mobile ones first: where each cell's frozen members begin
    frozen_from_.resize(total);
    for (std::size_t c = 0; c < total; ++c) {
      std::uint32_t q = start_[c];
      while (q < start_[c + 1] && items_[q] < nm) ++q;
      frozen_from_[c] = q;
    }
    cell_sorted_ = true;
    for (std::size_t i = 1; i < n; ++i)
      if (i != nm && cell_of_[i] < cell_of_[i - 1]) cell_sorted_ = false;
    // where each cell's mobile and frozen grains begin in a cell-sorted store
    mobile_start_.resize(total + 1);
    frozen_start_.resize(total + 1);
    mobile_start_[0] = 0;
    frozen_start_[0] = static_cast<std::uint32_t>(nm);
    for (std::size_t c = 0; c < total; ++c) {
      mobile_start_[c + 1] = mobile_start_[c] + (frozen_from_[c] - start_[c]);
      frozen_start_[c + 1] = frozen_start_[c] + (start_[c + 1] - frozen_from_[c]);
    }
  }

  Vec3 lo_ = Vec3::Zero();
  Vec3 inv_size_ = Vec3::Zero();
  std::array<int, 3> nc_{1, 1, 1};
  std::array<bool, 3> periodic_{};
  std::vector<std::uint32_t> cell_of_, start_, items_, fill_, frozen_from_, mobile_start_, frozen_start_;
  std::vector<std::uint32_t> count_;  // cell_order's scratch
  bool cell_sorted_ = false;
};

}  // namespace rheodem::neighbor
