// incline --export-lammps: the LAMMPS deck (io/lammps_deck.hpp) run by LAMMPS (Debian `lammps`,
// `lmp`, pair_style granular) against rheodem. Its contact law on head-on impacts, force for
// force at every step, and the restitution it gives; exported layers (320 grains) on 1 and on 2
// MPI ranks: without friction the forces of the first 50 steps grain by grain; with friction
// (where LAMMPS's tangential and rolling laws are its own) the mean velocity of the flowing
// grains and rheodem-analyse's bulk phi within the scatter of rheodem's own runs of the same
// state. A bad --export-lammps is refused before anything is written. Programs are spawned
// without a shell (io/process.hpp); the LAMMPS cases are skipped without lmp or mpirun.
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
#include "rheodem/io/lammps_deck.hpp"
#include "rheodem/io/lammps_dump.hpp"
#include "rheodem/io/lammps_dump_reader.hpp"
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
using Sim = Simulator<contact::Hertz, presets::FrictionalFriction, boundary::PeriodicXY>;
using FrictionlessSim = Simulator<contact::Hertz, contact::friction::None, boundary::PeriodicXY>;

fs::path workdir(const std::string& name) {
  const char* w = std::getenv("RHEODEM_TEST_WORKDIR");
  const fs::path d = fs::absolute(fs::path(w ? w : "/tmp/rheodem_test_work") / "incline_export_lammps" / name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// RHEODEM_LAMMPS names the executable, else `lmp` on PATH
std::string lammps_executable() {
  using rheodem_test::liggghts_detail::find_executable;
  if (const char* env = std::getenv("RHEODEM_LAMMPS"); env && *env) return find_executable(env);
  return find_executable("lmp");
}

// mpirun -np N lmp -in SCRIPT in dir (Open MPI: --oversubscribe, and --allow-run-as-root as root);
// N = 0: lmp alone (one rank, without mpirun's start-up)
void run_lammps(const fs::path& dir, const std::string& script, int ranks) {
  std::vector<std::string> cmd = {lammps_executable(), "-in", script, "-log", "log.lammps", "-screen", "none", "-nocite"};
  if (ranks > 0) cmd.insert(cmd.begin(), {"mpirun", "--oversubscribe", "-np", std::to_string(ranks)});
  if (ranks > 0 && geteuid() == 0) cmd.insert(cmd.begin() + 1, "--allow-run-as-root");
  const auto p = io::run_program(cmd, true, dir);
  INFO(rheodem_test::liggghts_detail::tail_of_file(dir / "log.lammps", 30));
  REQUIRE(p.exit_code == 0);
}

// The deck's script up to its first `run` (the model, the first stage's gravity), then every step's
// forces at full precision for `steps` steps (step 0: the setup forces, histories not advanced).
std::string force_script(const std::string& in_run, int steps) {
  const std::size_t run = in_run.find("\nrun ");
  REQUIRE(run != std::string::npos);
  return in_run.substr(0, run + 1) +
         "dump f all custom 1 forces.dump id type vx vy vz fx fy fz\n"
         "dump_modify f format float %.17g sort id\nrun " + std::to_string(steps) + "\n";
}

// Force per step and atom id, from a dump with id fx fy fz (and vx vy vz).
struct Trace {
  std::vector<std::map<long, Vec3>> f, v;
};
Trace read_trace(const fs::path& dump) {
  io::DumpReader r(dump);
  io::DumpFrame fr;
  Trace t;
  while (r.next(fr)) {
    const auto& id = *fr.column("id");
    const auto force = fr.vectors("fx", "fy", "fz");
    const auto vel = fr.vectors("vx", "vy", "vz");
    t.f.emplace_back();
    t.v.emplace_back();
    for (std::size_t i = 0; i < fr.atoms; ++i)
      t.f.back()[static_cast<long>(id[i])] = force[i], t.v.back()[static_cast<long>(id[i])] = vel[i];
  }
  return t;
}

// rheodem from a deck's data file through `steps` steps of the deck's first stage (gravity g at
// theta, the plate at z = 0): the forces of the mobile grains per step (step 0: after setup), by
// the deck's atom id.
template <class S = Sim>
Trace rheodem_trace(const fs::path& data, const setup::GrainParams& g, double gravity, double theta_deg, double dt, int steps) {
  const auto d = rheodem_test::read_deck_data(data);
  std::vector<long> atom_id;
  auto st = rheodem_test::deck_store(d, &atom_id);
  boundary::PeriodicXY b(Vec3(d.lo[0], d.lo[1], 0), Vec3(d.hi[0], d.hi[1], 0));
  b.add_wall({0.0, +1, 0});
  b.set_incline(gravity, setup::deg2rad(theta_deg));
  S sim(std::move(st), MaterialTable(g.material(), g.pair()), b, SimulatorOptions{.dt = dt, .skin = 0.1 * g.diameter});
  Trace t;
  auto record = [&] {
    const auto& p = sim.particles();
    t.f.emplace_back();
    t.v.emplace_back();
    for (std::uint32_t id = 0; id < p.size(); ++id) {
      const std::size_t i = sim.index_of(id);
      if (!p.is_frozen(i)) t.f.back()[atom_id[id]] = p.force[i], t.v.back()[atom_id[id]] = p.v[i];
    }
  };
  sim.setup();
  record();
  for (int s = 1; s <= steps; ++s) sim.step(), record();
  return t;
}

// The largest |F_lammps - F_rheodem| of the mobile grains over the steps, over the largest |F|.
double force_deviation(const Trace& lammps, const Trace& ours) {
  REQUIRE(lammps.f.size() == ours.f.size());
  double dev = 0, peak = 0;
  for (std::size_t s = 0; s < ours.f.size(); ++s)
    for (const auto& [id, f] : ours.f[s]) {
      REQUIRE(lammps.f[s].count(id) == 1);
      dev = std::max(dev, (lammps.f[s].at(id) - f).norm());
      peak = std::max(peak, f.norm());
    }
  REQUIRE(peak > 0);
  return dev / peak;
}

// A two-grain deck: grain 1 (glued or not) at x = 4 mm, grain 2 at 5.1 mm moving at -v along x,
// 1 mm grains of the incline's material with restitution e; no gravity, no friction (head-on).
io::LammpsDeck impact_deck(double e, bool glued, double v, double dt, std::uint64_t steps) {
  const setup::GrainParams g;
  io::LammpsDeck d;
  d.title = "two-grain impact";
  d.lo = Vec3::Zero(), d.hi = Vec3(10e-3, 10e-3, 0);
  d.youngs_modulus = g.youngs_modulus, d.poisson_ratio = g.poisson_ratio, d.restitution = e;
  d.mu_s = g.mu_s, d.mu_r = g.mu_r;
  d.rolling = io::lammps_rolling_spring(g.youngs_modulus, g.poisson_ratio, g.radius(), g.density, 9.81);
  d.gravity = 0, d.dt = dt, d.skin = 0.1 * g.diameter;
  d.stages = {{"impact", 0, steps, 0}};
  d.grains = {{Vec3(4e-3, 5e-3, 5e-3), Vec3::Zero(), Vec3::Zero(), g.radius(), g.density, glued},
              {Vec3(5.1e-3, 5e-3, 5e-3), Vec3(-v, 0, 0), Vec3::Zero(), g.radius(), g.density, false}};
  return d;
}

// The restitution of a head-on impact from the first and last velocities of a trace.
double restitution(const Trace& t) {
  auto rel = [&](std::size_t s) { return (t.v[s].count(1) ? t.v[s].at(1)[0] : 0.0) - t.v[s].at(2)[0]; };
  return -rel(t.v.size() - 1) / rel(0);
}

bool no_lammps() {
  const bool missing = lammps_executable().empty() || rheodem_test::liggghts_detail::find_executable("mpirun").empty();
  if (missing) std::fprintf(stderr, "\n*** SKIPPED: LAMMPS (lmp) or mpirun not found (apt-get install lammps). The LAMMPS runs were NOT made. ***\n\n");
  return missing;
}

std::vector<std::string> incline_args(const fs::path& out) {
  return {incline, "--lx", "6", "--ly", "6", "--H", "7", "--dt", "1.2e-5", "--tilt-duration", "0.02", "--max-transient",
          "0.01", "--measure", "0.012", "--dump-every", "0.002", "--sample-every", "0.002", "--blocks", "3", "--no-plots",
          "--quiet", "--out", out.string()};
}
}  // namespace

TEST_CASE("a bad --export-lammps is refused with the flag named, before anything is written") {
  const fs::path d = workdir("bad");
  { std::ofstream(d / "a_file") << "x"; }
  fs::create_directories(d / "not_empty");
  { std::ofstream(d / "not_empty" / "notes.txt") << "keep\n"; }
  const std::vector<std::vector<std::string>> bad = {
      {"--export-lammps", (d / "a_file").string()},           // a file, not a directory
      {"--export-lammps", (d / "a_file" / "deck").string()},  // under a file
      {"--export-lammps", (d / "not_empty").string()},        // holds something
      {"--export-lammps", ""},
      {"--export-lammps", (d / "deck").string(), "--contact", "consistent"},  // a law the deck does not write
      {"--export-lammps", (d / "deck").string(), "--export-liggghts", (d / "deck2").string()},  // two decks
      {"--export-lammps", (d / "deck").string(), "--continue-from", (d / "a_file").string()},
  };
  for (const auto& extra : bad) {
    auto args = incline_args(d / "out");
    args.insert(args.end(), extra.begin(), extra.end());
    CAPTURE(extra.back());
    try {  // the parser names the flag
      incline::parse(std::vector<std::string>(args.begin() + 1, args.end()));
      FAIL("accepted");
    } catch (const ParameterError& e) {
      CHECK(e.parameter() == "--export-lammps");
    }
    CHECK(io::run_program(args, true).exit_code == 2);  // and the program stops on it
    CHECK_FALSE(fs::exists(d / "out"));
    CHECK_FALSE(fs::exists(d / "deck"));
    CHECK_FALSE(fs::exists(d / "deck2"));
  }
  CHECK(read_file((d / "not_empty" / "notes.txt").string()) == "keep\n");
  // --overwrite lets a directory with things in it take the deck
  auto args = incline_args(d / "out");
  args.insert(args.end(), {"--export-lammps", (d / "not_empty").string(), "--overwrite"});
  CHECK_NOTHROW(incline::parse(std::vector<std::string>(args.begin() + 1, args.end())));
}

TEST_CASE("LAMMPS's Tsuji input for rheodem's damping") {
  // alpha(c) = -sqrt(5) beta(e) to rounding, for e across the incline's range (0.05, 1)
  for (double e : {0.051, 0.1, 0.3, 0.5, 0.8, 0.95, 0.999, 0.999999}) {
    CAPTURE(e);
    const double c = io::lammps_tsuji_input(e);
    CHECK(io::lammps_tsuji_alpha(c) == doctest::Approx(-std::sqrt(5.0) * beta_from_restitution(e)).epsilon(1e-13));
  }
  CHECK(io::lammps_tsuji_input(0.5) != doctest::Approx(0.5).epsilon(0.01));  // c is not e
  CHECK_THROWS_AS(io::lammps_tsuji_input(1.0), ParameterError);  // written as no damping instead
  CHECK_THROWS_AS(io::lammps_tsuji_input(0.0), ParameterError);
}

TEST_CASE("the LAMMPS deck writer: the model's lines, and a bad deck refused before anything is written") {
  const fs::path d = workdir("writer");
  auto deck = impact_deck(0.5, true, 0.5, 1e-6, 10);
  const std::string script = io::lammps_script(deck);
  const std::string c = io::deck_detail::num(io::lammps_tsuji_input(0.5));
  CHECK(script.find("pair_coeff * * hertz/material 1000000 " + c + " 0.29999999999999999 damping tsuji") != std::string::npos);
  CHECK(script.find("wall/gran granular hertz/material " + io::deck_detail::num(1e6 / 1.3) + " " + c) != std::string::npos);
  CHECK(script.find("rolling sds") != std::string::npos);
  CHECK(script.find("fix glue base freeze") != std::string::npos);
  deck.restitution = 1;  // no damping at all
  CHECK(io::lammps_script(deck).find("hertz/material 1000000 0 0.29999999999999999 damping velocity") != std::string::npos);
  deck.frictional = false;
  CHECK(io::lammps_script(deck).find("rolling") == std::string::npos);
  CHECK(io::lammps_script(deck).find("tangential linear_nohistory 0 0") != std::string::npos);
  for (double e : {0.0, 1.5}) {
    deck.restitution = e;
    CHECK_THROWS_AS(io::write_lammps_deck(deck, d), ParameterError);
  }
  deck.restitution = 0.5;
  deck.grains[1].radius = NAN;
  CHECK_THROWS_AS(io::write_lammps_deck(deck, d), ParameterError);
  CHECK(fs::is_empty(d));
}

TEST_CASE("the LAMMPS deck's contact law: head-on impacts force for force with rheodem, and their restitution" *
          doctest::skip(no_lammps())) {
  const setup::GrainParams g;
  constexpr double dt = 1e-6;
  constexpr int steps = 700;  // the impact (v = 0.5 m/s: contact after 0.2 ms, about 0.3 ms long) and after
  for (const bool glued : {false, true}) {
    for (const double e : {0.3, 0.8}) {
      CAPTURE(glued);
      CAPTURE(e);
      const fs::path d = workdir(std::string(glued ? "glued_" : "free_") + std::to_string(e));
      const auto deck = impact_deck(e, glued, 0.5, dt, steps);
      io::write_lammps_deck(deck, d);
      { std::ofstream(d / "in.forces") << force_script(read_file((d / "in.run").string()), steps); }
      run_lammps(d, "in.forces", 0);
      const Trace theirs = read_trace(d / "forces.dump");
      setup::GrainParams ge = g;
      ge.restitution = e;
      const Trace ours = rheodem_trace(d / "data.grains", ge, 0, 0, dt, steps);
      const double dev = force_deviation(theirs, ours);
      CAPTURE(dev);
      CHECK(dev < 1e-9);  // the same law: rounding
      std::fprintf(stderr, "lammps impact, %s, e = %g: forces within %.2g of the peak, e_lammps = %.6f, e_rheodem = %.6f\n",
                   glued ? "on a glued grain" : "two free grains", e, dev, restitution(theirs), restitution(ours));
      const double e_lammps = restitution(theirs), e_ours = restitution(ours);
      CAPTURE(e_lammps);
      CAPTURE(e_ours);
      CHECK(std::abs(e_lammps - e_ours) < 1e-9);
      CHECK(std::abs(e_lammps - e) < 5e-3);  // (the Tsuji form's restitution, at 300 steps an impact)
      if (!glued && e == 0.3) {
        // LAMMPS's own reading of the number, c = e, would damp less: the restitution it gives is
        // not e, which the check above would catch
        std::string s = read_file((d / "in.forces").string());
        const std::string c = io::deck_detail::num(io::lammps_tsuji_input(e));
        for (std::size_t at; (at = s.find(" " + c + " ")) != std::string::npos;) s.replace(at + 1, c.size(), "0.3");
        { std::ofstream(d / "in.raw") << s; }
        run_lammps(d, "in.raw", 0);
        const double e_raw = restitution(read_trace(d / "forces.dump"));
        CAPTURE(e_raw);
        CHECK(e_raw > e + 0.05);
        std::fprintf(stderr, "lammps impact with c = e = 0.3 as LAMMPS reads it: e_lammps = %.4f\n", e_raw);
      }
    }
  }
}

TEST_CASE("exported layers run by LAMMPS on 1 and 2 ranks: frictionless forces grain by grain, the frictional flow as rheodem's" *
          doctest::skip(no_lammps())) {
  const fs::path d = workdir("run");
  auto args = incline_args(d / "out");
  args.insert(args.end(), {"--export-lammps", (d / "deck").string()});
  REQUIRE(io::run_program(args).exit_code == 0);
  REQUIRE(fs::exists(d / "deck" / "in.run"));
  CHECK_FALSE(fs::exists(d / "out" / "summary.json"));  // the run stopped at the export
  const setup::GrainParams g;  // the incline's default grains, as exported
  constexpr double kDt = 1.2e-5;
  auto steps = [](double s) { return static_cast<std::uint64_t>(s / kDt + 0.5); };
  const std::string in_run = read_file((d / "deck" / "in.run").string());
  for (int ranks : {1, 2}) {
    CAPTURE(ranks);
    const fs::path run = d / ("ranks" + std::to_string(ranks));
    fs::create_directories(run);
    fs::copy_file(d / "deck" / "data.grains", run / "data.grains");
    fs::copy_file(d / "deck" / "in.run", run / "in.run");
    run_lammps(run, "in.run", ranks);
  }
  // The first steps, grain by grain. Without friction the two laws are the same (Hertz, Tsuji
  // damping of rheodem's coefficient, the glued grain's partner mass), so the forces agree to
  // rounding on any number of ranks. (With friction they do not: at a contact's first steps
  // LAMMPS caps spring + dashpot at mu_s |F_n|, rheodem caps the spring alone, as LIGGGHTS.)
  {
    auto a = incline_args(d / "out_frictionless");
    a.insert(a.end(), {"--friction", "frictionless", "--export-lammps", (d / "deck_frictionless").string()});
    REQUIRE(io::run_program(a).exit_code == 0);
    const std::string in_fl = read_file((d / "deck_frictionless" / "in.run").string());
    CHECK(in_fl.find("tangential linear_nohistory 0 0") != std::string::npos);
    setup::GrainParams gf = g;
    gf.mu_s = gf.mu_r = 0;
    const Trace ours = rheodem_trace<FrictionlessSim>(d / "deck_frictionless" / "data.grains", gf, setup::standard_gravity, 30, kDt, 50);
    for (int ranks : {1, 2}) {
      CAPTURE(ranks);
      const fs::path run = d / ("frictionless_ranks" + std::to_string(ranks));
      fs::create_directories(run);
      fs::copy_file(d / "deck_frictionless" / "data.grains", run / "data.grains");
      { std::ofstream(run / "in.forces") << force_script(in_fl, 50); }
      run_lammps(run, "in.forces", ranks);
      const double dev = force_deviation(read_trace(run / "forces.dump"), ours);
      CAPTURE(dev);
      CHECK(dev < 1e-9);
      std::fprintf(stderr, "lammps export, frictionless layer, %d rank(s): forces of 50 steps within %.2g of the largest\n", ranks, dev);
    }
  }
  // rheodem from the same state, as the LIGGGHTS test does: six samples of the flow (as it is,
  // and with one grain moved by 1e-4 d), frames at LAMMPS's steps
  std::vector<std::uint64_t> frame_steps;
  for (const auto& m : rheodem_test::frame_means(d / "ranks1" / "dump.lammpstrj", "type", 2)) frame_steps.push_back(m.step);
  REQUIRE(frame_steps.size() == 6);
  CHECK(frame_steps.front() > steps(0.03));
  CHECK(frame_steps.back() <= steps(0.042));
  io::DumpFrame first;
  {
    io::DumpReader r(d / "ranks1" / "dump.lammpstrj");
    REQUIRE(r.next(first));
  }
  auto time_mean = [](const std::vector<rheodem_test::FrameMean>& f) {
    double s = 0;
    for (const auto& m : f) s += m.vx;
    return s / static_cast<double>(f.size());
  };
  std::vector<double> v_ens, phi_ens;
  std::vector<rheodem_test::FrameMean> ours;
  std::string js_ours;
  const auto data = rheodem_test::read_deck_data(d / "deck" / "data.grains");
  for (long moved : {0L, 1L, 51L, 101L, 151L, 201L}) {
    auto dd = data;
    if (moved) dd.rows.at(moved).x[0] += 1e-4 * g.diameter;
    boundary::PeriodicXY b(Vec3(dd.lo[0], dd.lo[1], 0), Vec3(dd.hi[0], dd.hi[1], 0));
    b.add_wall({0.0, +1, 0});
    b.set_incline(setup::standard_gravity, setup::deg2rad(30));
    Sim sim(rheodem_test::deck_store(dd), MaterialTable(g.material(), g.pair()), b,
            SimulatorOptions{.dt = kDt, .skin = 0.1 * g.diameter});
    const fs::path dump = d / ("rheodem_" + std::to_string(moved) + ".dump");
    {
      std::ofstream out(dump);
      const std::uint64_t tilt = steps(0.02), total = tilt + steps(0.01) + steps(0.012);
      std::size_t next = 0;
      for (std::uint64_t step = 1; step <= total; ++step) {
        if (step == tilt + 1) sim.boundary().set_incline(setup::standard_gravity, setup::deg2rad(24));
        sim.step();
        if (next < frame_steps.size() && frame_steps[next] == step) {
          io::write_lammps_dump_frame(out, sim.particles(), sim.boundary().domain(), first.lo[2], first.hi[2],
                                      static_cast<long>(step), NAN, [&](std::uint32_t id) { return sim.index_of(id); });
          ++next;
        }
      }
      REQUIRE(out.good());
      CHECK(next == frame_steps.size());
    }
    const auto m = rheodem_test::frame_means(dump, "mobile", 0);
    REQUIRE(m.size() == frame_steps.size());
    if (moved == 0) ours = m;
    v_ens.push_back(time_mean(m));
    const fs::path an = d / ("an_rheodem_" + std::to_string(moved));
    REQUIRE(io::run_program({analyse, "--theta", "24", "--blocks", "3", "--dt", "1.2e-5", "--density", "2500", "--no-plots",
                             "--quiet", "--out", an.string(), dump.string()},
                            true)
                .exit_code == 0);
    const std::string js = read_file((an / "summary.json").string());
    if (moved == 0) js_ours = js;
    phi_ens.push_back(json_number(js, {"results", "phi_bulk"}));
  }
  auto mean_sd = [](const std::vector<double>& x) {
    double m = 0, s2 = 0;
    for (double v : x) m += v;
    m /= static_cast<double>(x.size());
    for (double v : x) s2 += (v - m) * (v - m);
    return std::pair{m, std::sqrt(s2 / static_cast<double>(x.size() - 1))};
  };
  const auto [v_mean, v_sd] = mean_sd(v_ens);
  const auto [phi_mean, phi_sd] = mean_sd(phi_ens);
  const double k = 3 * std::sqrt(1 + 1.0 / 6);  // a seventh sample of the same spread
  CAPTURE(v_mean);
  CAPTURE(v_sd);
  CAPTURE(phi_mean);
  CAPTURE(phi_sd);
  CHECK(v_sd > 0);
  for (int ranks : {1, 2}) {
    CAPTURE(ranks);
    const fs::path run = d / ("ranks" + std::to_string(ranks));
    const auto theirs = rheodem_test::frame_means(run / "dump.lammpstrj", "type", 2);
    REQUIRE(theirs.size() == ours.size());
    for (std::size_t f = 0; f < ours.size(); ++f) {
      CHECK(theirs[f].step == ours[f].step);
      CHECK(theirs[f].n == ours[f].n);  // no grain lost
    }
    const double v = time_mean(theirs);
    CAPTURE(v);
    CHECK(std::abs(v - v_mean) < k * v_sd);
    const fs::path an = d / ("an_" + std::to_string(ranks));
    REQUIRE(io::run_program({analyse, "--theta", "24", "--blocks", "3", "--dt", "1.2e-5", "--glued-type", "2", "--no-plots",
                             "--quiet", "--out", an.string(), (run / "dump.lammpstrj").string()},
                            true)
                .exit_code == 0);
    const std::string js = read_file((an / "summary.json").string());
    CHECK(json_number(js, {"system", "mobile_grains"}) == json_number(js_ours, {"system", "mobile_grains"}));
    const double phi = json_number(js, {"results", "phi_bulk"});
    CAPTURE(phi);
    CHECK(std::abs(phi - phi_mean) < k * phi_sd);
  }
  std::fprintf(stderr, "lammps export: v %.5g (1 rank) vs rheodem %.5g +- %.2g; phi mean %.4g +- %.2g\n",
               time_mean(rheodem_test::frame_means(d / "ranks1" / "dump.lammpstrj", "type", 2)), v_mean, v_sd, phi_mean, phi_sd);
}
