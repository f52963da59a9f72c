// The main job end to end: a short real frictional flow (theta = 24 deg, H_i = 10 d, 8 d x 8 d
// base) reaches a steady state with dense-flow numbers, and bad input is refused before anything
// is written.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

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

TEST_CASE("a run stopped mid-measurement and restarted from its checkpoint, on 2 threads, gives identical outputs") {
  const std::string common =
      " --lx 6 --ly 6 --H 6 --tilt-duration 0.1 --max-transient 0.3 --measure 0.1 --dump-every 0.02 --no-plots --quiet";
  const std::string a = workdir() + "/straight", b = workdir() + "/restarted";
  fs::remove_all(a);
  fs::remove_all(b);
  REQUIRE(run_command(exe + common + " --out " + a).exit_code == 0);
  // stop inside the measurement phase (settle ~22k, tilt 14.6k, transient 43.9k steps)
  const auto stopped = run_command(exe + common + " --out " + b + " --stop-at-step 88000");
  CHECK(stopped.exit_code == 130);
  REQUIRE(fs::exists(b + "/checkpoint.ckpt"));
  CHECK(read_file(b + "/summary.json").find("\"interrupted\": true") != std::string::npos);
  // only run-independent flags may accompany --restart
  const auto refused = run_command(exe + " --restart " + b + "/checkpoint.ckpt --theta 30");
  CHECK(refused.exit_code == 2);
  CHECK(refused.output.find("--theta") != std::string::npos);
  // resumed on 2 threads: the forces are summed in the same order for any thread count
  const auto resumed = run_command(exe + " --restart " + b + "/checkpoint.ckpt --threads 2 --quiet --no-plots");
  INFO(resumed.output);
  REQUIRE(resumed.exit_code == 0);
  CHECK(read_file(a + "/profiles.csv") == read_file(b + "/profiles.csv"));
  CHECK(read_file(a + "/dump.lammpstrj") == read_file(b + "/dump.lammpstrj"));
  CHECK(read_file(a + "/timeseries.csv") == read_file(b + "/timeseries.csv"));
  CHECK(json_raw(read_file(a + "/summary.json"), {"results", "mu_bulk"}) ==
        json_raw(read_file(b + "/summary.json"), {"results", "mu_bulk"}));
  CHECK(json_raw(read_file(b + "/summary.json"), {"protocol", "sessions"}) == "2");
  CHECK_FALSE(fs::exists(b + "/checkpoint.ckpt"));  // a finished run removes its checkpoint
}

TEST_CASE("a corrupted or foreign checkpoint is refused with a clear error") {
  const std::string dir = workdir() + "/badckpt";
  fs::create_directories(dir);
  { std::ofstream(dir + "/junk.ckpt") << "this is not a checkpoint"; }
  const auto r = run_command(exe + " --restart " + dir + "/junk.ckpt --quiet");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("not a rheodem checkpoint") != std::string::npos);
  const auto missing = run_command(exe + " --restart " + dir + "/nothing.ckpt --quiet");
  CHECK(missing.exit_code == 2);
  CHECK(missing.output.find("cannot open") != std::string::npos);
}

TEST_CASE("a real flow: D_z from the MSD and from the Kubo integral of the w autocorrelation agree within 20 %") {
  const std::string out = workdir() + "/micro";
  fs::remove_all(out);
  const auto r = run_command(exe + " --lx 8 --ly 8 --H 8 --theta 24 --measure 2 --max-transient 5 --seed 5 --no-plots --quiet --out " + out);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string js = read_file(out + "/summary.json");
  INFO(js);
  REQUIRE(json_raw(js, {"microscopic", "D_z_msd_diffusive"}) == "true");
  const double d_msd = json_number(js, {"microscopic", "D_z_msd_m2_per_s"});
  const double d_kubo = json_number(js, {"microscopic", "D_z_kubo_m2_per_s"});
  CHECK(d_msd > 0);
  CHECK(std::abs(d_kubo / d_msd - 1) < 0.2);
  const double tau = json_number(js, {"microscopic", "tau_exp_s"});
  CHECK(tau > 0);
  CHECK(tau < 0.1);
  CHECK(json_number(js, {"microscopic", "lc_over_d"}) > 0);
  for (const char* f : {"msd.csv", "vacf.csv", "slabs_microscopic.csv"}) CHECK(fs::exists(out + "/" + f));
}
