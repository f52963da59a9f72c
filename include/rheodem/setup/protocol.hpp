#pragma once
// The tilt protocol of the paper and steady-state detection.
//   1. settle at theta = 0 (done by the caller);
//   2. tilt to `tilt_deg` (30 deg) for `tilt_duration` to start the flow;
//   3. hold `theta_deg` and average <v_x> (mean velocity of the mobile grains) and the kinetic
//      energy per grain over windows of length `window`. The flow is *steady* when, over the last
//      `steady_windows` windows (a stretch of steady_windows x window seconds), the least-squares
//      linear trend of the window means changes <v_x> by less than `steady_tol` of its mean across
//      the whole stretch (and the kinetic energy by less than twice that), and no window deviates
//      from the trend line by more than 2 steady_tol: a slow drift is not a steady state.
//      *arrested* when a window's <v_x> falls below `arrest_velocity`; after `max_transient`
//      without a steady state, *accelerating* if, over the last two stretches, the trend of <v_x>
//      grew by more than steady_tol of its mean and by more than 3 times the largest deviation of
//      a window from that trend; else *undetermined* (e.g. an intermittent creep near arrest,
//      whose bursts can mimic a growth over one stretch).
#include <cmath>
#include <deque>
#include <numbers>
#include <string>

#include "rheodem/core/error.hpp"
#include "rheodem/io/checkpoint.hpp"
#include "rheodem/setup/incline.hpp"

namespace rheodem::setup {

enum class FlowState { transient, steady, arrested, accelerating, undetermined };
inline std::string to_string(FlowState s) {
  switch (s) {
    case FlowState::transient: return "transient";
    case FlowState::steady: return "steady";
    case FlowState::arrested: return "arrested";
    case FlowState::accelerating: return "accelerating";
    default: return "undetermined";
  }
}

struct ProtocolParams {
  real theta_deg = 24.0;      // held angle
  real tilt_deg = 30.0;       // start-up angle
  real tilt_duration = 0.3;   // s at tilt_deg
  real window = 0.2;          // s, averaging window of the steady-state test (~20 sqrt(d/g))
  real steady_tol = 0.02;     // relative drift allowed across the stretch of steady_windows windows
  int steady_windows = 5;     // windows in the stretch (1 s by default)
  real max_transient = 20.0;  // s after the tilt before giving up
  real arrest_velocity = 1e-3;  // m/s (1 % of sqrt(g d) for d = 1 mm)
  void validate() const {
    require_range("theta", theta_deg, 0.0, 90.0, false, true, "deg");
    require_range("tilt angle", tilt_deg, 0.0, 90.0, false, true, "deg");
    require_range("tilt duration", tilt_duration, 0.0, 1e4, false, false, "s");
    require_positive("window", window, "s");
    require_range("steady tolerance", steady_tol, 0.0, 1.0, true, false);
    require_range("steady windows", steady_windows, 3, 64);
    require_positive("max transient", max_transient, "s");
  }
};

// Tracks window averages and decides the state of the flow.
class SteadyStateDetector {
 public:
  explicit SteadyStateDetector(const ProtocolParams& p) : p_(p) {}

  // Feed one sample (mean v_x of the mobile grains, kinetic energy per grain); returns the state.
  FlowState add(real time, real mean_vx, real ke_per_grain) {
    if (window_start_ < 0) window_start_ = time;
    sum_v_ += mean_vx;
    sum_e_ += ke_per_grain;
    ++count_;
    if (time - window_start_ >= p_.window) {
      windows_.push_back({sum_v_ / count_, sum_e_ / count_});
      if (windows_.size() > 64) windows_.pop_front();
      sum_v_ = sum_e_ = 0;
      count_ = 0;
      window_start_ = time;
      decide(time);
    }
    return state_;
  }
  FlowState state() const { return state_; }

  void write_state(io::ByteWriter& w) const {
    w.put<std::uint64_t>(windows_.size());
    for (const auto& x : windows_) w.put(x.v), w.put(x.e);
    w.put(sum_v_), w.put(sum_e_), w.put(window_start_), w.put<std::uint64_t>(count_);
    w.put<std::int32_t>(static_cast<std::int32_t>(state_)), w.put(steady_since_);
  }
  void read_state(io::ByteReader& r) {
    const auto n = r.get<std::uint64_t>();
    if (n > 64) throw io::CheckpointError("checkpoint: steady-state detector holds too many windows");
    windows_.clear();
    for (std::uint64_t k = 0; k < n; ++k) {
      const real v = r.get<real>();
      windows_.push_back({v, r.get<real>()});
    }
    sum_v_ = r.get<real>(), sum_e_ = r.get<real>(), window_start_ = r.get<real>();
    count_ = r.get<std::uint64_t>();
    const auto st = r.get<std::int32_t>();
    if (st < 0 || st > static_cast<std::int32_t>(FlowState::undetermined))
      throw io::CheckpointError("checkpoint: unknown flow state");
    state_ = static_cast<FlowState>(st);
    steady_since_ = r.get<real>();
  }
  real steady_since() const { return steady_since_; }  // time the last quiet stretch began
  real last_window_velocity() const { return windows_.empty() ? 0 : windows_.back().v; }

 private:
  struct Window {
    real v, e;
  };
  // Linear trend of the last m windows of a series: the change across the stretch and the largest
  // deviation of a window from the trend line.
  struct Trend {
    real change, max_dev, mean;
  };
  Trend trend(std::size_t m, bool energy) const {
    const std::size_t n = windows_.size();
    real sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t k = 0; k < m; ++k) {
      const real x = static_cast<real>(k), y = energy ? windows_[n - m + k].e : windows_[n - m + k].v;
      sx += x, sy += y, sxx += x * x, sxy += x * y;
    }
    const real mm = static_cast<real>(m);
    const real slope = (mm * sxy - sx * sy) / (mm * sxx - sx * sx);
    const real mean = sy / mm, x_mean = sx / mm;
    real dev = 0;
    for (std::size_t k = 0; k < m; ++k) {
      const real y = energy ? windows_[n - m + k].e : windows_[n - m + k].v;
      dev = std::max(dev, std::abs(y - (mean + slope * (static_cast<real>(k) - x_mean))));
    }
    return {slope * (mm - 1), dev, mean};
  }
  void decide(real time) {
    const std::size_t n = windows_.size();
    if (n == 0) return;
    if (std::abs(windows_.back().v) < p_.arrest_velocity) {
      state_ = FlowState::arrested;
      return;
    }
    const auto m = static_cast<std::size_t>(p_.steady_windows);
    if (n < m) return;
    const Trend tv = trend(m, false), te = trend(m, true);
    const real v = std::abs(tv.mean), e = std::abs(te.mean);
    const bool quiet = std::abs(tv.change) <= p_.steady_tol * v && tv.max_dev <= 2 * p_.steady_tol * v &&
                       std::abs(te.change) <= 2 * p_.steady_tol * e && te.max_dev <= 4 * p_.steady_tol * e;
    if (quiet && state_ != FlowState::steady) {
      state_ = FlowState::steady;
      steady_since_ = time - static_cast<real>(m) * p_.window;
    } else if (!quiet) {
      state_ = FlowState::transient;
    }
  }
  ProtocolParams p_;
  std::deque<Window> windows_;
  real sum_v_ = 0, sum_e_ = 0, window_start_ = -1;
  std::size_t count_ = 0;
  FlowState state_ = FlowState::transient;
  real steady_since_ = -1;

 public:
  // After max_transient without a steady state: accelerating if <v_x> grew, over the last two
  // stretches, by more than the tolerance and clearly more than the window-to-window scatter
  // (a 2 s stretch averages bursts of about a second out; measured near arrest, see
  // docs/reproduction.md).
  FlowState verdict_after_timeout() const {
    if (state_ == FlowState::steady || state_ == FlowState::arrested) return state_;
    const auto m = std::min<std::size_t>(windows_.size(), 2 * static_cast<std::size_t>(p_.steady_windows));
    if (m < 3) return FlowState::undetermined;
    const Trend tv = trend(m, false);
    const bool grew = tv.change > p_.steady_tol * std::abs(tv.mean) && tv.change > 3 * tv.max_dev;
    return grew ? FlowState::accelerating : FlowState::undetermined;
  }
};

// Mean x velocity and kinetic energy per grain of the mobile grains.
template <class Sim>
std::pair<real, real> flow_observables(const Sim& sim) {
  const auto& p = sim.particles();
  const std::size_t n = p.n_mobile();
  real vx = 0;
  for (std::size_t i = 0; i < n; ++i) vx += p.v[i][0];
  return {n ? vx / n : 0, n ? sim.kinetic_energy() / n : 0};
}

inline real deg2rad(real deg) { return deg * std::numbers::pi / 180.0; }

}  // namespace rheodem::setup
