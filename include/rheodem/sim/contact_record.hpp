#pragma once
// The contacts of a force computation, as analysis reads them (stresses, fabric).
#include <cstdint>

#include "rheodem/core/vec.hpp"

namespace rheodem {

// One contact, as the pair loop saw it in the last force computation (for analysis: stress etc.).
struct ContactRecord {
  std::uint32_t i, j;   // store indices; j == UINT32_MAX for a wall contact
  Vec3 branch;          // x_i - x_j (minimum image), m
  Vec3 force;           // total contact force on i, N
};

}  // namespace rheodem
