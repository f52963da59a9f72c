#pragma once
// Local bond-orientational order (Steinhardt, Nelson & Ronchetti, Phys. Rev. B 28, 784 (1983)):
//   q_lm(i) = (1 / N_b(i)) sum_{j in N(i)} Y_lm(r_ij / |r_ij|)
//   q_l(i)  = sqrt(4 pi / (2 l + 1) sum_{m=-l..l} |q_lm(i)|^2)
// the averaged variant of Lechner & Dellago (J. Chem. Phys. 129, 114707 (2008), eqs. 5-6), over
// the grain and its neighbours:
//   qbar_lm(i) = (1 / (N_b(i) + 1)) sum_{k in {i} + N(i)} q_lm(k),  qbar_l(i) from qbar_lm as above
// and the solid-bond criterion of ten Wolde, Ruiz-Montero & Frenkel (J. Chem. Phys. 104, 9932 (1996)):
//   s_ij = sum_m q_6m(i) q_6m(j)^* / (|q_6(i)| |q_6(j)|),  |q_6(i)| = sqrt(sum_m |q_6m(i)|^2)
//   bond i-j is solid if s_ij > bond_threshold (0.7); grain i is crystal-like with >= 7 solid bonds
//   (0.7 / 7 is a common pair for hard spheres; others are in use, e.g. >= 8 bonds in Gasser et al.,
//   Science 292, 258 (2001): both are parameters).
// Neighbour rule: j is a neighbour of i if |x_j - x_i| < cutoff_factor (r_i + r_j), i.e. closer than
// 1.2 d for one size (between the first peak of g(r) at d and its first minimum near 1.4 d in
// dense packings); optionally only the n_nearest closest of those (a fixed coordination number).
// Periodic along x and y by box lengths (minimum image, positions need not be wrapped), open in z.
// Textbook values with this rule: FCC q4/q6 = 0.19094/0.57452, HCP 0.09722/0.48476 (12 neighbours),
// BCC 0.03637/0.51069 (14: the 8 at d and the 6 at 1.155 d are both inside 1.2 d), simple cubic
// q6 = 0.35355 (6). The spherical harmonics are computed here (normalised associated Legendre
// recurrence), so the header needs no special-function library.
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "rheodem/core/error.hpp"
#include "rheodem/core/vec.hpp"

namespace rheodem::analysis {

// Y_l^m(u) for m = 0..l into out[0..l] (u need not be normalised, must be non-zero). Negative m
// follow from Y_l^{-m} = (-1)^m conj(Y_l^m), which is all that q_l and s_ij need. Condon-Shortley
// phase included; the fully normalised recurrence (Numerical Recipes 3rd ed., sec. 6.7) stays
// finite for the l <= 12 used here, unlike factorial-based normalisation.
inline void spherical_harmonics(int l, const Vec3& u, std::span<std::complex<real>> out) {
  RHEODEM_ASSERT(l >= 0 && out.size() >= static_cast<std::size_t>(l + 1), "spherical_harmonics: out too short");
  const real r = u.norm();
  const real x = u.z() / r;                      // cos theta
  const real s = std::sqrt(std::max(0.0, (1.0 - x) * (1.0 + x)));  // sin theta
  const real phi = std::atan2(u.y(), u.x());
  real pmm = 1.0;  // P_m^m without normalisation, built as prod (2k-1)/(2k) sin^2 to stay O(1)
  for (int m = 0; m <= l; ++m) {
    if (m > 0) pmm *= s * s * (2.0 * m - 1.0) / (2.0 * m);
    real p_mm = std::sqrt((2.0 * m + 1.0) * pmm / (4.0 * std::numbers::pi));
    if (m % 2 == 1) p_mm = -p_mm;
    real p_l = p_mm;
    if (l > m) {
      real prev = p_mm, cur = x * std::sqrt(2.0 * m + 3.0) * p_mm;
      real old_fact = std::sqrt(2.0 * m + 3.0);
      for (int ll = m + 2; ll <= l; ++ll) {
        const real fact = std::sqrt((4.0 * ll * ll - 1.0) / (static_cast<real>(ll * ll) - m * m));
        const real next = (x * cur - prev / old_fact) * fact;
        old_fact = fact;
        prev = cur;
        cur = next;
      }
      p_l = cur;
    }
    out[static_cast<std::size_t>(m)] = p_l * std::polar(1.0, m * phi);
  }
}

struct NeighborRule {
  real cutoff_factor = 1.2;   // j neighbours i if |x_ij| < cutoff_factor (r_i + r_j)
  std::size_t n_nearest = 0;  // > 0: keep only the n nearest inside the cutoff
};

struct StructureParams {
  real d = 1e-3;                   // grain diameter, m: radius d/2 when no radii are given; slab unit
  NeighborRule neighbors;
  real lx = 0.0, ly = 0.0;         // periodic box lengths, m; 0 = open axis (z is always open)
  real bond_threshold = 0.7;       // solid bond: s_ij > bond_threshold
  std::size_t min_solid_bonds = 7; // crystal-like: at least this many solid bonds
  real slab_width = 0.0;           // per-slab summary along z, m; 0 = d
  std::optional<real> z_lo, z_hi;  // slab range, m; default the extent of the grain centres
};

// Neighbours in CSR form: of(i) lists the neighbours of i (each pair appears in both lists).
struct Neighbors {
  std::vector<std::size_t> offset{0};
  std::vector<std::uint32_t> index;
  std::size_t size() const { return offset.size() - 1; }
  std::span<const std::uint32_t> of(std::size_t i) const {
    return {index.data() + offset[i], index.data() + offset[i + 1]};
  }
};

namespace detail {
// Minimum image along the periodic axes (length > 0).
inline Vec3 min_image(Vec3 d, real lx, real ly) {
  if (lx > 0) d.x() -= lx * std::nearbyint(d.x() / lx);
  if (ly > 0) d.y() -= ly * std::nearbyint(d.y() / ly);
  return d;
}
inline real radius_of(std::span<const real> radius, std::size_t i, real d) {
  return radius.empty() ? 0.5 * d : radius[i];
}
inline void check_input(std::span<const Vec3> x, std::span<const real> radius, const StructureParams& p) {
  require_positive("StructureParams.d", p.d, "m");
  require_positive("NeighborRule.cutoff_factor", p.neighbors.cutoff_factor);
  require_range("StructureParams.lx", p.lx, 0.0, INFINITY, false, true, "m");
  require_range("StructureParams.ly", p.ly, 0.0, INFINITY, false, true, "m");
  if (!radius.empty() && radius.size() != x.size())
    throw ParameterError("radius span size", std::to_string(radius.size()), "0 or " + std::to_string(x.size()));
}
}  // namespace detail

// Neighbour lists by the rule above, with a cell list of cells at least one cutoff wide.
inline Neighbors find_neighbors(std::span<const Vec3> x, std::span<const real> radius, const StructureParams& p) {
  detail::check_input(x, radius, p);
  const std::size_t n = x.size();
  Neighbors nb;
  if (n == 0) return nb;
  // One cell size for all pairs: the widest cutoff, that of the two largest grains.
  real r_max = 0.0;
  for (std::size_t i = 0; i < n; ++i) r_max = std::max(r_max, detail::radius_of(radius, i, p.d));
  const real rc = 2.0 * r_max * p.neighbors.cutoff_factor;
  // A shorter periodic box would make a grain its own neighbour or count one partner twice.
  for (real len : {p.lx, p.ly})
    if (len > 0 && len < 2.0 * rc)
      throw ParameterError("periodic box length", rheodem::detail::format_real(len) + " m",
                           ">= 2 cutoffs = " + rheodem::detail::format_real(2.0 * rc) + " m");
  // Cells: periodic axes wrap over [0, L); the open axes span the grains' extent.
  std::array<real, 3> lo{}, len{};
  std::array<int, 3> nc{};
  const std::array<real, 3> box{p.lx, p.ly, 0.0};
  for (int k = 0; k < 3; ++k) {
    if (box[k] > 0) {
      lo[k] = 0.0, len[k] = box[k];
    } else {
      real a = INFINITY, b = -INFINITY;
      for (const Vec3& xi : x) a = std::min(a, xi[k]), b = std::max(b, xi[k]);
      lo[k] = a, len[k] = std::max(b - a, rc);
    }
    nc[k] = static_cast<int>(std::clamp(std::floor(len[k] / rc), 1.0, 1024.0));
  }
  // No more than ~8 cells per grain, so a few far-flung grains cannot blow up memory.
  while (static_cast<std::size_t>(nc[0]) * nc[1] * nc[2] > std::max<std::size_t>(27, 8 * n)) {
    int& widest = *std::max_element(nc.begin(), nc.end());
    widest = std::max(1, widest / 2);
  }
  auto cell_coord = [&](const Vec3& xi, int k) {
    int c = static_cast<int>(std::floor((xi[k] - lo[k]) / len[k] * nc[k]));
    return box[k] > 0 ? ((c % nc[k]) + nc[k]) % nc[k] : std::clamp(c, 0, nc[k] - 1);
  };
  auto flat = [&](int cx, int cy, int cz) { return static_cast<std::size_t>((cz * nc[1] + cy) * nc[0] + cx); };
  const std::size_t cells = static_cast<std::size_t>(nc[0]) * nc[1] * nc[2];
  std::vector<std::size_t> start(cells + 1, 0), cell_of(n);
  std::vector<std::uint32_t> items(n);
  for (std::size_t i = 0; i < n; ++i) {
    cell_of[i] = flat(cell_coord(x[i], 0), cell_coord(x[i], 1), cell_coord(x[i], 2));
    ++start[cell_of[i] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) start[c + 1] += start[c];
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) items[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
  }
  std::vector<std::pair<real, std::uint32_t>> cand;  // (r2, j) of one grain, reused
  for (std::size_t i = 0; i < n; ++i) {
    cand.clear();
    const real ri = detail::radius_of(radius, i, p.d);
    const std::array<int, 3> ci{cell_coord(x[i], 0), cell_coord(x[i], 1), cell_coord(x[i], 2)};
    // Distinct cell offsets per axis (fewer than 3 cells: the wrapped offsets coincide).
    std::array<std::array<int, 3>, 3> axis{};
    std::array<int, 3> count{};
    for (int k = 0; k < 3; ++k)
      for (int o = -1; o <= 1; ++o) {
        int v = ci[k] + o;
        if (box[k] > 0) v = ((v % nc[k]) + nc[k]) % nc[k];
        else if (v < 0 || v >= nc[k]) continue;
        if (std::find(axis[k].begin(), axis[k].begin() + count[k], v) == axis[k].begin() + count[k])
          axis[k][count[k]++] = v;
      }
    for (int a = 0; a < count[2]; ++a)
      for (int b = 0; b < count[1]; ++b)
        for (int c = 0; c < count[0]; ++c) {
          const std::size_t cell = flat(axis[0][c], axis[1][b], axis[2][a]);
          for (std::size_t s = start[cell]; s < start[cell + 1]; ++s) {
            const std::uint32_t j = items[s];
            if (j == i) continue;
            const real r2 = detail::min_image(x[j] - x[i], p.lx, p.ly).squaredNorm();
            const real cut = p.neighbors.cutoff_factor * (ri + detail::radius_of(radius, j, p.d));
            if (r2 < cut * cut) cand.emplace_back(r2, j);
          }
        }
    // Sorted by distance (then index) so the n-nearest rule and the output are deterministic.
    std::sort(cand.begin(), cand.end());
    const std::size_t keep = p.neighbors.n_nearest > 0 ? std::min(cand.size(), p.neighbors.n_nearest) : cand.size();
    for (std::size_t k = 0; k < keep; ++k) nb.index.push_back(cand[k].second);
    nb.offset.push_back(nb.index.size());
  }
  return nb;
}

// q_lm, q_l and qbar_l of one l for every grain. qlm holds m = 0..l per grain (stride l + 1).
// Grains without neighbours get q_lm = 0 and q_l = qbar_l = NaN (no orientation to speak of).
struct BondOrder {
  int l = 0;
  std::vector<std::complex<real>> qlm, qbar_lm;
  std::vector<real> q, qbar;
  std::span<const std::complex<real>> qlm_of(std::size_t i) const {
    return {qlm.data() + i * static_cast<std::size_t>(l + 1), static_cast<std::size_t>(l + 1)};
  }
};

namespace detail {
// sum_{m=-l..l} a_m b_m^* from the m >= 0 halves: the +-m terms are complex conjugates.
inline real dot_lm(std::span<const std::complex<real>> a, std::span<const std::complex<real>> b) {
  real s = (a[0] * std::conj(b[0])).real();
  for (std::size_t m = 1; m < a.size(); ++m) s += 2.0 * (a[m] * std::conj(b[m])).real();
  return s;
}
inline real q_from_lm(std::span<const std::complex<real>> a, int l) {
  return std::sqrt(std::max(0.0, 4.0 * std::numbers::pi / (2.0 * l + 1.0) * dot_lm(a, a)));
}
}  // namespace detail

inline BondOrder bond_order(int l, std::span<const Vec3> x, const Neighbors& nb, const StructureParams& p) {
  require_range("bond order l", l, 1, 12);
  RHEODEM_ASSERT(nb.size() == x.size(), "bond_order: neighbour lists do not match the positions");
  const std::size_t n = x.size(), stride = static_cast<std::size_t>(l + 1);
  const real nan = std::numeric_limits<real>::quiet_NaN();
  BondOrder b;
  b.l = l;
  b.qlm.assign(n * stride, std::complex<real>(0.0));
  b.qbar_lm.assign(n * stride, std::complex<real>(0.0));
  b.q.assign(n, nan);
  b.qbar.assign(n, nan);
  std::array<std::complex<real>, 13> y{};  // l <= 12
  for (std::size_t i = 0; i < n; ++i) {
    const auto js = nb.of(i);
    if (js.empty()) continue;
    std::complex<real>* qi = b.qlm.data() + i * stride;
    for (std::uint32_t j : js) {
      spherical_harmonics(l, detail::min_image(x[j] - x[i], p.lx, p.ly), y);
      for (std::size_t m = 0; m < stride; ++m) qi[m] += y[m];
    }
    for (std::size_t m = 0; m < stride; ++m) qi[m] /= static_cast<real>(js.size());
    b.q[i] = detail::q_from_lm(b.qlm_of(i), l);
  }
  // Second pass: qbar needs every neighbour's q_lm finished. Lechner & Dellago include grain i
  // itself, so qbar is defined (= q) even for a grain whose neighbours all lack neighbours.
  for (std::size_t i = 0; i < n; ++i) {
    const auto js = nb.of(i);
    if (js.empty()) continue;
    std::complex<real>* qb = b.qbar_lm.data() + i * stride;
    for (std::size_t m = 0; m < stride; ++m) qb[m] = b.qlm[i * stride + m];
    for (std::uint32_t j : js)
      for (std::size_t m = 0; m < stride; ++m) qb[m] += b.qlm[j * stride + m];
    for (std::size_t m = 0; m < stride; ++m) qb[m] /= static_cast<real>(js.size() + 1);
    b.qbar[i] = detail::q_from_lm({qb, stride}, l);
  }
  return b;
}

// Everything per grain: neighbours, q4, q6 (with their averaged forms), solid bonds, crystal flag.
struct LocalStructure {
  Neighbors neighbors;
  BondOrder q4, q6;
  std::vector<std::uint32_t> solid_bonds;
  std::vector<std::uint8_t> crystal;  // 1: crystal-like by the solid-bond criterion
  std::size_t size() const { return crystal.size(); }
};

inline LocalStructure local_structure(std::span<const Vec3> x, std::span<const real> radius,
                                      const StructureParams& p) {
  require_range("StructureParams.bond_threshold", p.bond_threshold, -1.0, 1.0);
  LocalStructure s;
  s.neighbors = find_neighbors(x, radius, p);
  s.q4 = bond_order(4, x, s.neighbors, p);
  s.q6 = bond_order(6, x, s.neighbors, p);
  const std::size_t n = x.size();
  s.solid_bonds.assign(n, 0);
  s.crystal.assign(n, 0);
  // |q6(i)| without the 4 pi / 13 factor: s_ij is a cosine between two 13-component vectors.
  std::vector<real> norm(n);
  for (std::size_t i = 0; i < n; ++i) norm[i] = std::sqrt(detail::dot_lm(s.q6.qlm_of(i), s.q6.qlm_of(i)));
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t j : s.neighbors.of(i)) {
      if (norm[i] == 0.0 || norm[j] == 0.0) continue;  // all q_6m can vanish by symmetry: no direction, no bond
      const real sij = detail::dot_lm(s.q6.qlm_of(i), s.q6.qlm_of(j)) / (norm[i] * norm[j]);
      if (sij > p.bond_threshold) ++s.solid_bonds[i];
    }
    s.crystal[i] = s.solid_bonds[i] >= p.min_solid_bonds ? 1 : 0;
  }
  return s;
}
inline LocalStructure local_structure(std::span<const Vec3> x, const StructureParams& p) {
  return local_structure(x, {}, p);
}

// Means over grains (NaN q's excluded; the crystal fraction counts every grain) in all and per slab
// lo_k = z_lo + k w <= z_centre < lo_k + w.
struct StructureSlab {
  real z = 0.0;  // slab centre, m
  std::size_t grains = 0;
  real q6 = 0.0, qbar6 = 0.0, crystal_fraction = 0.0;  // NaN in empty slabs
};
struct StructureSummary {
  std::size_t grains = 0;
  real q4 = 0.0, q6 = 0.0, qbar4 = 0.0, qbar6 = 0.0, crystal_fraction = 0.0;
  std::vector<StructureSlab> slabs;
};

namespace detail {
struct Mean {
  real sum = 0.0;
  std::size_t n = 0;
  void add(real v) {
    if (std::isfinite(v)) sum += v, ++n;
  }
  real value() const { return n > 0 ? sum / static_cast<real>(n) : std::numeric_limits<real>::quiet_NaN(); }
};
}  // namespace detail

inline StructureSummary summarize(const LocalStructure& s, std::span<const Vec3> x, const StructureParams& p) {
  RHEODEM_ASSERT(s.size() == x.size(), "summarize: structure and positions differ in size");
  const real nan = std::numeric_limits<real>::quiet_NaN();
  StructureSummary out;
  out.grains = x.size();
  detail::Mean q4, q6, qb4, qb6, cr;
  for (std::size_t i = 0; i < x.size(); ++i) {
    q4.add(s.q4.q[i]), q6.add(s.q6.q[i]), qb4.add(s.q4.qbar[i]), qb6.add(s.q6.qbar[i]), cr.add(s.crystal[i]);
  }
  out.q4 = q4.value(), out.q6 = q6.value(), out.qbar4 = qb4.value(), out.qbar6 = qb6.value();
  out.crystal_fraction = cr.value();
  if (x.empty()) return out;
  const real w = p.slab_width > 0 ? p.slab_width : p.d;
  real zmin = INFINITY, zmax = -INFINITY;
  for (const Vec3& xi : x) zmin = std::min(zmin, xi.z()), zmax = std::max(zmax, xi.z());
  // The default top lies just above the highest centre, so that grain falls inside a slab.
  const real z_lo = p.z_lo.value_or(zmin), z_hi = p.z_hi.value_or(zmax + 1e-9 * w);
  require_positive("structure slab range z_hi - z_lo", z_hi - z_lo, "m");
  const auto ns = static_cast<std::size_t>(std::ceil((z_hi - z_lo) / w - 1e-9));
  std::vector<std::array<detail::Mean, 3>> acc(std::max<std::size_t>(ns, 1));
  for (std::size_t i = 0; i < x.size(); ++i) {
    const real k = std::floor((x[i].z() - z_lo) / w);
    if (k < 0 || k >= static_cast<real>(acc.size())) continue;
    auto& a = acc[static_cast<std::size_t>(k)];
    a[0].add(s.q6.q[i]), a[1].add(s.q6.qbar[i]), a[2].add(s.crystal[i]);
  }
  for (std::size_t k = 0; k < acc.size(); ++k) {
    StructureSlab sl;
    sl.z = z_lo + (static_cast<real>(k) + 0.5) * w;
    sl.grains = acc[k][2].n;
    sl.q6 = acc[k][0].value(), sl.qbar6 = acc[k][1].value();
    sl.crystal_fraction = sl.grains > 0 ? acc[k][2].value() : nan;
    out.slabs.push_back(sl);
  }
  return out;
}

inline StructureSummary structure_summary(std::span<const Vec3> x, std::span<const real> radius,
                                          const StructureParams& p) {
  return summarize(local_structure(x, radius, p), x, p);
}

}  // namespace rheodem::analysis
