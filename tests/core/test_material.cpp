// Material mixing and time-step limits against hand-computed values, and parameter validation
// that names the parameter and its allowed range.
#include <doctest/doctest.h>

#include <string>

#include "rheodem/rheodem.hpp"
#include "support/approx.hpp"

using namespace rheodem;
using rheodem_test::rel;

TEST_CASE("LIGGGHTS mixing: Y*, G*, beta") {
  const Material a{1e6, 0.3, 2500}, b{7e10, 0.25, 2500};
  // identical grains: Y* = Y / (2 (1 - nu^2)) = 1e6 / 1.82
  CHECK(y_eff(a, a) == rel(1e6 / 1.82, 1e-14));
  // G* = [2 (2 - nu)(1 + nu) / Y] ^-1 / 2 for identical grains = Y / (4 (2 - nu)(1 + nu)) = 1e6 / 8.84
  CHECK(g_eff(a, a) == rel(1e6 / 8.84, 1e-14));
  CHECK(y_eff(a, b) == rel(1.0 / (0.91 / 1e6 + 0.9375 / 7e10), 1e-14));
  // beta(0.5) = ln 0.5 / sqrt(ln^2 0.5 + pi^2) = -0.2154538 (computed independently with Python)
  CHECK(beta_from_restitution(0.5) == rel(-0.21545376, 1e-7));
  CHECK(beta_from_restitution(1.0) == 0.0);
}

TEST_CASE("time-step limits: Rayleigh and Hertz times of the paper's grains") {
  const Material glass{1e6, 0.3, 2500};
  const double R = 0.5e-3;
  // G = 1e6 / 2.6; T_R = pi R sqrt(rho / G) / (0.1631 * 0.3 + 0.8766)
  const double tr = M_PI * R * std::sqrt(2500 / (1e6 / 2.6)) / (0.1631 * 0.3 + 0.8766);
  CHECK(rayleigh_time(glass, R) == rel(tr, 1e-14));
  CHECK(tr == rel(1.368315e-4, 1e-6));  // 0.137 ms: dt = 1e-6 s is 0.7 % of it
  const double m = 4.0 / 3.0 * M_PI * R * R * R * 2500;
  CHECK(hertz_time(glass, R, 1.0) == rel(2.87 * std::pow(m * m / (R / 2 * std::pow(1e6 / 1.82, 2) * 1.0), 0.2), 1e-14));
}

TEST_CASE("bad material input names the parameter and the allowed range") {
  auto message_of = [](auto&& f) {
    try {
      f();
    } catch (const ParameterError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string m1 = message_of([] { MaterialTable(Material{}, PairProps{0.01, 0.5, 0.01, 0}); });
  CHECK(m1.find("restitution") != std::string::npos);
  CHECK(m1.find("(0.05, 1]") != std::string::npos);
  const std::string m2 = message_of([] { MaterialTable(Material{-1.0, 0.3, 2500}, PairProps{}); });
  CHECK(m2.find("youngs_modulus") != std::string::npos);
  const std::string m3 = message_of([] { MaterialTable(Material{1e6, 0.7, 2500}, PairProps{}); });
  CHECK(m3.find("poisson_ratio") != std::string::npos);
  CHECK(m3.find("[0, 0.5]") != std::string::npos);
  const std::string m4 = message_of([] {
    ParticleStore s;
    s.add({.radius = 0});
  });
  CHECK(m4.find("radius") != std::string::npos);
  // a box smaller than two interaction ranges cannot be periodic with a unique minimum image
  const std::string m5 = message_of([] {
    ParticleStore s;
    s.add({});
    presets::FrictionalHertz sim(std::move(s), MaterialTable(Material{}, PairProps{}),
                                 boundary::PeriodicXY(Vec3::Zero(), Vec3(1e-3, 1e-2, 0)), SimulatorOptions{});
  });
  CHECK(m5.find("box length x") != std::string::npos);
}
