// Profile binning against constructed configurations whose profiles are known in closed form:
// lattices of known phi, imposed shear and fluctuation fields, and static columns whose contact
// forces carry the weight above (hydrostatic, tilted for a known shear stress).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "rheodem/analysis/profile_binning.hpp"
#include "rheodem/analysis/slab_volume.hpp"
#include "rheodem/sim/simulator.hpp"  // ContactRecord, the engine's contact format
#include "support/approx.hpp"

using rheodem_test::rel;
using namespace rheodem;
using namespace rheodem::analysis;

static_assert(ContactLike<ContactRecord>);

namespace {

constexpr double d = 1e-3;        // grain diameter, m
constexpr double r = 0.5 * d;
constexpr double rho = 2500.0;    // kg/m^3
constexpr double g = 9.81;        // m/s^2
const double pi = std::numbers::pi;
const double m_grain = rho * pi * d * d * d / 6.0;

struct Grains {
  std::vector<Vec3> x, v;
  std::vector<double> radius, mass;
  void add(const Vec3& xi, const Vec3& vi = Vec3::Zero()) {
    x.push_back(xi);
    v.push_back(vi);
    radius.push_back(r);
    mass.push_back(m_grain);
  }
  std::size_t size() const { return x.size(); }
};

// Simple cubic lattice of touching grains, n x n columns, nz layers, lowest centre at z0 + d/2.
Grains cubic(int n, int nz, double z0 = 0.0) {
  Grains gr;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) gr.add(Vec3((i + 0.5) * d, (j + 0.5) * d, z0 + (k + 0.5) * d));
  return gr;
}

template <class B>
void add(B& binner, const Grains& gr) {
  binner.add_sample(gr.x, gr.v, gr.radius, gr.mass);
}

ProfileParams params(int n, double z_hi, double width = 0.0, double z_lo = 0.0) {
  return ProfileParams{.z_lo = z_lo, .z_hi = z_hi, .lx = n * d, .ly = n * d, .d = d, .width = width, .z_base = {}};
}

// The static column of `cubic(n, nz)` under gravity g_vec: the contact below layer k carries the
// weight of layers k..nz-1; the bottom layer rests on a wall at z = 0. Orientation (which grain
// is i) is flipped at random: a pair must count the same either way.
std::vector<ContactRecord> column_contacts(int n, int nz, const Vec3& g_vec, std::mt19937_64& rng) {
  std::vector<ContactRecord> c;
  std::bernoulli_distribution flip(0.5);
  auto idx = [n](int i, int j, int k) { return static_cast<std::uint32_t>((k * n + j) * n + i); };
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Vec3 f = -(nz - k) * m_grain * g_vec;  // on the upper grain, from the one below
        if (k == 0) {
          c.push_back({idx(i, j, 0), UINT32_MAX, Vec3(0, 0, r), f});
        } else if (flip(rng)) {
          c.push_back({idx(i, j, k - 1), idx(i, j, k), Vec3(0, 0, -d), -f});
        } else {
          c.push_back({idx(i, j, k), idx(i, j, k - 1), Vec3(0, 0, d), f});
        }
      }
  return c;
}

}  // namespace

TEST_CASE("sphere_slab_volume: cap formula and partition of unity") {
  const double R = 0.7e-3, zc = 0.2e-3, V = sphere_volume(R);
  // Cap of height a = 0.3 R above z = zc + 0.7 R: pi a^2 (3R - a) / 3.
  const double a = 0.3 * R;
  CHECK(sphere_slab_volume(zc, R, zc + R - a, 1.0) == rel(pi * a * a * (3 * R - a) / 3.0, 1e-12));
  CHECK(sphere_slab_volume(zc, R, zc, zc + R) == rel(0.5 * V, 1e-12));
  CHECK(sphere_slab_volume(zc, R, -1.0, 1.0) == rel(V, 1e-12));
  CHECK(sphere_slab_volume(zc, R, zc + R, 1.0) == 0.0);
  CHECK(sphere_slab_volume(zc, R, zc + 0.1 * R, zc - 0.1 * R) == 0.0);  // empty slab

  // Any partition of the line, here with uneven random cuts, sums to the sphere volume.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.05e-3, 0.4e-3);
  double lo = zc - 1.3 * R, exact = 0.0, centre = 0.0;
  int holding_centre = 0;
  while (lo < zc + 1.3 * R) {
    const double hi = lo + u(rng);
    exact += ExactVolume{}(zc, R, lo, hi);
    const double c = CentreCount{}(zc, R, lo, hi);
    centre += c;
    holding_centre += c > 0;
    lo = hi;
  }
  CHECK(exact == rel(V, 1e-12));
  CHECK(centre == rel(V, 1e-12));
  CHECK(holding_centre == 1);
}

TEST_CASE("phi of a simple cubic lattice is pi/6 in interior slabs, for any lattice offset") {
  const int n = 4, nz = 10;
  for (double offset : {0.0, 0.3 * d, 0.77 * d}) {
    CAPTURE(offset);
    ProfileBinner b(params(n, 14 * d));
    add(b, cubic(n, nz, offset));
    const ProfileSnapshot s = b.snapshot();
    REQUIRE(s.size() == 14);
    for (int k = 1; k < nz - 1; ++k) CHECK(s.phi[k] == rel(pi / 6.0, 1e-12));
    CHECK(s.phi[12] == 0.0);
    CHECK(s.rho_p[3] == rel(rho, 1e-12));
  }
  // Half-diameter slabs aligned with the layers: each holds a hemisphere per column.
  ProfileBinner half(params(n, 12 * d, 0.5 * d));
  add(half, cubic(n, nz));
  const ProfileSnapshot s = half.snapshot();
  REQUIRE(s.size() == 24);
  for (int k = 0; k < 2 * nz; ++k) CHECK(s.phi[k] == rel(pi / 6.0, 1e-12));
  // Counting centres puts whole grains in slabs holding centres: 2 pi/6 and 0, alternating.
  ProfileBinner<CentreCount> cc(params(n, 12 * d, 0.5 * d));
  add(cc, cubic(n, nz));
  const ProfileSnapshot c = cc.snapshot();
  CHECK(c.phi[2] == 0.0);
  CHECK(c.phi[3] == rel(pi / 3.0, 1e-12));
}

TEST_CASE("phi of a random (ideal-gas) packing matches N V_grain / V_layer, averaged over samples") {
  const int n = 10, samples = 20, count = 2000;
  const double h = 20 * d;
  ProfileBinner b(params(n, h));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ux(0.0, n * d), uz(0.0, h);
  for (int t = 0; t < samples; ++t) {
    Grains gr;
    for (int i = 0; i < count; ++i) gr.add(Vec3(ux(rng), ux(rng), uz(rng)));
    add(b, gr);
  }
  const ProfileSnapshot s = b.snapshot();
  CHECK(s.samples == samples);
  const double expected = count * sphere_volume(r) / (n * d * n * d * h);
  // Slabs within r of the layer edges see only part of the grains; interior ones see all.
  for (int k = 1; k < 19; ++k) CHECK(s.phi[k] == rel(expected, 0.08));
  CHECK(s.bulk_average(s.phi, h, d) == rel(expected, 0.02));
}

TEST_CASE("linear shear v_x = gammadot0 z gives <v_x>(z) and gammadot(z) = gammadot0") {
  const int n = 4, nz = 10;
  const double gd0 = 50.0;  // 1/s
  {  // Layers aligned with the slabs: one layer per slab, so mean and variance are exact.
    Grains gr = cubic(n, nz);
    for (std::size_t i = 0; i < gr.size(); ++i) gr.v[i] = Vec3(gd0 * gr.x[i].z(), 0, 0);
    ProfileBinner b(params(n, nz * d));
    add(b, gr);
    const ProfileSnapshot s = b.snapshot();
    for (int k = 0; k < nz; ++k) {
      CHECK(s.vx[k] == rel(gd0 * s.z[k], 1e-12));
      CHECK(s.gammadot[k] == rel(gd0, 1e-9));  // one-sided at both ends
      CHECK(s.dvx2[k] < 1e-12 * gd0 * gd0 * d * d);
      CHECK(s.vz[k] == 0.0);
    }
  }
  {  // Offset layers: every slab holds two layers, so the raw variance picks up the mean shear
     // across the slab; the local variance (about the linear profile) removes it.
    Grains gr = cubic(n, nz, 0.3 * d);
    for (std::size_t i = 0; i < gr.size(); ++i) gr.v[i] = Vec3(gd0 * gr.x[i].z(), 0, 0);
    ProfileBinner b(params(n, (nz + 1) * d));
    add(b, gr);
    const ProfileSnapshot s = b.snapshot();
    const double unit = gd0 * gd0 * d * d;
    // Slabs 0 and nz hold one partial layer each, so the differences are exact from slab 2 to nz - 2.
    for (int k = 2; k < nz - 1; ++k) {
      CHECK(s.gammadot[k] == rel(gd0, 1e-9));
      CHECK(s.dvx2[k] > 0.01 * unit);
      CHECK(s.dvx2_local[k] < 1e-9 * unit);
    }
  }
}

TEST_CASE("random velocity fluctuations of known variance give delta v^2 and the kinetic stress") {
  const int n = 10, nz = 10, samples = 200;
  const double U = 0.2, sx = 0.01, sy = 0.007, sz = 0.005;  // m/s
  ProfileBinner all(params(n, nz * d)), first(params(n, nz * d)), second(params(n, nz * d));
  std::mt19937_64 rng(3);
  std::normal_distribution<double> nx(U, sx), ny(0.0, sy), nzd(0.0, sz);
  Grains gr = cubic(n, nz);
  for (int t = 0; t < samples; ++t) {
    for (auto& v : gr.v) v = Vec3(nx(rng), ny(rng), nzd(rng));
    add(all, gr);
    add(t < samples / 2 ? first : second, gr);
  }
  const ProfileSnapshot s = all.snapshot();
  for (int k = 0; k < nz; ++k) {
    CHECK(s.vx[k] == rel(U, 2e-3));
    CHECK(s.dvx2[k] == rel(sx * sx, 0.05));
    CHECK(s.dvx2_local[k] == rel(sx * sx, 0.05));
    CHECK(s.dvy2[k] == rel(sy * sy, 0.05));
    CHECK(s.dvz2[k] == rel(sz * sz, 0.05));
    CHECK(s.sigma_kinetic[k](1, 1) == rel(s.phi[k] * s.rho_p[k] * s.dvy2[k], 1e-9));
    // Kinetic stress = mass density x variance, the same moments seen two ways.
    CHECK(s.sigma_kinetic[k](2, 2) == rel(s.phi[k] * s.rho_p[k] * s.dvz2[k], 1e-9));
    CHECK(s.sigma_kinetic[k](0, 0) == rel(s.phi[k] * s.rho_p[k] * s.dvx2[k], 1e-9));
  }
  // Two realisations merged equal one run over all samples.
  first.merge(second);
  const ProfileSnapshot m = first.snapshot();
  CHECK(m.samples == samples);
  for (int k = 0; k < nz; ++k) {
    CHECK(m.vx[k] == rel(s.vx[k], 1e-12));
    CHECK(m.dvx2[k] == rel(s.dvx2[k], 1e-9));
    CHECK(m.phi[k] == rel(s.phi[k], 1e-12));
  }
  ProfileBinner other(params(n, 2 * nz * d));
  CHECK_THROWS_AS(first.merge(other), ParameterError);
}

TEST_CASE("static column: sigma_zz is the weight per area above, P = phi rho_p g (H - z)") {
  const int n = 3, nz = 8;
  std::mt19937_64 rng(5);
  const Grains gr = cubic(n, nz);
  const auto contacts = column_contacts(n, nz, Vec3(0, 0, -g), rng);
  ProfileBinner b(params(n, 12 * d));
  b.add_sample(gr.x, gr.v, gr.radius, gr.mass, contacts);
  const ProfileSnapshot s = b.snapshot();
  CHECK(s.contact_samples == 1);
  const double H = s.free_surface();
  CHECK(H == rel(nz * d, 1e-12));
  for (int k = 0; k < nz; ++k) {
    CAPTURE(k);
    // Weight of the layers above z_k (half of the grain centred at z_k) per column area d^2.
    CHECK(s.pressure[k] == rel((nz - k - 0.5) * m_grain * g / (d * d), 1e-12));
    CHECK(s.pressure[k] == rel(s.phi[k] * s.rho_p[k] * g * (H - s.z[k]), 1e-12));
    CHECK(s.sigma[k](0, 2) == 0.0);
    CHECK(s.inertial[k] == 0.0);  // at rest
  }
  CHECK(s.pressure[nz] == 0.0);
  CHECK(std::isnan(s.mu[nz]));

  // Half-diameter slabs resolve the steps: between layer centres m - 1/2 and m + 1/2 the contacts
  // carry the weight of the nz - m layers above.
  ProfileBinner fine(params(n, nz * d, 0.5 * d));
  fine.add_sample(gr.x, gr.v, gr.radius, gr.mass, contacts);
  const ProfileSnapshot f = fine.snapshot();
  const double w_grain = m_grain * g / (d * d);  // one grain's weight per column area, Pa
  for (std::size_t k = 0; k < f.size(); ++k) {
    const int layers_above = nz - static_cast<int>((k + 1) / 2);
    CHECK(std::abs(f.pressure[k] - layers_above * w_grain) < 1e-12 * nz * w_grain);
  }
}

TEST_CASE("tilted static column with imposed shear: sigma_xz, mu = tan(theta) and I") {
  const int n = 3, nz = 8;
  const double theta = 25.0 * pi / 180.0, gd0 = 30.0;
  const Vec3 g_vec(g * std::sin(theta), 0.0, -g * std::cos(theta));
  std::mt19937_64 rng(9);
  Grains gr = cubic(n, nz);
  // Aligned layers: each slab holds one layer, so the shear adds no kinetic stress.
  for (std::size_t i = 0; i < gr.size(); ++i) gr.v[i] = Vec3(gd0 * gr.x[i].z(), 0, 0);
  const auto contacts = column_contacts(n, nz, g_vec, rng);
  ProfileBinner b(params(n, nz * d));
  b.add_sample(gr.x, gr.v, gr.radius, gr.mass, contacts);
  const ProfileSnapshot s = b.snapshot();
  for (int k = 0; k < nz; ++k) {
    CAPTURE(k);
    const double w_above = (nz - k - 0.5) * m_grain * g / (d * d);
    CHECK(s.sigma[k](0, 2) == rel(-w_above * std::sin(theta), 1e-12));  // grains above drag along +x
    CHECK(s.pressure[k] == rel(w_above * std::cos(theta), 1e-12));
    CHECK(s.mu[k] == rel(std::tan(theta), 1e-12));
    CHECK(s.inertial[k] == rel(gd0 * d * std::sqrt(rho / s.pressure[k]), 1e-9));
  }
  const std::vector<double> sxz = s.sigma_component(0, 2);
  CHECK(sxz[2] == s.sigma[2](0, 2));
}

TEST_CASE("free surface at half the bulk phi, and bulk averages without the boundary slabs") {
  const int n = 4, nz = 12;
  ProfileParams p = params(n, 20 * d, 0.0, -2 * d);  // slabs start 2 d below the bed at z = 0
  p.z_base = 0.0;
  Grains gr = cubic(n, nz);
  gr.add(Vec3(d, d, 16 * d));  // stray grains above the layer must not move the surface
  gr.add(Vec3(3 * d, 2 * d, 17.2 * d));
  ProfileBinner b(p);
  add(b, gr);
  const ProfileSnapshot s = b.snapshot();
  CHECK(s.free_surface() == rel(nz * d, 1e-12));
  CHECK(s.thickness() == rel(nz * d, 1e-12));
  // Bulk rule: slabs wholly in [2 d, H - 2 d], so centres 2.5 d ... 9.5 d, mean 6 d.
  CHECK(s.bulk_average(s.z, s.free_surface()) == rel(6.0 * d, 1e-12));
  CHECK(s.bulk_average(s.phi, s.free_surface()) == rel(pi / 6.0, 1e-12));
  CHECK(s.bulk_average(s.z, s.free_surface(), 0.0) == rel(6.0 * d, 1e-12));  // 0.5 d ... 11.5 d

  // A random layer of height 15 d: phi falls off over about one diameter around 15 d.
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> ux(0.0, 10 * d), uz(0.0, 15 * d);
  ProfileBinner rb(params(10, 25 * d));
  for (int t = 0; t < 10; ++t) {
    Grains layer;
    for (int i = 0; i < 1500; ++i) layer.add(Vec3(ux(rng), ux(rng), uz(rng)));
    add(rb, layer);
  }
  CHECK(std::abs(rb.snapshot().free_surface() - 15 * d) < 0.3 * d);
}

TEST_CASE("CSV output: one header naming units, one row per slab") {
  const int n = 3, nz = 4;
  std::mt19937_64 rng(1);
  const Grains gr = cubic(n, nz);
  ProfileBinner b(params(n, 6 * d));
  b.add_sample(gr.x, gr.v, gr.radius, gr.mass, column_contacts(n, nz, Vec3(0, 0, -g), rng));
  std::ostringstream os;
  b.snapshot().write_csv(os);
  std::istringstream is(os.str());
  std::string line;
  std::getline(is, line);
  CHECK(line.rfind("z_m,phi,vx_m_per_s,", 0) == 0);
  CHECK(line.find("P_Pa,mu,I") != std::string::npos);
  const auto columns = std::count(line.begin(), line.end(), ',');
  int rows = 0;
  while (std::getline(is, line)) {
    CHECK(std::count(line.begin(), line.end(), ',') == columns);
    ++rows;
  }
  CHECK(rows == 6);
}

TEST_CASE("bad input is reported by name") {
  CHECK_THROWS_AS(ProfileBinner(params(3, -1.0)), ParameterError);
  ProfileBinner b(params(3, 4 * d));
  Grains gr = cubic(3, 2);
  gr.radius.pop_back();
  CHECK_THROWS_AS(add(b, gr), ParameterError);
  const Grains ok = cubic(3, 2);
  std::vector<ContactRecord> bad{{100, 0, Vec3(0, 0, d), Vec3::Zero()}};
  CHECK_THROWS_AS(b.add_sample(ok.x, ok.v, ok.radius, ok.mass, bad), ParameterError);
}
