#pragma once
// The time step of a setup against the limits of its grains' contacts (docs/timestep.md).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "rheodem/setup/grains.hpp"
#include "rheodem/sim/timestep.hpp"

namespace rheodem::setup {

// Time-step limits, as fractions of min(Rayleigh time, Hertz time at v_max) (sim/timestep.hpp):
//  * guideline, 10 %: LIGGGHTS's rule (its examples stay below it; `fix check/timestep/gran`
//    warns above it);
//  * refusal, 20 %: above it a head-on Hertz impact at the incline's speeds loses its
//    restitution by more than 5 % (e = 0.5; velocity Verlet goes unstable, e > 1, from about
//    70 %), measured by examples/timestep_scan (docs/timestep.md);
//  * recommended (the default), 10 %: the largest dt at which the incline's measured quantities
//    agree with 5 % within their seed scatter (docs/timestep.md, the time-step study).
inline constexpr real time_step_guideline_fraction = 0.1;
inline constexpr real time_step_refusal_fraction = 0.2;

struct TimeStepLimit {
  real rayleigh, hertz;  // s, for the smallest grain
  real guideline;        // s: above it, a warning
  real refusal;          // s: above it, refused
  real recommended;      // s: the default
};
inline TimeStepLimit time_step_limit(const GrainParams& g, real v_max) {
  const real r_min = g.radius() * (1.0 - (g.gaussian ? 2.5 : 1.0) * g.polydispersity);
  const real tr = rayleigh_time(g.material(), r_min);
  const real th = hertz_time(g.material(), r_min, std::max(v_max, real(0.1)));
  const real t = std::min(tr, th);
  return {tr, th, time_step_guideline_fraction * t, time_step_refusal_fraction * t, time_step_guideline_fraction * t};
}

// A checked time step: the dt to use, and a warning (empty unless dt is above the guideline)
// for the caller to show.
struct TimeStep {
  real dt = 0;
  real percent_of_limiting_time = 0;  // dt as % of min(Rayleigh, Hertz time)
  bool above_guideline = false;
  std::string warning;
};
// Returns the recommended dt when requested <= 0; throws ParameterError above the refusal limit.
// A limit printed to 6 digits and typed back (rounded up by up to 5e-6) counts as the limit.
inline TimeStep check_time_step(const GrainParams& g, real requested, real v_max) {
  const TimeStepLimit t = time_step_limit(g, v_max);
  constexpr real typed = 1.0 + 1e-5;
  const real dt = requested <= 0 ? t.recommended : requested;
  const std::string times = "Rayleigh time " + detail::format_short(t.rayleigh) + " s, Hertz time " +
                            detail::format_short(t.hertz) + " s at v_max = " + detail::format_short(v_max) + " m/s";
  if (dt > t.refusal * typed)
    throw ParameterError("dt", detail::format_real(dt) + " s",
                         "(0, " + detail::format_real(t.refusal) + "] s = 20 % of min(" + times +
                             "); a collision is no longer resolved above it");
  TimeStep r;
  r.dt = dt;
  r.percent_of_limiting_time = 100 * dt / std::min(t.rayleigh, t.hertz);
  r.above_guideline = dt > t.guideline * typed;
  if (r.above_guideline)
    r.warning = "dt = " + detail::format_real(dt) + " s is " + detail::format_short(r.percent_of_limiting_time) +
                " % of min(" + times + "), above the 10 % guideline (up to 20 % is allowed): a damped collision's restitution " +
                "is off by up to about 5 % there (docs/timestep.md)";
  return r;
}
// The dt alone (callers that only take the default or a checked value, without showing warnings).
inline real checked_time_step(const GrainParams& g, real requested, real v_max) {
  return check_time_step(g, requested, v_max).dt;
}

}  // namespace rheodem::setup
