// A rigid group of frozen grains (sim/rigid_group.hpp): it carries its grains exactly, the
// rebuild check follows it so that no contact with it is missed (against a brute-force search),
// a pressure-controlled top wall settles where the layer's stress balances P, and a sheared
// layer between a still and a moving wall takes a velocity profile between theirs.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>
#include <vector>

#include "rheodem/analysis/profile_binning.hpp"
#include "rheodem/rheodem.hpp"
#include "rheodem/setup/plane_shear.hpp"
#include "rheodem/setup/time_step.hpp"
#include "support/approx.hpp"

using namespace rheodem;
using rheodem_test::rel;

namespace {

// The touching pairs (by id, lower first) with a frozen grain or a mobile one, by brute force.
template <class Sim>
std::set<std::pair<std::uint32_t, std::uint32_t>> touching_brute_force(const Sim& sim) {
  const auto& p = sim.particles();
  std::set<std::pair<std::uint32_t, std::uint32_t>> out;
  for (std::size_t i = 0; i < p.n_mobile(); ++i)
    for (std::size_t j = 0; j < p.size(); ++j) {
      if (j == i || (j < p.n_mobile() && j < i)) continue;
      Vec3 d = p.x[i] - p.x[j];
      sim.boundary().min_image(d);
      if (d.norm() < p.radius[i] + p.radius[j])
        out.insert({std::min(p.id[i], p.id[j]), std::max(p.id[i], p.id[j])});
    }
  return out;
}
template <class Sim>
std::set<std::pair<std::uint32_t, std::uint32_t>> touching_found(const Sim& sim) {
  const auto& p = sim.particles();
  std::set<std::pair<std::uint32_t, std::uint32_t>> out;
  for (const ContactRecord& c : sim.contacts())
    if (c.j != UINT32_MAX) out.insert({std::min(p.id[c.i], p.id[c.j]), std::max(p.id[c.i], p.id[c.j])});
  return out;
}

}  // namespace

// Mobile grains at rest on a lattice; a row of frozen grains, a rigid group, sweeps through them
// along x at 1 m/s. No mobile grain moves before it is hit, so only the group's displacement can
// call for the rebuilds that find its new contacts.
TEST_CASE("a rigid group carries its grains at V and no contact with it is missed") {
  for (const auto& [relative, threads] : {std::pair{true, 1}, std::pair{false, 1}, std::pair{true, 2}}) {
    CAPTURE(relative);
    CAPTURE(threads);
    const real r = 0.5e-3, L = 8e-3;
    ParticleStore s;
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) s.add({.x = Vec3(2e-3 * a + 1e-3, 2e-3 * b + 1e-3, 1.3e-3), .radius = r});
    std::vector<std::uint32_t> row;
    for (int b = 0; b < 4; ++b) row.push_back(s.add({.x = Vec3(0.0, 2e-3 * b + 1.4e-3, 2.0e-3), .radius = r, .frozen = true}));
    const std::uint32_t still = s.add({.x = Vec3(4e-3, 4e-3, 6e-3), .radius = r, .frozen = true});
    boundary::PeriodicXY b(Vec3::Zero(), Vec3(L, L, 0));
    presets::FrictionalHertz sim(std::move(s), MaterialTable(Material{}, PairProps{0.5, 0.5, 0.01, 0}), b,
                                 SimulatorOptions{.dt = 2e-6, .skin = 0.1e-3, .relative_rebuild = relative, .threads = threads});
    const Vec3 V(1.0, 0, 0);
    sim.set_rigid_group(RigidGroup(row, V));
    std::vector<Vec3> x0;
    for (auto id : row) x0.push_back(sim.particles().x[sim.index_of(id)]);
    const Vec3 still0 = sim.particles().x[sim.index_of(still)];
    sim.record_contacts(true);
    const std::uint64_t rebuilds0 = sim.rebuild_count();
    std::size_t touching_steps = 0;
    for (int k = 0; k < 4000; ++k) {  // 8 mm: once round the box
      sim.step();
      const auto expect = touching_brute_force(sim);
      REQUIRE(touching_found(sim) == expect);
      touching_steps += !expect.empty();
    }
    CHECK(touching_steps > 100);  // the row did hit grains
    CHECK(sim.rebuild_count() - rebuilds0 >= 10);
    const auto& p = sim.particles();
    for (std::size_t k = 0; k < row.size(); ++k) {
      const std::uint32_t i = sim.index_of(row[k]);
      const Vec3 unwrapped = p.x[i] + Vec3(p.image[i][0] * L, p.image[i][1] * L, 0);
      CHECK((unwrapped - (x0[k] + V * sim.time())).norm() < 1e-12);
      CHECK(p.v[i] == V);
    }
    CHECK(sim.rigid_group().displacement()[0] == doctest::Approx(V[0] * sim.time()).epsilon(1e-12));
    CHECK(p.x[sim.index_of(still)] == still0);  // frozen grains outside the group stay
  }
}

TEST_CASE("members of a rigid group must be frozen grains") {
  ParticleStore s;
  const auto mobile = s.add({.x = Vec3(1e-3, 1e-3, 1e-3)});
  s.add({.x = Vec3(3e-3, 3e-3, 1e-3), .frozen = true});
  presets::FrictionalHertz sim(std::move(s), MaterialTable(Material{}, PairProps{0.5, 0.5, 0.01, 0}),
                               boundary::PeriodicXY(Vec3::Zero(), Vec3(6e-3, 6e-3, 0)), SimulatorOptions{.dt = 2e-6});
  CHECK_THROWS_AS(sim.set_rigid_group(RigidGroup({mobile}, Vec3(1, 0, 0))), ParameterError);
  CHECK_THROWS_AS(sim.set_rigid_group(RigidGroup({7}, Vec3(1, 0, 0))), ParameterError);
  CHECK_THROWS_AS(RigidGroup({1}, Vec3::Zero(), PressureControl{100, 0, 1, 1}), ParameterError);
  RigidGroup imposed({1}, Vec3::Zero());
  CHECK_THROWS_AS(imposed.set_pressure(100), ParameterError);  // no pressure control to change
}

namespace {

struct Cell {
  setup::GrainParams g;
  real dt = 0, lx = 0, ly = 0, pressure = 0;
  setup::ShearCell cell;
};
// Frictional paper grains between rough walls 6 d x 6 d, about `layers` layers of them.
Cell make_cell(real pressure, real layers) {
  Cell c;
  const real d = c.g.diameter;
  c.lx = c.ly = 6 * d, c.pressure = pressure;
  c.dt = setup::checked_time_step(c.g, 0, 1.0);
  const auto base = setup::make_rough_base(c.g, c.lx, c.ly, 3, c.dt);
  const real v_grain = std::numbers::pi / 6.0 * d * d * d;
  const auto n = static_cast<std::size_t>(0.6 * c.lx * c.ly * layers * d / v_grain);
  c.cell = setup::make_shear_cell(c.g, c.lx, c.ly, base, n, 0.3, 5);
  return c;
}
presets::FrictionalHertz make_sim(Cell& c, int threads = 1) {
  return presets::FrictionalHertz(c.cell.grains, MaterialTable(c.g.material(), c.g.pair()),
                                  boundary::PeriodicXY(Vec3::Zero(), Vec3(c.lx, c.ly, 0)),
                                  SimulatorOptions{.dt = c.dt, .skin = 0.1 * c.g.diameter, .threads = threads});
}
[[maybe_unused]] analysis::ProfileBinner<> binner_between_walls(const Cell& c, real top) {
  return analysis::ProfileBinner<>(
      analysis::ProfileParams{.z_lo = c.cell.bottom_z, .z_hi = top, .lx = c.lx, .ly = c.ly, .d = c.g.diameter, .width = 0, .z_base = {}});
}
template <class Sim>
[[maybe_unused]] void sample(analysis::ProfileBinner<>& b, const Sim& sim) {
  const auto& p = sim.particles();
  const std::size_t nm = p.n_mobile();
  b.add_sample(std::span(p.x).first(nm), std::span(p.v).first(nm), std::span(p.radius).first(nm), std::span(p.mass).first(nm),
               sim.contacts());
}

}  // namespace

// A loose layer compressed by the top wall under P (no gravity, no shear): at rest, the grains'
// force on the wall is P A, and the contact stress sigma_zz is P at every height.
TEST_CASE("a top wall under pressure settles where the layer's stress balances P") {
  Cell c = make_cell(1000.0, 6);
  auto sim = make_sim(c);
  sim.set_rigid_group(setup::top_wall(c.cell, c.g, 0.0, c.pressure, 6));
  const real PA = c.pressure * c.lx * c.ly;
  sim.run(20000);  // 0.14 s: compressed and at rest
  sim.record_contacts(true);
  auto prof = binner_between_walls(c, c.cell.top_surface(sim));
  real force = 0, gap_lo = INFINITY, gap_hi = -INFINITY;
  const int samples = 50;
  for (int k = 0; k < samples; ++k) {
    sim.run(100);
    force += sim.rigid_group().force()[2] / samples;
    const real gap = c.cell.top_surface(sim) - c.cell.bottom_z;
    gap_lo = std::min(gap_lo, gap), gap_hi = std::max(gap_hi, gap);
    sample(prof, sim);
  }
  const auto snap = prof.snapshot();
  CHECK(force == rel(PA, 0.01));
  CHECK(gap_hi - gap_lo < 1e-3 * c.g.diameter);  // at rest: no ringing, no drift
  // sigma_zz of the slabs 1 d clear of both walls' grain surfaces
  const auto szz = snap.sigma_component(2, 2);
  int bulk = 0;
  for (std::size_t k = 0; k < snap.size(); ++k)
    if (snap.slab_lo(k) >= c.cell.bottom_z + c.g.diameter && snap.slab_hi(k) <= c.cell.bottom_z + gap_lo - c.g.diameter) {
      CAPTURE(snap.z[k]);
      CHECK(szz[k] == rel(c.pressure, 0.01));
      ++bulk;
    }
  CHECK(bulk >= 3);
}

// The same cell sheared: the top wall moves at V along x under P. The layer's mean velocity lies
// between the walls' and grows from the bottom wall to the top one; the wall still carries P,
// and the grains resist the shear (the force on the top wall points against V).
TEST_CASE("a sheared layer takes a velocity profile between the walls' velocities") {
  Cell c = make_cell(1000.0, 8);
  auto sim = make_sim(c);
  sim.set_rigid_group(setup::top_wall(c.cell, c.g, 0.0, c.pressure, 8));
  sim.run(20000);  // compressed
  const real V = 0.4;
  sim.rigid_group().set_velocity(Vec3(V, 0, 0));
  sim.run(30000);  // 0.2 s, a shear strain of about 10
  sim.record_contacts(true);
  auto prof = binner_between_walls(c, c.cell.top_surface(sim));
  Vec3 force = Vec3::Zero();
  real w = 0;
  const int samples = 100, every = 200;
  for (int k = 0; k < samples; ++k) {
    sim.run(every, [&](const auto& m) { force += m.rigid_group().force(), w += m.rigid_group().velocity()[2]; });
    sample(prof, sim);
  }
  force /= samples * every, w /= samples * every;
  const real PA = c.pressure * c.lx * c.ly;
  const auto snap = prof.snapshot();
  CHECK(force[2] == rel(PA, 0.02));
  CHECK(std::abs(w) < 1e-3 * V);
  // the bulk, 1 d clear of both walls' grain surfaces: momentum balance makes sigma_zz = P and
  // sigma_xz the wall's shear stress at every height
  const real top = c.cell.top_surface(sim), d = c.g.diameter;
  const real mu_wall = -force[0] / force[2];
  CHECK(mu_wall > 0.1);
  real last_vx = 0;
  int bulk = 0;
  for (std::size_t k = 0; k < snap.size(); ++k) {
    CAPTURE(snap.z[k]);
    if (snap.phi[k] > 0.3) CHECK((snap.vx[k] > 0 && snap.vx[k] < V));
    if (snap.slab_lo(k) < c.cell.bottom_z + d || snap.slab_hi(k) > top - d) continue;
    CHECK(snap.vx[k] > last_vx);
    last_vx = snap.vx[k];
    CHECK(snap.sigma[k](2, 2) == rel(c.pressure, 0.02));
    CHECK(snap.mu[k] == rel(mu_wall, 0.03));
    ++bulk;
  }
  CHECK(bulk >= 4);
}

// The force on the group feeds back into its motion, so the sum over its members must come out
// the same on any number of threads (the frozen grains' forces from other threads' records).
TEST_CASE("a pressure-controlled wall runs bit-identically on 1 and 2 threads") {
  Cell c = make_cell(1000.0, 6);
  std::vector<Vec3> wall, grains;
  for (int threads : {1, 2}) {
    auto sim = make_sim(c, threads);
    sim.set_rigid_group(setup::top_wall(c.cell, c.g, 0.3, c.pressure, 6));
    sim.run(3000);
    wall.push_back(sim.rigid_group().displacement());
    grains.push_back(sim.particles().x[sim.index_of(0)]);
  }
  CHECK(wall[0][2] < -c.g.diameter);  // it did move down onto the layer
  CHECK(wall[0] == wall[1]);
  CHECK(grains[0] == grains[1]);
}
