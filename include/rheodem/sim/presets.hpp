#pragma once
// Named compositions. The paper's setups (Dumont et al.) use LIGGGHTS's models exactly: Hertz with
// tangential history and cdt rolling resistance for frictional grains, Hertz without friction for
// the frictionless ones. The consistent composition changes only what Chung & Ooi's impact tests
// show to be off (docs/contact-models.md): F_n clamped at zero with the damping recalibrated for
// it, the whole tangential force capped at mu_s F_n, lever arm R, Mindlin's incremental spring.
#include "rheodem/boundary/periodic_xy.hpp"
#include "rheodem/contact/friction/none.hpp"
#include "rheodem/contact/friction/rolling_cdt.hpp"
#include "rheodem/contact/friction/rolling_epsd.hpp"
#include "rheodem/contact/friction/sliding_capped.hpp"
#include "rheodem/contact/friction/sliding_history.hpp"
#include "rheodem/contact/friction/stack.hpp"
#include "rheodem/contact/normal/hertz.hpp"
#include "rheodem/contact/normal/hertz_clamped.hpp"
#include "rheodem/contact/normal/hooke.hpp"
#include "rheodem/sim/simulator.hpp"

namespace rheodem::presets {

using FrictionalFriction = contact::friction::Stack<contact::friction::SlidingHistory, contact::friction::RollingCdt>;
using FrictionalHertz = Simulator<contact::Hertz, FrictionalFriction, boundary::PeriodicXY>;
using FrictionlessHertz = Simulator<contact::Hertz, contact::friction::None, boundary::PeriodicXY>;
using LiggghtsHertz = FrictionalHertz;  // the LIGGGHTS-exact composition, by what it is

using ConsistentSliding = contact::friction::SlidingCapped<contact::LeverArm::radius,
                                                           contact::friction::TangentialSpring::incremental>;
using ConsistentFriction = contact::friction::Stack<ConsistentSliding, contact::friction::RollingCdt>;
using ConsistentHertz = Simulator<contact::HertzClamped, ConsistentFriction, boundary::PeriodicXY>;

}  // namespace rheodem::presets
