// Faults in a run stop it with a diagnostic naming the grain, the step and what to change.
#include <doctest/doctest.h>

#include <cstring>
#include <limits>
#include <string>

#include "rheodem/rheodem.hpp"

using namespace rheodem;

namespace {
std::string fault_of(auto&& f) {
  try {
    f();
  } catch (const SimulationFault& e) {
    return e.what();
  }
  return "no fault";
}
// which check stopped it, for a caller that acts on the kind (incline names --max-overlap)
int kind_of(auto&& f) {
  try {
    f();
  } catch (const SimulationFault& e) {
    return static_cast<int>(e.kind());
  }
  return -1;
}
boundary::PeriodicXY box() { return boundary::PeriodicXY(Vec3(-5e-3, -5e-3, 0), Vec3(5e-3, 5e-3, 0)); }
}  // namespace

TEST_CASE("an exploding overlap (time step far too large) is a fault that says to reduce dt") {
  ParticleStore s;
  s.add({.x = Vec3(-0.6e-3, 0, 0), .v = Vec3(5, 0, 0)});
  s.add({.x = Vec3(0.6e-3, 0, 0), .v = Vec3(-5, 0, 0)});
  presets::FrictionalHertz sim(std::move(s), MaterialTable(Material{}, PairProps{}), box(),
                               SimulatorOptions{.dt = 2e-5, .skin = 0.2e-3});
  presets::FrictionalHertz again = sim;
  const std::string msg = fault_of([&] { sim.run(100); });
  CHECK(msg.find("overlap of grains") != std::string::npos);
  CHECK(msg.find("reduce dt") != std::string::npos);
  CHECK(kind_of([&] { again.run(100); }) == static_cast<int>(SimulationFault::Kind::overlap));
  // a 2 m/s collision with a proper time step runs through (max overlap ~ 0.25 R for E = 1 MPa)
  ParticleStore s2;
  s2.add({.x = Vec3(-0.6e-3, 0, 0), .v = Vec3(1, 0, 0)});
  s2.add({.x = Vec3(0.6e-3, 0, 0), .v = Vec3(-1, 0, 0)});
  presets::FrictionalHertz ok(std::move(s2), MaterialTable(Material{}, PairProps{}), box(),
                              SimulatorOptions{.dt = 1e-6, .skin = 0.2e-3});
  CHECK(fault_of([&] { ok.run(2000); }) == "no fault");
}

TEST_CASE("a non-finite position is a fault naming the grain") {
  ParticleStore s;
  s.add({.x = Vec3(0, 0, 1e-3)});
  s.add({.x = Vec3(2e-3, 0, 1e-3)});
  presets::FrictionalHertz sim(std::move(s), MaterialTable(Material{}, PairProps{}), box(),
                               SimulatorOptions{.dt = 1e-6, .skin = 0.2e-3});
  sim.run(10);
  sim.particles().v[sim.index_of(1)][2] = std::numeric_limits<double>::quiet_NaN();
  presets::FrictionalHertz again = sim;
  const std::string msg = fault_of([&] { sim.run(10); });
  CHECK(msg.find("grain 1 has a non-finite position") != std::string::npos);
  CHECK(kind_of([&] { again.run(10); }) == static_cast<int>(SimulationFault::Kind::non_finite));
}

TEST_CASE("a grain shot through a flat wall is a fault") {
  ParticleStore s;
  s.add({.x = Vec3(0, 0, 0.6e-3), .v = Vec3(0, 0, -200.0)});
  auto b = box();
  b.add_wall({0.0, +1, 0});
  presets::FrictionalHertz sim(std::move(s), MaterialTable(Material{}, PairProps{}), b,
                               SimulatorOptions{.dt = 1e-5, .skin = 0.2e-3, .max_overlap_fraction = 1.0});
  presets::FrictionalHertz again = sim;
  const std::string msg = fault_of([&] { sim.run(10); });
  CHECK(msg.find("passed through wall 0 (its centre is") != std::string::npos);
  CHECK(kind_of([&] { again.run(10); }) == static_cast<int>(SimulationFault::Kind::through_wall));
}

TEST_CASE("with 2 threads a fault stops at the same step, with the same message and the same state, as with 1") {
  // overlap fault and wall fault; with several threads the last half kick runs in the force
  // region and must not be applied once a fault is found
  for (bool wall : {false, true}) {
    CAPTURE(wall);
    std::string msg[2];
    std::vector<Vec3> v[2], x[2];
    for (int threads : {1, 2}) {
      ParticleStore s;
      for (int k = 0; k < 8; ++k) s.add({.x = Vec3(-4e-3 + 1.05e-3 * k, 0, 1e-3), .v = Vec3(0, 0, 0)});
      s.add({.x = Vec3(-0.6e-3, 0, 2.05e-3), .v = wall ? Vec3(0, 0, 0) : Vec3(5, 0, 0)});
      s.add({.x = Vec3(0.6e-3, 0, 2.05e-3), .v = wall ? Vec3(0, 0, -200.0) : Vec3(-5, 0, 0)});
      auto b = box();
      if (wall) b.add_wall({0.0, +1, 0});
      presets::FrictionalHertz sim(std::move(s), MaterialTable(Material{}, PairProps{}), b,
                                   SimulatorOptions{.dt = 2e-5, .skin = 0.2e-3, .threads = threads,
                                                    .max_overlap_fraction = wall ? 1e9 : 0.3});
      msg[threads - 1] = fault_of([&] { sim.run(100); });
      v[threads - 1] = sim.particles().v;
      x[threads - 1] = sim.particles().x;
    }
    CHECK(msg[0] != "no fault");
    CHECK(msg[0] == msg[1]);
    CHECK(v[0] == v[1]);
    CHECK(x[0] == x[1]);
  }
}

TEST_CASE("with 2 threads a fault of the rebuild check stops before the forces, as with 1") {
  // With several threads the check runs at the start of the force region; a fault it finds
  // (a NaN, a grain moved absurdly far in one step) must end the step before any force or
  // contact history of it is computed, with the state and the message of one thread.
  for (int kind : {0, 1}) {
    CAPTURE(kind);
    std::string msg[2];
    std::vector<Vec3> x[2], v[2], f[2];
    for (int threads : {1, 2}) {
      ParticleStore s;
      for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b)
          for (int c = 0; c < 3; ++c)
            s.add({.x = Vec3(a - 1.5, b - 1.5, c + 0.5) * 0.99e-3, .v = Vec3(0.1 * (a - b), 0.05 * c, -0.1)});
      presets::FrictionalHertz sim(std::move(s), MaterialTable(Material{}, PairProps{0.5, 0.5, 0.01, 0}),
                                   boundary::PeriodicXY(Vec3(-2e-3, -2e-3, 0), Vec3(2e-3, 2e-3, 0)),
                                   SimulatorOptions{.dt = 1e-6, .skin = 0.2e-3, .threads = threads});
      sim.run(30);
      auto& p = sim.particles();
      if (kind == 0) p.v[sim.index_of(17)][2] = std::numeric_limits<double>::quiet_NaN();
      else p.v[sim.index_of(40)][0] = 1e5;  // 0.1 m in one step
      msg[threads - 1] = fault_of([&] { sim.run(5); });
      x[threads - 1] = p.x, v[threads - 1] = p.v, f[threads - 1] = p.force;
    }
    CHECK(msg[0].find(kind == 0 ? "non-finite position" : "the integration diverged") != std::string::npos);
    CHECK(msg[0] == msg[1]);
    auto same_bits = [](const std::vector<Vec3>& a, const std::vector<Vec3>& b) {  // (NaN != NaN)
      return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
    };
    CHECK(same_bits(x[0], x[1]));
    CHECK(same_bits(v[0], v[1]));
    CHECK(same_bits(f[0], f[1]));
  }
}

TEST_CASE("a fault's advice names its likely cause: the input placed overlapping, a non-finite input, or dt") {
  // grains placed overlapping by 60 % of a radius: the fault comes in setup(), before any step
  ParticleStore s;
  s.add({.x = Vec3(-0.2e-3, 0, 0)});
  s.add({.x = Vec3(0.2e-3, 0, 0)});
  presets::FrictionalHertz sim(std::move(s), MaterialTable(Material{}, PairProps{}), box(),
                               SimulatorOptions{.dt = 1e-6, .skin = 0.2e-3});
  const std::string placed = fault_of([&] { sim.run(1); });
  CHECK(placed.find("placed overlapping") != std::string::npos);
  CHECK(placed.find("reduce dt") == std::string::npos);
  // a NaN velocity set between steps
  ParticleStore s2;
  s2.add({.x = Vec3(0, 0, 1e-3)});
  presets::FrictionalHertz nan_sim(std::move(s2), MaterialTable(Material{}, PairProps{}), box(),
                                   SimulatorOptions{.dt = 1e-6, .skin = 0.2e-3});
  nan_sim.run(5);
  nan_sim.particles().v[0][0] = std::numeric_limits<double>::quiet_NaN();
  CHECK(fault_of([&] { nan_sim.run(5); }).find("non-finite input") != std::string::npos);
}

TEST_CASE("non-finite gravity, and a radius whose mass underflows, are refused") {
  auto b = box();
  CHECK_THROWS_AS(b.set_gravity(Vec3(0, 0, std::numeric_limits<double>::quiet_NaN())), ParameterError);
  CHECK_THROWS_AS(b.set_incline(9.81, std::numeric_limits<double>::quiet_NaN()), ParameterError);
  CHECK_THROWS_AS(b.set_incline(std::numeric_limits<double>::infinity(), 0.3), ParameterError);
  CHECK(b.gravity() == Vec3::Zero());  // a refused value changes nothing
  b.set_incline(9.81, 0.3);
  CHECK(b.gravity()[0] == doctest::Approx(9.81 * std::sin(0.3)));
  ParticleStore s;
  CHECK_THROWS_AS(s.add({.radius = 1e-110}), ParameterError);  // mass ~ 1e-327 kg: below the doubles
  CHECK(s.size() == 0);
  CHECK_NOTHROW(s.add({.radius = 1e-9}));
}

TEST_CASE("a state is saved only once set up: before it a checkpoint could not be read back") {
  ParticleStore s;
  s.add({.x = Vec3(0, 0, 1e-3)});
  presets::FrictionalHertz sim(std::move(s), MaterialTable(Material{}, PairProps{}), box(),
                               SimulatorOptions{.dt = 1e-6, .skin = 0.2e-3});
  io::ByteWriter w;
  CHECK_THROWS_AS(sim.write_state(w), std::logic_error);
  sim.setup();
  CHECK_NOTHROW(sim.write_state(w));
}
