#pragma once
// Continuation: a run that starts from the final state of a finished run (its DIR/state.ckpt,
// written with --keep-state) instead of a fresh fill, settling and start-up tilt. The paper's
// sweep runs each layer and grain family over many angles: starting each from the steady flow
// of the neighbouring angle makes the transient short. The state holds the grains, the glued
// base and the neighbour list, so the parent must be a run of the same grains and geometry.
#include <string>

#include "options.hpp"
#include "run_state.hpp"

namespace incline {

// Refuses a continuation whose flags would describe other grains or another geometry than the
// parent's state holds, naming the first flag that differs.
inline void check_continuation(const Options& parent, const Options& child, const std::string& file) {
  using rheodem::ParameterError;
  const auto& a = parent.grains;
  const auto& b = child.grains;
  auto same = [&](const char* flag, bool equal, const std::string& theirs, const std::string& ours) {
    if (!equal)
      throw ParameterError(flag, ours, theirs + ", as in " + file + " (a continued run takes its parent's grains and geometry)");
  };
  auto num = [](double x) { return rheodem::detail::format_real(x); };
  same("--friction", parent.friction == child.friction, parent.friction, child.friction);
  same("--contact", parent.contact == child.contact, parent.contact, child.contact);
  same("--E", a.youngs_modulus == b.youngs_modulus, num(a.youngs_modulus), num(b.youngs_modulus));
  same("--nu", a.poisson_ratio == b.poisson_ratio, num(a.poisson_ratio), num(b.poisson_ratio));
  same("--restitution", a.restitution == b.restitution, num(a.restitution), num(b.restitution));
  same("--diameter", a.diameter == b.diameter, num(a.diameter), num(b.diameter));
  same("--density", a.density == b.density, num(a.density), num(b.density));
  same("--mu-s", a.mu_s == b.mu_s, num(a.mu_s), num(b.mu_s));
  same("--mu-r", a.mu_r == b.mu_r, num(a.mu_r), num(b.mu_r));
  same("--polydispersity", a.polydispersity == b.polydispersity, num(a.polydispersity), num(b.polydispersity));
  same("--polydispersity-shape", a.gaussian == b.gaussian, a.gaussian ? "gaussian" : "uniform", b.gaussian ? "gaussian" : "uniform");
  same("--base-size", parent.base_size == child.base_size, num(parent.base_size), num(child.base_size));
  same("--lx", parent.geometry.lx_d == child.geometry.lx_d, num(parent.geometry.lx_d), num(child.geometry.lx_d));
  same("--ly", parent.geometry.ly_d == child.geometry.ly_d, num(parent.geometry.ly_d), num(child.geometry.ly_d));
  same("--H", parent.geometry.h_i_d == child.geometry.h_i_d, num(parent.geometry.h_i_d), num(child.geometry.h_i_d));
  same("--seed", parent.seed == child.seed, std::to_string(parent.seed), std::to_string(child.seed));
}

// The parent's state, loaded into sim and st, becomes the start of a new run at this run's angle:
// its transient starts now, and nothing of the parent's measurement is carried over.
template <class Sim>
void begin_continuation(const Options& o, Sim& sim, RunState& st, const std::string& parent) {
  st.phase = Phase::transient;
  st.phase_steps = 0;
  st.t_tilt_end = sim.time();  // the transient's start
  st.t_steady = -1, st.t_measure_start = -1;
  st.state = rheodem::setup::FlowState::transient;
  st.wall_before = 0;
  st.restarts = 0;
  st.timeseries.clear();
  st.dump_bytes = 0;
  st.structure = {};
  st.parent = parent;
  st.steps_before = sim.step_count();
  sim.boundary().set_incline(rheodem::setup::standard_gravity, rheodem::setup::deg2rad(o.protocol.theta_deg));
}

}  // namespace incline
