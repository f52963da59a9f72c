// plane_shear end to end: a short shear at imposed pressure gives a dense flow whose bulk stress
// balances the wall (sigma_zz = P, mu from the stresses = the wall's -F_x / F_z), with a velocity
// profile between the walls'; bad input is refused before anything is written.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "support/run_command.hpp"
#include "support/summary_json.hpp"

using namespace rheodem_test;
namespace fs = std::filesystem;

namespace {
std::string workdir() {
  const char* w = std::getenv("RHEODEM_TEST_WORKDIR");
  return std::string(w ? w : "/tmp/rheodem_test_work") + "/plane_shear";
}
const std::string exe = RHEODEM_PLANE_SHEAR_EXE;
}  // namespace

TEST_CASE("a short plane shear at imposed pressure: the bulk stress balances the wall") {
  const std::string out = workdir() + "/short";
  fs::remove_all(out);
  const std::string cmd = exe + " --lx 6 --ly 6 --H 8 --P 1000 --V 0.4 --transient-strain 5 --measure-strain 5 --quiet --out " + out;
  const auto r = run_command(cmd);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string js = read_file(out + "/summary.json");
  const double mu = json_number(js, {"results", "mu"}), wall_mu = json_number(js, {"results", "wall_mu"});
  CHECK(mu > 0.2);
  CHECK(std::abs(mu / wall_mu - 1) < 0.03);  // sigma_xz / sigma_zz is uniform: the wall's ratio
  CHECK(std::abs(json_number(js, {"results", "P_bulk_Pa"}) / 1000 - 1) < 0.03);
  CHECK(std::abs(json_number(js, {"results", "wall_force_over_PA"}) - 1) < 0.03);
  // error bars from 5 blocks of the measurement: positive, and small against the value
  const double mu_err = json_number(js, {"results", "mu_error"});
  CHECK(mu_err > 0);
  CHECK(mu_err < 0.2 * mu);
  CHECK(json_number(js, {"results", "phi_error"}) > 0);
  CHECK(json_number(js, {"results", "blocks", "count"}) == 5);
  const double phi = json_number(js, {"results", "phi"});
  CHECK(phi > 0.55);
  CHECK(phi < 0.65);
  // I = gammadot d sqrt(rho / P) with the bulk shear rate
  CHECK(std::abs(json_number(js, {"results", "I"}) / (json_number(js, {"results", "gammadot_per_s"}) * 1e-3 * std::sqrt(2.5)) - 1) < 0.05);
  const auto prof = read_csv(out + "/profiles.csv");
  const auto& vx = prof.at("vx_m_per_s");
  const auto& ph = prof.at("phi");
  for (std::size_t k = 0; k < vx.size(); ++k)
    if (ph[k] > 0.3) CHECK((vx[k] > 0 && vx[k] < 0.4));
  // a second run into the same directory is refused, and the results stay
  const auto again = run_command(cmd);
  CHECK(again.exit_code == 2);
  CHECK(again.output.find("--overwrite") != std::string::npos);
  CHECK(read_file(out + "/summary.json") == js);
  // the run's options, as plane_shear --config reads them back
  const std::string config = read_file(out + "/config.toml");
  CHECK(config.find("P = 1000") != std::string::npos);
  CHECK(config.find("measure-strain = 5") != std::string::npos);
}

TEST_CASE("plane_shear refuses bad input, naming the flag and its range, before writing anything") {
  const std::string out = workdir() + "/refused";
  fs::remove_all(out);
  for (const auto& [flags, expect] : std::vector<std::pair<std::string, std::string>>{
           {"--P 0", "--P = 0 Pa is out of range; allowed: (0, 1e+07] Pa"},
           {"--V 0", "--V"},
           {"--lx 2", "--lx"},
           {"--mu-s -1", "--mu-s"},
           {"--dt 1", "--dt"},
           {"--dt -1e-5", "--dt = -1e-05 s is out of range; allowed: [0, 1] s"},
           {"--samples 0", "--samples"},
           {"--transient-strain 0.5 --ramp-strain 1", "--ramp-strain = 1 is out of range; allowed: [0, 0.5] (at most --transient-strain)"},
           {"--blocks 1", "--blocks = 1 is out of range; allowed: [2, 100]"},
           {"--samples 3 --blocks 4", "--blocks = 4 is out of range; allowed: [2, 3]"},
           // steps beyond any machine (and an integer's count): refused, not run for ever
           {"--dt 1e-18", "--dt = 1e-18 s is out of range; allowed: >= "},
           {"--V 1e-12", "the time step set by --E = "},
           {"--P", "a value after --P"},
           {"--bogus 1", "'--bogus'"}}) {
    CAPTURE(flags);
    const auto r = run_command("timeout 20 " + exe + " --quiet --out " + out + " " + flags);
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find(expect) != std::string::npos);
    CHECK(!fs::exists(out));
  }
}

TEST_CASE("the top wall's velocity ramps up: a start at V at once drives wall grains into the layer") {
  // 10 d x 10 d, H = 12 d, V = 1.2 m/s, seed 1: started at V at once, a wall grain reaches an
  // overlap of 30 % of a radius within 60 steps of the start of the shear (exit 3); ramped up
  // over the default strain of 1 the run finishes
  const std::string out = workdir() + "/ramp";
  fs::remove_all(out);
  const std::string cmd = exe + " --lx 10 --ly 10 --H 12 --V 1.2 --transient-strain 1.5 --measure-strain 0.5 --quiet --out " + out;
  const auto ramped = run_command(cmd);
  INFO(ramped.output);
  CHECK(ramped.exit_code == 0);
  CHECK(json_number(read_file(out + "/summary.json"), {"parameters", "ramp_strain"}) == 1);
  const auto at_once = run_command(cmd + " --overwrite --ramp-strain 0");
  INFO(at_once.output);
  CHECK(at_once.exit_code == 3);
  CHECK(at_once.output.find("overlap") != std::string::npos);
}

TEST_CASE("plane_shear stopped in each phase and restarted gives the uninterrupted run, bit for bit") {
  const std::string a = workdir() + "/whole", b = workdir() + "/restarted";
  fs::remove_all(a), fs::remove_all(b);
  const std::string opts = " --quiet --lx 6 --ly 6 --H 8 --V 0.4 --transient-strain 2 --measure-strain 2";
  REQUIRE(run_command(exe + opts + " --out " + a).exit_code == 0);
  // before the first step, in the compression, in the shear, in the measurement (steps 4000,
  // 9000, 12508 of 13815 in this build)
  auto r = run_command(exe + opts + " --out " + b + " --stop-at-step 0");
  INFO(r.output);
  REQUIRE(r.exit_code == 130);
  CHECK(!fs::exists(b + "/summary.json"));
  for (const char* at : {"3000", "9000", "12500"}) {
    CAPTURE(at);
    r = run_command(exe + " --quiet --restart " + b + "/checkpoint.ckpt --stop-at-step " + at);
    INFO(r.output);
    REQUIRE(r.exit_code == 130);
  }
  // only --quiet and --stop-at-step go with --restart; a corrupted checkpoint is refused
  r = run_command(exe + " --restart " + b + "/checkpoint.ckpt --V 0.5");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("--V") != std::string::npos);
  fs::copy_file(b + "/checkpoint.ckpt", b + "/copy.ckpt");
  {
    std::fstream f(b + "/copy.ckpt", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(200);
    f.put('\x5a');
  }
  r = run_command(exe + " --quiet --restart " + b + "/copy.ckpt");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("checksum") != std::string::npos);
  r = run_command(exe + " --quiet --restart " + b + "/checkpoint.ckpt");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(!fs::exists(b + "/checkpoint.ckpt"));  // a finished run removes it
  const std::string ja = read_file(a + "/summary.json"), jb = read_file(b + "/summary.json");
  CHECK(ja.substr(ja.find("\"results\""), ja.find("\"run\"") - ja.find("\"results\"")) ==
        jb.substr(jb.find("\"results\""), jb.find("\"run\"") - jb.find("\"results\"")));
  CHECK(json_number(ja, {"run", "steps"}) == json_number(jb, {"run", "steps"}));
  CHECK(read_file(a + "/profiles.csv") == read_file(b + "/profiles.csv"));
}
