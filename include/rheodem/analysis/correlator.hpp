#pragma once
// MultipleTauCorrelator: on-line time autocorrelation of a per-grain scalar (the normal velocity
// w of the paper, Fig. S3b), averaged over grains and time origins, with bounded memory.
//
//   C(t) = [<w(t0) w(t0 + t)> - <w(t0)><w(t0 + t)>] / [<w^2> - <w>^2]
//
// <.> averages over grains and origins t0; the means are taken per lag so a drift in the mean
// (or a non-zero mean) does not leak into C. C(0) = 1.
//
// Multiple-tau scheme (Ramirez, Sinha, Hadjiconstantinou, Manke, J. Chem. Phys. 133, 154103
// (2010)); with p = buffer, m = block, L = levels:
//   level 0 keeps the last p raw samples (spacing dt); level l keeps the last p averages of m^l
//   consecutive samples (spacing m^l dt), each built from m values of level l-1.
//   Lags: level 0 gives 0 .. p-1 samples; level l >= 1 gives j m^l for j = p/m .. p-1, so the
//   lags cover [0, (p-1) m^(L-1)] samples with p(1 - 1/m) points per level, evenly in log t.
// The block average at level l smooths C over m^l dt, i.e. over at most m/p of the lag; for an
// exponential decay with p = 16, m = 2 the relative bias, (m^l dt / tau)^2 / 12, is below
// 0.2 % at t <= tau and about 3 % at t = 5 tau, ample for the exponential fit and the Kubo integral (kubo.hpp).
//
// MEMORY BOUND: per grain L (p + 1) reals (the buffers and one running block sum per level),
// i.e. 8 L (p + 1) bytes, twice that with per-slab binning (the grain height is kept alike);
// defaults p = 16, L = 12: 1632 bytes per grain (41 MB for 25 000 grains), lags up to
// 15 * 2^11 = 30 720 samples. Nothing grows with the number of samples. The accumulators are
// 4 reals per lag per bin (bins = groups + slabs), independent of the number of grains.
//
// Statistical errors: grains are dealt into `groups` groups (grain index mod groups) whose
// correlations are kept apart; the spread of a quantity over groups / sqrt(groups) is its error.
// Sampling must be uniform in time (one add() per dt) and in the same grain order every time.
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "rheodem/core/config.hpp"
#include "rheodem/core/error.hpp"
#include "rheodem/io/checkpoint.hpp"

namespace rheodem::analysis {

struct MultipleTauParams {
  std::size_t buffer = 16;  // p: values kept per level; p / m lags per level must be >= 1
  std::size_t block = 2;    // m: values of level l merged into one value of level l + 1
  std::size_t levels = 12;  // L: longest lag (p - 1) m^(L-1) samples

  void validate() const {
    require_range("multiple-tau block m", static_cast<double>(block), 2, 64);
    require_range("multiple-tau buffer p", static_cast<double>(buffer), static_cast<double>(block), 4096);
    if (buffer % block != 0)
      throw ParameterError("multiple-tau buffer p", std::to_string(buffer), "a multiple of block m = " + std::to_string(block));
    require_range("multiple-tau levels L", static_cast<double>(levels), 1, 40);
    if (std::pow(static_cast<double>(block), static_cast<double>(levels - 1)) * buffer > 9e15)
      throw ParameterError("multiple-tau levels L", std::to_string(levels), "m^(L-1) p below 2^53");
  }
};

// Optional binning of grains by their height at the time origin (slab lo_k = z_lo + k width).
struct SlabBins {
  real z_lo = 0;
  real width = 0;        // 0: no slabs
  std::size_t count = 0;
  bool enabled() const { return width > 0 && count > 0; }
  // Slab of height z, or count (none) outside [z_lo, z_lo + count width).
  std::size_t index(real z) const {
    const real u = (z - z_lo) / width;
    return (u >= 0 && u < static_cast<real>(count)) ? static_cast<std::size_t>(u) : count;
  }
  std::vector<real> centres() const {
    std::vector<real> c(count);
    for (std::size_t k = 0; k < count; ++k) c[k] = z_lo + (static_cast<real>(k) + 0.5) * width;
    return c;
  }
};

// The lag table and ring-buffer arithmetic shared by every multiple-tau estimator (msd.hpp too).
class MultipleTauSchedule {
 public:
  explicit MultipleTauSchedule(const MultipleTauParams& p) : p_(p) {
    p_.validate();
    stride_.resize(p_.levels);
    first_lag_index_.resize(p_.levels);
    std::size_t s = 1, index = 0;
    for (std::size_t l = 0; l < p_.levels; ++l, s *= p_.block) {
      stride_[l] = s;
      first_lag_index_[l] = index;
      for (std::size_t j = first_distance(l); j < p_.buffer; ++j) lags_.push_back(j * s);
      index += p_.buffer - first_distance(l);
    }
  }
  const MultipleTauParams& params() const { return p_; }
  std::size_t levels() const { return p_.levels; }
  std::size_t buffer() const { return p_.buffer; }
  std::size_t block() const { return p_.block; }
  std::size_t stride(std::size_t level) const { return stride_[level]; }  // m^level samples
  // Smallest ring distance used at a level: coarser levels skip the lags finer ones cover.
  std::size_t first_distance(std::size_t level) const { return level == 0 ? 0 : p_.buffer / p_.block; }
  std::size_t lag_count() const { return lags_.size(); }
  const std::vector<std::size_t>& lags() const { return lags_; }  // increasing, in samples
  std::size_t lag_index(std::size_t level, std::size_t distance) const {
    return first_lag_index_[level] + distance - first_distance(level);
  }
  // Ring slot of the value `back` steps before the newest, when `count` values have arrived.
  std::size_t slot(std::size_t count, std::size_t back) const { return (count - 1 - back) % p_.buffer; }

 private:
  MultipleTauParams p_;
  std::vector<std::size_t> stride_, first_lag_index_, lags_;
};

// One correlation curve C(t) on the lags of the schedule.
struct CorrelationCurve {
  std::vector<real> c;           // normalised C(t); NaN where no pair was seen
  std::vector<real> covariance;  // <dw(0) dw(t)>, (unit of w)^2
  std::vector<real> pairs;       // (grain, origin) pairs averaged at each lag
  real variance = std::numeric_limits<real>::quiet_NaN();  // <w^2> - <w>^2
  real mean = std::numeric_limits<real>::quiet_NaN();      // <w>
};

struct CorrelationResult {
  std::vector<real> t;                  // lag times, s (t[0] = 0)
  CorrelationCurve total;               // all grains
  std::vector<CorrelationCurve> groups; // grain index mod groups: for error bars
  std::vector<CorrelationCurve> slabs;  // by the grain height at the origin (empty without slabs)
  std::vector<real> slab_z;             // slab centres, m
  real sample_dt = 0;
  std::size_t samples = 0, grains = 0;
};

class MultipleTauCorrelator {
 public:
  MultipleTauCorrelator(std::size_t grains, real sample_dt, const MultipleTauParams& params = {},
                        std::size_t groups = 8, const SlabBins& slabs = {})
      : sched_(params), n_(grains), dt_(sample_dt), groups_(std::min(groups, grains)), slabs_(slabs) {
    require_range("correlator grains", static_cast<double>(grains), 1, 1e9);
    require_positive("correlator sample dt", sample_dt, "s");
    require_range("correlator groups", static_cast<double>(groups), 1, 1e6);
    if ((slabs.width > 0) != (slabs.count > 0) || slabs.width < 0)
      throw ParameterError("correlator slabs", "width or count zero", "width > 0 and count > 0, or both 0");
    const std::size_t cells = sched_.levels() * sched_.buffer() * n_;
    value_.assign(cells, 0.0);
    block_sum_.assign(sched_.levels() * n_, 0.0);
    if (slabs_.enabled()) {
      z_.assign(cells, 0.0);
      z_block_sum_.assign(sched_.levels() * n_, 0.0);
    }
    count_.assign(sched_.levels(), 0);
    acc_.assign((groups_ + (slabs_.enabled() ? slabs_.count : 0)) * sched_.lag_count(), Acc{});
  }

  // One sample: w[i] for grain i (and its height z[i], needed only with slabs).
  void add(std::span<const real> w, std::span<const real> z = {}) {
    if (w.size() != n_) throw ParameterError("correlator sample size", std::to_string(w.size()), std::to_string(n_));
    if (slabs_.enabled() && z.size() != n_)
      throw ParameterError("correlator heights size", std::to_string(z.size()), std::to_string(n_) + " (slabs enabled)");
    push(0, w.data(), slabs_.enabled() ? z.data() : nullptr);
    ++samples_;
  }

  CorrelationResult result() const {
    CorrelationResult r;
    r.sample_dt = dt_;
    r.samples = samples_;
    r.grains = n_;
    for (std::size_t lag : sched_.lags()) r.t.push_back(static_cast<real>(lag) * dt_);
    std::vector<Acc> sum(sched_.lag_count());
    for (std::size_t g = 0; g < groups_; ++g) {
      r.groups.push_back(curve(&acc_[g * sched_.lag_count()]));
      for (std::size_t k = 0; k < sum.size(); ++k) sum[k] += acc_[g * sched_.lag_count() + k];
    }
    r.total = curve(sum.data());
    if (slabs_.enabled()) {
      r.slab_z = slabs_.centres();
      for (std::size_t s = 0; s < slabs_.count; ++s) r.slabs.push_back(curve(&acc_[(groups_ + s) * sched_.lag_count()]));
    }
    return r;
  }

  // Bytes held; constant after construction (the memory bound above, checked by the tests).
  std::size_t memory_bytes() const {
    return sizeof(real) * (value_.capacity() + block_sum_.capacity() + z_.capacity() + z_block_sum_.capacity()) +
           sizeof(Acc) * acc_.capacity() + sizeof(std::size_t) * count_.capacity();
  }
  static std::size_t bytes_per_grain(const MultipleTauParams& p, bool with_slabs) {
    return sizeof(real) * p.levels * (p.buffer + 1) * (with_slabs ? 2 : 1);
  }
  const MultipleTauSchedule& schedule() const { return sched_; }
  std::size_t samples() const { return samples_; }

  // Accumulated state for checkpoints; read_state expects an object built with the same
  // grain count and parameters.
  void write_state(io::ByteWriter& w) const {
    w.put_vector(value_);
    w.put_vector(block_sum_);
    w.put_vector(z_);
    w.put_vector(z_block_sum_);
    w.put_vector(count_);
    w.put_vector(acc_);
    w.put<std::uint64_t>(samples_);
  }
  void read_state(io::ByteReader& r) {
    r.get_vector_into(value_, "correlator value_");
    r.get_vector_into(block_sum_, "correlator block_sum_");
    r.get_vector_into(z_, "correlator z_");
    r.get_vector_into(z_block_sum_, "correlator z_block_sum_");
    r.get_vector_into(count_, "correlator count_");
    r.get_vector_into(acc_, "correlator acc_");
    samples_ = r.get<std::uint64_t>();
  }

 private:
  struct Acc {
    real w0wt = 0, w0 = 0, wt = 0, n = 0;
    Acc& operator+=(const Acc& o) {
      w0wt += o.w0wt;
      w0 += o.w0;
      wt += o.wt;
      n += o.n;
      return *this;
    }
  };

  real* level_values(std::size_t l, std::size_t slot) { return &value_[(l * sched_.buffer() + slot) * n_]; }
  real* level_z(std::size_t l, std::size_t slot) { return &z_[(l * sched_.buffer() + slot) * n_]; }

  // A new value of level l for every grain: store, correlate with the ring, feed level l + 1.
  void push(std::size_t l, const real* w, const real* z) {
    const std::size_t c = ++count_[l];
    const std::size_t slot_new = (c - 1) % sched_.buffer();
    std::copy(w, w + n_, level_values(l, slot_new));
    if (z) std::copy(z, z + n_, level_z(l, slot_new));
    const real* wn = level_values(l, slot_new);
    const std::size_t lags = sched_.lag_count();
    for (std::size_t j = sched_.first_distance(l); j < std::min(c, sched_.buffer()); ++j) {
      const std::size_t slot_o = sched_.slot(c, j);
      const real* wo = level_values(l, slot_o);
      const real* zo = z ? level_z(l, slot_o) : nullptr;
      const std::size_t k = sched_.lag_index(l, j);
      // Grain i belongs to group i mod groups; g follows it without a division per grain.
      for (std::size_t i = 0, g = 0; i < n_; ++i, g = (g + 1 == groups_ ? 0 : g + 1)) {
        Acc& a = acc_[g * lags + k];
        a.w0wt += wo[i] * wn[i];
        a.w0 += wo[i];
        a.wt += wn[i];
        a.n += 1;
        if (zo) {
          const std::size_t s = slabs_.index(zo[i]);
          if (s < slabs_.count) {
            Acc& b = acc_[(groups_ + s) * lags + k];
            b.w0wt += wo[i] * wn[i];
            b.w0 += wo[i];
            b.wt += wn[i];
            b.n += 1;
          }
        }
      }
    }
    if (l + 1 == sched_.levels()) return;
    // Block sum towards level l + 1; every m values, push their average.
    real* bs = &block_sum_[(l + 1) * n_];
    real* zs = z ? &z_block_sum_[(l + 1) * n_] : nullptr;
    for (std::size_t i = 0; i < n_; ++i) bs[i] += wn[i];
    if (zs) {
      const real* zn = level_z(l, slot_new);
      for (std::size_t i = 0; i < n_; ++i) zs[i] += zn[i];
    }
    if (c % sched_.block() != 0) return;
    const real inv_m = 1.0 / static_cast<real>(sched_.block());
    for (std::size_t i = 0; i < n_; ++i) bs[i] *= inv_m;
    if (zs)
      for (std::size_t i = 0; i < n_; ++i) zs[i] *= inv_m;
    push(l + 1, bs, zs);
    std::fill(bs, bs + n_, 0.0);
    if (zs) std::fill(zs, zs + n_, 0.0);
  }

  CorrelationCurve curve(const Acc* a) const {
    const real nan = std::numeric_limits<real>::quiet_NaN();
    CorrelationCurve c;
    const std::size_t lags = sched_.lag_count();
    c.c.assign(lags, nan);
    c.covariance.assign(lags, nan);
    c.pairs.assign(lags, 0.0);
    if (a[0].n > 0) {
      c.mean = a[0].w0 / a[0].n;
      c.variance = a[0].w0wt / a[0].n - c.mean * c.mean;
    }
    for (std::size_t k = 0; k < lags; ++k) {
      c.pairs[k] = a[k].n;
      if (a[k].n <= 0) continue;
      c.covariance[k] = a[k].w0wt / a[k].n - (a[k].w0 / a[k].n) * (a[k].wt / a[k].n);
      if (c.variance > 0) c.c[k] = c.covariance[k] / c.variance;
    }
    return c;
  }

  MultipleTauSchedule sched_;
  std::size_t n_;
  real dt_;
  std::size_t groups_;
  SlabBins slabs_;
  std::vector<real> value_, block_sum_, z_, z_block_sum_;  // [level][slot][grain], [level][grain]
  std::vector<std::size_t> count_;                         // values received per level
  std::vector<Acc> acc_;                                   // [bin][lag]
  std::size_t samples_ = 0;
};

}  // namespace rheodem::analysis
