// CellGrid: every grain in the cell of its position, members listed per cell, and the cell
// order of a store (a stable sort by cell, mobile and frozen grains apart) against a brute-force
// sort of the same grains.
#include <doctest/doctest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "rheodem/rheodem.hpp"

using namespace rheodem;

TEST_CASE("cell order is a stable sort by cell within the mobile and the frozen grains") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ParticleStore s;
  for (int k = 0; k < 400; ++k)
    s.add({.x = Vec3(10e-3 * u(rng), 10e-3 * u(rng), 5e-3 * u(rng)), .radius = 0.3e-3 + 0.2e-3 * u(rng), .frozen = k % 5 == 0});
  const boundary::Box box{Vec3(0, 0, 0), Vec3(10e-3, 10e-3, 0), {true, true, false}};
  neighbor::CellGrid grid;
  grid.build(s, box, 1.1e-3);
  for (std::size_t i = 0; i < s.size(); ++i) CHECK(grid.cell_of(i) == grid.cell_index(s.x[i]));
  std::vector<std::uint32_t> perm;
  grid.cell_order(s.n_mobile(), perm);
  // brute force: sort each range by (cell, index)
  std::vector<std::uint32_t> want(s.size());
  std::iota(want.begin(), want.end(), 0u);
  auto by_cell = [&](std::uint32_t a, std::uint32_t b) {
    return grid.cell_of(a) != grid.cell_of(b) ? grid.cell_of(a) < grid.cell_of(b) : a < b;
  };
  const auto mid = want.begin() + static_cast<std::ptrdiff_t>(s.n_mobile());
  std::sort(want.begin(), mid, by_cell);
  std::sort(mid, want.end(), by_cell);
  CHECK(perm == want);
  // the store permuted by it keeps its partition and its grains
  const auto ids = s.id;
  s.permute(perm);
  for (std::size_t k = 0; k < s.size(); ++k) CHECK(s.id[k] == ids[perm[k]]);
  for (std::size_t k = 0; k < s.n_mobile(); ++k) CHECK(perm[k] < s.n_mobile());
}
