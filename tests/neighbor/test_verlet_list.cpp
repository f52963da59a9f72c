// Neighbour lists against a brute-force O(N^2) search, on random polydisperse periodic
// configurations (including boxes only 1-2 cells wide), before and after many rebuilds of a
// running simulation; and contact history that follows its contact through cell-order re-sorts.
#include <doctest/doctest.h>

#include <map>
#include <numeric>
#include <random>
#include <set>

#include "rheodem/rheodem.hpp"
#include "support/approx.hpp"

using namespace rheodem;

namespace {

using PairSet = std::set<std::pair<std::uint32_t, std::uint32_t>>;  // by id, (lo, hi)

template <class B>
PairSet brute_force(const ParticleStore& s, const B& b, double skin) {
  PairSet out;
  for (std::size_t i = 0; i < s.size(); ++i)
    for (std::size_t j = i + 1; j < s.size(); ++j) {
      if (s.is_frozen(i) && s.is_frozen(j)) continue;
      Vec3 d = s.x[i] - s.x[j];
      b.min_image(d);
      const double cut = s.radius[i] + s.radius[j] + skin;
      if (d.squaredNorm() < cut * cut) out.insert({std::min(s.id[i], s.id[j]), std::max(s.id[i], s.id[j])});
    }
  return out;
}

// The listed pairs by id; malformed: a pair listed twice, or a row listing a partner that is
// not above its owner (the half list's orientation, which the simulator's threads rely on:
// no row hands forces to a lower thread's grains)
template <std::size_t H>
PairSet listed(const ParticleStore& s, const neighbor::VerletList<H>& list, bool& malformed) {
  PairSet out;
  malformed = false;
  for (std::size_t i = 0; i + 1 < list.offset.size(); ++i)
    for (std::uint32_t k = list.offset[i]; k < list.offset[i + 1]; ++k) {
      const auto a = s.id[i], b = s.id[list.partner[k]];
      malformed |= !out.insert({std::min(a, b), std::max(a, b)}).second;
      malformed |= list.partner[k] <= i;
    }
  return out;
}

ParticleStore random_grains(std::size_t n, Vec3 lo, Vec3 hi, std::uint64_t seed, double frozen_fraction) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  ParticleStore s;
  for (std::size_t k = 0; k < n; ++k) {
    Vec3 x;
    for (int c = 0; c < 3; ++c) x[c] = lo[c] + u(rng) * (hi[c] - lo[c]);
    s.add({.x = x,
           .v = Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * 0.5,
           .radius = 0.4e-3 + 0.2e-3 * u(rng),
           .frozen = u(rng) < frozen_fraction});
  }
  return s;
}

// Sorts the store by cell as the simulator does (mobile grains, then frozen ones, each in cell
// order of the grid built on it); returns the permutation (grain k is the old grain perm[k]).
std::vector<std::uint32_t> sort_by_cell(ParticleStore& s, const neighbor::CellGrid& grid) {
  std::vector<std::uint32_t> perm(s.size());
  std::iota(perm.begin(), perm.end(), 0u);
  std::stable_sort(perm.begin(), perm.end(), [&](std::uint32_t a, std::uint32_t c) {
    return std::pair(s.is_frozen(a), grid.cell_of(a)) < std::pair(s.is_frozen(c), grid.cell_of(c));
  });
  s.permute(perm);
  return perm;
}

}  // namespace

TEST_CASE("Verlet half list equals brute force on random periodic configurations") {
  const double skin = 0.15e-3;
  // Box widths from 2.2 interaction ranges (1-2 cells per axis: wrapped stencils coincide) to many cells.
  for (double lx : {3.2e-3, 5.0e-3, 12e-3}) {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      CAPTURE(lx);
      CAPTURE(seed);
      const Vec3 lo(0, 0, 0), hi(lx, 0.8 * lx + 1e-3, 6e-3);
      ParticleStore s = random_grains(300, lo, hi, seed, 0.2);
      boundary::PeriodicXY b(lo, hi);
      neighbor::CellGrid grid;
      grid.build(s, b.domain(), 2 * s.max_radius() + skin);
      neighbor::VerletList<3> list;
      list.build(s, b, grid, skin);
      bool dup = false;
      const PairSet got = listed(s, list, dup);
      CHECK_FALSE(dup);
      CHECK(got == brute_force(s, b, skin));
      CHECK(got.size() > 100);
      // The same grains in cell order (mobile, then frozen, as the simulator sorts them): the
      // build then skips the lower cells' mobile grains unseen, and must still find every pair.
      CHECK_FALSE(grid.cell_sorted());
      sort_by_cell(s, grid);
      grid.build(s, b.domain(), 2 * s.max_radius() + skin);
      CHECK(grid.cell_sorted());  // (used where distinct_images(): not in the 1-2 cell boxes)
      list.build(s, b, grid, skin);
      const PairSet sorted_got = listed(s, list, dup);
      CHECK_FALSE(dup);
      CHECK(sorted_got == got);
    }
  }
}

TEST_CASE("a grid permuted with its store equals a grid built afresh on the permuted store") {
  // The simulator sorts the store by cell and then permutes the grid instead of building it again.
  const double skin = 0.15e-3;
  const Vec3 lo(0, 0, 0), hi(5e-3, 6e-3, 6e-3);
  ParticleStore s = random_grains(300, lo, hi, 9, 0.2);
  boundary::PeriodicXY b(lo, hi);
  neighbor::CellGrid grid;
  grid.build(s, b.domain(), 2 * s.max_radius() + skin);
  CHECK_FALSE(grid.cell_sorted());
  std::vector<std::uint32_t> perm = sort_by_cell(s, grid);
  grid.permute(perm, s.n_mobile());
  neighbor::CellGrid fresh;
  fresh.build(s, b.domain(), 2 * s.max_radius() + skin);
  CHECK(grid.cell_sorted());
  REQUIRE(grid.cell_count() == fresh.cell_count());
  int differing = 0, members = 0;
  for (std::size_t i = 0; i < s.size(); ++i) differing += grid.cell_of(i) != fresh.cell_of(i);
  for (std::uint32_t c = 0; c < grid.cell_count(); ++c) {
    const auto a = grid.members(c), f = fresh.members(c);
    members += static_cast<int>(a.size());
    differing += !std::equal(a.begin(), a.end(), f.begin(), f.end());
    differing += grid.frozen_members(c).size() != fresh.frozen_members(c).size();
    differing += grid.mobile_range(c) != fresh.mobile_range(c) || grid.frozen_range(c) != fresh.frozen_range(c);
  }
  CHECK(differing == 0);
  CHECK(members == static_cast<int>(s.size()));
  // a permutation of another store's size is refused, naming the parameter
  perm.pop_back();
  CHECK_THROWS_WITH_AS(grid.permute(perm, s.n_mobile()), doctest::Contains("perm.size()"), ParameterError);
}

TEST_CASE("in a cell-sorted store the range scan lists the same partners, in the same order, as the cell scan") {
  // The simulator's stores are cell-sorted, and build() then scans index ranges instead of cells.
  // The forces are summed in list order, so the lists must be equal entry for entry, not only as
  // sets: boxes with x-wrapped rows, frozen grains inside the mobile cells, 1 and 2 threads.
  const double skin = 0.15e-3;
  int compared = 0;
  for (double lx : {3.4e-3, 5.0e-3, 12e-3}) {
    for (double frozen : {0.0, 0.2}) {
      for (int threads : {1, 2}) {
        CAPTURE(lx);
        CAPTURE(frozen);
        CAPTURE(threads);
        const Vec3 lo(0, 0, 0), hi(lx, 0.8 * lx + 1e-3, 6e-3);
        ParticleStore s = random_grains(400, lo, hi, 5, frozen);
        boundary::PeriodicXY b(lo, hi);
        neighbor::CellGrid grid;
        grid.build(s, b.domain(), 2 * s.max_radius() + skin);
        sort_by_cell(s, grid);
        grid.build(s, b.domain(), 2 * s.max_radius() + skin);
        REQUIRE(grid.cell_sorted());
        if (!grid.distinct_images()) continue;  // (1-2 cells per axis: only the cell scan applies)
        neighbor::VerletList<3> fast, slow;
        slow.scan_ranges = false;
        fast.build(s, b, grid, skin, threads);
        slow.build(s, b, grid, skin, threads);
        CHECK(fast.pair_count() > 200);
        CHECK(fast.offset == slow.offset);
        CHECK(fast.partner == slow.partner);
        CHECK(fast.image == slow.image);
        CHECK(fast.owner == slow.owner);
        bool dup = false;
        CHECK(listed(s, fast, dup) == brute_force(s, b, skin));
        CHECK_FALSE(dup);
        ++compared;
      }
    }
  }
  CHECK(compared >= 8);
}

TEST_CASE("any split of the owners between threads gives the same list and restores the same histories") {
  // The simulator hands its pair loop's split to the build and the history restore; the lists
  // (summed in list order) and the histories must not depend on it. Splits that are not T + 1
  // ascending bounds from 0 to the mobile count fall back to equal shares.
  const Vec3 lo(0, 0, 0), hi(8e-3, 7e-3, 6e-3);
  const double skin = 0.15e-3;
  ParticleStore s = random_grains(400, lo, hi, 21, 0.2);
  boundary::PeriodicXY b(lo, hi);
  neighbor::CellGrid grid;
  grid.build(s, b.domain(), 2 * s.max_radius() + skin);
  sort_by_cell(s, grid);
  grid.build(s, b.domain(), 2 * s.max_radius() + skin);
  const std::size_t nm = s.n_mobile();
  const std::array<std::int8_t, 3> parity{-1, -1, -1};
  neighbor::VerletList<3> ref;
  ref.build(s, b, grid, skin, 1);
  REQUIRE(ref.pair_count() > 200);
  std::vector<double> marked(ref.hist.size());
  for (std::size_t q = 0; q < marked.size(); ++q) marked[q] = q % 5 == 0 ? 0.0 : 1e-6 * static_cast<double>(q + 1);
  const std::vector<std::vector<std::size_t>> splits{
      {},                      // equal shares
      {0, 7, nm},              // skewed
      {0, nm, nm},             // one thread gets nothing
      {0, nm / 3, nm / 2, nm}, // three threads
      {0, nm / 2, nm + 1},     // past the mobile grains: equal shares
      {0, nm / 2 + 1, nm / 2, nm},  // descending: equal shares
      {0, nm},                 // wrong size for 2 threads: equal shares
  };
  int compared = 0;
  for (const auto& split : splits) {
    for (int threads : {2, 3}) {
      CAPTURE(threads);
      CAPTURE(split.size());
      neighbor::VerletList<3> list;
      list.build(s, b, grid, skin, 1);
      list.hist = marked;
      list.save_history(s, parity, threads);
      list.build(s, b, grid, skin, threads, split);
      CHECK(list.offset == ref.offset);
      CHECK(list.partner == ref.partner);
      CHECK(list.image == ref.image);
      CHECK(list.owner == ref.owner);
      list.restore_history(s, parity, threads, split);
      CHECK(list.hist == marked);
      ++compared;
    }
  }
  CHECK(compared == 14);
}

TEST_CASE("the list stays complete through many rebuilds and re-sorts of a running gas") {
  const Vec3 lo(0, 0, 0), hi(6e-3, 6e-3, 6e-3);
  ParticleStore s = random_grains(250, lo, hi, 7, 0.0);
  for (auto& v : s.v) v *= 4.0;  // fast grains: frequent rebuilds
  const double skin = 0.1e-3;
  using F = contact::friction::Stack<contact::friction::SlidingHistory, contact::friction::RollingCdt>;
  Simulator<contact::Hertz, F, boundary::PeriodicXY> sim(std::move(s), MaterialTable(Material{}, PairProps{0.9, 0.5, 0.01, 0}),
                                                         boundary::PeriodicXY(lo, hi, true),
                                                         // random start overlaps: no overlap fault here
                                                         SimulatorOptions{.dt = 1e-6, .skin = skin, .max_overlap_fraction = INFINITY});
  sim.setup();  // the setup build is checked by the previous test; compare every later rebuild
  std::uint64_t last = sim.rebuild_count();
  int checked = 0, mismatches = 0;
  bool permuted = false;
  for (int n = 0; n < 3000; ++n) {
    sim.step();
    if (sim.rebuild_count() != last) {
      last = sim.rebuild_count();
      bool dup = false;
      const auto& p = sim.particles();
      if (listed(p, sim.neighbor_list(), dup) != brute_force(p, sim.boundary(), skin) || dup) ++mismatches;
      for (std::size_t i = 0; i < p.size(); ++i) permuted |= p.id[i] != i;
      ++checked;
    }
  }
  CHECK(checked > 20);
  CHECK(mismatches == 0);
  CHECK(permuted);  // the cell-order sort really reordered the store
}

TEST_CASE("tangential history follows its contact through re-sorts") {
  // The same dense frictional system run with and without the cell-order re-sort: the histories
  // (by id pair, oriented lower id first) and trajectories must agree to rounding.
  auto make = [](bool sort) {
    const Vec3 lo(0, 0, 0), hi(6e-3, 6e-3, 6e-3);
    ParticleStore s;
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int a = 0; a < 6; ++a)
      for (int b = 0; b < 6; ++b)
        for (int c = 0; c < 6; ++c)  // slightly overlapping lattice: many lasting contacts
          s.add({.x = Vec3(a + 0.5, b + 0.5, c + 0.5) * 0.99e-3, .v = Vec3(u(rng), u(rng), u(rng)) * 0.5,
                 .omega = Vec3(u(rng), u(rng), u(rng)) * 200});
    using F = contact::friction::Stack<contact::friction::SlidingHistory, contact::friction::RollingEpsd>;
    return Simulator<contact::Hertz, F, boundary::PeriodicXY>(
        std::move(s), MaterialTable(Material{}, PairProps{0.5, 0.5, 0.05, 0.3}), boundary::PeriodicXY(lo, hi, true),
        SimulatorOptions{.dt = 1e-6, .skin = 0.02e-3, .sort_on_rebuild = sort});
  };
  auto sorted = make(true);
  auto unsorted = make(false);
  sorted.run(400);
  unsorted.run(400);
  CHECK(sorted.rebuild_count() > 10);
  auto histories = [](const auto& sim) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::array<double, 6>> out;
    const auto& p = sim.particles();
    const auto& l = sim.neighbor_list();
    constexpr auto parity = std::decay_t<decltype(sim)>::friction_type::history_parity;
    for (std::size_t i = 0; i + 1 < l.offset.size(); ++i)
      for (std::uint32_t k = l.offset[i]; k < l.offset[i + 1]; ++k) {
        const auto a = p.id[i], b = p.id[l.partner[k]];
        std::array<double, 6> h{};
        bool any = false;
        for (int q = 0; q < 6; ++q) {
          h[q] = l.hist[k * 6 + q] * (a < b ? 1 : parity[q]);
          any |= h[q] != 0;
        }
        if (any) out[{std::min(a, b), std::max(a, b)}] = h;
      }
    return out;
  };
  const auto hs = histories(sorted), hu = histories(unsorted);
  CHECK(hs.size() > 100);
  REQUIRE(hs.size() == hu.size());
  double scale = 0, worst = 0;
  for (const auto& [key, h] : hu)
    for (int q = 0; q < 3; ++q) scale = std::max(scale, std::abs(h[q]));
  for (const auto& [key, h] : hs) {
    REQUIRE(hu.count(key) == 1);
    for (int q = 0; q < 3; ++q) worst = std::max(worst, std::abs(h[q] - hu.at(key)[q]));
  }
  CHECK(worst < 1e-9 * scale);
  double dx = 0;
  for (std::uint32_t id = 0; id < 216; ++id)
    dx = std::max(dx, (sorted.particles().x[sorted.index_of(id)] - unsorted.particles().x[unsorted.index_of(id)]).norm());
  CHECK(dx < 1e-15);
}
