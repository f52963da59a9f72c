// Bond-orientational order (q4, q6, qbar6, crystal fraction) on perfect lattices against the
// textbook values, on amorphous packings, with and without periodic x, y; the layering parameter
// of stacked close-packed layers against amorphous packings, and the ordered-flow rule.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "rheodem/analysis/layering.hpp"
#include "rheodem/analysis/local_structure.hpp"
#include "support/approx.hpp"

using rheodem_test::rel;
using namespace rheodem;
using namespace rheodem::analysis;

namespace {
constexpr double d = 1e-3;

struct Config {
  std::vector<Vec3> x;
  double lx = 0, ly = 0;
};

// Cubic lattice of n x n x nz conventional cells (lattice constant a) with the given basis.
Config cubic(double a, const std::vector<Vec3>& basis, int n, int nz) {
  Config c;
  c.lx = c.ly = n * a;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < nz; ++k)
        for (const Vec3& b : basis) c.x.push_back(a * (Vec3(i, j, k) + b));
  return c;
}
Config fcc(int n, int nz) {
  return cubic(std::sqrt(2.0) * d, {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}}, n, nz);
}
Config bcc(int n, int nz) { return cubic(2.0 * d / std::sqrt(3.0), {{0, 0, 0}, {0.5, 0.5, 0.5}}, n, nz); }
Config simple_cubic(int n, int nz) { return cubic(d, {{0, 0, 0}}, n, nz); }

// Close-packed (triangular, spacing d) layers stacked along z at `spacing`; stack[k] in {0, 1, 2}
// picks the A, B, C site of layer k. ABC... is FCC (111), ABAB... HCP at spacing sqrt(2/3) d.
Config hex_stack(int nx, int ny, const std::vector<int>& stack, double spacing, double z0 = 0.0) {
  Config c;
  c.lx = nx * d;
  c.ly = ny * std::sqrt(3.0) / 2.0 * d;  // ny even keeps the lattice periodic
  const Vec3 shift[3] = {{0, 0, 0}, {0.5 * d, std::sqrt(3.0) / 6.0 * d, 0}, {0, std::sqrt(3.0) / 3.0 * d, 0}};
  for (std::size_t k = 0; k < stack.size(); ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        c.x.push_back(Vec3((i + 0.5 * (j % 2)) * d, j * std::sqrt(3.0) / 2.0 * d, z0 + k * spacing) + shift[stack[k]]);
  return c;
}

StructureParams params_for(const Config& c) {
  StructureParams p;
  p.d = d;
  p.lx = c.lx;
  p.ly = c.ly;
  return p;
}

// Grains at least 1.5 d from the open z ends: their shells are complete.
bool interior(const Config& c, std::size_t i, double margin = 1.5 * d) {
  double lo = INFINITY, hi = -INFINITY;
  for (const Vec3& x : c.x) lo = std::min(lo, x.z()), hi = std::max(hi, x.z());
  return c.x[i].z() > lo + margin && c.x[i].z() < hi - margin;
}

void check_lattice(const Config& c, const StructureParams& p, std::size_t nb, double q4, double q6, bool crystal) {
  const LocalStructure s = local_structure(c.x, p);
  std::size_t checked = 0;
  for (std::size_t i = 0; i < c.x.size(); ++i) {
    if (!interior(c, i)) continue;
    ++checked;
    CHECK(s.neighbors.of(i).size() == nb);
    CHECK(s.q4.q[i] == rel(q4, 1e-4));
    CHECK(s.q6.q[i] == rel(q6, 1e-4));
    // Neighbours of a grain one more shell deep share its q_lm: qbar = q.
    if (interior(c, i, 2.7 * d)) CHECK(s.q6.qbar[i] == rel(q6, 1e-4));
    CHECK(static_cast<bool>(s.crystal[i]) == crystal);
  }
  CHECK(checked > 50);
}

// Random sequential addition of n spheres in lx x ly (periodic) x [d/2, h - d/2].
Config rsa(int n, double l, double h, unsigned seed) {
  Config c;
  c.lx = c.ly = l;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  while (static_cast<int>(c.x.size()) < n) {
    const Vec3 t(u(rng) * l, u(rng) * l, 0.5 * d + u(rng) * (h - d));
    bool free = true;
    for (const Vec3& y : c.x) {
      Vec3 r = y - t;
      r.x() -= l * std::nearbyint(r.x() / l);
      r.y() -= l * std::nearbyint(r.y() / l);
      if (r.squaredNorm() < d * d) {
        free = false;
        break;
      }
    }
    if (free) c.x.push_back(t);
  }
  return c;
}

// Dense amorphous packing: random centres pushed apart (half the overlap each, repeatedly) until
// no pair overlaps by more than 0.005 d; flat walls at z = 0 and z = h. A quench from random
// positions does not crystallise.
Config quenched(int n, double l, double h, unsigned seed) {
  Config c;
  c.lx = c.ly = l;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < n; ++i) c.x.emplace_back(u(rng) * l, u(rng) * l, 0.5 * d + u(rng) * (h - d));
  StructureParams p = params_for(c);
  p.neighbors.cutoff_factor = 1.0;  // neighbours = overlapping pairs
  for (int iter = 0; iter < 2000; ++iter) {
    const Neighbors nb = find_neighbors(c.x, {}, p);
    std::vector<Vec3> dx(c.x.size(), Vec3::Zero());
    double worst = 0.0;
    for (std::size_t i = 0; i < c.x.size(); ++i)
      for (std::uint32_t j : nb.of(i)) {
        Vec3 r = c.x[i] - c.x[j];
        r.x() -= l * std::nearbyint(r.x() / l);
        r.y() -= l * std::nearbyint(r.y() / l);
        const double dist = r.norm(), overlap = d - dist;
        worst = std::max(worst, overlap);
        dx[i] += 0.5 * 1.2 * overlap * r / dist;  // 20 % over-relaxation speeds the quench up
      }
    for (std::size_t i = 0; i < c.x.size(); ++i) {
      c.x[i] += 0.5 * dx[i];  // each pair is seen from both sides
      c.x[i].z() = std::clamp(c.x[i].z(), 0.5 * d, h - 0.5 * d);
    }
    if (worst < 5e-3 * d) {
      MESSAGE("quench converged after ", iter, " iterations");
      break;
    }
  }
  return c;
}

// The one dense packing both test cases use, built once (the quench is the slowest part).
const Config& dense_packing() {
  static const Config c = quenched(1770, 10 * d, 16 * d, 5);
  return c;
}

LayeringParams layering_for(const Config& c, double z_lo, double z_hi) {
  LayeringParams p;
  p.d = d;
  p.lx = c.lx;
  p.ly = c.ly;
  p.z_lo = z_lo;
  p.z_hi = z_hi;
  return p;
}
}  // namespace

TEST_CASE("spherical harmonics: closed forms and the addition theorem") {
  std::array<std::complex<double>, 13> y{};
  const double th = 0.7, ph = -2.1;
  const Vec3 u(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
  spherical_harmonics(1, 3.0 * u, y);  // any length
  CHECK(y[0].real() == rel(std::sqrt(3.0 / (4 * std::numbers::pi)) * std::cos(th), 1e-12));
  CHECK(std::abs(y[1] - (-std::sqrt(3.0 / (8 * std::numbers::pi)) * std::sin(th) * std::polar(1.0, ph))) < 1e-12);
  spherical_harmonics(6, u, y);
  CHECK(std::abs(y[6] - std::sqrt(3003.0 / std::numbers::pi) / 64.0 * std::pow(std::sin(th), 6) *
                             std::polar(1.0, 6 * ph)) < 1e-12);
  // sum_m |Y_lm|^2 = (2l + 1) / (4 pi) in every direction, poles included.
  for (int l = 1; l <= 12; ++l)
    for (const Vec3& v : {u, Vec3(0, 0, 1), Vec3(0, 0, -1), Vec3(1, -2, 0.3)}) {
      spherical_harmonics(l, v, y);
      double s = std::norm(y[0]);
      for (int m = 1; m <= l; ++m) s += 2 * std::norm(y[m]);
      CHECK(s == rel((2 * l + 1) / (4 * std::numbers::pi), 1e-12));
    }
}

TEST_CASE("q4, q6 of perfect lattices against the textbook values") {
  // crystal detection relies on FCC scoring above simple cubic in q6
  const double q6_fcc = structure_summary(fcc(4, 6).x, {}, params_for(fcc(4, 6))).q6;
  const double q6_sc = structure_summary(simple_cubic(6, 8).x, {}, params_for(simple_cubic(6, 8))).q6;
  CHECK(q6_fcc == rel(0.57452, 1e-3));
  MESSAGE("whole-sample mean q6 (surface grains included): FCC ", q6_fcc, ", simple cubic ", q6_sc);
  CHECK(q6_sc < q6_fcc - 0.1);
  SUBCASE("FCC, 12 neighbours") {
    const Config c = fcc(4, 6);
    check_lattice(c, params_for(c), 12, 0.19094, 0.57452, true);
  }
  SUBCASE("HCP (ABAB close-packed layers), 12 neighbours") {
    std::vector<int> ab;
    for (int k = 0; k < 10; ++k) ab.push_back(k % 2);
    const Config c = hex_stack(6, 6, ab, std::sqrt(2.0 / 3.0) * d);
    check_lattice(c, params_for(c), 12, 0.09722, 0.48476, true);
  }
  SUBCASE("FCC built as ABC close-packed layers") {
    std::vector<int> abc;
    for (int k = 0; k < 10; ++k) abc.push_back(k % 3);
    const Config c = hex_stack(6, 6, abc, std::sqrt(2.0 / 3.0) * d);
    check_lattice(c, params_for(c), 12, 0.19094, 0.57452, true);
  }
  SUBCASE("BCC, 14 neighbours (first shell at d, second at 1.155 d, both inside 1.2 d)") {
    const Config c = bcc(5, 7);
    check_lattice(c, params_for(c), 14, 0.03637, 0.51069, true);
  }
  SUBCASE("BCC, 8 nearest neighbours (cube vertices)") {
    const Config c = bcc(5, 7);
    StructureParams p = params_for(c);
    p.neighbors.n_nearest = 8;
    check_lattice(c, p, 8, 0.50918, 0.62854, true);
  }
  SUBCASE("simple cubic, 6 neighbours: too few bonds to count as crystal-like") {
    const Config c = simple_cubic(6, 8);
    check_lattice(c, params_for(c), 6, 0.76376, 0.35355, false);
  }
}

TEST_CASE("periodic x, y: edge grains equal interior ones; an open box does not") {
  Config c = fcc(4, 6);
  const double a = std::sqrt(2.0) * d;
  // Shift out of [0, L): the minimum image needs no wrapped positions.
  for (Vec3& x : c.x) x += Vec3(0.37 * c.lx, -1.6 * c.ly, 0.0);
  const LocalStructure s = local_structure(c.x, params_for(c));
  StructureParams open = params_for(c);
  open.lx = open.ly = 0.0;
  const LocalStructure o = local_structure(c.x, open);
  std::size_t edge = 0;
  for (std::size_t i = 0; i < c.x.size(); ++i) {
    if (!interior(c, i)) continue;
    CHECK(s.q6.q[i] == rel(0.57452, 1e-4));
    CHECK(s.neighbors.of(i).size() == 12);
    const double ex = std::fmod(c.x[i].x() - 0.37 * c.lx + 1e-9, c.lx);  // position in the original cell
    if (ex < 0.25 * a) {
      ++edge;
      // A (100) face grain keeps 8 of 12 neighbours; its q6 happens to stay near 0.575, q4 does not.
      CHECK(o.neighbors.of(i).size() <= 8);  // 5 on an edge line
      CHECK(std::abs(o.q4.q[i] - 0.19094) > 0.05);
    }
  }
  CHECK(edge > 10);
  // Neighbour lists agree with brute force over all pairs.
  for (std::size_t i = 0; i < c.x.size(); i += 7) {
    std::size_t count = 0;
    for (std::size_t j = 0; j < c.x.size(); ++j) {
      if (j == i) continue;
      Vec3 r = c.x[j] - c.x[i];
      r.x() -= c.lx * std::nearbyint(r.x() / c.lx);
      r.y() -= c.ly * std::nearbyint(r.y() / c.ly);
      count += r.norm() < 1.2 * d;
    }
    CHECK(s.neighbors.of(i).size() == count);
  }
  // A box shorter than two cutoffs would count one partner twice.
  StructureParams tiny = params_for(c);
  tiny.lx = 2.0 * d;
  CHECK_THROWS_AS(find_neighbors(c.x, {}, tiny), ParameterError);
}

TEST_CASE("amorphous packings: low q6 and qbar6, crystal fraction near 0") {
  {  // the generator's premise: the requested number of grains, none overlapping
    const Config c = rsa(150, 8 * d, 8 * d, 5);  // phi = 0.15, far below the RSA limit (0.38)
    REQUIRE(c.x.size() == 150);
    double closest = INFINITY;
    for (std::size_t i = 0; i < c.x.size(); ++i)
      for (std::size_t j = i + 1; j < c.x.size(); ++j) closest = std::min(closest, (c.x[i] - c.x[j]).norm());
    CHECK(closest >= d * (1 - 1e-9));
  }
  SUBCASE("random sequential addition, phi = 0.35, 12 nearest within 2 d") {
    const double l = 10 * d, h = 15 * d;
    const Config c = rsa(1000, l, h, 11);
    StructureParams p = params_for(c);
    // 1.2 d holds only ~2.5 partners at this density, which makes q6 large for any structure:
    // a fixed coordination of 12 compares it with FCC on equal terms.
    p.neighbors.cutoff_factor = 2.0;
    p.neighbors.n_nearest = 12;
    const StructureSummary s = structure_summary(c.x, {}, p);
    MESSAGE("RSA phi 0.35: q4 ", s.q4, " q6 ", s.q6, " qbar6 ", s.qbar6, " crystal fraction ", s.crystal_fraction);
    CHECK(s.q6 < 0.40);
    CHECK(s.qbar6 < 0.20);
    CHECK(s.crystal_fraction < 0.02);
  }
  SUBCASE("quenched random packing, phi ~ 0.58, default rule (1.2 d)") {
    const Config& c = dense_packing();
    StructureParams p = params_for(c);
    const LocalStructure ls = local_structure(c.x, p);
    const StructureSummary s = summarize(ls, c.x, p);
    double nb = 0;
    for (std::size_t i = 0; i < c.x.size(); ++i) nb += ls.neighbors.of(i).size();
    MESSAGE("quenched: mean neighbours ", nb / c.x.size(), " q6 ", s.q6, " qbar6 ", s.qbar6, " crystal fraction ",
            s.crystal_fraction);
    CHECK(s.q6 < 0.45);
    CHECK(s.qbar6 < 0.30);
    CHECK(s.crystal_fraction < 0.05);
    // Per-slab values cover the layer and agree with the overall mean in the bulk.
    CHECK(s.slabs.size() >= 14);
    CHECK(s.slabs[7].grains > 50);
    CHECK(s.slabs[7].q6 == rel(s.q6, 0.15));
  }
}

TEST_CASE("layering: a cosine profile returns its amplitude and wavelength") {
  LayeringParams p;
  p.d = d;
  p.slab_width = d / 20;
  std::vector<double> phi;
  for (int k = 0; k < 400; ++k) phi.push_back(0.6 * (1 + 0.3 * std::cos(2 * std::numbers::pi * (k + 0.5) * d / 20 / (0.9 * d))));
  const LayeringProfile lp = layering_from_phi(phi, p);
  CHECK(lp.windows() == 33);  // (20 d - 4 d) / (d / 2) + 1
  for (std::size_t k = 0; k < lp.windows(); ++k) {
    CHECK(lp.amplitude[k] == rel(0.3, 0.02));
    CHECK(lp.wavelength[k] == rel(0.9 * d, 0.01));
  }
  const std::vector<double> flat(400, 0.6);
  CHECK(layering_from_phi(flat, p).average(0, 20 * d) < 1e-12);
}

TEST_CASE("layering and the ordered-flow rule: layered stacks vs amorphous packings") {
  const double s = std::sqrt(2.0 / 3.0) * d;
  const OrderedFlowRule rule{};  // above 5 d; L >= 0.1 and crystal fraction >= 0.2
  // the default thresholds lie between the measured amorphous (L < 0.05, crystal < 0.05) and
  // layered (L >= 0.18, crystal ~1) levels of the subcases
  CHECK(rule.min_layering > 0.05);
  CHECK(rule.min_layering < 0.18);
  CHECK(rule.min_crystal_fraction > 0.05);
  CHECK(rule.min_crystal_fraction < 0.8);
  std::mt19937 rng(3);
  SUBCASE("FCC (111) stack: L = 2 F(pi d / s) = 0.24, ordered") {
    std::vector<int> abc;
    for (int k = 0; k < 20; ++k) abc.push_back(k % 3);
    const Config c = hex_stack(10, 12, abc, s, 0.5 * d);
    const LayeringProfile lp = layering_profile(c.x, {}, layering_for(c, 0.0, 17 * d));
    const double u = std::numbers::pi * d / s;
    const double expected = 2 * 3 * (std::sin(u) - u * std::cos(u)) / (u * u * u);
    const double in_bulk = lp.average(1 * d, 16 * d);
    MESSAGE("FCC stack: L ", in_bulk, " (expected ", expected, "), wavelength ", lp.wavelength[10] / d, " d");
    CHECK(in_bulk == rel(expected, 0.05));
    const OrderVerdict v = classify_order(lp, local_structure(c.x, params_for(c)), c.x, {0.0, 5.0, 16 * d});
    MESSAGE("FCC stack above 5 d: crystal fraction ", v.crystal_fraction);
    CHECK(v.ordered);
    CHECK(v.crystal_fraction > 0.9);
  }
  SUBCASE("random stacking at spacing 0.82 d with 0.05 d jitter: ordered") {
    std::vector<int> st{0};
    for (int k = 1; k < 20; ++k) st.push_back((st.back() + 1 + static_cast<int>(rng() % 2)) % 3);
    Config c = hex_stack(10, 12, st, 0.82 * d, 0.5 * d);
    std::normal_distribution<double> g(0.0, 0.05 * d);
    for (Vec3& x : c.x) x += Vec3(g(rng), g(rng), g(rng));
    const LayeringParams lpar = layering_for(c, 0.0, 17 * d);
    const LayeringProfile lp = layering_profile(c.x, {}, lpar);
    OrderedFlowRule r = rule;
    r.z_top = 15 * d;
    const OrderVerdict v = classify_order(c.x, {}, params_for(c), lpar, r);
    MESSAGE("random stack + jitter: L ", v.layering, " crystal fraction ", v.crystal_fraction, " (", v.windows,
            " windows, ", v.grains, " grains)");
    CHECK(v.layering > 0.18);
    CHECK(v.crystal_fraction > 0.8);
    CHECK(v.ordered);
    CHECK(lp.average(5 * d, 15 * d) == rel(v.layering, 1e-12));
  }
  SUBCASE("sliding layers: spacing 0.9 d, random in-plane registry, 0.05 d jitter: ordered") {
    // What the issue describes: close-packed layers riding over each other, so each layer sits at
    // an arbitrary offset rather than in the hollows of the one below, slightly further apart.
    Config c = hex_stack(10, 12, std::vector<int>(18, 0), 0.9 * d, 0.5 * d);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::normal_distribution<double> g(0.0, 0.05 * d);
    const std::size_t per_layer = 120;
    for (std::size_t k = 0; k < 18; ++k) {
      const Vec3 offset(u(rng) * d, u(rng) * d, 0.0);
      for (std::size_t i = k * per_layer; i < (k + 1) * per_layer; ++i) c.x[i] += offset + Vec3(g(rng), g(rng), g(rng));
    }
    const LayeringParams lpar = layering_for(c, 0.0, 17 * d);
    OrderedFlowRule r = rule;
    r.z_top = 15 * d;
    const OrderVerdict v = classify_order(c.x, {}, params_for(c), lpar, r);
    const LayeringProfile lp = layering_profile(c.x, {}, lpar);
    MESSAGE("sliding layers: L ", v.layering, " at wavelength ", lp.wavelength[12] / d, " d, crystal fraction ",
            v.crystal_fraction, ", q6 ", structure_summary(c.x, {}, params_for(c)).q6);
    CHECK(v.layering > 0.3);
    CHECK(v.ordered);
  }
  SUBCASE("a thin crystallised layer (7 d) is judged below its surface and found ordered") {
    // the whole 5 d .. surface - 2 d range is thinner than one window: the thin-layer range is used
    std::vector<int> abc;
    for (int k = 0; k < 9; ++k) abc.push_back(k % 3);
    const Config c = hex_stack(10, 12, abc, s, 0.5 * d);  // top layer centre at 7.0 d
    OrderedFlowRule r = rule;
    for (double top : {5.5, 5.2, 5.3, 5.45}) {  // any top, aligned with the window grid or not
      r.z_top = top * d;
      const OrderVerdict v = classify_order(c.x, {}, params_for(c), layering_for(c, 0.0, 9 * d), r);
      MESSAGE("thin FCC layer, top ", top, " d: L ", v.layering, " crystal fraction ", v.crystal_fraction, " from ",
              v.from / d, " d");
      CHECK(v.thin_layer);
      CHECK(v.from == doctest::Approx((top - 4.5) * d));  // one window plus one step below the top
      CHECK(v.windows >= 1);
      CHECK(v.ordered);
    }
  }
  SUBCASE("quenched amorphous packing between flat walls: layered at the wall only, not ordered") {
    const Config& c = dense_packing();
    const LayeringParams lpar = layering_for(c, 0.0, 16 * d);
    const LayeringProfile lp = layering_profile(c.x, {}, lpar);
    const OrderVerdict v = classify_order(lp, local_structure(c.x, params_for(c)), c.x, {0.0, 5.0, 11 * d});
    const double at_wall = lp.amplitude[0];
    double worst = 0;
    for (std::size_t k = 0; k < lp.windows(); ++k)
      if (lp.window_lo[k] >= 5 * d && lp.window_hi[k] <= 11 * d) worst = std::max(worst, lp.amplitude[k]);
    MESSAGE("amorphous: L at the wall ", at_wall, ", mean above 5 d ", v.layering, ", max above 5 d ", worst,
            ", crystal fraction ", v.crystal_fraction);
    CHECK(at_wall > 2 * v.layering);  // the flat wall layers the first grains, as the rough base does
    CHECK(v.layering < 0.05);
    CHECK(worst < 0.08);
    CHECK(v.crystal_fraction < 0.05);
    CHECK_FALSE(v.ordered);
  }
  SUBCASE("random sequential addition: not ordered") {
    const Config c = rsa(1000, 10 * d, 15 * d, 17);
    const OrderVerdict v =
        classify_order(c.x, {}, params_for(c), layering_for(c, 0.0, 15 * d), OrderedFlowRule{0.0, 5.0, 10 * d});
    MESSAGE("RSA: L ", v.layering, " crystal fraction ", v.crystal_fraction);
    CHECK(v.layering < 0.05);
    CHECK_FALSE(v.ordered);
  }
}

TEST_CASE("bad input is reported") {
  const std::vector<Vec3> x{Vec3::Zero(), Vec3(d, 0, 0)};
  StructureParams p;
  p.d = d;
  const std::vector<double> r1{0.5 * d};
  CHECK_THROWS_AS(local_structure(x, r1, p), ParameterError);
  p.d = -1;
  CHECK_THROWS_AS(local_structure(x, p), ParameterError);
  LayeringParams lp;
  lp.d = d;
  CHECK_THROWS_AS(fine_phi_profile(x, {}, lp), ParameterError);  // no box area
  // Isolated grains have no orientation: NaN, left out of the means.
  p.d = d;
  const std::vector<Vec3> far{Vec3::Zero(), Vec3(5 * d, 0, 0)};
  const StructureSummary s = structure_summary(far, {}, p);
  CHECK(std::isnan(s.q6));
  CHECK(s.crystal_fraction == 0.0);
}
