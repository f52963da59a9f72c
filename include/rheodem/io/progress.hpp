#pragma once
// A one-line progress bar on stderr: phase, simulated time, steps/s, particle-steps/s and ETA.
// Redraws at most every `min_interval` seconds; prints plain lines instead of '\r' redraws when
// stderr is not a terminal (logs stay readable). Quiet mode prints nothing.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

namespace rheodem::io {

class ProgressBar {
 public:
  explicit ProgressBar(bool quiet = false, double min_interval = 0.5)
      : quiet_(quiet), tty_(isatty(2) != 0), min_interval_(tty_ ? min_interval : 10.0) {}

  // Starts a phase of `total_steps` steps (0 = open-ended: no bar, no ETA); `already_done` steps
  // of it were done before (a restarted run): they count for the bar, not for the rates.
  void begin(const std::string& phase, std::uint64_t total_steps, std::size_t grains, std::uint64_t already_done = 0) {
    finish();
    phase_ = phase;
    total_ = total_steps;
    grains_ = grains;
    start_ = last_ = clock::now();
    done_ = first_ = already_done;
    active_ = true;
  }

  void update(std::uint64_t steps_done, double sim_time, const std::string& note = "") {
    done_ = steps_done;
    if (quiet_ || !active_) return;
    const auto now = clock::now();
    if (std::chrono::duration<double>(now - last_).count() < min_interval_) return;
    last_ = now;
    draw(sim_time, note, false);
  }

  void finish(double sim_time = -1, const std::string& note = "") {
    if (!active_) return;
    if (!quiet_) draw(sim_time, note, true);
    active_ = false;
  }

  double elapsed() const { return std::chrono::duration<double>(clock::now() - start_).count(); }

  static std::string format_duration(double s) {
    char buf[32];
    if (s < 0 || !std::isfinite(s)) return "--:--";
    const long t = static_cast<long>(s + 0.5);
    if (t >= 3600)
      std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
    else
      std::snprintf(buf, sizeof buf, "%02ld:%02ld", t / 60, t % 60);
    return buf;
  }

 private:
  using clock = std::chrono::steady_clock;
  void draw(double sim_time, const std::string& note, bool final) {
    const double el = elapsed();
    const double rate = el > 0 ? (done_ - first_) / el : 0;
    char line[256];
    std::string bar;
    if (total_ > 0) {
      const double f = std::min(1.0, static_cast<double>(done_) / total_);
      const int w = 24, fill = static_cast<int>(f * w);
      bar = "[" + std::string(fill, '#') + std::string(w - fill, '.') + "] ";
      char pct[16];
      std::snprintf(pct, sizeof pct, "%3.0f%% ", 100 * f);
      bar += pct;
    }
    const double eta = (total_ > 0 && rate > 0) ? (total_ - done_) / rate : -1;
    std::snprintf(line, sizeof line, "%-10s %st = %.4f s | %.0f steps/s | %.2e grain-steps/s | %s %s %s",
                  phase_.c_str(), bar.c_str(), sim_time, rate, rate * grains_, final ? "took" : "ETA",
                  format_duration(final ? el : eta).c_str(), note.c_str());
    if (tty_)
      std::fprintf(stderr, "\r\033[K%s%s", line, final ? "\n" : "");
    else
      std::fprintf(stderr, "%s\n", line);
    std::fflush(stderr);
  }
  bool quiet_, tty_;
  double min_interval_;
  std::string phase_;
  std::uint64_t total_ = 0, done_ = 0, first_ = 0;
  std::size_t grains_ = 0;
  clock::time_point start_, last_;
  bool active_ = false;
};

}  // namespace rheodem::io
