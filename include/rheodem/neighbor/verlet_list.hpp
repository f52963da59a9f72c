#pragma once
// VerletList<H>: a half neighbour list in CSR form (each pair once, stored with the lower index
// i as owner: partner[offset[i] .. offset[i+1])), built from a CellGrid with a skin, and the
// per-contact history (H reals per pair) stored beside it: hist[k*H .. k*H+H) belongs to pair k.
//
// History survives rebuilds and re-sorts: before a rebuild, save_history() keeps the old list
// aside with each grain's old index by id; after the rebuild, restore_history() finds each new
// pair in the old list's row of its lower old index (orientation flipped with the stage's swap
// parity where the order of the two grains changed). A rebuild costs O(N): no hash maps, no
// N^2 springs, no copy of the histories.
// Pairs of two frozen grains are never listed (they cannot interact).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "rheodem/threads/cache_line.hpp"
#include "rheodem/core/error.hpp"
#include "rheodem/neighbor/cell_grid.hpp"

#ifdef RHEODEM_HAVE_OPENMP
#include <omp.h>
#endif

namespace rheodem::neighbor {

template <std::size_t H>
class VerletList {
 public:
  static constexpr std::size_t history_size = H;

  std::vector<std::uint32_t> offset;   // size n+1
  std::vector<std::uint32_t> partner;  // size = pair count
  std::vector<real> hist;              // size = pair count * H
  // Derived per pair (filled by build, and by find_images after a restart): the owner, and the periodic image of the partner
  // that the pair uses, coded (n_x+1) + 3 (n_y+1) + 9 (n_z+1) for d = x_i - x_j - n L. Between
  // rebuilds grains move far less than L/2 - range, so a pair that can touch keeps its image:
  // the pair loop adds a tabulated shift instead of rounding (image_shifts()).
  std::vector<std::uint32_t> owner;
  std::vector<std::uint8_t> image;
  // false: build() scans the neighbour cells grain by grain even in a cell-sorted store (the
  // reference its faster range scan is tested against; the lists are the same either way).
  bool scan_ranges = true;

  std::size_t pair_count() const { return partner.size(); }

  // Builds the list for interaction range r_i + r_j + skin, using the boundary's min_image, with
  // `threads` threads over owner ranges (the result does not depend on the thread count, nor on
  // the ranges). split: thread t's owners are [split[t], split[t+1]) (the simulator passes its
  // pair loop's split, which balances the threads' pair work); empty, or not T + 1 ascending
  // bounds from 0 to the mobile count: equal shares.
  template <class B>
  void build(const ParticleStore& s, const B& boundary, const CellGrid& grid, real skin, int threads = 1,
             std::span<const std::size_t> split = {}) {
    const std::size_t n = s.size();
    const std::size_t n_mobile = s.n_mobile();  // frozen owners would only list frozen partners (j > i)
    const Vec3 len = boundary.domain().length();
    const std::size_t T = team_size(threads);
    offset.assign(n + 1, 0);
    const bool imaged = grid.distinct_images();
    const std::array<Vec3, 27> shift = image_shifts(len);
    chunks_.resize(T);
#pragma omp parallel num_threads(static_cast<int>(T)) if (T > 1)
    {
      std::size_t t = 0;
#ifdef RHEODEM_HAVE_OPENMP
      t = static_cast<std::size_t>(omp_get_thread_num());
#endif
      auto& P = chunks_[t].partner;
      auto& I = chunks_[t].image;
      const auto [i0, i1] = owner_range(split, n_mobile, t, T);
      if (scan_ranges && imaged && grid.cell_sorted())
        build_rows_by_ranges(s, grid, shift, skin, i0, i1, chunks_[t]);
      else
        build_rows_by_cells(s, boundary, grid, shift, skin, imaged, i0, i1, P, I);
#pragma omp barrier
#pragma omp single
      {
        for (std::size_t i = 0; i < n; ++i) offset[i + 1] += offset[i];
        partner.resize(offset[n]);
        image.resize(offset[n]);
        owner.resize(offset[n]);
        // hist is the buffer of the list before last (save_history swaps them): its values are
        // overwritten below, so a short buffer is replaced, not grown (no copy), and with 1/8
        // headroom, since the pair count drifts up and down by a few per mille between rebuilds
        // (growing it to the exact size reallocated at every fourth rebuild here, 1.2 ms each)
        const std::size_t need = std::size_t{offset[n]} * H;
        if (hist.capacity() < need) {
          std::vector<real>().swap(hist);
          hist.reserve(need + need / 8);
        }
        hist.resize(need);
      }  // (implicit barrier) each thread then fills in its own owners' rows
      const auto at = static_cast<std::ptrdiff_t>(offset[i0]);
      const auto m = static_cast<std::ptrdiff_t>(offset[i1] - offset[i0]);  // P, I may hold more (ranges)
      std::copy(P.begin(), P.begin() + m, partner.begin() + at);
      std::copy(I.begin(), I.begin() + m, image.begin() + at);
      for (std::size_t i = i0; i < i1; ++i)
        std::fill(owner.begin() + offset[i], owner.begin() + offset[i + 1], static_cast<std::uint32_t>(i));
      std::fill(hist.begin() + at * static_cast<std::ptrdiff_t>(H), hist.begin() + static_cast<std::ptrdiff_t>(offset[i1] * H), 0.0);
    }
  }

  // Owner and image code of every pair, from the current positions (after a build or a restart).
  template <class B>
  void find_images(const ParticleStore& s, const B& boundary) {
    const Vec3 len = boundary.domain().length();
    owner.resize(partner.size());
    image.resize(partner.size());
    const std::size_t n = offset.empty() ? 0 : offset.size() - 1;
    for (std::size_t i = 0; i < n; ++i)
      for (std::uint32_t k = offset[i]; k < offset[i + 1]; ++k) {
        const Vec3 raw = s.x[i] - s.x[partner[k]];
        Vec3 d = raw;
        boundary.min_image(d);
        owner[k] = static_cast<std::uint32_t>(i);
        image[k] = image_code(raw, d, len);
      }
  }

  // Image code of a pair from its raw separation and its minimum image.
  static std::uint8_t image_code(const Vec3& raw, const Vec3& d, const Vec3& len) {
    int code = 0;
    for (int a = 2; a >= 0; --a) {
      const real m = len[a] > 0 ? std::nearbyint((raw[a] - d[a]) / len[a]) : 0.0;
      if (std::abs(m) > 1) throw ParameterError("pair separation", "more than one box length", "< L/2");
      code = 3 * code + static_cast<int>(m) + 1;
    }
    return static_cast<std::uint8_t>(code);
  }

  // The shift d_min - (x_i - x_j) = -n L of each image code, for a box of lengths len (exact:
  // adding it reproduces the boundary's min_image d - L nearbyint(d / L) bit for bit).
  static std::array<Vec3, 27> image_shifts(const Vec3& len) {
    std::array<Vec3, 27> t{};
    for (int code = 0; code < 27; ++code) {
      int c = code;
      for (int a = 0; a < 3; ++a, c /= 3) {
        const real m = static_cast<real>(c % 3 - 1);
        t[static_cast<std::size_t>(code)][a] = -(len[a] * m);
      }
    }
    return t;
  }

  // Keeps the current list and its histories aside, with each grain's current index by id.
  // Call with the store *before* any re-sort; the list is then rebuilt by build().
  void save_history(const ParticleStore& s, [[maybe_unused]] const std::array<std::int8_t, H>& parity,
                    [[maybe_unused]] int threads = 1) {
    if constexpr (H == 0) return;
    old_offset_.swap(offset);  // swaps, no copies: the buffers are reused at every rebuild
    old_partner_.swap(partner);
    old_hist_.swap(hist);
    std::uint32_t max_id = 0;
    for (auto id : s.id) max_id = std::max(max_id, id);
    old_index_of_id_.assign(std::size_t{max_id} + 1, UINT32_MAX);
    for (std::size_t i = 0; i < s.size(); ++i) old_index_of_id_[s.id[i]] = static_cast<std::uint32_t>(i);
    std::size_t count = 0;
    const auto pairs = static_cast<std::ptrdiff_t>(old_partner_.size());
#pragma omp parallel for num_threads(threads) if (threads > 1) schedule(static) reduction(+ : count)
    for (std::ptrdiff_t k = 0; k < pairs; ++k) count += nonzero(old_hist_.data() + k * static_cast<std::ptrdiff_t>(H)) ? 1 : 0;
    saved_count_ = count;
  }

  // Puts the kept histories on the freshly built list (the store may have been re-sorted): the
  // pair (i, j) was (a, b) = the old indices of their ids, listed under min(a, b); its history
  // is oriented from the old owner to the old partner, so it flips (by the stage's swap parity)
  // when a > b. Old rows are short (a few pairs) and, since grains barely move between sorts,
  // read nearly in order.
  // split: the owner ranges of the threads, as for build().
  void restore_history(const ParticleStore& s, const std::array<std::int8_t, H>& parity, [[maybe_unused]] int threads = 1,
                       std::span<const std::size_t> split = {}) {
    if constexpr (H == 0) return;
    if (saved_count_ == 0 || old_offset_.empty()) return;
    const std::size_t old_n = old_offset_.size() - 1;
    const std::size_t T = team_size(threads);
    std::size_t restored = 0;
    // rows are independent (each writes only its own pairs' histories): any split gives the same
    // bits; frozen owners list no pairs
#pragma omp parallel num_threads(static_cast<int>(T)) if (T > 1) reduction(+ : restored)
    {
      std::size_t t = 0;
#ifdef RHEODEM_HAVE_OPENMP
      t = static_cast<std::size_t>(omp_get_thread_num());
#endif
      const auto [i0, i1] = owner_range(split, s.n_mobile(), t, T);
      restored += restore_rows(s, parity, old_n, i0, i1);
    }
    // A contact with history is always within the interaction range, so it must be re-listed.
    RHEODEM_ASSERT(restored == saved_count_, "contact history lost at neighbour rebuild");
    saved_count_ = 0;
  }

  // Heap bytes of the list, its histories and the rebuild scratch.
  std::size_t memory_bytes() const {
    std::size_t b = detail::capacity_bytes(offset, partner, hist, owner, image, old_offset_, old_partner_, old_hist_,
                                           old_index_of_id_);
    for (const Chunk& c : chunks_) b += detail::capacity_bytes(c.partner, c.image);
    return b;
  }

 private:
  // The threads a build or restore runs on: one pass over all owners without OpenMP.
  static std::size_t team_size([[maybe_unused]] int threads) {
#ifdef RHEODEM_HAVE_OPENMP
    return static_cast<std::size_t>(std::max(1, threads));
#else
    return 1;
#endif
  }

  // Thread t's owners out of T: split's range where split is T + 1 ascending bounds from 0 to
  // n_mobile, else an equal share.
  static std::pair<std::size_t, std::size_t> owner_range(std::span<const std::size_t> split, std::size_t n_mobile,
                                                         std::size_t t, std::size_t T) {
    bool ok = split.size() == T + 1 && split.front() == 0 && split.back() == n_mobile;
    for (std::size_t u = 0; ok && u < T; ++u) ok = split[u] <= split[u + 1];
    if (ok) return {split[t], split[t + 1]};
    return {n_mobile * t / T, n_mobile * (t + 1) / T};
  }

  // restore_history(): the rows [i0, i1); returns the histories it put back.
  std::size_t restore_rows(const ParticleStore& s, const std::array<std::int8_t, H>& parity, std::size_t old_n,
                           std::size_t i0, std::size_t i1) {
    std::size_t restored = 0;
    for (std::size_t i = i0; i < i1; ++i) {
      const std::uint32_t a = s.id[i] < old_index_of_id_.size() ? old_index_of_id_[s.id[i]] : UINT32_MAX;
      for (std::uint32_t k = offset[i]; k < offset[i + 1]; ++k) {
        const std::uint32_t j = partner[k];
        const std::uint32_t b = s.id[j] < old_index_of_id_.size() ? old_index_of_id_[s.id[j]] : UINT32_MAX;
        const std::uint32_t lo = std::min(a, b), hi = std::max(a, b);
        if (hi == UINT32_MAX || lo >= old_n) continue;  // a grain the old list did not have
        for (std::uint32_t q = old_offset_[lo]; q < old_offset_[lo + 1]; ++q) {
          if (old_partner_[q] != hi) continue;
          const real* src = old_hist_.data() + std::size_t{q} * H;
          if (nonzero(src)) {
            real* h = hist.data() + std::size_t{k} * H;
            for (std::size_t c = 0; c < H; ++c) h[c] = a < b ? src[c] : parity[c] * src[c];
            ++restored;
          }
          break;
        }
      }
    }
    return restored;
  }

  struct Range {
    std::uint32_t lo, hi;  // store indices [lo, hi)
    std::uint8_t code;     // their periodic image as seen from the cell
    bool mobile;
  };

  // build(): the rows of owners [i0, i1), each row's count in offset[i + 1] (the prefix sum
  // comes later). The general path, for any store order: every grain of the 27 neighbour cells.
  template <class B, class PV, class IV>
  void build_rows_by_cells(const ParticleStore& s, const B& boundary, const CellGrid& grid,
                           const std::array<Vec3, 27>& shift, real skin, bool imaged, std::size_t i0, std::size_t i1,
                           PV& P, IV& I) {
    const Vec3 len = boundary.domain().length();
    P.clear();
    I.clear();
    const bool cell_ordered = grid.cell_sorted();
    for (std::size_t i = i0; i < i1; ++i) {
      const std::size_t before = P.size();
      const Vec3 xi = s.x[i];
      const real ri = s.radius[i];
      const std::uint32_t ci = grid.cell_of(i);
      const std::uint32_t first = grid.members(ci)[0];  // cell-ordered: ci's mobile grains are first, first+1, ...
      // The members j > i of cell c. In a cell-ordered store the cells below ci hold only lower
      // mobile grains, so only their frozen grains are looked at.
      auto candidates = [&](std::uint32_t c) {
        if (!cell_ordered) return grid.members(c);
        if (c < ci) return grid.frozen_members(c);
        if (c == ci) return grid.members(c).subspan(i - first + 1);
        return grid.members(c);
      };
      if (imaged) {  // each neighbour cell's image is known, no rounding
        grid.for_each_neighbor_cell_imaged(ci, [&](std::uint32_t c, std::uint8_t code) {
          const Vec3& sh = shift[code];
          for (std::uint32_t j : candidates(c)) {
            if (j <= i) continue;
            Vec3 d = xi - s.x[j];
            d += sh;
            const real cut = ri + s.radius[j] + skin;
            if (d.squaredNorm() < cut * cut) {
              P.push_back(j);
              I.push_back(code);
            }
          }
        });
      } else {  // fewer than 3 cells along a periodic axis: images by rounding
        grid.for_each_neighbor_cell(ci, [&](std::uint32_t c) {
          for (std::uint32_t j : grid.members(c)) {
            if (j <= i) continue;
            const Vec3 raw = xi - s.x[j];
            Vec3 d = raw;
            boundary.min_image(d);
            const real cut = ri + s.radius[j] + skin;
            if (d.squaredNorm() < cut * cut) {
              P.push_back(j);
              I.push_back(image_code(raw, d, len));
            }
          }
        });
      }
      offset[i + 1] = static_cast<std::uint32_t>(P.size() - before);  // a count until the prefix sum
    }
  }

  // The same rows for a cell-sorted store (the simulator's), found faster: every cell's mobile
  // and frozen grains are consecutive store indices, so the neighbour cells of a cell become a
  // few index ranges (the three cells of a row merge into one), worked out once per cell for all
  // its grains, and each range is scanned without branches. The partners come in the same order
  // as build_rows_by_cells gives them (cell by cell, mobile before frozen), so the lists are equal.
  template <class C>
  void build_rows_by_ranges(const ParticleStore& s, const CellGrid& grid, const std::array<Vec3, 27>& shift, real skin,
                            std::size_t i0, std::size_t i1, C& chunk) {
    auto& P = chunk.partner;
    auto& I = chunk.image;
    auto& segs = chunk.ranges;
    std::size_t m = 0;  // pairs found; P and I are kept at least m + one range long
    std::uint32_t cell = UINT32_MAX;
    for (std::size_t i = i0; i < i1; ++i) {
      const std::uint32_t ci = grid.cell_of(i);
      if (ci != cell) {  // the neighbour ranges of a new cell, in the order of for_each_neighbor_cell_imaged
        cell = ci;
        neighbor_ranges(grid, ci, segs);
      }
      const std::size_t before = m;
      const Vec3 xi = s.x[i];
      const real ri = s.radius[i];
      const auto self = static_cast<std::uint32_t>(i);
      for (const Range& g : segs) {
        // mobile partners j > i only: of the ranges from cells >= ci only ci's own starts at or below i
        const std::uint32_t lo = g.mobile ? std::max(g.lo, self + 1) : g.lo;
        if (lo >= g.hi) continue;
        if (P.size() < m + (g.hi - lo)) {
          P.resize(2 * (m + (g.hi - lo)) + 256);
          I.resize(P.size());
        }
        const Vec3& sh = shift[g.code];
        std::uint32_t* const out = P.data();
        std::uint8_t* const code = I.data();
        for (std::uint32_t j = lo; j < g.hi; ++j) {
          Vec3 d = xi - s.x[j];
          d += sh;
          const real cut = ri + s.radius[j] + skin;
          out[m] = j;  // written always, kept when close enough: no branch to mispredict
          code[m] = g.code;
          m += d.squaredNorm() < cut * cut ? 1 : 0;
        }
      }
      offset[i + 1] = static_cast<std::uint32_t>(m - before);  // a count until the prefix sum
    }
  }

  // The candidate ranges of the grains of cell ci in a cell-sorted store: cell by cell in the
  // order of for_each_neighbor_cell_imaged, each cell's mobile grains (only from cells >= ci:
  // the lower cells' are lower grains) and then its frozen ones; consecutive ranges of one image
  // are merged. A row of three cells without a wrap or a frozen grain is one range at once.
  static void neighbor_ranges(const CellGrid& grid, std::uint32_t ci, std::vector<Range>& segs) {
    segs.clear();
    auto add = [&](std::pair<std::uint32_t, std::uint32_t> r, std::uint8_t code, bool mobile) {
      if (r.second <= r.first) return;
      if (!segs.empty() && segs.back().code == code && segs.back().mobile == mobile && segs.back().hi == r.first)
        segs.back().hi = r.second;  // the next cell's grains follow on: one range
      else
        segs.push_back({r.first, r.second, code, mobile});
    };
    const auto& nc = grid.dims();
    const CellGrid::Stencil st = grid.stencil_imaged(ci);
    const bool plain_row = st.cnt[0] == 3 && st.img[0][0] == 0 && st.img[0][2] == 0;  // cx-1, cx, cx+1 in order
    for (int a = 0; a < st.cnt[2]; ++a)
      for (int b = 0; b < st.cnt[1]; ++b) {
        const auto row = static_cast<std::uint32_t>((st.idx[2][a] * nc[1] + st.idx[1][b]) * nc[0]);
        if (plain_row) {
          const std::uint32_t c0 = row + static_cast<std::uint32_t>(st.idx[0][0]), c3 = c0 + 3;
          const auto frozen = grid.frozen_range(c0, c3);
          if (frozen.first == frozen.second) {  // mobile grains only, of the cells >= ci
            add(grid.mobile_range(std::clamp(ci, c0, c3), c3), CellGrid::image_code(st, 0, b, a), true);
            continue;
          }
        }
        for (int d = 0; d < st.cnt[0]; ++d) {
          const std::uint32_t c = row + static_cast<std::uint32_t>(st.idx[0][d]);
          const std::uint8_t code = CellGrid::image_code(st, d, b, a);
          if (c >= ci) add(grid.mobile_range(c), code, true);
          add(grid.frozen_range(c), code, false);
        }
      }
  }

  // build(): one thread's partners and images; each thread's vectors (their headers and their
  // buffers) on cache lines of their own, since the build writes them for every pair found
  struct alignas(threads::kFalseSharingSpan) Chunk {
    std::vector<std::uint32_t, threads::LineAllocator<std::uint32_t>> partner;
    std::vector<std::uint8_t, threads::LineAllocator<std::uint8_t>> image;
    std::vector<Range> ranges;  // build_rows_by_ranges: the current cell's neighbour ranges
  };
  std::vector<Chunk> chunks_;
  static bool nonzero(const real* h) {
    bool any = false;
    for (std::size_t q = 0; q < H; ++q) any |= h[q] != 0.0;
    return any;
  }
  // save_history(): the previous list, its histories, and each grain's index in it by id
  std::vector<std::uint32_t> old_offset_, old_partner_, old_index_of_id_;
  std::vector<real> old_hist_;
  std::size_t saved_count_ = 0;  // pairs with a non-zero history in the previous list
};

}  // namespace rheodem::neighbor
