// Cluster length l_c / d = delta v / (gammadot d) on constructed profiles, and the crossover fit
// l_c / d = a (1 + b / I^beta) on synthetic runs with the paper's values (a = 0.25, b = 1.5,
// beta = 0.52) plus 2 % scatter.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "rheodem/analysis/cluster_length.hpp"
#include "support/approx.hpp"

using rheodem_test::rel;
using namespace rheodem;
using namespace rheodem::analysis;

namespace {
constexpr double d = 1e-3;
}

TEST_CASE("l_c / d per slab and thickness-averaged") {
  // Bagnold-like gammadot(z) ~ sqrt(H - z) and delta v = 3 gammadot d: l_c / d = 3 everywhere.
  const double h = 0.03;
  std::vector<double> gd, dv2;
  for (int k = 0; k < 30; ++k) {
    const double z = (k + 0.5) * d;
    gd.push_back(-40.0 * std::sqrt((h - z) / h));  // sign of the shear irrelevant
    dv2.push_back(std::pow(3.0 * std::abs(gd.back()) * d, 2));
  }
  const ClusterLengthProfile p = cluster_length(dv2, gd, d);
  for (double v : p.lc_over_d) CHECK(v == rel(3.0, 1e-12));
  CHECK(p.ratio_of_averages == rel(3.0, 1e-12));
  CHECK(p.average_of_ratios == rel(3.0, 1e-12));
  CHECK(p.slabs_used == 30);

  // Ratio of averages differs from the average of ratios when l_c varies: two slabs,
  // dv = (1, 3) mm/s, gammadot = (1, 1) 1/s: ratio (2 / 1) / d vs mean of (1, 3).
  const std::vector<double> dv2b = {1e-6, 9e-6, NAN}, gdb = {1.0, 1.0, 2.0};
  const ClusterLengthProfile q = cluster_length(dv2b, gdb, d);
  CHECK(q.lc_over_d[0] == rel(1.0, 1e-12));
  CHECK(q.lc_over_d[1] == rel(3.0, 1e-12));
  CHECK(std::isnan(q.lc_over_d[2]));
  CHECK(q.ratio_of_averages == rel(2.0, 1e-12));
  const std::vector<double> dv2c = {1e-6, 4e-6}, gdc = {1.0, 3.0};  // ratios 1 and 2/3; averaged: 1.5 / 2 = 0.75
  const ClusterLengthProfile r = cluster_length(dv2c, gdc, d);
  CHECK(r.ratio_of_averages == rel(0.75, 1e-12));
  CHECK(r.average_of_ratios == rel((1.0 + 2.0 / 3.0) / 2, 1e-12));
  // Slab range: only slab 1.
  CHECK(cluster_length(dv2c, gdc, d, 1, 2).ratio_of_averages == rel(2.0 / 3.0, 1e-12));
  CHECK_THROWS_AS(cluster_length(dv2c, gdb, d), ParameterError);
}

TEST_CASE("l_c / d from a ProfileSnapshot uses the bulk slabs") {
  ProfileSnapshot s;
  s.d = d;
  s.width = d;
  s.z_base = 0;
  for (int k = 0; k < 20; ++k) {
    s.z.push_back((k + 0.5) * d);
    s.gammadot.push_back(30.0);
    // l_c / d = 2 in the bulk, 10 in the two slabs at each edge (base and surface artefacts).
    const bool edge = k < 2 || k >= 18;
    s.dvx2.push_back(std::pow((edge ? 10.0 : 2.0) * 30.0 * d, 2));
  }
  const ClusterLengthProfile p = cluster_length(s, 20 * d, 2 * d);
  CHECK(p.slabs_used == 16);
  CHECK(p.ratio_of_averages == rel(2.0, 1e-12));
  CHECK(p.lc_over_d[0] == rel(10.0, 1e-12));
}

TEST_CASE("crossover fit l_c / d = a (1 + b / I^beta)") {
  std::vector<double> inertial;
  for (int k = 0; k < 16; ++k) inertial.push_back(0.003 * std::pow(0.6 / 0.003, k / 15.0));
  auto truth = [](double i) { return 0.25 * (1 + 1.5 * std::pow(i, -0.52)); };
  // the I range must span both regimes, or a, b and beta cannot be told apart
  CHECK(truth(inertial.front()) > 10 * 0.25);
  CHECK(truth(inertial.back()) < 3 * 0.25);
  SUBCASE("exact") {
    std::vector<double> y;
    for (double i : inertial) y.push_back(truth(i));
    const CrossoverFit f = fit_crossover(inertial, y);
    CHECK(f.converged);
    CHECK(f.a.value == rel(0.25, 1e-7));
    CHECK(f.b.value == rel(1.5, 1e-7));
    CHECK(f.beta.value == rel(0.52, 1e-7));
    CHECK(f(0.1) == rel(truth(0.1), 1e-7));
  }
  SUBCASE("2 % scatter, 40 seeds") {
    double s2a = 0, s2b = 0, s2g = 0, worst = 0;
    const int seeds = 40;
    for (int seed = 1; seed <= seeds; ++seed) {
      std::mt19937_64 rng(static_cast<unsigned>(seed));
      std::normal_distribution<double> noise(0.0, 0.02);
      std::vector<double> y;
      for (double i : inertial) y.push_back(truth(i) * (1 + noise(rng)));
      const CrossoverFit f = fit_crossover(inertial, y);
      REQUIRE(f.converged);
      const double pa = (f.a.value - 0.25) / f.a.error, pb = (f.b.value - 1.5) / f.b.error,
                   pg = (f.beta.value - 0.52) / f.beta.error;
      s2a += pa * pa / seeds;
      s2b += pb * pb / seeds;
      s2g += pg * pg / seeds;
      worst = std::max({worst, std::abs(pa), std::abs(pb), std::abs(pg)});
      if (seed == 1) {
        MESSAGE("seed 1: a = " << f.a.value << " +- " << f.a.error << ", b = " << f.b.value << " +- " << f.b.error
                               << ", beta = " << f.beta.value << " +- " << f.beta.error
                               << ", chi2_red = " << f.chi2_reduced);
        CHECK(std::abs(pa) < 3);
        CHECK(std::abs(pb) < 3);
        CHECK(std::abs(pg) < 3);
        CHECK(f.chi2_reduced == rel(4e-4, 0.6));  // relative residual variance, 0.02^2
      }
    }
    MESSAGE("pull rms (a, b, beta): " << std::sqrt(s2a) << " " << std::sqrt(s2b) << " " << std::sqrt(s2g) << "; max |pull| "
                                      << worst);
    for (double s2 : {s2a, s2b, s2g}) {
      CHECK(std::sqrt(s2) > 0.6);
      CHECK(std::sqrt(s2) < 1.5);
    }
    CHECK(worst < 4.0);
  }
}
