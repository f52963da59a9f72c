#pragma once
// Materials and their pairwise mixing, exactly as LIGGGHTS 3.8 mixes them
// (LIGGGHTS-PUBLIC 3.8.0 src/global_properties.cpp):
//   Y* = [ (1-nu_i^2)/Y_i + (1-nu_j^2)/Y_j ]^-1
//   G* = [ 2(2-nu_i)(1+nu_i)/Y_i + 2(2-nu_j)(1+nu_j)/Y_j ]^-1
//   beta = ln(e) / sqrt(ln(e)^2 + pi^2)            (<= 0; 0 for e = 1)
// Y and nu are per material type; restitution and friction coefficients are per type *pair*,
// as LIGGGHTS takes them (peratomtypepair). Walls are a type like any other: one mixing path.
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "rheodem/core/config.hpp"
#include "rheodem/core/error.hpp"

namespace rheodem {

struct Material {
  real youngs_modulus = 1.0e6;  // Y, Pa; INFINITY for a rigid body (it drops out of Y* and G*)
  real poisson_ratio = 0.3;     // nu, dimensionless, [0, 0.5]
  real density = 2500.0;        // rho, kg/m^3

  // A rigid wall: Y = infinity, so a grain of (Y, nu) meets it with Y* = Y/(1 - nu^2) and
  // G* = Y/(2 (2 - nu)(1 + nu)) exactly. Its nu and density never enter a force.
  static Material rigid() { return {INFINITY, 0.0, 1.0}; }
};

struct PairProps {
  real restitution = 0.5;       // e, (0.05, 1] as LIGGGHTS checks (why not 0: validate below)
  real mu_s = 0.5;              // sliding friction coefficient (coefficientFriction)
  real mu_r = 0.01;             // rolling friction coefficient (coefficientRollingFriction)
  real eta_r = 0.0;             // rolling viscous damping ratio (epsd only; coefficientRollingViscousDamping)
};

inline real y_eff(const Material& a, const Material& b) {
  return 1.0 / ((1.0 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus +
                (1.0 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus);
}
inline real g_eff(const Material& a, const Material& b) {
  return 1.0 / (2.0 * (2.0 - a.poisson_ratio) * (1.0 + a.poisson_ratio) / a.youngs_modulus +
                2.0 * (2.0 - b.poisson_ratio) * (1.0 + b.poisson_ratio) / b.youngs_modulus);
}
inline real beta_from_restitution(real e) {
  const real l = std::log(e);
  return l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
}

inline void validate(const Material& m, const std::string& where) {
  require_range(where + ".youngs_modulus", m.youngs_modulus, 0.0, INFINITY, true, false, "Pa");  // inf: rigid
  require_range(where + ".poisson_ratio", m.poisson_ratio, 0.0, 0.5);
  require_positive(where + ".density", m.density, "kg/m^3");
}
inline void validate(const PairProps& p, const std::string& where) {
  // LIGGGHTS's bound. e = 0 is only a limit of the damping: the critical ratio for LIGGGHTS's
  // Hooke and Hertz (the overlap then closes ever more slowly), an infinite one once F_n is
  // clamped at zero (contact/normal/hertz_clamped.hpp).
  if (!(p.restitution > 0.05 && p.restitution <= 1.0))
    throw ParameterError(where + ".restitution", detail::format_real(p.restitution),
                         "(0.05, 1]; e = 0 is reached only at critical (LIGGGHTS Hooke, Hertz) or "
                         "infinite (F_n clamped at zero) damping");
  require_range(where + ".mu_s", p.mu_s, 0.0, INFINITY, false, true);
  require_range(where + ".mu_r", p.mu_r, 0.0, INFINITY, false, true);
  require_range(where + ".eta_r", p.eta_r, 0.0, INFINITY, false, true);
}

// Per-type materials plus a symmetric per-pair table. Type indices are 0-based.
class MaterialTable {
 public:
  MaterialTable() = default;
  // One material type and its self-pair: the common monodisperse case.
  MaterialTable(const Material& m, const PairProps& p) : types_{m}, pairs_{p} { validate_all(); }
  MaterialTable(std::vector<Material> types, std::vector<PairProps> pairs_row_major)
      : types_(std::move(types)), pairs_(std::move(pairs_row_major)) {
    if (pairs_.size() != types_.size() * types_.size())
      throw ParameterError("pairs.size()", std::to_string(pairs_.size()),
                           std::to_string(types_.size() * types_.size()) + " (ntypes^2)");
    validate_all();
  }

  std::size_t ntypes() const { return types_.size(); }
  const Material& material(std::size_t t) const { return types_.at(t); }
  const PairProps& pair(std::size_t a, std::size_t b) const { return pairs_.at(a * types_.size() + b); }
  void set_pair(std::size_t a, std::size_t b, const PairProps& p) {
    validate(p, "pair(" + std::to_string(a) + "," + std::to_string(b) + ")");
    pairs_.at(a * types_.size() + b) = p;
    pairs_.at(b * types_.size() + a) = p;
  }
  std::size_t add_type(const Material& m, const PairProps& with_all) {
    validate(m, "material[" + std::to_string(types_.size()) + "]");
    const std::size_t n = types_.size();
    std::vector<PairProps> np((n + 1) * (n + 1), with_all);
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = 0; b < n; ++b) np[a * (n + 1) + b] = pairs_[a * n + b];
    types_.push_back(m);
    pairs_ = std::move(np);
    return n;
  }

 private:
  void validate_all() const {
    if (types_.empty()) throw ParameterError("ntypes", "0", ">= 1");
    for (std::size_t t = 0; t < types_.size(); ++t) validate(types_[t], "material[" + std::to_string(t) + "]");
    for (std::size_t a = 0; a < types_.size(); ++a)
      for (std::size_t b = 0; b < types_.size(); ++b) {
        validate(pair(a, b), "pair(" + std::to_string(a) + "," + std::to_string(b) + ")");
        const PairProps& p = pair(a, b);
        const PairProps& q = pair(b, a);
        if (p.restitution != q.restitution || p.mu_s != q.mu_s || p.mu_r != q.mu_r || p.eta_r != q.eta_r)
          throw ParameterError("pair(" + std::to_string(a) + "," + std::to_string(b) + ")", "asymmetric",
                               "pair(a,b) == pair(b,a)");
      }
  }
  std::vector<Material> types_;
  std::vector<PairProps> pairs_;
};

}  // namespace rheodem
