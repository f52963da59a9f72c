#pragma once
// ProfileBinner: time-averaged depth profiles of a layer flowing down an incline (z normal to the
// bed, flow along +x), in slabs lo_k = z_lo + k w <= z < lo_k + w of volume V = Lx Ly w.
// Fed with plain spans (positions, velocities, radii, masses; contacts), so any code's data works.
//
// Per slab, with f_ik = Weight(z_i, r_i, slab) / V_i the fraction of grain i in slab k (exact
// sphere-slab volume by default) and <.> the average over grains and samples weighted by m_i f_ik:
//   phi        = <sum_i f_ik V_i> / V
//   v          = <m f v> / <m f>                 mass-weighted (momentum / mass): the velocity of
//                                                 the momentum balance; equal to the volume-weighted
//                                                 mean for grains of one density
//   dvx2       = <(v_x - v_x(slab))^2>           the paper's delta v^2 (Fig. 2b); includes the
//                                                 spread of the mean profile across the slab,
//                                                 ~ gammadot^2 var(z_c), which matters at large I
//   dvx2_local = <(v_x - v_x(slab) - gammadot (z_c - <z_c>))^2>   about the local mean profile at
//                                                 the grain centre: that shear bias removed
//   dvy2, dvz2 = <(v_y - v_y(slab))^2>, <(v_z - v_z(slab))^2>; dvx2 + dvy2 + dvz2 is the full
//                                                 fluctuation <|v - v(slab)|^2>, the other reading
//                                                 of the paper's delta v^2
//   gammadot   = d v_x / dz, central differences of slab means (one-sided at ends and gaps)
//   sigma      = sigma_kinetic + sigma_contact, COMPRESSION POSITIVE (minus the Cauchy stress):
//     sigma_kinetic_ab = <sum_i m_i f_ik v'_a v'_b> / V, v' = v - v(slab)
//     sigma_contact_ab = <sum_c g_ck F_a b_b> / V, F the force on grain i, b = x_i - x_j the
//       branch vector (each pair once; a wall contact: x_i minus the contact point), g_ck the
//       fraction of the segment [x_i - b, x_i] lying in slab k ("line" coarse graining, which
//       conserves momentum: sigma_az is exactly the flux of a-momentum through z-planes)
//   A layer at rest under gravity has sigma_zz = weight per area above > 0; flow down +x has
//   sigma_xz < 0 (the grains above drag the grains below along +x). Hence
//   P = sigma_zz,  mu = -sigma_xz / sigma_zz  (= tan theta in steady flow, > 0 downhill),
//   I = |gammadot| d sqrt(rho_p / P), rho_p = <m f> / <f V> the grain material density.
// Columns are averaged over samples; the contact part over the samples that carried contacts.
// Empty slabs give NaN velocities; mu and I are NaN where P <= 0.
// Free surface and bulk averages: see ProfileSnapshot below.
#include <algorithm>
#include <cmath>
#include <concepts>
#include <limits>
#include <optional>
#include <ostream>
#include <ranges>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "rheodem/analysis/slab_volume.hpp"
#include "rheodem/core/error.hpp"
#include "rheodem/core/vec.hpp"
#include "rheodem/io/checkpoint.hpp"

namespace rheodem::analysis {

// A recorded contact: index i of the grain the force acts on, branch x_i - x_j (or x_i minus the
// wall point) and force on i. rheodem::ContactRecord satisfies it; so does any struct alike.
template <class C>
concept ContactLike = requires(const C& c) {
  { c.i } -> std::convertible_to<std::size_t>;
  { c.branch } -> std::convertible_to<Vec3>;
  { c.force } -> std::convertible_to<Vec3>;
};

struct ProfileParams {
  real z_lo = 0.0;             // bottom of the first slab, m
  real z_hi = 0.0;             // top of the binned range, m (the last slab may end above it)
  real lx = 0.0, ly = 0.0;     // periodic box lengths, m
  real d = 1e-3;               // grain diameter, m: default width, unit of the margins, used in I
  real width = 0.0;            // slab width w, m; 0 means d
  std::optional<real> z_base;  // bed height (z = 0 of the paper), m; default z_lo
};

struct ProfileSnapshot {
  real d = 0, width = 0, z_base = 0;
  std::size_t samples = 0, contact_samples = 0;
  std::vector<real> z;           // slab centre, m
  std::vector<real> phi;         // volume fraction
  std::vector<real> vx, vy, vz;  // mass-weighted mean velocity, m/s
  std::vector<real> dvx2, dvx2_local, dvy2, dvz2;  // velocity variances, m^2/s^2
  std::vector<real> gammadot;    // shear rate d vx / dz, 1/s
  std::vector<real> rho_p;       // grain material density, kg/m^3
  std::vector<Mat3> sigma_kinetic, sigma;  // compression positive, Pa; (a, b) = (force, branch)
  std::vector<real> pressure, mu, inertial;  // P = sigma_zz (Pa), -sigma_xz / P, I

  std::size_t size() const { return z.size(); }
  real slab_lo(std::size_t k) const { return z[k] - 0.5 * width; }
  real slab_hi(std::size_t k) const { return z[k] + 0.5 * width; }

  std::vector<real> sigma_component(int a, int b) const {
    std::vector<real> out(size());
    for (std::size_t k = 0; k < size(); ++k) out[k] = sigma[k](a, b);
    return out;
  }

  // Thickness average (1/L) integral A dz over the bulk: the mean of the finite values of the
  // slabs lying wholly inside [z_base + margin, z_surface - margin] (slabs have equal widths).
  // The paper's overline A = (1/H) integral_0^H A dz, without the slabs nearest the base (glued
  // grains order the packing) and the free surface (dilute, P -> 0). NaN if no slab qualifies.
  real bulk_average(std::span<const real> column, real z_surface, real margin) const {
    RHEODEM_ASSERT(column.size() == size(), "bulk_average: column length differs from slab count");
    const real eps = 1e-9 * width;  // slab edges computed by two routes must still compare equal
    real sum = 0.0;
    std::size_t n = 0;
    for (std::size_t k = 0; k < size(); ++k)
      if (slab_lo(k) >= z_base + margin - eps && slab_hi(k) <= z_surface - margin + eps &&
          std::isfinite(column[k])) {
        sum += column[k];
        ++n;
      }
    return n > 0 ? sum / static_cast<real>(n) : std::numeric_limits<real>::quiet_NaN();
  }
  // Default rule: exclude 2 d at the base and 2 d below the free surface.
  real bulk_average(std::span<const real> column, real z_surface) const {
    return bulk_average(column, z_surface, 2.0 * d);
  }

  // Free surface z_H, m: the highest height where phi falls below half its bulk value, linear
  // between slab centres (the top of the binned range if the top slab is still dense). The bulk
  // value is bulk_average(phi, z_H) itself, so both are found by fixed-point iteration from the
  // top of the highest occupied slab; layers too thin for the 2 d margins use margin 0.
  // A few stray grains above the layer add far less than phi/2 and do not move z_H.
  real free_surface() const {
    const real nan = std::numeric_limits<real>::quiet_NaN();
    std::size_t top = size();
    for (std::size_t k = size(); k-- > 0;)
      if (phi[k] > 0.0) {
        top = k;
        break;
      }
    if (top == size()) return nan;
    real h = slab_hi(top);
    for (int iter = 0; iter < 50; ++iter) {
      real ref = bulk_average(phi, h);
      if (!(ref > 0.0)) ref = bulk_average(phi, h, 0.0);
      if (!(ref > 0.0)) return nan;
      const real h_new = half_crossing(0.5 * ref);
      if (std::abs(h_new - h) <= 1e-9 * d) return h_new;
      h = h_new;
    }
    return h;
  }
  real thickness() const { return free_surface() - z_base; }

  // The columns of write_csv, in its order: (name with unit, one value per slab); `extra`
  // appends caller columns of the same length, e.g. a hydrostatic pressure for comparison.
  using Columns = std::vector<std::pair<std::string, std::vector<real>>>;
  Columns columns(const Columns& extra = {}) const {
    for (const auto& [name, col] : extra)
      RHEODEM_ASSERT(col.size() == size(), "ProfileSnapshot columns: extra column " + name + " has the wrong length");
    std::vector<real> szz_kinetic(size());
    for (std::size_t k = 0; k < size(); ++k) szz_kinetic[k] = sigma_kinetic[k](2, 2);
    Columns c = {{"z_m", z},
                 {"phi", phi},
                 {"vx_m_per_s", vx},
                 {"vy_m_per_s", vy},
                 {"vz_m_per_s", vz},
                 {"dvx2_m2_per_s2", dvx2},
                 {"dvx2_local_m2_per_s2", dvx2_local},
                 {"dvz2_m2_per_s2", dvz2},
                 {"gammadot_per_s", gammadot},
                 {"rho_p_kg_per_m3", rho_p},
                 {"sxx_Pa", sigma_component(0, 0)},
                 {"syy_Pa", sigma_component(1, 1)},
                 {"szz_Pa", sigma_component(2, 2)},
                 {"sxy_Pa", sigma_component(0, 1)},
                 {"sxz_Pa", sigma_component(0, 2)},
                 {"syz_Pa", sigma_component(1, 2)},
                 {"szz_kinetic_Pa", std::move(szz_kinetic)},
                 {"P_Pa", pressure},
                 {"mu", mu},
                 {"I", inertial},
                 {"dvy2_m2_per_s2", dvy2}};
    c.insert(c.end(), extra.begin(), extra.end());
    return c;
  }

  // CSV with a header line naming each column and its unit (columns(extra)), 10 significant digits.
  void write_csv(std::ostream& os, const Columns& extra = {}) const { write_columns_csv(os, columns(extra)); }
  static void write_columns_csv(std::ostream& os, const Columns& c) {
    for (std::size_t j = 0; j < c.size(); ++j) os << (j ? "," : "") << c[j].first;
    os << '\n';
    const auto old_precision = os.precision(10);
    const std::size_t rows = c.empty() ? 0 : c[0].second.size();
    for (std::size_t k = 0; k < rows; ++k) {
      for (std::size_t j = 0; j < c.size(); ++j) os << (j ? "," : "") << c[j].second[k];
      os << '\n';
    }
    os.precision(old_precision);
  }

 private:
  real half_crossing(real half) const {
    for (std::size_t k = size(); k-- > 0;) {
      if (phi[k] < half) continue;
      if (k + 1 == size()) return slab_hi(k);
      return z[k] + (phi[k] - half) / (phi[k] - phi[k + 1]) * width;
    }
    return std::numeric_limits<real>::quiet_NaN();
  }
};

template <SlabWeight Weight = ExactVolume>
class ProfileBinner {
 public:
  explicit ProfileBinner(const ProfileParams& p, Weight weight = {}) : p_(p), weight_(weight) {
    require_positive("ProfileParams.d", p_.d, "m");
    if (p_.width == 0.0) p_.width = p_.d;
    require_positive("ProfileParams.width", p_.width, "m");
    require_positive("ProfileParams.lx", p_.lx, "m");
    require_positive("ProfileParams.ly", p_.ly, "m");
    require_positive("ProfileParams.z_hi - z_lo", p_.z_hi - p_.z_lo, "m");
    // The tolerance keeps a range of exactly n widths at n slabs despite rounding.
    const auto n = static_cast<std::size_t>(std::ceil((p_.z_hi - p_.z_lo) / p_.width - 1e-9));
    slabs_.assign(std::max<std::size_t>(n, 1), Slab{});
  }

  const ProfileParams& params() const { return p_; }
  std::size_t slab_count() const { return slabs_.size(); }
  std::size_t samples() const { return samples_; }
  std::size_t contact_samples() const { return contact_samples_; }

  // One time sample of the grains (any subset: e.g. only the mobile range [0, n_mobile)).
  void add_sample(std::span<const Vec3> x, std::span<const Vec3> v, std::span<const real> radius,
                  std::span<const real> mass) {
    check_sizes(x, v, radius, mass);
    for (std::size_t i = 0; i < x.size(); ++i) add_grain(x[i][2], radius[i], mass[i], v[i]);
    ++samples_;
  }

  // One time sample of grains and of their contacts; contact indices i refer to x.
  template <std::ranges::input_range Contacts>
    requires ContactLike<std::ranges::range_value_t<Contacts>>
  void add_sample(std::span<const Vec3> x, std::span<const Vec3> v, std::span<const real> radius,
                  std::span<const real> mass, const Contacts& contacts) {
    check_sizes(x, v, radius, mass);
    for (const auto& c : contacts)
      if (static_cast<std::size_t>(c.i) >= x.size())
        throw ParameterError("contact index i", std::to_string(c.i), "< " + std::to_string(x.size()));
    add_sample(x, v, radius, mass);
    for (const auto& c : contacts) add_contact(x[c.i][2], c.branch, c.force);
    ++contact_samples_;
  }

  // Adds the samples of another realisation (same slabs) to this one.
  void merge(const ProfileBinner& o) {
    if (o.p_.z_lo != p_.z_lo || o.p_.width != p_.width || o.slabs_.size() != slabs_.size() ||
        o.p_.lx != p_.lx || o.p_.ly != p_.ly)
      throw ParameterError("merge", "binner with other slabs or box", "identical z_lo, width, slab count, lx, ly");
    for (std::size_t k = 0; k < slabs_.size(); ++k) {
      Slab& s = slabs_[k];
      const Slab& t = o.slabs_[k];
      s.vol += t.vol;
      s.mass += t.mass;
      s.mv += t.mv;
      s.mvv += t.mvv;
      s.mdz += t.mdz;
      s.mdz2 += t.mdz2;
      s.mdzvx += t.mdzvx;
      s.contact += t.contact;
    }
    samples_ += o.samples_;
    contact_samples_ += o.contact_samples_;
  }

  // Accumulators for checkpoints (the parameters are the caller's: it rebuilds the binner with
  // the same ProfileParams and then reads the sums back).
  void write_state(io::ByteWriter& w) const {
    w.put<std::uint64_t>(slabs_.size());
    for (const Slab& s : slabs_) {
      w.put(s.vol), w.put(s.mass), w.put(s.mv), w.put(s.mvv), w.put(s.mdz), w.put(s.mdz2), w.put(s.mdzvx);
      w.put(s.contact);
    }
    w.put<std::uint64_t>(samples_);
    w.put<std::uint64_t>(contact_samples_);
  }
  void read_state(io::ByteReader& r) {
    if (r.get<std::uint64_t>() != slabs_.size()) throw io::CheckpointError("checkpoint: profile slab count differs");
    for (Slab& s : slabs_) {
      s.vol = r.get<real>(), s.mass = r.get<real>(), s.mv = r.get<Vec3>(), s.mvv = r.get<Mat3>();
      s.mdz = r.get<real>(), s.mdz2 = r.get<real>(), s.mdzvx = r.get<real>(), s.contact = r.get<Mat3>();
    }
    samples_ = r.get<std::uint64_t>();
    contact_samples_ = r.get<std::uint64_t>();
  }

  ProfileSnapshot snapshot() const {
    const real nan = std::numeric_limits<real>::quiet_NaN();
    const std::size_t n = slabs_.size();
    const real w = p_.width, vol_slab = p_.lx * p_.ly * w;
    ProfileSnapshot r;
    r.d = p_.d;
    r.width = w;
    r.z_base = p_.z_base.value_or(p_.z_lo);
    r.samples = samples_;
    r.contact_samples = contact_samples_;
    for (auto* col : {&r.z, &r.phi, &r.vx, &r.vy, &r.vz, &r.dvx2, &r.dvx2_local, &r.dvy2, &r.dvz2, &r.gammadot, &r.rho_p,
                      &r.pressure, &r.mu, &r.inertial})
      col->assign(n, nan);
    r.sigma_kinetic.assign(n, Mat3::Zero());
    r.sigma.assign(n, Mat3::Zero());
    const real ns = static_cast<real>(std::max<std::size_t>(samples_, 1));
    const real nc = static_cast<real>(std::max<std::size_t>(contact_samples_, 1));
    for (std::size_t k = 0; k < n; ++k) {
      const Slab& s = slabs_[k];
      r.z[k] = centre(k);
      r.phi[k] = s.vol / (ns * vol_slab);
      if (s.mass > 0.0) {
        const Vec3 vm = s.mv / s.mass;
        const Mat3 cov = s.mvv / s.mass - vm * vm.transpose();  // <v v> - <v><v>
        r.vx[k] = vm.x();
        r.vy[k] = vm.y();
        r.vz[k] = vm.z();
        r.dvx2[k] = std::max(cov(0, 0), 0.0);
        r.dvy2[k] = std::max(cov(1, 1), 0.0);
        r.dvz2[k] = std::max(cov(2, 2), 0.0);
        r.rho_p[k] = s.mass / s.vol;
        r.sigma_kinetic[k] = (s.mass / (ns * vol_slab)) * cov;
      }
      r.sigma[k] = r.sigma_kinetic[k] + s.contact / (nc * vol_slab);
    }
    for (std::size_t k = 0; k < n; ++k) {
      // Central difference where both neighbours hold grains, else one-sided, else NaN.
      if (!std::isfinite(r.vx[k])) continue;
      const std::size_t lo = (k > 0 && std::isfinite(r.vx[k - 1])) ? k - 1 : k;
      const std::size_t hi = (k + 1 < n && std::isfinite(r.vx[k + 1])) ? k + 1 : k;
      if (lo == hi) continue;
      r.gammadot[k] = (r.vx[hi] - r.vx[lo]) / (static_cast<real>(hi - lo) * w);
      // Variance about vx + gammadot (z_c - <z_c>), expanded in the accumulated moments.
      const Slab& s = slabs_[k];
      const real mz = s.mdz / s.mass;
      const real var_z = s.mdz2 / s.mass - mz * mz;
      const real cov_zv = s.mdzvx / s.mass - mz * r.vx[k];
      const real g = r.gammadot[k];
      r.dvx2_local[k] = std::max(r.dvx2[k] - 2.0 * g * cov_zv + g * g * var_z, 0.0);
    }
    for (std::size_t k = 0; k < n; ++k) {
      const real pz = r.sigma[k](2, 2);
      r.pressure[k] = pz;
      if (!(pz > 0.0)) continue;
      r.mu[k] = -r.sigma[k](0, 2) / pz;
      if (std::isfinite(r.gammadot[k]) && std::isfinite(r.rho_p[k]))
        r.inertial[k] = std::abs(r.gammadot[k]) * p_.d * std::sqrt(r.rho_p[k] / pz);
    }
    return r;
  }

 private:
  // Sums over grains and samples; dz = z_c - slab centre keeps the z moments well conditioned.
  struct Slab {
    real vol = 0.0;                            // grain volume in the slab, m^3
    real mass = 0.0;                           // sum m f, kg
    Vec3 mv = Vec3::Zero();                    // sum m f v, kg m/s
    Mat3 mvv = Mat3::Zero();                   // sum m f v v^T, kg m^2/s^2
    real mdz = 0.0, mdz2 = 0.0, mdzvx = 0.0;   // sum m f dz, m f dz^2, m f dz v_x
    Mat3 contact = Mat3::Zero();               // sum g F b^T, N m
  };

  real lo(std::size_t k) const { return p_.z_lo + static_cast<real>(k) * p_.width; }
  real centre(std::size_t k) const { return lo(k) + 0.5 * p_.width; }
  real top() const { return lo(slabs_.size()); }
  // Slab index of height z, unclamped (negative below z_lo).
  long long index(real z) const { return static_cast<long long>(std::floor((z - p_.z_lo) / p_.width)); }

  // Slabs [k0, k1] that the interval [a, b] touches, clipped to the binned range; false if none.
  bool touched(real a, real b, std::size_t& k0, std::size_t& k1) const {
    const long long last = static_cast<long long>(slabs_.size()) - 1;
    const long long i0 = index(a), i1 = index(b);
    if (i1 < 0 || i0 > last) return false;
    k0 = static_cast<std::size_t>(std::max(i0, 0LL));
    k1 = static_cast<std::size_t>(std::min(i1, last));
    return true;
  }

  void check_sizes(std::span<const Vec3> x, std::span<const Vec3> v, std::span<const real> radius,
                   std::span<const real> mass) const {
    const std::size_t n = x.size();
    if (v.size() != n || radius.size() != n || mass.size() != n)
      throw ParameterError("span sizes (x, v, radius, mass)",
                           std::to_string(n) + ", " + std::to_string(v.size()) + ", " + std::to_string(radius.size()) +
                               ", " + std::to_string(mass.size()),
                           "all equal");
  }

  void add_grain(real zc, real r, real m, const Vec3& v) {
    std::size_t k0, k1;
    if (!touched(zc - r, zc + r, k0, k1)) return;
    const real vol = sphere_volume(r);
    const Mat3 vv = v * v.transpose();
    for (std::size_t k = k0; k <= k1; ++k) {
      const real vin = weight_(zc, r, lo(k), lo(k) + p_.width);
      if (vin <= 0.0) continue;
      const real mf = m * vin / vol;
      const real dz = zc - centre(k);
      Slab& s = slabs_[k];
      s.vol += vin;
      s.mass += mf;
      s.mv += mf * v;
      s.mvv += mf * vv;
      s.mdz += mf * dz;
      s.mdz2 += mf * dz * dz;
      s.mdzvx += mf * dz * v.x();
    }
  }

  // Line coarse graining: F b^T spread over the slabs in proportion to the length of the branch
  // segment [z_i - b_z, z_i] in each. A horizontal branch (no length along z) goes to z_i's slab.
  void add_contact(real zi, const Vec3& branch, const Vec3& force) {
    const Mat3 fb = force * branch.transpose();
    const real a = std::min(zi, zi - branch.z()), b = std::max(zi, zi - branch.z());
    const real len = b - a;
    if (len <= 1e-12 * p_.width) {
      if (zi >= p_.z_lo && zi < top())
        slabs_[std::min(static_cast<std::size_t>(index(zi)), slabs_.size() - 1)].contact += fb;
      return;
    }
    std::size_t k0, k1;
    if (!touched(a, b, k0, k1)) return;
    for (std::size_t k = k0; k <= k1; ++k) {
      const real inside = std::min(b, lo(k) + p_.width) - std::max(a, lo(k));
      if (inside > 0.0) slabs_[k].contact += (inside / len) * fb;
    }
  }

  ProfileParams p_;
  Weight weight_;
  std::vector<Slab> slabs_;
  std::size_t samples_ = 0, contact_samples_ = 0;
};

}  // namespace rheodem::analysis
