#pragma once
// MsdAccumulator: on-line mean-square displacement along x, y and z (Fig. S3a of the paper),
//   Delta_a(t) = <(r_a(t0 + t) - r_a(t0))^2>,  a = x, y, z,
// averaged over grains and time origins t0, from UNWRAPPED positions (add the image shifts
// yourself; a periodic jump would count as a displacement). Thickness-averaged (all grains) and
// per starting slab (the slab of the grain's height z(t0) at the time origin).
// fit_diffusion() extracts D_a from the diffusive regime Delta_a = 2 D_a t (rule below).
//
// Multiple-tau by decimation (order-n algorithm of Frenkel & Smit, "Understanding Molecular
// Simulation", sec. 4.4.2, on positions): level l keeps the last p positions sampled every m^l
// samples, so displacements are exact (no block averaging, which would bias an MSD) and the lags
// are those of MultipleTauSchedule: 1 .. p-1 samples at level 0, j m^l (j = p/m .. p-1) above.
// Origins at level l are every m^l samples; they overlap, as in any sliding-origin MSD.
//
// MEMORY BOUND: per grain L p positions of 3 reals plus a 4-byte group tag:
//   24 L p + 4 bytes; defaults p = 8, m = 2, L = 14: 2692 bytes per grain (67 MB for 25 000
//   grains), lags up to 7 * 2^13 = 57 344 samples. Nothing grows with the number of samples;
//   accumulators are 4 reals per lag per bin (groups + slabs).
//
// Errors: grains are dealt into `groups` groups (index mod groups); D is fitted on each group's
// MSD over the range chosen on the total, and the spread / sqrt(groups) is the error of D.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "rheodem/analysis/correlator.hpp"
#include "rheodem/analysis/fit.hpp"
#include "rheodem/core/error.hpp"
#include "rheodem/io/checkpoint.hpp"
#include "rheodem/core/vec.hpp"

namespace rheodem::analysis {

enum class Axis { x = 0, y = 1, z = 2 };

inline constexpr MultipleTauParams msd_default_params{8, 2, 14};

struct MsdCurve {
  std::vector<real> x, y, z;  // m^2; NaN where no pair was seen
  std::vector<real> pairs;    // (grain, origin) pairs averaged per lag
  const std::vector<real>& along(Axis a) const { return a == Axis::x ? x : a == Axis::y ? y : z; }
};

struct MsdResult {
  std::vector<real> t;            // lag times, s (lag 0 left out: log-log plots and fits)
  MsdCurve total;                 // all grains
  std::vector<MsdCurve> groups;   // grain index mod groups
  std::vector<MsdCurve> slabs;    // by the slab of z(t0); empty without slabs
  std::vector<real> slab_z;       // slab centres, m
  real sample_dt = 0;
  std::size_t samples = 0, grains = 0;
  real run_length() const { return samples > 1 ? static_cast<real>(samples - 1) * sample_dt : 0.0; }
};

class MsdAccumulator {
 public:
  MsdAccumulator(std::size_t grains, real sample_dt, const MultipleTauParams& params = msd_default_params,
                 std::size_t groups = 8, const SlabBins& slabs = {})
      : sched_(params), n_(grains), dt_(sample_dt), groups_(std::min(groups, grains)), slabs_(slabs) {
    require_range("msd grains", static_cast<double>(grains), 1, 1e9);
    require_positive("msd sample dt", sample_dt, "s");
    require_range("msd groups", static_cast<double>(groups), 1, 1e6);
    if ((slabs.width > 0) != (slabs.count > 0) || slabs.width < 0)
      throw ParameterError("msd slabs", "width or count zero", "width > 0 and count > 0, or both 0");
    pos_.assign(sched_.levels() * sched_.buffer() * n_, Vec3::Zero());
    group_.resize(n_);
    for (std::size_t i = 0; i < n_; ++i) group_[i] = static_cast<std::uint32_t>(i % groups_);
    count_.assign(sched_.levels(), 0);
    acc_.assign((groups_ + (slabs_.enabled() ? slabs_.count : 0)) * sched_.lag_count(), Acc{});
  }

  // One sample of unwrapped positions, m, in the same grain order every time.
  void add(std::span<const Vec3> unwrapped) {
    if (unwrapped.size() != n_) throw ParameterError("msd sample size", std::to_string(unwrapped.size()), std::to_string(n_));
    // Sample n (0-based) enters level l when m^l divides n.
    for (std::size_t l = 0; l < sched_.levels(); ++l) {
      if (samples_ % sched_.stride(l) != 0) break;
      push(l, unwrapped.data());
    }
    ++samples_;
  }

  MsdResult result() const {
    MsdResult r;
    r.sample_dt = dt_;
    r.samples = samples_;
    r.grains = n_;
    const std::size_t lags = sched_.lag_count();
    for (std::size_t k = 1; k < lags; ++k) r.t.push_back(static_cast<real>(sched_.lags()[k]) * dt_);
    std::vector<Acc> sum(lags);
    for (std::size_t g = 0; g < groups_; ++g) {
      r.groups.push_back(curve(&acc_[g * lags]));
      for (std::size_t k = 0; k < lags; ++k) sum[k] += acc_[g * lags + k];
    }
    r.total = curve(sum.data());
    if (slabs_.enabled()) {
      r.slab_z = slabs_.centres();
      for (std::size_t s = 0; s < slabs_.count; ++s) r.slabs.push_back(curve(&acc_[(groups_ + s) * lags]));
    }
    return r;
  }

  std::size_t memory_bytes() const {
    return sizeof(Vec3) * pos_.capacity() + sizeof(std::uint32_t) * group_.capacity() + sizeof(Acc) * acc_.capacity() +
           sizeof(std::size_t) * count_.capacity();
  }
  static std::size_t bytes_per_grain(const MultipleTauParams& p) {
    return sizeof(Vec3) * p.levels * p.buffer + sizeof(std::uint32_t);
  }
  const MultipleTauSchedule& schedule() const { return sched_; }
  std::size_t samples() const { return samples_; }

  // Accumulated state for checkpoints; read_state expects an object built with the same
  // grain count and parameters.
  void write_state(io::ByteWriter& w) const {
    w.put_vector(pos_);
    w.put_vector(group_);
    w.put_vector(count_);
    w.put_vector(acc_);
    w.put<std::uint64_t>(samples_);
  }
  void read_state(io::ByteReader& r) {
    r.get_vector_into(pos_, "msd pos_");
    r.get_vector_into(group_, "msd group_");
    r.get_vector_into(count_, "msd count_");
    r.get_vector_into(acc_, "msd acc_");
    samples_ = r.get<std::uint64_t>();
  }

 private:
  struct Acc {
    real dx2 = 0, dy2 = 0, dz2 = 0, n = 0;
    Acc& operator+=(const Acc& o) {
      dx2 += o.dx2;
      dy2 += o.dy2;
      dz2 += o.dz2;
      n += o.n;
      return *this;
    }
    void add(const Vec3& d) {
      dx2 += d.x() * d.x();
      dy2 += d.y() * d.y();
      dz2 += d.z() * d.z();
      n += 1;
    }
  };

  Vec3* level_pos(std::size_t l, std::size_t slot) { return &pos_[(l * sched_.buffer() + slot) * n_]; }

  void push(std::size_t l, const Vec3* x) {
    const std::size_t c = ++count_[l];
    Vec3* xn = level_pos(l, (c - 1) % sched_.buffer());
    std::copy(x, x + n_, xn);
    const std::size_t lags = sched_.lag_count();
    for (std::size_t j = std::max<std::size_t>(sched_.first_distance(l), 1); j < std::min(c, sched_.buffer()); ++j) {
      const Vec3* xo = level_pos(l, sched_.slot(c, j));
      const std::size_t k = sched_.lag_index(l, j);
      for (std::size_t i = 0; i < n_; ++i) {
        const Vec3 d = xn[i] - xo[i];
        acc_[group_[i] * lags + k].add(d);
        if (slabs_.enabled()) {
          const std::size_t s = slabs_.index(xo[i].z());  // height at the origin
          if (s < slabs_.count) acc_[(groups_ + s) * lags + k].add(d);
        }
      }
    }
  }

  MsdCurve curve(const Acc* a) const {
    const real nan = std::numeric_limits<real>::quiet_NaN();
    MsdCurve c;
    for (std::size_t k = 1; k < sched_.lag_count(); ++k) {
      const bool seen = a[k].n > 0;
      c.x.push_back(seen ? a[k].dx2 / a[k].n : nan);
      c.y.push_back(seen ? a[k].dy2 / a[k].n : nan);
      c.z.push_back(seen ? a[k].dz2 / a[k].n : nan);
      c.pairs.push_back(a[k].n);
    }
    return c;
  }

  MultipleTauSchedule sched_;
  std::size_t n_;
  real dt_;
  std::size_t groups_;
  SlabBins slabs_;
  std::vector<Vec3> pos_;             // [level][slot][grain]
  std::vector<std::uint32_t> group_;  // group of each grain
  std::vector<std::size_t> count_;    // values received per level
  std::vector<Acc> acc_;              // [bin][lag]
  std::size_t samples_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Diffusive-regime rule (documented in docs/analysis.md):
//  1. usable lags: t > 0, Delta finite and > 0, t <= max_lag_fraction * run length (longer lags
//     rest on too few independent origins);
//  2. local slope s_k = d ln Delta / d ln t: least-squares slope over the usable lags within a
//     factor sqrt(slope_window) of t_k on either side (at least the two neighbours);
//  3. diffusive range: the longest contiguous run of usable lags (measured in ln t) with
//     |s_k - 1| <= slope_tolerance; ties go to the later run. Not "the final run": in a layer of
//     finite thickness Delta_z saturates at long lags and the last lags are sub-diffusive;
//  4. refused (diffusive = false, D = NaN, reason says why) unless the run has >= min_points lags
//     and spans t_hi / t_lo >= min_span: ballistic motion (slope 2) never qualifies;
//  5. fit Delta = 2 D t + c by least squares with an intercept (the ballistic start leaves
//     Delta = 2 D (t - tau) at long t, which a fit through the origin would read as a smaller D),
//     weighted by 1 / Delta^2 so every decade of t counts alike.
struct DiffusionRule {
  real slope_tolerance = 0.1;
  real slope_window = 2.0;
  real max_lag_fraction = 0.1;
  real min_span = 4.0;
  std::size_t min_points = 4;
};

struct DiffusionFit {
  bool diffusive = false;
  Estimate diffusion;  // D, m^2/s; error = group_error when there are >= 2 groups, else fit_error
  real fit_error = std::numeric_limits<real>::quiet_NaN();    // least squares; lags are correlated: optimistic
  real group_error = std::numeric_limits<real>::quiet_NaN();  // spread over grain groups / sqrt(groups)
  real intercept = std::numeric_limits<real>::quiet_NaN();    // c, m^2
  real t_lo = std::numeric_limits<real>::quiet_NaN(), t_hi = std::numeric_limits<real>::quiet_NaN();
  std::size_t points = 0;
  std::vector<real> local_slope;  // s_k per input lag, NaN where unusable
  std::string reason;             // why no diffusive regime was found
};

namespace detail {
// Delta = 2 D t + c over the lags t in [t_lo, t_hi], weights 1 / Delta^2.
inline LinearFit fit_msd_line(std::span<const real> t, std::span<const real> msd, real t_lo, real t_hi) {
  std::vector<real> xs, ys, ss;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] >= t_lo && t[k] <= t_hi && std::isfinite(msd[k]) && msd[k] > 0) {
      xs.push_back(t[k]);
      ys.push_back(msd[k]);
      ss.push_back(msd[k]);
    }
  return fit_linear(xs, ys, ss);
}
}  // namespace detail

inline DiffusionFit fit_diffusion(std::span<const real> t, std::span<const real> msd, const DiffusionRule& rule = {},
                                  real run_length = INFINITY) {
  if (t.size() != msd.size()) throw ParameterError("diffusion fit msd size", std::to_string(msd.size()), std::to_string(t.size()));
  require_range("diffusion rule slope_tolerance", rule.slope_tolerance, 0, 1, true);
  require_range("diffusion rule slope_window", rule.slope_window, 1, INFINITY, true);
  require_range("diffusion rule max_lag_fraction", rule.max_lag_fraction, 0, 1, true);
  require_range("diffusion rule min_span", rule.min_span, 1, INFINITY);
  DiffusionFit f;
  f.local_slope.assign(t.size(), std::numeric_limits<real>::quiet_NaN());
  std::vector<std::size_t> use;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] > 0 && std::isfinite(msd[k]) && msd[k] > 0 && t[k] <= rule.max_lag_fraction * run_length) use.push_back(k);
  if (use.size() < std::max<std::size_t>(rule.min_points, 2)) {
    f.reason = "fewer than min_points usable lags";
    return f;
  }
  const real half = 0.5 * std::log(rule.slope_window);
  std::vector<real> slope(use.size());
  for (std::size_t q = 0; q < use.size(); ++q) {
    real s1 = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    const real lt = std::log(t[use[q]]);
    for (std::size_t r = 0; r < use.size(); ++r) {
      const real lx = std::log(t[use[r]]);
      const bool neighbour = r + 1 == q || r == q + 1 || r == q;
      if (!neighbour && std::abs(lx - lt) > half) continue;
      const real ly = std::log(msd[use[r]]);
      s1 += 1;
      sx += lx;
      sy += ly;
      sxx += lx * lx;
      sxy += lx * ly;
    }
    slope[q] = (s1 * sxy - sx * sy) / (s1 * sxx - sx * sx);
    f.local_slope[use[q]] = slope[q];
  }
  // Longest contiguous run with |s - 1| <= tolerance; ">=" lets a later equal run win.
  std::size_t best_lo = 0, best_hi = 0;
  real best_span = -1;
  for (std::size_t q = 0; q < use.size();) {
    if (std::abs(slope[q] - 1) > rule.slope_tolerance) {
      ++q;
      continue;
    }
    std::size_t e = q;
    while (e + 1 < use.size() && std::abs(slope[e + 1] - 1) <= rule.slope_tolerance) ++e;
    const real span = std::log(t[use[e]] / t[use[q]]);
    if (span >= best_span) {
      best_span = span;
      best_lo = q;
      best_hi = e;
    }
    q = e + 1;
  }
  if (best_span < 0) {
    f.reason = "no lag with local log-log slope within 1 +- slope_tolerance";
    return f;
  }
  f.points = best_hi - best_lo + 1;
  f.t_lo = t[use[best_lo]];
  f.t_hi = t[use[best_hi]];
  if (f.points < rule.min_points || f.t_hi / f.t_lo < rule.min_span) {
    f.reason = "longest range with slope within 1 +- slope_tolerance is too short (t_hi / t_lo = " +
               rheodem::detail::format_real(f.t_hi / f.t_lo) + ", " + std::to_string(f.points) + " lags)";
    return f;
  }
  const LinearFit line = detail::fit_msd_line(t, msd, f.t_lo, f.t_hi);
  f.diffusive = true;
  f.diffusion = {0.5 * line.slope.value, 0.5 * line.slope.error};
  f.fit_error = f.diffusion.error;
  f.intercept = line.intercept.value;
  return f;
}

// D along an axis from the thickness-averaged MSD, with the group error.
inline DiffusionFit fit_diffusion(const MsdResult& r, Axis axis = Axis::z, const DiffusionRule& rule = {}) {
  DiffusionFit f = fit_diffusion(r.t, r.total.along(axis), rule, r.run_length());
  if (!f.diffusive || r.groups.size() < 2) return f;
  std::vector<real> d;
  for (const MsdCurve& g : r.groups) {
    const auto& m = g.along(axis);
    std::size_t n = 0;
    for (std::size_t k = 0; k < r.t.size(); ++k) n += r.t[k] >= f.t_lo && r.t[k] <= f.t_hi && std::isfinite(m[k]) && m[k] > 0;
    if (n >= 3) d.push_back(0.5 * detail::fit_msd_line(r.t, m, f.t_lo, f.t_hi).slope.value);
  }
  if (d.size() < 2) return f;
  real mean = 0, var = 0;
  for (real v : d) mean += v / static_cast<real>(d.size());
  for (real v : d) var += (v - mean) * (v - mean) / static_cast<real>(d.size() - 1);
  f.group_error = std::sqrt(var / static_cast<real>(d.size()));
  f.diffusion.error = f.group_error;
  return f;
}

// D along an axis per starting slab (the rule applied to each slab's MSD; least-squares errors).
inline std::vector<DiffusionFit> fit_diffusion_per_slab(const MsdResult& r, Axis axis = Axis::z,
                                                        const DiffusionRule& rule = {}) {
  std::vector<DiffusionFit> out;
  for (const MsdCurve& s : r.slabs) out.push_back(fit_diffusion(r.t, s.along(axis), rule, r.run_length()));
  return out;
}

}  // namespace rheodem::analysis
