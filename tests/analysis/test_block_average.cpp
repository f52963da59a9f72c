// Block averages on synthetic data with known answers: blocks of chosen means give the textbook
// standard error, a constant series gives zero, undefined blocks give NaN, and for independent
// Gaussian blocks the stated error matches the scatter of the mean over many seeds.
#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <vector>

#include "rheodem/analysis/block_average.hpp"
#include "support/approx.hpp"

using rheodem_test::rel;
using namespace rheodem::analysis;

TEST_CASE("blocks of known means give the standard error s / sqrt(B)") {
  // values 1, 2, 3, 4, 5: mean 3, sample variance 2.5, SE = sqrt(2.5 / 5) = sqrt(0.5)
  const std::vector<double> v{1, 2, 3, 4, 5};
  const BlockEstimate e = block_estimate(v);
  CHECK(e.blocks == 5);
  CHECK(e.mean == rel(3.0, 1e-14));
  CHECK(e.error == rel(std::sqrt(0.5), 1e-14));
  // shifting every block moves the mean, not the error; scaling scales both
  std::vector<double> w;
  for (double x : v) w.push_back(10 * x + 7);
  const BlockEstimate f = block_estimate(w);
  CHECK(f.mean == rel(37.0, 1e-14));
  CHECK(f.error == rel(10 * std::sqrt(0.5), 1e-14));
}

TEST_CASE("a constant series has zero error; too few or undefined blocks give NaN") {
  const std::vector<double> c(8, 0.58);
  const BlockEstimate e = block_estimate(c);
  CHECK(e.mean == rel(0.58, 1e-14));
  CHECK(e.error == 0.0);
  CHECK(std::isnan(block_estimate(std::vector<double>{1.0}).error));
  CHECK(std::isnan(block_estimate(std::vector<double>{}).mean));
  const BlockEstimate n = block_estimate(std::vector<double>{1.0, NAN, 2.0});
  CHECK(std::isnan(n.mean));
  CHECK(std::isnan(n.error));
}

TEST_CASE("independent Gaussian blocks: the stated error matches the scatter of the mean over seeds") {
  // B = 8 blocks of N(0.5, 0.1^2): the true SE of the mean is 0.1 / sqrt(8); the average of the
  // stated variances and the variance of the means over 4000 seeds both approach it.
  const int blocks = 8, seeds = 4000;
  const double sigma = 0.1, se_true = sigma / std::sqrt(blocks);
  std::mt19937_64 rng(42);
  std::normal_distribution<double> n(0.5, sigma);
  double stated2 = 0, scatter2 = 0;
  for (int s = 0; s < seeds; ++s) {
    std::vector<double> v(blocks);
    for (auto& x : v) x = n(rng);
    const BlockEstimate e = block_estimate(v);
    stated2 += e.error * e.error;
    scatter2 += (e.mean - 0.5) * (e.mean - 0.5);
  }
  CHECK(std::sqrt(stated2 / seeds) == rel(se_true, 0.04));
  CHECK(std::sqrt(scatter2 / seeds) == rel(se_true, 0.04));
}

TEST_CASE("steps are shared between blocks in order and in near-equal parts") {
  const std::uint64_t n = 103;
  const std::size_t blocks = 5;
  std::vector<int> count(blocks, 0);
  std::size_t last = 0;
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::size_t b = block_index(i, n, blocks);
    REQUIRE(b < blocks);
    CHECK(b >= last);  // consecutive
    last = b;
    ++count[b];
  }
  CHECK(block_index(0, n, blocks) == 0);
  CHECK(block_index(n - 1, n, blocks) == blocks - 1);
  for (int c : count) {
    CHECK(c >= 20);
    CHECK(c <= 21);
  }
}
