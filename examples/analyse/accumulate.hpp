#pragma once
// The sums over the frames of a dump series: depth profiles (every grain, glued ones too, as the
// incline bins them), the same profiles per run of frames for the block error bars, and the MSD
// and w autocorrelation of the flowing grains followed by id. Whatever a frame cannot give is
// recorded as a reason, not filled with a made-up number.
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "contacts.hpp"
#include "frames.hpp"
#include "rheodem/analysis/block_average.hpp"
#include "rheodem/analysis/correlator.hpp"
#include "rheodem/analysis/msd.hpp"
#include "rheodem/analysis/profile_binning.hpp"

namespace analyse {

using rheodem::analysis::ProfileBinner;

class Accumulator {
 public:
  // contacts: the pair dumps, or nullptr
  Accumulator(const Options& o, const Layout& l, ContactSource* contacts) : o_(o), l_(l), contacts_(contacts) {}

  void add(const DumpFrame& f, const std::string& where) {
    const Grains g = grains_of(f, l_, o_, where);
    if (frames_ == 0) first_frame(f, g);
    else check_box(f, where);
    const std::vector<Vec3> x = heights(g);
    const auto c = contacts_ ? contacts_->at(f.timestep, g.id, f.lo, f.hi, f.periodic) : std::nullopt;
    ProfileBinner<>& chunk = next_chunk();
    if (c) {
      binner_->add_sample(x, g.v, g.radius, g.mass, *c);
      chunk.add_sample(x, g.v, g.radius, g.mass, *c);
    } else {
      binner_->add_sample(x, g.v, g.radius, g.mass);  // in the incline's order of sums
      chunk.add_sample(x, g.v, g.radius, g.mass);
    }
    micro(f, g, where);
    times_.push_back(time_of(f));
    ++frames_;
  }

  std::size_t frames() const { return frames_; }
  const ProfileBinner<>& binner() const { return *binner_; }
  double d() const { return d_; }
  double z_base() const { return z_base_; }
  const std::string& base_source() const { return base_source_; }
  std::size_t mobile() const { return flowing_; }  // grains of the first frame that are not glued
  std::size_t glued() const { return glued_; }
  double lx() const { return lx_; }
  double ly() const { return ly_; }
  const std::vector<double>& times() const { return times_; }
  // The frames split into `blocks` runs of frames (as the incline splits its samples), each
  // summed into one binner; empty with fewer frames than blocks.
  std::vector<ProfileBinner<>> blocks(std::size_t blocks) const {
    std::vector<ProfileBinner<>> out;
    if (frames_ < blocks) return out;
    out.assign(blocks, empty_);
    for (std::size_t c = 0; c < chunks_.size(); ++c)
      out[rheodem::analysis::block_index(c * per_chunk_, frames_, blocks)].merge(chunks_[c]);
    return out;
  }
  // The microscopic sums, or the reason they are missing.
  bool have_micro() const { return micro_reason_.empty() && msd_.has_value(); }
  std::string micro_reason() const {
    if (!micro_reason_.empty()) return micro_reason_;
    if (!msd_) return std::to_string(frames_) + " frame(s): correlations need at least two frames evenly spaced in time";
    return "";
  }
  rheodem::analysis::MsdResult msd() const { return msd_->result(); }
  rheodem::analysis::CorrelationResult vacf() const { return vacf_->result(); }
  double interval() const { return interval_; }

 private:
  static constexpr std::size_t kMaxChunks = 256;  // bounded memory for any number of frames

  static std::vector<Vec3> heights(const Grains& g) {
    std::vector<Vec3> x(g.z.size());
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = Vec3(0, 0, g.z[i]);  // the profiles need z alone
    return x;
  }
  double time_of(const DumpFrame& f) const {
    if (std::isfinite(f.time)) return f.time;
    if (o_.dt) return static_cast<double>(f.timestep) * *o_.dt;
    return NAN;
  }

  void first_frame(const DumpFrame& f, const Grains& g) {
    lx_ = f.hi[0] - f.lo[0], ly_ = f.hi[1] - f.lo[1];
    double sum_d = 0, top = 0;
    std::size_t n_flow = 0;
    for (std::size_t i = 0; i < g.z.size(); ++i) {
      if (g.glued[i]) {
        top += g.z[i] + g.radius[i];
        ++glued_;
      } else {
        sum_d += 2 * g.radius[i];
        ++n_flow;
      }
    }
    if (n_flow == 0) throw DumpError("the first frame has no flowing grains (all are glued, or the frame is empty)");
    flowing_ = n_flow;
    d_ = o_.diameter ? *o_.diameter : sum_d / static_cast<double>(n_flow);
    if (o_.z_base) {
      z_base_ = *o_.z_base, base_source_ = "--z-base";
    } else if (glued_ > 0) {
      z_base_ = top / static_cast<double>(glued_);
      base_source_ = "mean top of the glued grains (" + std::string(l_.glued_by_type ? "--glued-type" : "mobile column") + ")";
    } else {
      z_base_ = f.lo[2];
      base_source_ = "bottom of the box (no glued grains: give --glued-type or --z-base)";
    }
    if (!(f.hi[2] > f.lo[2])) throw DumpError("the box has no height along z");
    binner_.emplace(rheodem::analysis::ProfileParams{.z_lo = f.lo[2], .z_hi = f.hi[2], .lx = lx_, .ly = ly_, .d = d_,
                                                     .width = o_.bin_width_d * d_, .z_base = z_base_});
    empty_ = *binner_;
    // the flowing grains, followed by id in the MSD and the w correlation
    if (!l_.id) {
      micro_reason_ = "the dump has no id column: grains cannot be followed from frame to frame";
    } else {
      for (std::size_t i = 0; i < g.id.size(); ++i)
        if (!g.glued[i]) mobile_ids_.push_back(g.id[i]);
      std::sort(mobile_ids_.begin(), mobile_ids_.end());
      if (std::adjacent_find(mobile_ids_.begin(), mobile_ids_.end()) != mobile_ids_.end())
        micro_reason_ = "the first frame names an id twice: grains cannot be followed";
    }
    if (micro_reason_.empty() && !l_.unwrapped[2])
      micro_reason_ = "no unwrapped z (zu, or z with iz, or z in a box not periodic along z)";
  }

  void check_box(const DumpFrame& f, const std::string& where) const {
    const double tol = 1e-9 * std::max(lx_, ly_);
    if (std::abs(f.hi[0] - f.lo[0] - lx_) > tol || std::abs(f.hi[1] - f.lo[1] - ly_) > tol)
      throw DumpError(where + ": the box's x or y length differs from the first frame's; the profiles need one box");
  }

  // The chunk this frame goes to; at kMaxChunks, pairs of chunks become one (twice the frames each).
  ProfileBinner<>& next_chunk() {
    if (!chunks_.empty() && in_last_ < per_chunk_) {
      ++in_last_;
      return chunks_.back();
    }
    if (chunks_.size() == kMaxChunks) {
      std::vector<ProfileBinner<>> merged;
      for (std::size_t c = 0; c + 1 < chunks_.size(); c += 2) {
        merged.push_back(chunks_[c]);
        merged.back().merge(chunks_[c + 1]);
      }
      chunks_ = std::move(merged);
      per_chunk_ *= 2;
    }
    chunks_.push_back(empty_);
    in_last_ = 1;
    return chunks_.back();
  }

  void micro(const DumpFrame& f, const Grains& g, const std::string& where) {
    if (!micro_reason_.empty()) return;
    const double t = time_of(f);
    if (!std::isfinite(t)) {
      micro_reason_ = "frame times unknown: the dump has no ITEM: TIME; give --dt (s per timestep)";
      return;
    }
    // rows of the flowing grains in id order
    std::map<std::uint64_t, std::size_t> row;
    for (std::size_t i = 0; i < g.id.size(); ++i) row.emplace(g.id[i], i);
    std::vector<Vec3> x(mobile_ids_.size());
    std::vector<double> w(mobile_ids_.size()), z(mobile_ids_.size());
    for (std::size_t k = 0; k < mobile_ids_.size(); ++k) {
      const auto it = row.find(mobile_ids_[k]);
      if (it == row.end()) {
        micro_reason_ = where + " lacks grain id " + std::to_string(mobile_ids_[k]) + " of the first frame";
        return;
      }
      x[k] = g.x[it->second];
      w[k] = l_.velocity ? g.v[it->second][2] : NAN;
      z[k] = g.z[it->second];
    }
    if (frames_ == 0) {
      first_t_ = t, first_x_ = std::move(x), first_w_ = std::move(w), first_z_ = std::move(z);
      return;
    }
    if (!msd_) {
      interval_ = t - first_t_;
      if (!(interval_ > 0)) {
        micro_reason_ = "the first two frames are not later in time one after the other";
        return;
      }
      const double top = binner_->params().z_hi;
      const rheodem::analysis::SlabBins slabs{z_base_, d_, static_cast<std::size_t>(std::max(1.0, std::ceil((top - z_base_) / d_)))};
      msd_.emplace(mobile_ids_.size(), interval_, rheodem::analysis::msd_default_params, 8, slabs);
      vacf_.emplace(mobile_ids_.size(), interval_, rheodem::analysis::MultipleTauParams{}, 8, slabs);
      msd_->add(first_x_);
      vacf_->add(first_w_, first_z_);
      last_t_ = first_t_;
    }
    const double dt = t - last_t_;
    if (std::abs(dt - interval_) > 1e-6 * interval_) {
      micro_reason_ = where + " is " + rheodem::detail::format_short(dt) + " s after the previous frame, the first two " +
                      rheodem::detail::format_short(interval_) + " s apart: correlations need evenly spaced frames";
      msd_.reset(), vacf_.reset();
      return;
    }
    last_t_ = t;
    msd_->add(x);
    vacf_->add(w, z);
  }

  const Options& o_;
  Layout l_;
  ContactSource* contacts_;
  std::size_t frames_ = 0, glued_ = 0, flowing_ = 0;
  double d_ = 0, z_base_ = 0, lx_ = 0, ly_ = 0;
  std::string base_source_;
  std::optional<ProfileBinner<>> binner_;
  ProfileBinner<> empty_{rheodem::analysis::ProfileParams{.z_lo = 0, .z_hi = 1, .lx = 1, .ly = 1, .d = 1, .width = 1, .z_base = 0}};  // (replaced at the first frame)
  std::vector<ProfileBinner<>> chunks_;
  std::size_t per_chunk_ = 1, in_last_ = 0;
  std::vector<double> times_;
  std::vector<std::uint64_t> mobile_ids_;
  std::string micro_reason_;
  double first_t_ = NAN, last_t_ = NAN, interval_ = NAN;
  std::vector<Vec3> first_x_;
  std::vector<double> first_w_, first_z_;
  std::optional<rheodem::analysis::MsdAccumulator> msd_;
  std::optional<rheodem::analysis::MultipleTauCorrelator> vacf_;
};

}  // namespace analyse
