#pragma once
// Small fixed-size vector aliases on Eigen. Vec3 has no alignment requirement (24 bytes),
// so it is safe in std::vector without aligned allocators.
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

#include "rheodem/core/config.hpp"

namespace rheodem {
using Vec3 = Eigen::Matrix<real, 3, 1>;
using Vec3i = Eigen::Matrix<int, 3, 1>;
using Mat3 = Eigen::Matrix<real, 3, 3>;
}  // namespace rheodem
