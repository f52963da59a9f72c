// The command line and run files of incline and rheodem-analyse: both flag spellings give the
// same run; a run's DIR/config.toml reruns it bit for bit; flags override a run file; a bad key or
// value in a run file is refused before anything is written; --version and --help.
#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/run_command.hpp"

using namespace rheodem_test;
namespace fs = std::filesystem;

namespace {
std::string workdir() {
  const char* w = std::getenv("RHEODEM_TEST_WORKDIR");
  return std::string(w ? w : "/tmp/rheodem_test_work") + "/command_line";
}
const std::string incline = RHEODEM_INCLINE_EXE;
const std::string analyse = RHEODEM_ANALYSE_EXE;
const std::string small = " --lx 6 --ly 6 --H 6 --tilt-duration 0.1 --max-transient 0.3 --measure 0.1 --no-plots --quiet";

// A file's text without the lines that hold wall-clock time (they differ between runs).
std::string without_wall_time(const std::string& path) {
  std::istringstream in(read_file(path));
  std::string line, out;
  while (std::getline(in, line))
    if (line.find("wall_time") == std::string::npos && line.find("_per_s\"") == std::string::npos) out += line + "\n";
  return out;
}
void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }
// A small finished run into out (fresh); its exit status must be 0.
void run_into(const std::string& out, const std::string& args) {
  fs::remove_all(out);
  const auto r = run_command(incline + " " + args + " --out " + out);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
}
}  // namespace

TEST_CASE("--flag VALUE and --flag=VALUE give the same run; its config.toml reruns it bit for bit") {
  const std::string a = workdir() + "/spaced", b = workdir() + "/joined", c = workdir() + "/rerun";
  run_into(a, small + " --theta 22 --seed 2 --friction frictionless");
  run_into(b, "--lx=6 --ly=6 --H=6 --tilt-duration=0.1 --max-transient=0.3 --measure=0.1 --no-plots --quiet --theta=22 "
              "--seed=2 --friction=frictionless");
  CHECK(read_file(a + "/profiles.csv") == read_file(b + "/profiles.csv"));
  CHECK(without_wall_time(a + "/summary.json") == without_wall_time(b + "/summary.json"));
  // the run file holds every option, defaults and derived values included
  const std::string cfg = read_file(a + "/config.toml");
  for (const char* line : {"\ntheta = 22\n", "\nseed = 2\n", "\nfriction = 'frictionless'\n", "\nmu-s = 0\n", "\nrestitution = 0.5\n",
                           "\ndt = ", "\nquiet = true\n", "\nkeep-state = false\n", "\n# restart =", "\nout = '"})
    CHECK_MESSAGE(cfg.find(line) != std::string::npos, line);
  run_into(c, "--config " + a + "/config.toml");  // (--out overrides the file's)
  CHECK(read_file(a + "/profiles.csv") == read_file(c + "/profiles.csv"));
  CHECK(without_wall_time(a + "/summary.json") == without_wall_time(c + "/summary.json"));
  // what one invocation asked for is not replayed: a run given --overwrite and --stop-at-step
  // writes both as comments, so its run file, given alone, neither overwrites its results nor stops
  const std::string d = workdir() + "/invocation";
  fs::remove_all(d);
  CHECK(run_command(incline + small + " --overwrite --stop-at-step 100 --out " + d).exit_code == 130);
  const std::string dcfg = read_file(d + "/config.toml");
  CHECK(dcfg.find("\n# overwrite =") != std::string::npos);
  CHECK(dcfg.find("\n# stop-at-step =") != std::string::npos);
  CHECK(dcfg.find("\noverwrite = true") == std::string::npos);
  run_into(d + "_done", small + " --overwrite");
  const std::string before = read_file(d + "_done/profiles.csv");
  const auto again = run_command(incline + " --config " + d + "_done/config.toml");
  CHECK(again.exit_code == 2);  // its DIR holds results, and the file does not say --overwrite
  CHECK(read_file(d + "_done/profiles.csv") == before);
}

TEST_CASE("flags on the command line override the run file; the run file may hold any option") {
  const std::string dir = workdir() + "/override";
  fs::remove_all(dir);
  fs::create_directories(dir);
  write_text(dir + "/run.toml", "# a run file\ntheta = 21\nlx = 4\nly = 4\nH = 2\nstop-at-step = 0\nquiet = true\nno-plots = true\n"
                                "contact = \"consistent\"\n");
  const auto r = run_command(incline + " --config " + dir + "/run.toml --theta=23 --lx 5 --out " + dir + "/out");
  INFO(r.output);
  CHECK(r.exit_code == 130);  // stopped before the first step, as the file asks
  const std::string cfg = read_file(dir + "/out/config.toml");
  for (const char* line : {"\ntheta = 23\n", "\nlx = 5\n", "\nly = 4\n", "\nH = 2\n", "\ncontact = 'consistent'\n", "\n# stop-at-step ="})
    CHECK_MESSAGE(cfg.find(line) != std::string::npos, line);
  // a value CLI11's reader cannot give back as it is ('#' starts a comment) is a comment, not a wrong value
  const auto hashed = run_command(incline + " --config " + dir + "/run.toml --out '" + dir + "/out#2'");
  CHECK(hashed.exit_code == 130);
  CHECK(read_file(dir + "/out#2/config.toml").find("\n# out: not representable") != std::string::npos);
  // a restart takes only run-independent flags, from a run file as from the command line
  const auto refused = run_command(incline + " --restart " + dir + "/out/checkpoint.ckpt --config " + dir + "/run.toml");
  CHECK(refused.exit_code == 2);
  CHECK(refused.output.find("given with --restart") != std::string::npos);
  const auto resumed = run_command(incline + " --restart=" + dir + "/out/checkpoint.ckpt --threads=1 --stop-at-step=5 --quiet");
  INFO(resumed.output);
  CHECK(resumed.exit_code == 130);
}

TEST_CASE("a bad key or a bad value in a run file is refused, naming it and the file, before anything is written") {
  const std::string dir = workdir() + "/bad";
  fs::remove_all(dir);
  fs::create_directories(dir);
  struct Case {
    std::string text, must_mention;
  };
  const Case cases[] = {
      {"theta = 22\nthetas = 23\n", "key 'thetas'"},
      {"theta = 95\n", "--theta (in " + dir + "/run.toml) = 95 deg"},
      {"blocks = many\n", "--blocks (in " + dir + "/run.toml)"},
      {"quiet = perhaps\n", "--quiet (in " + dir + "/run.toml)"},
      {"help = true\n", dir + "/run.toml"},
  };
  for (const auto& c : cases) {
    CAPTURE(c.text);
    write_text(dir + "/run.toml", c.text);
    const auto r = run_command(incline + " --config " + dir + "/run.toml --out " + dir + "/out");
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find(c.must_mention) != std::string::npos);
    CHECK(r.output.find(dir + "/run.toml") != std::string::npos);
    CHECK_FALSE(fs::exists(dir + "/out"));
    const auto a = run_command(analyse + " --config " + dir + "/run.toml --out " + dir + "/out x.dump");
    CHECK(a.exit_code == 2);
    CHECK_FALSE(fs::exists(dir + "/out"));
  }
  const auto missing = run_command(incline + " --config " + dir + "/none.toml --out " + dir + "/out");
  CHECK(missing.exit_code == 2);
  CHECK(missing.output.find("none.toml") != std::string::npos);
}

TEST_CASE("--version gives the project's version; --help lists the groups and the exit codes") {
  for (const std::string& exe : {incline, analyse}) {
    const auto v = run_command(exe + " --version");
    CHECK(v.exit_code == 0);
    CHECK(v.output.find(RHEODEM_PROJECT_VERSION) != std::string::npos);
  }
  const auto h = run_command(incline + " --help");
  CHECK(h.exit_code == 0);
  for (const char* s : {"geometry and protocol:", "grains (defaults", "numerics and output:", "--config FILE", "--theta DEG",
                        "exit codes: 0 done, 1 failed writing, 2 bad input", "3 the simulation stopped", "130 interrupted"})
    CHECK_MESSAGE(h.output.find(s) != std::string::npos, s);
  const auto a = run_command(analyse + " --help");
  CHECK(a.exit_code == 0);
  CHECK(a.output.find("exit codes: 0 done, 1 failed writing, 2 bad input") != std::string::npos);
}

TEST_CASE("rheodem-analyse: its config.toml reruns the analysis bit for bit; flags override it") {
  const std::string run = workdir() + "/dumped", a = workdir() + "/analysed", b = workdir() + "/reanalysed";
  run_into(run, small + " --dump-every 0.02");
  fs::remove_all(a);
  fs::remove_all(b);
  const auto r = run_command(analyse + " --theta=24 --density 2500 --blocks=4 --no-plots --quiet --out " + a + " " + run +
                             "/dump.lammpstrj");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string cfg = read_file(a + "/config.toml");
  CHECK(cfg.find("\ndumps = ['" + run + "/dump.lammpstrj']\n") != std::string::npos);
  CHECK(cfg.find("\n# diameter =   (not set)\n") != std::string::npos);
  const auto again = run_command(analyse + " --config " + a + "/config.toml --out " + b);
  INFO(again.output);
  REQUIRE(again.exit_code == 0);
  CHECK(read_file(a + "/profiles.csv") == read_file(b + "/profiles.csv"));
  CHECK(without_wall_time(a + "/summary.json") == without_wall_time(b + "/summary.json"));
  const auto other = run_command(analyse + " --config " + a + "/config.toml --blocks 2 --overwrite --out " + b);
  REQUIRE(other.exit_code == 0);
  CHECK(read_file(b + "/config.toml").find("\nblocks = 2\n") != std::string::npos);
}
