#pragma once
// Time-step limits as LIGGGHTS's `fix check/timestep/gran` computes them
// (LIGGGHTS-PUBLIC 3.8.0 doc/fix_check_timestep_gran.txt):
//   Rayleigh time T_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766),  G = Y / (2 (1 + nu))
//   Hertz time    T_H = 2.87 [m^2 / (R_eff Y*^2 v_max)]^{1/5}, a grain hitting its own copy:
//                 m = the grain's mass, R_eff = R/2, Y* = Y / (2 (1 - nu^2)).
// LIGGGHTS's bundled examples keep dt below 10 % of each.
#include <cmath>
#include <numbers>

#include "rheodem/core/material.hpp"

namespace rheodem {

inline real rayleigh_time(const Material& m, real radius) {
  const real g = m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio));
  return std::numbers::pi * radius * std::sqrt(m.density / g) / (0.1631 * m.poisson_ratio + 0.8766);
}

inline real hertz_time(const Material& m, real radius, real v_max) {
  const real mass = 4.0 / 3.0 * std::numbers::pi * radius * radius * radius * m.density;
  const real y = rheodem::y_eff(m, m);
  return 2.87 * std::pow(mass * mass / (0.5 * radius * y * y * v_max), 0.2);
}

}  // namespace rheodem
