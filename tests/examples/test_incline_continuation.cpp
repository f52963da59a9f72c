// Continuation: a finished run keeps its state (--keep-state), and a run started from it at
// another angle (--continue-from) skips the fill, settling and start-up tilt, records its parent,
// restarts bit-identically, and is refused when its flags describe other grains or geometry.
#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "support/run_command.hpp"
#include "support/summary_json.hpp"

using namespace rheodem_test;
namespace fs = std::filesystem;

namespace {
std::string workdir() {
  const char* w = std::getenv("RHEODEM_TEST_WORKDIR");
  return std::string(w ? w : "/tmp/rheodem_test_work") + "/continuation";
}
const std::string exe = RHEODEM_INCLINE_EXE;
// the small flow of the incline tests (6 d x 6 d, H_i = 6 d): 0.3 s of transient at most, 0.1 s measured
const std::string common = " --lx 6 --ly 6 --H 6 --tilt-duration 0.1 --max-transient 0.3 --measure 0.1 --no-plots --quiet";

// The parent run, once per test binary: 24 deg, its state kept.
std::string parent_state() {
  static const std::string state = [] {
    const std::string p = workdir() + "/parent";
    fs::remove_all(p);
    const auto r = run_command(exe + common + " --keep-state --out " + p);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    return p + "/state.ckpt";
  }();
  return state;
}
long long steps_of(const std::string& dir) { return std::stoll(json_raw(read_file(dir + "/summary.json"), {"performance", "steps"})); }
}  // namespace

TEST_CASE("a run continued from a finished run's state starts at the transient of its own angle") {
  const std::string state = parent_state();
  const std::string p = fs::path(state).parent_path().string(), c = workdir() + "/child";
  CHECK(fs::exists(state));
  CHECK_FALSE(fs::exists(p + "/checkpoint.ckpt"));  // kept as state.ckpt, not as a checkpoint to resume
  fs::remove_all(c);
  const auto r = run_command(exe + common + " --theta 26 --continue-from " + state + " --out " + c);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string js = read_file(c + "/summary.json");
  CHECK(json_raw(js, {"protocol", "continued_from"}) == fs::absolute(state).lexically_normal().string());
  CHECK(json_raw(read_file(p + "/summary.json"), {"protocol", "continued_from"}) == "null");
  CHECK(json_number(js, {"parameters", "theta_deg"}) == 26);
  // no fill, settling or tilt: at most the transient and the measurement, in steps of dt
  const double dt = std::stod(json_raw(js, {"parameters", "dt_s"}));
  const long long most = static_cast<long long>(0.4 / dt) + 2;
  CHECK(steps_of(c) <= most);
  CHECK(steps_of(p) > most);  // (the parent did settle and tilt)
  // the child's time series starts in the transient at 26 deg, where the parent's ended
  std::istringstream ts(read_file(c + "/timeseries.csv"));
  std::string header, first;
  std::getline(ts, header);
  std::getline(ts, first);
  CHECK(first.find(",transient,26,") != std::string::npos);
  const double t0 = std::stod(first.substr(0, first.find(',')));
  CHECK(t0 > std::stod(json_raw(read_file(p + "/summary.json"), {"protocol", "end_s"})));
  // the same base under it
  CHECK(read_file(c + "/base.csv") == read_file(p + "/base.csv"));
}

TEST_CASE("a continued run stopped and restarted from its checkpoint gives identical outputs") {
  const std::string state = parent_state();
  const std::string a = workdir() + "/straight", b = workdir() + "/stopped";
  fs::remove_all(a);
  fs::remove_all(b);
  const std::string cont = common + " --theta 22 --continue-from " + state;
  REQUIRE(run_command(exe + cont + " --out " + a).exit_code == 0);
  // --stop-at-step counts the parent's steps too: stop 20000 steps into the child
  const long long stop = steps_of(fs::path(state).parent_path().string()) + 20000;
  CHECK(run_command(exe + cont + " --out " + b + " --stop-at-step " + std::to_string(stop)).exit_code == 130);
  const auto resumed = run_command(exe + " --restart " + b + "/checkpoint.ckpt --quiet --no-plots");
  INFO(resumed.output);
  REQUIRE(resumed.exit_code == 0);
  CHECK(read_file(a + "/profiles.csv") == read_file(b + "/profiles.csv"));
  CHECK(read_file(a + "/timeseries.csv") == read_file(b + "/timeseries.csv"));
  CHECK(json_raw(read_file(b + "/summary.json"), {"protocol", "continued_from"}) ==
        json_raw(read_file(a + "/summary.json"), {"protocol", "continued_from"}));
}

TEST_CASE("a continuation with other grains or geometry, or from an unfinished run, is refused before anything is written") {
  const std::string state = parent_state();
  struct Case {
    std::string flags, names;
  };
  const Case cases[] = {{" --lx 6 --H 8", "--H"},
                        {" --lx 8 --H 6", "--lx"},
                        {" --lx 6 --H 6 --friction frictionless", "--friction"},
                        {" --lx 6 --H 6 --contact consistent", "--contact"},
                        {" --lx 6 --H 6 --mu-s 0.4", "--mu-s"},
                        {" --lx 6 --H 6 --seed 2", "--seed"},
                        {" --lx 6 --H 6 --polydispersity 0.05", "--polydispersity"}};
  for (const auto& k : cases) {
    CAPTURE(k.flags);
    const std::string out = workdir() + "/refused";
    fs::remove_all(out);
    const auto r = run_command(exe + " --ly 6 --no-plots --quiet --theta 26" + k.flags + " --continue-from " +
                               state + " --out " + out);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find(k.names) != std::string::npos);
    CHECK(r.output.find(state) != std::string::npos);  // names the parent it compared with
    CHECK_FALSE(fs::exists(out));
  }
  // not both ways of starting at once
  const auto both = run_command(exe + " --continue-from " + state + " --restart " + state);
  CHECK(both.exit_code == 2);
  CHECK(both.output.find("--continue-from") != std::string::npos);
  // an unfinished run's checkpoint is continued with --restart, not started from
  const std::string u = workdir() + "/unfinished";
  fs::remove_all(u);
  CHECK(run_command(exe + common + " --out " + u + " --stop-at-step 30000").exit_code == 130);
  const auto unfinished = run_command(exe + common + " --theta 26 --continue-from " + u + "/checkpoint.ckpt --out " + workdir() + "/never");
  CHECK(unfinished.exit_code == 2);
  CHECK(unfinished.output.find("--restart") != std::string::npos);
  CHECK_FALSE(fs::exists(workdir() + "/never"));
  // a file that is not a state at all
  const auto missing = run_command(exe + common + " --continue-from " + workdir() + "/no_such_file --out " + workdir() + "/never");
  CHECK(missing.exit_code == 2);
  CHECK_FALSE(fs::exists(workdir() + "/never"));
}
