#pragma once
// ParticleStore: spheres in structure-of-arrays form, one std::vector per named field.
// Mobile grains occupy [0, n_mobile()), immobile ("glued", frozen) grains [n_mobile(), size()):
// integrators loop over the mobile range only, without a per-grain branch.
// Each grain keeps a stable `id` (its creation order); storage order changes at neighbour
// rebuilds (cell-order sort), so anything that outlives a step must use ids, not indices.
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include "rheodem/core/error.hpp"
#include "rheodem/core/vec.hpp"

namespace rheodem {

struct GrainInit {
  Vec3 x = Vec3::Zero();      // m
  Vec3 v = Vec3::Zero();      // m/s
  Vec3 omega = Vec3::Zero();  // rad/s
  real radius = 0.5e-3;       // m
  real density = 2500.0;      // kg/m^3
  std::uint32_t type = 0;     // material type (0-based)
  bool frozen = false;        // glued grain: takes part in contacts, never integrated
};

class ParticleStore {
 public:
  // Fields, reached by name. Vectors are xyz-contiguous (Eigen 3-vectors packed back to back).
  std::vector<Vec3> x, v, omega, force, torque;
  std::vector<real> radius, mass, inv_mass, inv_inertia;
  std::vector<std::uint32_t> id, type;
  std::vector<Vec3i> image;  // periodic image counts: unwrapped = x + image .* box length

  // Calls f(name, field) for every field, in one fixed order (permutation, checkpoints and the
  // memory count all go through it, so a new field is added here and in add() only).
  template <class F>
  void for_each_field(F&& f) { fields(*this, f); }
  template <class F>
  void for_each_field(F&& f) const { fields(*this, f); }

  std::size_t size() const { return x.size(); }
  std::size_t n_mobile() const { return n_mobile_; }
  bool is_frozen(std::size_t i) const { return i >= n_mobile_; }

  // Adds a grain and returns its id. Mobile grains are inserted before the frozen range so the
  // partition invariant holds at all times.
  std::uint32_t add(const GrainInit& g) {
    require_positive("radius", g.radius, "m");
    require_positive("density", g.density, "kg/m^3");
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(g.x[k])) throw ParameterError("x", "non-finite", "finite coordinates");
      if (!std::isfinite(g.v[k]) || !std::isfinite(g.omega[k]))
        throw ParameterError("v/omega", "non-finite", "finite values");
    }
    const real m = 4.0 / 3.0 * std::numbers::pi * g.radius * g.radius * g.radius * g.density;
    // a mass or moment of inertia that under- or overflows would turn every force into inf or NaN
    if (!std::isnormal(m) || !std::isnormal(0.4 * m * g.radius * g.radius))
      throw ParameterError("radius", detail::format_real(g.radius) + " m (with density " + detail::format_real(g.density) + " kg/m^3)",
                           "a radius and density whose mass and moment of inertia are normal, finite doubles");
    const std::uint32_t new_id = static_cast<std::uint32_t>(size());
    const std::size_t at = g.frozen ? size() : n_mobile_;
    auto ins = [at](auto& vec, auto val) { vec.insert(vec.begin() + static_cast<std::ptrdiff_t>(at), val); };
    ins(x, g.x);
    ins(v, g.frozen ? Vec3::Zero().eval() : g.v);
    ins(omega, g.frozen ? Vec3::Zero().eval() : g.omega);
    ins(force, Vec3::Zero().eval());
    ins(torque, Vec3::Zero().eval());
    ins(radius, g.radius);
    ins(mass, m);
    ins(inv_mass, 1.0 / m);
    // Solid sphere, I = 0.4 m R^2 (LIGGGHTS fix nve/sphere INERTIA = 0.4).
    ins(inv_inertia, 1.0 / (0.4 * m * g.radius * g.radius));
    ins(id, new_id);
    ins(type, g.type);
    ins(image, Vec3i::Zero().eval());
    if (!g.frozen) ++n_mobile_;
    return new_id;
  }

  // Applies `perm` (new index k takes old index perm[k]) to every field. The permutation must
  // keep the mobile/frozen partition (callers sort the two ranges separately). With threads > 1
  // the gathers are split over OpenMP threads in equal index ranges (same result).
  void permute(const std::vector<std::uint32_t>& perm, int threads = 1) {
    RHEODEM_ASSERT(perm.size() == size(), "permutation size");
    threads_ = threads;
    for_each_field([&](const char*, auto& f) { apply(f, perm); });
  }

  // A store of n grains (the first n_mobile mobile) whose values are to be overwritten, e.g. by
  // Simulator::read_state when restarting from a checkpoint.
  static ParticleStore placeholder(std::size_t n, std::size_t n_mobile) {
    ParticleStore s;
    for (std::size_t k = 0; k < n; ++k) s.add({.frozen = k >= n_mobile});
    return s;
  }

  // Heap bytes held by the fields and the permutation scratch.
  std::size_t memory_bytes() const {
    std::size_t b = detail::capacity_bytes(s_vec_, s_real_, s_u32_, s_veci_);
    for_each_field([&](const char*, const auto& f) { b += detail::capacity_bytes(f); });
    return b;
  }

  real max_radius() const {
    real r = 0;
    for (real ri : radius) r = std::max(r, ri);
    return r;
  }

 private:
  template <class Self, class F>
  static void fields(Self& s, F& f) {
    f("x", s.x); f("v", s.v); f("omega", s.omega); f("force", s.force); f("torque", s.torque);
    f("radius", s.radius); f("mass", s.mass); f("inv_mass", s.inv_mass); f("inv_inertia", s.inv_inertia);
    f("id", s.id); f("type", s.type); f("image", s.image);
  }

  // Gather into a scratch vector, then swap: the scratch keeps the old capacity, so after the
  // first permute no allocation happens.
  template <class T>
  void apply_with(std::vector<T>& f, std::vector<T>& scratch, const std::vector<std::uint32_t>& perm) const {
    scratch.resize(f.size());
    const std::size_t n = f.size();
    [[maybe_unused]] const int threads = threads_;
#pragma omp parallel for num_threads(threads) if (threads > 1) schedule(static)
    for (std::size_t k = 0; k < n; ++k) scratch[k] = f[perm[k]];
    f.swap(scratch);
  }
  void apply(std::vector<Vec3>& f, const std::vector<std::uint32_t>& p) { apply_with(f, s_vec_, p); }
  void apply(std::vector<real>& f, const std::vector<std::uint32_t>& p) { apply_with(f, s_real_, p); }
  void apply(std::vector<std::uint32_t>& f, const std::vector<std::uint32_t>& p) { apply_with(f, s_u32_, p); }
  void apply(std::vector<Vec3i>& f, const std::vector<std::uint32_t>& p) { apply_with(f, s_veci_, p); }

  std::size_t n_mobile_ = 0;
  int threads_ = 1;  // of the permute in progress
  std::vector<Vec3> s_vec_;
  std::vector<real> s_real_;
  std::vector<std::uint32_t> s_u32_;
  std::vector<Vec3i> s_veci_;
};

}  // namespace rheodem
