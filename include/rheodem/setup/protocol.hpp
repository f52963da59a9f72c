#pragma once
// The tilt protocol of the paper and steady-state detection.
//   1. settle at theta = 0 (done by the caller);
//   2. tilt to `tilt_deg` (30 deg) for `tilt_duration` to start the flow;
//   3. hold `theta_deg` and average over windows of length `window`: the flow is *steady* when,
//      for `steady_windows` consecutive windows, both the mean velocity <v_x> and the kinetic
//      energy per grain change by less than `steady_tol` (relative) from one window to the next;
//      *arrested* when the mean velocity falls below `arrest_velocity`; *accelerating* when it has
//      not become steady after `max_transient` and the mean velocity grew over the last windows.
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
  real window = 0.1;          // s, averaging window of the steady-state test (~10 sqrt(d/g))
  real steady_tol = 0.02;     // relative change allowed between windows
  int steady_windows = 4;     // consecutive quiet windows
  real max_transient = 20.0;  // s after the tilt before giving up
  real arrest_velocity = 1e-3;  // m/s (1 % of sqrt(g d) for d = 1 mm)
  void validate() const {
    require_range("theta", theta_deg, 0.0, 90.0, false, true, "deg");
    require_range("tilt angle", tilt_deg, 0.0, 90.0, false, true, "deg");
    require_range("tilt duration", tilt_duration, 0.0, 1e4, false, false, "s");
    require_positive("window", window, "s");
    require_range("steady tolerance", steady_tol, 0.0, 1.0, true, false);
    require_range("steady windows", steady_windows, 1, 1000);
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
  void decide(real time) {
    const std::size_t n = windows_.size();
    if (n == 0) return;
    if (std::abs(windows_.back().v) < p_.arrest_velocity) {
      state_ = FlowState::arrested;
      return;
    }
    if (n < static_cast<std::size_t>(p_.steady_windows) + 1) return;
    bool quiet = true;
    for (std::size_t k = n - p_.steady_windows; k < n; ++k) {
      const auto& a = windows_[k - 1];
      const auto& b = windows_[k];
      quiet &= std::abs(b.v - a.v) <= p_.steady_tol * std::abs(b.v);
      quiet &= std::abs(b.e - a.e) <= 2.0 * p_.steady_tol * std::abs(b.e);  // KE ~ v^2: twice the tolerance
    }
    if (quiet && state_ != FlowState::steady) {
      state_ = FlowState::steady;
      steady_since_ = time - p_.steady_windows * p_.window;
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
  // After max_transient without a steady state: accelerating if the mean velocity grew by more
  // than the tolerance per window on average over the last steady_windows windows.
  FlowState verdict_after_timeout() const {
    if (state_ == FlowState::steady || state_ == FlowState::arrested) return state_;
    const std::size_t n = windows_.size();
    if (n < 2) return FlowState::undetermined;
    const std::size_t k = n - std::min<std::size_t>(n - 1, p_.steady_windows);
    const real growth = (windows_.back().v - windows_[k - 1].v) / std::abs(windows_.back().v) / (n - k);
    return growth > p_.steady_tol ? FlowState::accelerating : FlowState::undetermined;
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
