#pragma once
// Block averages: a measurement of N equal steps is split into B consecutive blocks; each block
// gives one value of an observable, and the spread of those values gives the statistical error
// of the whole-run value. With blocks longer than the correlation time the block values are
// nearly independent, so the standard error of their mean is
//   SE = s / sqrt(B),   s^2 = sum_b (x_b - mean)^2 / (B - 1).
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>

#include "rheodem/core/config.hpp"
#include "rheodem/core/error.hpp"

namespace rheodem::analysis {

// The block (0 .. blocks-1) that step `i` of `n` steps (i in [0, n)) belongs to: equal shares,
// the first blocks one step shorter when n is not a multiple of blocks.
inline std::size_t block_index(std::uint64_t i, std::uint64_t n, std::size_t blocks) {
  RHEODEM_ASSERT(blocks > 0 && i < n, "block_index: step outside the measurement or no blocks");
  return static_cast<std::size_t>((static_cast<unsigned __int128>(i) * blocks) / n);
}

struct BlockEstimate {
  real mean = std::numeric_limits<real>::quiet_NaN();   // mean of the block values
  real error = std::numeric_limits<real>::quiet_NaN();  // standard error of that mean, s / sqrt(B)
  std::size_t blocks = 0;
};

// Mean and standard error of block values; NaN (both) when fewer than two values are given or a
// value is not finite (a block without a defined value makes the error undefined, not smaller).
inline BlockEstimate block_estimate(std::span<const real> values) {
  BlockEstimate e;
  e.blocks = values.size();
  if (values.size() < 2) return e;
  real sum = 0;
  for (real v : values) {
    if (!std::isfinite(v)) return e;
    sum += v;
  }
  const real b = static_cast<real>(values.size());
  const real mean = sum / b;
  real ss = 0;
  for (real v : values) ss += (v - mean) * (v - mean);
  e.mean = mean;
  e.error = std::sqrt(ss / (b - 1) / b);
  return e;
}

}  // namespace rheodem::analysis
