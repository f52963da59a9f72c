// The steady-state detector on synthetic mean-velocity series with known behaviour, and the
// time-step guard.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "rheodem/setup/protocol.hpp"

using namespace rheodem;
using namespace rheodem::setup;

namespace {
// Feeds v(t) (and KE ~ v^2) sampled every 2 ms for `duration`; returns the detector.
template <class F>
SteadyStateDetector feed(F v_of_t, double duration, double noise = 0.0, std::uint64_t seed = 1) {
  ProtocolParams p;
  SteadyStateDetector det(p);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, 1);
  for (double t = 0; t < duration; t += 0.002) {
    const double v = v_of_t(t) * (1 + noise * g(rng));
    const auto st = det.add(t, v, 1e-7 * v * v);
    if (st == FlowState::steady || st == FlowState::arrested) break;
  }
  return det;
}
}  // namespace

TEST_CASE("a constant flow with fluctuations is steady after one stretch") {
  const auto det = feed([](double) { return 0.3; }, 5.0, 0.05);
  CHECK(det.state() == FlowState::steady);
  CHECK(det.steady_since() < 0.5);
}

TEST_CASE("a slow drift is not steady: 10 % per second (the flow that fooled a window-to-window test)") {
  const auto det = feed([](double t) { return 0.5 * (1 + 0.1 * t); }, 5.0, 0.01);
  CHECK(det.state() == FlowState::transient);
  CHECK(det.verdict_after_timeout() == FlowState::accelerating);
}

TEST_CASE("an intermittent creep near arrest is undetermined, not accelerating, whatever the phase at the timeout") {
  // <v_x> in bursts of +-50 % with a 0.9 s period (as a polydisperse frictionless layer at 9 deg,
  // 8 d thick, showed): over one 1 s stretch a burst can look like a growth beyond the tolerance.
  int accelerating = 0;
  for (int k = 0; k < 40; ++k) {
    const double duration = 6.0 + 0.025 * k;
    const auto det = feed([](double t) { return 0.01 * (1 + 0.5 * std::sin(2 * std::numbers::pi * t / 0.9)); }, duration);
    CHECK(det.state() != FlowState::steady);
    accelerating += det.verdict_after_timeout() == FlowState::accelerating;
  }
  CHECK(accelerating == 0);
}

TEST_CASE("a noisy but real acceleration is still called accelerating") {
  const auto det = feed([](double t) { return 0.2 * (1 + 0.05 * t * t); }, 6.0, 0.3);
  CHECK(det.verdict_after_timeout() == FlowState::accelerating);
}

TEST_CASE("an exponential approach becomes steady once the remaining drift is below tolerance") {
  // v = 0.5 (1 - 0.5 exp(-t / 1 s)): drift over a 1 s stretch falls below 2 % near t ~ 3.9 s
  const auto det = feed([](double t) { return 0.5 * (1 - 0.5 * std::exp(-t)); }, 20.0, 0.005);
  CHECK(det.state() == FlowState::steady);
  CHECK(det.steady_since() > 2.0);
  CHECK(det.steady_since() < 5.0);
}

TEST_CASE("a decelerating flow is arrested") {
  const auto det = feed([](double t) { return std::max(0.0, 0.2 - 0.1 * t); }, 5.0);
  CHECK(det.state() == FlowState::arrested);
}

TEST_CASE("the time-step check: default 10 %, the guideline,, a warning above the 10 % guideline, a refusal above 20 %") {
  GrainParams g;
  const TimeStepLimit lim = time_step_limit(g, 2.0);
  const double t = std::min(lim.rayleigh, lim.hertz);
  CHECK(lim.guideline == doctest::Approx(0.1 * t).epsilon(1e-12).scale(0));
  CHECK(lim.refusal == doctest::Approx(0.2 * t).epsilon(1e-12).scale(0));
  CHECK(checked_time_step(g, 0.0, 2.0) == doctest::Approx(0.1 * t).epsilon(1e-12).scale(0));
  // at or below the guideline: no warning
  const TimeStep ok = check_time_step(g, lim.guideline, 2.0);
  CHECK(ok.dt == lim.guideline);
  CHECK_FALSE(ok.above_guideline);
  CHECK(ok.warning.empty());
  // the guideline as printed (6 digits, rounded up) and typed back as a --dt is the guideline
  const double typed = std::stod(rheodem::detail::format_real(lim.guideline * (1 + 4e-6)));
  CHECK_FALSE(check_time_step(g, typed, 2.0).above_guideline);
  // between guideline and refusal: accepted, with a warning giving dt and its % of T_R
  const TimeStep warned = check_time_step(g, 0.15 * t, 2.0);
  CHECK(warned.dt == 0.15 * t);
  CHECK(warned.above_guideline);
  CHECK(warned.percent_of_limiting_time == doctest::Approx(15.0).epsilon(1e-9));
  CHECK(warned.warning.find("15 %") != std::string::npos);
  CHECK(warned.warning.find(rheodem::detail::format_real(0.15 * t)) != std::string::npos);
  CHECK(warned.warning.find("Rayleigh time") != std::string::npos);
  // above the refusal limit: refused, with the limit in the message
  try {
    check_time_step(g, 1.01 * lim.refusal, 2.0);
    CHECK(false);
  } catch (const ParameterError& e) {
    CHECK(std::string(e.what()).find("Rayleigh time") != std::string::npos);
    CHECK(std::string(e.what()).find(rheodem::detail::format_real(lim.refusal)) != std::string::npos);
    CHECK(std::string(e.what()).find("dt") != std::string::npos);
  }
  CHECK_NOTHROW(check_time_step(g, lim.refusal, 2.0));
}
