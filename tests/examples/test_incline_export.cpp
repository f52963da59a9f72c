// incline --export-liggghts: the deck of a settled layer (320 grains) run by LIGGGHTS 3.8 on 1 and
// on 2 MPI ranks and analysed by rheodem-analyse, against rheodem's own runs of the same state
// (the deck's data file stepped through the same stages here): the mean velocity of the flowing
// grains and the bulk phi within the scatter of such runs. A bad --export-liggghts is refused
// before anything is written. Programs are spawned without a shell (io/process.hpp). The
// LIGGGHTS case is skipped (status 77) without LIGGGHTS or mpirun.
#include <doctest/doctest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "../../examples/incline/options.hpp"
#include "rheodem/io/dump_series.hpp"
#include "rheodem/io/lammps_dump.hpp"
#include "rheodem/io/process.hpp"
#include "rheodem/setup/protocol.hpp"
#include "support/deck_reference.hpp"
#include "support/liggghts_runner.hpp"
#include "support/run_command.hpp"
#include "support/summary_json.hpp"

using namespace rheodem;
namespace fs = std::filesystem;
using rheodem_test::json_number;
using rheodem_test::read_file;

namespace {
const std::string incline = RHEODEM_INCLINE_EXE;
const std::string analyse = RHEODEM_ANALYSE_EXE;

fs::path workdir(const std::string& name) {
  const char* w = std::getenv("RHEODEM_TEST_WORKDIR");
  const fs::path d = fs::absolute(fs::path(w ? w : "/tmp/rheodem_test_work") / "incline_export" / name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A 6 d x 6 d layer of H = 7 d (about 290 flowing grains on 32 glued ones); the deck's stages:
// 0.02 s at 30 deg, 0.01 s + 0.012 s at 24 deg, frames every 0.002 s of the last: 3500 steps.
constexpr double kDt = 1.2e-5;
std::vector<std::string> incline_args(const fs::path& out) {
  return {incline, "--lx", "6", "--ly", "6", "--H", "7", "--dt", "1.2e-5", "--tilt-duration", "0.02", "--max-transient",
          "0.01", "--measure", "0.012", "--dump-every", "0.002", "--sample-every", "0.002", "--blocks", "3", "--no-plots",
          "--quiet", "--out", out.string()};
}
std::uint64_t steps(double s) { return static_cast<std::uint64_t>(s / kDt + 0.5); }

using Sim = Simulator<contact::Hertz, presets::FrictionalFriction, boundary::PeriodicXY>;

// rheodem from the deck's data file (type 2 glued), run through the deck's stages, with a dump
// frame at each of the given timesteps with the z bounds zlo, zhi (rheodem-analyse bins from the
// first frame's lower bound: LIGGGHTS's, for slabs in the same places); grain `moved` (an id, 0:
// none) shifted by 1e-4 d in x.
void rheodem_reference(const fs::path& data, const std::vector<std::uint64_t>& frame_steps, double zlo, double zhi,
                       const fs::path& dump, long moved) {
  auto d = rheodem_test::read_deck_data(data);
  REQUIRE(d.rows.size() > 100);
  if (moved) d.rows.at(moved).x[0] += 1e-7;
  const double lx = d.hi[0], ly = d.hi[1];
  auto st = rheodem_test::deck_store(d);  // mobile grains first, in id order
  const setup::GrainParams g;  // the incline's default grains, as exported
  boundary::PeriodicXY b(Vec3::Zero(), Vec3(lx, ly, 0));
  b.add_wall({0.0, +1, 0});
  b.set_incline(setup::standard_gravity, setup::deg2rad(30));
  Sim sim(std::move(st), MaterialTable(g.material(), g.pair()), b, SimulatorOptions{.dt = kDt, .skin = 0.1 * g.diameter});
  std::ofstream out(dump);
  const std::uint64_t tilt = steps(0.02), total = tilt + steps(0.01) + steps(0.012);
  std::size_t next = 0;
  for (std::uint64_t step = 1; step <= total; ++step) {
    if (step == tilt + 1) sim.boundary().set_incline(setup::standard_gravity, setup::deg2rad(24));
    sim.step();
    if (next < frame_steps.size() && frame_steps[next] == step) {
      io::write_lammps_dump_frame(out, sim.particles(), sim.boundary().domain(), zlo, zhi, static_cast<long>(step), NAN,
                                  [&](std::uint32_t id) { return sim.index_of(id); });
      ++next;
    }
  }
  REQUIRE(out.good());
  CHECK(next == frame_steps.size());
}

using rheodem_test::FrameMean;
using rheodem_test::frame_means;

std::vector<std::string> analyse_args(const fs::path& out, const fs::path& dump) {
  return {analyse, "--theta", "24", "--blocks", "3", "--dt", "1.2e-5", "--no-plots", "--quiet", "--out", out.string(), dump.string()};
}
}  // namespace

TEST_CASE("a bad --export-liggghts is refused with the flag named, before anything is written") {
  const fs::path d = workdir("bad");
  { std::ofstream(d / "a_file") << "x"; }
  fs::create_directories(d / "has_deck");
  { std::ofstream(d / "has_deck" / "in.run") << "# a deck\n"; }
  const std::vector<std::vector<std::string>> bad = {
      {"--export-liggghts", (d / "a_file").string()},           // a file, not a directory
      {"--export-liggghts", (d / "a_file" / "deck").string()},  // under a file
      {"--export-liggghts", (d / "has_deck").string()},         // a deck there already
      {"--export-liggghts", ""},
      {"--export-liggghts", (d / "deck").string(), "--contact", "consistent"},  // no such law in LIGGGHTS
  };
  for (const auto& extra : bad) {
    auto args = incline_args(d / "out");
    args.insert(args.end(), extra.begin(), extra.end());
    CAPTURE(extra[1]);
    try {  // the parser names the flag
      incline::parse(std::vector<std::string>(args.begin() + 1, args.end()));
      FAIL("accepted");
    } catch (const ParameterError& e) {
      CHECK(e.parameter() == "--export-liggghts");
    }
    CHECK(io::run_program(args, true).exit_code == 2);  // and the program stops on it
    CHECK_FALSE(fs::exists(d / "out"));
    CHECK_FALSE(fs::exists(d / "deck"));
  }
  CHECK(read_file((d / "has_deck" / "in.run").string()) == "# a deck\n");
  // --overwrite lets a deck be replaced
  auto args = incline_args(d / "out");
  args.insert(args.end(), {"--export-liggghts", (d / "has_deck").string(), "--overwrite"});
  CHECK_NOTHROW(incline::parse(std::vector<std::string>(args.begin() + 1, args.end())));
}

namespace {
// Without LIGGGHTS or mpirun this case is skipped (doctest counts it as skipped); the refusal
// case above still runs and reports its own result.
bool no_liggghts() {
  const bool missing = !rheodem_test::liggghts_available() || rheodem_test::liggghts_detail::find_executable("mpirun").empty();
  if (missing) std::fprintf(stderr, "\n*** SKIPPED: LIGGGHTS or mpirun not found (apt-get install liggghts). The export was NOT run. ***\n\n");
  return missing;
}
}  // namespace

TEST_CASE("the exported deck run by LIGGGHTS on 1 and 2 ranks flows as rheodem does from the same state" *
          doctest::skip(no_liggghts())) {
  const fs::path d = workdir("run");
  auto args = incline_args(d / "out");
  args.insert(args.end(), {"--export-liggghts", (d / "deck").string()});
  REQUIRE(io::run_program(args).exit_code == 0);
  REQUIRE(fs::exists(d / "deck" / "in.run"));
  CHECK_FALSE(fs::exists(d / "out" / "summary.json"));  // the run stopped at the export
  const std::string exe = rheodem_test::liggghts_detail::liggghts_executable();
  const std::vector<std::string> liggghts = {exe, "-in", "in.run", "-log", "log.liggghts", "-screen", "none", "-nocite"};
  for (int ranks : {1, 2}) {
    const fs::path run = d / ("ranks" + std::to_string(ranks));
    fs::create_directories(run);
    for (const char* f : {"in.run", "data.grains"}) fs::copy_file(d / "deck" / f, run / f);
    std::vector<std::string> cmd = {"mpirun", "--oversubscribe", "-np", std::to_string(ranks)};
    if (geteuid() == 0) cmd.insert(cmd.begin() + 1, "--allow-run-as-root");
    cmd.insert(cmd.end(), liggghts.begin(), liggghts.end());
    const auto p = io::run_program(cmd, true, run);
    INFO(rheodem_test::liggghts_detail::tail_of_file(run / "log.liggghts", 30));
    REQUIRE(p.exit_code == 0);
  }
  // rheodem at LIGGGHTS's frame steps (all in the measurement: after 2500 steps). The two codes
  // agree force for force at first (to 1e-12), but a granular flow is chaotic: any difference
  // (rounding, a re-formed contact's spring: docs/contact-models.md) grows until the
  // trajectories are two samples of the same
  // flow. The statistical error is the scatter of such samples: rheodem from the same state and
  // from it with one grain moved by 1e-4 d (five grains in turn), six runs.
  std::vector<std::uint64_t> frame_steps;
  for (const auto& m : frame_means(d / "ranks1" / "dump.lammpstrj", "type", 2)) frame_steps.push_back(m.step);
  REQUIRE(frame_steps.size() == 6);
  CHECK(frame_steps.front() > steps(0.03));
  CHECK(frame_steps.back() <= steps(0.042));
  auto time_mean = [](const std::vector<FrameMean>& f) {
    double s = 0;
    for (const auto& m : f) s += m.vx;
    return s / static_cast<double>(f.size());
  };
  io::DumpFrame first;
  {
    io::DumpReader r(d / "ranks1" / "dump.lammpstrj");
    REQUIRE(r.next(first));
  }
  std::vector<double> v_ens, phi_ens;
  std::vector<FrameMean> ours;
  std::string js_ours;
  for (long moved : {0L, 1L, 51L, 101L, 151L, 201L}) {
    const fs::path dump = d / ("rheodem_" + std::to_string(moved) + ".dump");
    rheodem_reference(d / "deck" / "data.grains", frame_steps, first.lo[2], first.hi[2], dump, moved);
    const auto m = frame_means(dump, "mobile", 0);
    REQUIRE(m.size() == frame_steps.size());
    if (moved == 0) ours = m;
    v_ens.push_back(time_mean(m));
    auto a = analyse_args(d / ("an_rheodem_" + std::to_string(moved)), dump);
    a.insert(a.begin() + 1, {"--density", "2500"});
    REQUIRE(io::run_program(a, true).exit_code == 0);
    const std::string js = read_file((d / ("an_rheodem_" + std::to_string(moved)) / "summary.json").string());
    if (moved == 0) js_ours = js;
    phi_ens.push_back(json_number(js, {"results", "phi_bulk"}));
  }
  // mean and standard deviation of the six; a seventh sample lies within 3 sqrt(1 + 1/6) of them
  auto mean_sd = [](const std::vector<double>& x) {
    double m = 0, s2 = 0;
    for (double v : x) m += v;
    m /= static_cast<double>(x.size());
    for (double v : x) s2 += (v - m) * (v - m);
    return std::pair{m, std::sqrt(s2 / static_cast<double>(x.size() - 1))};
  };
  const auto [v_mean, v_sd] = mean_sd(v_ens);
  const auto [phi_mean, phi_sd] = mean_sd(phi_ens);
  const double k = 3 * std::sqrt(1 + 1.0 / 6);
  CAPTURE(v_mean);
  CAPTURE(v_sd);
  CAPTURE(phi_mean);
  CAPTURE(phi_sd);
  CHECK(v_sd > 0);  // the moved grain changed the flow: the scatter is measured, not zero
  for (int ranks : {1, 2}) {
    CAPTURE(ranks);
    const fs::path run = d / ("ranks" + std::to_string(ranks));
    const auto theirs = frame_means(run / "dump.lammpstrj", "type", 2);
    REQUIRE(theirs.size() == ours.size());
    for (std::size_t f = 0; f < ours.size(); ++f) {
      CHECK(theirs[f].step == ours[f].step);
      CHECK(theirs[f].n == ours[f].n);  // no grain lost
    }
    const double v = time_mean(theirs);
    CAPTURE(v);
    CHECK(std::abs(v - v_mean) < k * v_sd);
    auto b = analyse_args(d / ("an_" + std::to_string(ranks)), run / "dump.lammpstrj");
    b.insert(b.begin() + 1, {"--glued-type", "2", "--contacts", (run / "pairs.*.dump").string()});
    REQUIRE(io::run_program(b, true).exit_code == 0);
    const std::string js = read_file((d / ("an_" + std::to_string(ranks)) / "summary.json").string());
    CHECK(json_number(js, {"system", "mobile_grains"}) == json_number(js_ours, {"system", "mobile_grains"}));
    CHECK(json_number(js, {"input", "contact_frames"}) == 6);
    const double phi = json_number(js, {"results", "phi_bulk"});
    CAPTURE(phi);
    CHECK(std::abs(phi - phi_mean) < k * phi_sd);
  }
}
