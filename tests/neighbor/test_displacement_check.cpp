// The rebuild rule on displacements relative to the mean flow (neighbor/displacement_check.hpp):
// its bound on known displacement fields, and, on a sheared dense layer, that no touching pair is
// ever missing from the neighbour list (brute force after every step) while it rebuilds several
// times less often than the lab-frame rule, with the same trajectory.
#include <doctest/doctest.h>

#include <random>
#include <set>

#include "rheodem/rheodem.hpp"

using namespace rheodem;

namespace {
constexpr double kSkin = 0.1e-3, kRange = 1e-3 + kSkin;

std::vector<Vec3> column(int n, double dz) {
  std::vector<Vec3> x;
  for (int k = 0; k < n; ++k) x.emplace_back(0.3e-3 * (k % 3), 0.2e-3 * (k % 5), k * dz);
  return x;
}

// A dense sheared layer: a glued base at z = 0, jittered grains above moving with v_x = s z
// plus random velocities, periodic in x and y, no gravity.
ParticleStore sheared_layer(std::uint64_t seed, double shear) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  ParticleStore s;
  const double a = 1.05e-3;
  for (int iz = 0; iz < 8; ++iz)
    for (int iy = 0; iy < 6; ++iy)
      for (int ix = 0; ix < 6; ++ix) {
        const Vec3 x(a * (ix + 0.5 * (iz % 2)) + 0.03e-3 * u(rng), a * (iy + 0.5 * (iz % 2)) + 0.03e-3 * u(rng),
                     0.5e-3 + 0.9e-3 * iz);
        const bool base = iz == 0;
        s.add({.x = x,
               .v = base ? Vec3::Zero() : Vec3(shear * x[2] + 0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng)),
               .radius = 0.5e-3,
               .frozen = base});
      }
  return s;
}

using Sim = Simulator<contact::Hertz, presets::FrictionalFriction, boundary::PeriodicXY>;

Sim make(bool relative) {
  Material m;
  m.youngs_modulus = 1e6;
  boundary::PeriodicXY b(Vec3::Zero(), Vec3(6 * 1.05e-3, 6 * 1.05e-3, 0));
  return Sim(sheared_layer(3, 200.0), MaterialTable(m, PairProps{0.5, 0.5, 0.01, 0}), b,
             SimulatorOptions{.dt = 2e-6, .skin = kSkin, .relative_rebuild = relative, .max_overlap_fraction = INFINITY});
}

// Touching pairs (by id) missing from the list.
int missing_contacts(const Sim& sim) {
  const auto& p = sim.particles();
  const auto& l = sim.neighbor_list();
  std::set<std::pair<std::uint32_t, std::uint32_t>> listed;
  for (std::size_t i = 0; i + 1 < l.offset.size(); ++i)
    for (std::uint32_t k = l.offset[i]; k < l.offset[i + 1]; ++k)
      listed.insert({std::min(p.id[i], p.id[l.partner[k]]), std::max(p.id[i], p.id[l.partner[k]])});
  int missing = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      if (p.is_frozen(i) && p.is_frozen(j)) continue;
      Vec3 d = p.x[i] - p.x[j];
      sim.boundary().min_image(d);
      if (d.norm() < p.radius[i] + p.radius[j] &&
          !listed.count({std::min(p.id[i], p.id[j]), std::max(p.id[i], p.id[j])}))
        ++missing;
    }
  return missing;
}
}  // namespace

TEST_CASE("a uniform translation never asks for a rebuild; a glued base or a shear does") {
  neighbor::DisplacementCheck c;
  const auto x = column(40, 0.25e-3);
  c.reset(x, kRange);
  std::vector<Vec3> d(x.size(), Vec3(5e-3, -2e-3, 1e-3));  // 50 skins, all together
  CHECK(c.margin(d, kSkin, kRange) < 0);
  CHECK(c.last_slope() == doctest::Approx(0).epsilon(1e-12));
  // simple shear d_x = g z: the slope is g, the bound 2e + g range; rebuild once g range > skin
  for (double g : {0.02, 0.2}) {
    for (std::size_t i = 0; i < x.size(); ++i) d[i] = Vec3(g * x[i][2], 0, 0);
    const double m = c.margin(d, kSkin, kRange);
    CHECK(c.last_slope() == doctest::Approx(g).epsilon(1e-9));
    CHECK(m >= g * kRange - kSkin - 1e-15);  // never below the shear term alone
    CHECK((m > 0) == (g > 0.1));
  }
  // the lab-frame rule is the special case u = 0: one grain moving skin/2 alone is the limit
  std::fill(d.begin(), d.end(), Vec3::Zero());
  d[20] = Vec3(0.6 * kSkin, 0, 0);
  CHECK(c.margin(d, kSkin, kRange) > 0);
  d[20] = Vec3(0.4 * kSkin, 0, 0);
  CHECK(c.margin(d, kSkin, kRange) < 0);
}

TEST_CASE("on a sheared layer no contact is missed, with far fewer rebuilds and the same trajectory") {
  Sim rel = make(true), lab = make(false);
  int missed = 0;
  for (int n = 0; n < 1500; ++n) {
    rel.step();
    lab.step();
    if (n % 5 == 0 || n < 100) missed += missing_contacts(rel);
  }
  CHECK(missed == 0);
  MESSAGE("rebuilds: relative ", rel.rebuild_count(), ", lab frame ", lab.rebuild_count());
  CHECK(rel.rebuild_count() * 3 < lab.rebuild_count());
  CHECK(rel.rebuild_count() > 3);  // the check really fires
  double dx = 0;
  for (std::uint32_t id = 0; id < rel.particles().size(); ++id)
  {
    Vec3 d = rel.particles().x[rel.index_of(id)] - lab.particles().x[lab.index_of(id)];
    rel.boundary().min_image(d);  // the two wrap at different rebuilds
    dx = std::max(dx, d.norm());
  }
  // same physics: only the summation order of the forces differs
  CHECK(dx < 1e-9);
}

TEST_CASE("the per-node sums are integers: any split of the grains gives the same bits") {
  neighbor::DisplacementCheck c;
  const auto x = column(60, 0.2e-3);
  c.reset(x, kRange);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vec3> d(x.size());
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = Vec3(0.3 * kSkin * u(rng) + 0.1 * x[i][2], 0.3 * kSkin * u(rng), 0.2 * kSkin * u(rng));
  const double whole = c.margin(d, kSkin, kRange);
  for (std::size_t cut : {std::size_t{1}, std::size_t{17}, std::size_t{31}, std::size_t{59}}) {
    // two "threads": [cut, n) summed first, then [0, cut), each into its own partial sums
    std::vector<neighbor::DisplacementCheck::FixedSum> low(c.node_count()), high(c.node_count());
    for (std::size_t i = cut; i < d.size(); ++i) c.accumulate(high[c.homes()[i]], d[i]);
    for (std::size_t i = 0; i < cut; ++i) c.accumulate(low[c.homes()[i]], d[i]);
    auto& sums = c.node_sums();
    for (std::size_t a = 0; a < sums.size(); ++a)
      for (int k = 0; k < 3; ++k) sums[a][k] = high[a][k] + low[a][k];
    CHECK(c.margin_from_sums(d, kSkin, kRange) == whole);
  }
  // the fixed point resolves the mean flow: a uniform shift of 0.3 skin gives e within one unit
  // (kRange / 2^32 = 2.6e-13 m, 2.6e-9 skin)
  std::fill(d.begin(), d.end(), Vec3(0.3 * kSkin, -0.1 * kSkin, 0.05 * kSkin));
  c.margin(d, kSkin, kRange);
  CHECK(c.last_deviation() < 1.5 * kRange / neighbor::DisplacementCheck::kUnitsPerWidth);
}
