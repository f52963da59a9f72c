#pragma once
// Named compositions for the paper's setups (Dumont et al.): Hertz with tangential history and
// cdt rolling resistance for frictional grains; Hertz without friction for the frictionless ones.
#include "rheodem/boundary/periodic_xy.hpp"
#include "rheodem/contact/friction/none.hpp"
#include "rheodem/contact/friction/rolling_cdt.hpp"
#include "rheodem/contact/friction/rolling_epsd.hpp"
#include "rheodem/contact/friction/sliding_history.hpp"
#include "rheodem/contact/friction/stack.hpp"
#include "rheodem/contact/normal/hertz.hpp"
#include "rheodem/contact/normal/hooke.hpp"
#include "rheodem/sim/simulator.hpp"

namespace rheodem::presets {

using FrictionalFriction = contact::friction::Stack<contact::friction::SlidingHistory, contact::friction::RollingCdt>;
using FrictionalHertz = Simulator<contact::Hertz, FrictionalFriction, boundary::PeriodicXY>;
using FrictionlessHertz = Simulator<contact::Hertz, contact::friction::None, boundary::PeriodicXY>;

}  // namespace rheodem::presets
