// The main job end to end: a short real frictional flow (theta = 24 deg, H_i = 10 d, 8 d x 8 d
// base) reaches a steady state with dense-flow numbers, and bad input is refused before anything
// is written.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "support/run_command.hpp"

using namespace rheodem_test;
namespace fs = std::filesystem;

namespace {
std::string workdir() {
  const char* w = std::getenv("RHEODEM_TEST_WORKDIR");
  return std::string(w ? w : "/tmp/rheodem_test_work") + "/incline";
}
const std::string exe = RHEODEM_INCLINE_EXE;
}  // namespace

TEST_CASE("a short frictional flow at 24 deg is steady, dense, Bagnold-like, with mu = tan(theta)") {
  const std::string out = workdir() + "/flow24";
  fs::remove_all(out);
  const auto r = run_command(exe + " --lx 8 --ly 8 --H 10 --theta 24 --measure 0.5 --max-transient 6 --seed 3 --no-plots --quiet --out " + out);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string js = read_file(out + "/summary.json");
  CHECK(json_raw(js, {"protocol", "state"}) == "steady");
  const double phi = json_number(js, {"results", "phi_bulk"});
  CHECK(phi > 0.55);
  CHECK(phi < 0.62);
  // mu from the measured stresses (contacts + kinetic) must balance gravity: tan(theta) in the bulk
  const double mu = json_number(js, {"results", "mu_bulk"});
  CHECK(std::abs(mu - std::tan(24 * M_PI / 180)) < 0.03);
  // Bagnold profile: slab means over 100 samples carry ~1 % noise of the surface speed; a
  // residual above 3 % means the profile shape is wrong (plug flow, linear, or unsteady)
  CHECK(json_raw(js, {"results", "bagnold", "ok"}) == "true");
  CHECK(json_number(js, {"results", "bagnold", "relative_residual"}) < 0.03);
  const double h = json_number(js, {"results", "H_d"});
  CHECK(h > 9.0);
  CHECK(h < 13.0);
  for (const char* f : {"profiles.csv", "dump.lammpstrj", "timeseries.csv", "base.csv"}) CHECK(fs::exists(out + "/" + f));
  // the profiles CSV has a unit header and one row per slab
  const std::string csv = read_file(out + "/profiles.csv");
  CHECK(csv.find("z_m,phi,vx_m_per_s") != std::string::npos);
  CHECK(csv.find("P_hydrostatic_Pa") != std::string::npos);
}

TEST_CASE("bad flags and values give a clear error, exit code 2, and write nothing") {
  struct Case {
    std::string args, must_mention;
  };
  const Case cases[] = {
      {"--theta 95", "theta"},
      {"--theta abc", "--theta"},
      {"--restitution 0", "restitution"},
      {"--H -3", "H_i"},
      {"--lx 2", "lx"},
      {"--friction sticky", "--friction"},
      {"--friction frictionless --mu-s 0.5", "--mu-s"},
      {"--bogus 1", "--bogus"},
      {"--dt 1e-3", "Rayleigh"},  // above the stable limit: the message gives the computed limit
      {"--threads 0", "--threads"},
      {"--measure", "--measure"},  // missing value
  };
  for (const auto& c : cases) {
    const std::string out = workdir() + "/bad";
    fs::remove_all(out);
    const auto r = run_command(exe + " " + c.args + " --quiet --no-plots --out " + out);
    CAPTURE(c.args);
    CAPTURE(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find(c.must_mention) != std::string::npos);
    CHECK(r.output.find("allowed") != std::string::npos);
    CHECK_FALSE(fs::exists(out));
  }
}

TEST_CASE("an output directory holding results is not overwritten without --overwrite") {
  const std::string out = workdir() + "/keep";
  fs::create_directories(out);
  { std::ofstream(out + "/summary.json") << "{\"precious\": 1}\n"; }
  const auto r = run_command(exe + " --quiet --no-plots --out " + out);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("--overwrite") != std::string::npos);
  CHECK(read_file(out + "/summary.json") == "{\"precious\": 1}\n");
}

TEST_CASE("--help lists the flags with units") {
  const auto r = run_command(exe + " --help");
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("--theta DEG") != std::string::npos);
  CHECK(r.output.find("--restitution") != std::string::npos);
}
