#pragma once
// A small, self-contained description of a contact scenario that can be run both in LIGGGHTS
// (through liggghts_runner.hpp) and in rheodem, so the two traces can be compared step by step.
// SI units throughout. Plain std types only: this header does not depend on rheodem.
#include <array>
#include <string>
#include <vector>

namespace rheodem_test {

struct ScenarioGrain {
  int id = 1;                        // LIGGGHTS atom id (1-based, unique)
  int type = 1;                      // material type (1-based)
  double radius = 0.5e-3;            // m
  double density = 2500.0;           // kg/m^3
  std::array<double, 3> x{};         // m
  std::array<double, 3> v{};         // m/s
  std::array<double, 3> omega{};     // rad/s
  bool frozen = false;               // glued grain: `fix freeze` group in LIGGGHTS, never integrated
};

struct ScenarioWall {                // optional flat wall z = z0 with normal +z (fix wall/gran zplane)
  bool enabled = false;
  double z0 = 0.0;
  int type = 1;                      // material type of the wall
};

struct Scenario {
  std::string name = "scenario";
  std::string normal_model = "hertz";       // "hertz" | "hooke"
  std::string tangential_model = "history"; // "no_history" | "history"
  std::string rolling_model = "off";        // "off" | "cdt" | "epsd"
  int ntypes = 1;
  std::vector<double> youngs_modulus;       // per type, Pa
  std::vector<double> poisson_ratio;        // per type
  std::vector<double> restitution;          // ntypes x ntypes, row-major
  std::vector<double> friction;             // ntypes x ntypes (coefficientFriction)
  std::vector<double> rolling_friction;     // ntypes x ntypes (coefficientRollingFriction)
  std::vector<double> rolling_viscous_damping; // ntypes x ntypes (epsd only)
  double characteristic_velocity = 1.0;     // m/s, hooke only
  std::array<double, 3> gravity{0.0, 0.0, 0.0}; // m/s^2 (vector)
  std::array<double, 3> box_lo{-0.01, -0.01, -0.01};
  std::array<double, 3> box_hi{0.01, 0.01, 0.01};
  std::array<bool, 3> periodic{true, true, false};
  double dt = 1e-6;                          // s
  int nsteps = 1000;
  double skin = 0.2e-3;                      // m (neighbor ... bin)
  ScenarioWall wall;
  std::vector<ScenarioGrain> grains;
};

// One dumped row: values at the end of a step (LIGGGHTS `dump custom ... id x y z vx vy vz fx fy fz
// omegax omegay omegaz tqx tqy tqz`). step 0 is the state after `run 0` (setup forces).
struct TraceRow {
  long step = 0;
  int id = 0;
  std::array<double, 3> x{}, v{}, f{}, omega{}, torque{};
};

}  // namespace rheodem_test
