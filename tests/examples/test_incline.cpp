// The main job end to end: a short real frictional flow (theta = 24 deg, H_i = 10 d, 8 d x 8 d
// base) reaches a steady state with dense-flow numbers, and bad input is refused before anything
// is written.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "rheodem/io/checkpoint.hpp"
#include "rheodem/rheodem.hpp"
#include "support/run_command.hpp"
#include "support/summary_json.hpp"

using namespace rheodem_test;
namespace fs = std::filesystem;

namespace {
std::string workdir() {
  const char* w = std::getenv("RHEODEM_TEST_WORKDIR");
  return std::string(w ? w : "/tmp/rheodem_test_work") + "/incline";
}
const std::string exe = RHEODEM_INCLINE_EXE;
// A small flow (6 d x 6 d, H_i = 6 d, 0.1 s of measurement, about 2 s of wall time) into out
// with extra flags; returns its summary.json (the run must succeed).
std::string run_small(const std::string& out, const std::string& extra) {
  const auto r = run_command(exe + " --lx 6 --ly 6 --H 6 --tilt-duration 0.1 --max-transient 0.3 --measure 0.1 " + extra +
                             " --no-plots --quiet --overwrite --out " + out);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  return read_file(out + "/summary.json");
}
// How often needle occurs in text.
std::size_t count_of(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1)) ++n;
  return n;
}
using FrictionalKind = rheodem::Simulator<rheodem::contact::Hertz, rheodem::presets::FrictionalFriction, rheodem::boundary::PeriodicXY>;
using ConsistentFrictionlessKind =
    rheodem::Simulator<rheodem::contact::HertzClamped, rheodem::contact::friction::None, rheodem::boundary::PeriodicXY>;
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
  // block error bars (5 blocks of 0.1 s): finite and positive, and small against the value for
  // a steady flow (a block-to-block scatter of tens of percent would mean it is not steady)
  CHECK(json_number(js, {"results", "blocks", "count"}) == 5);
  for (const char* key : {"phi_bulk", "I_bulk", "mu_bulk", "gammadot_bulk_per_s", "v_surface_m_per_s"}) {
    CAPTURE(key);
    const double v = json_number(js, {"results", key});
    const double e = json_number(js, {"results", std::string(key) + "_error"});
    CHECK(std::isfinite(e));
    CHECK(e > 0);
    CHECK(e < 0.2 * std::abs(v));
  }
  const double lc_error = json_number(js, {"microscopic", "dv_over_gammadot_d_error"});
  CHECK(std::isfinite(lc_error));
  CHECK(lc_error > 0);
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
      {"--H -3", "--H ="},
      {"--lx 2", "lx"},
      {"--friction sticky", "--friction"},
      {"--friction frictionless --mu-s 0.5", "--mu-s"},
      {"--bogus 1", "--bogus"},
      {"--dt 1e-3", "Rayleigh"},  // above the refusal limit: the message gives the computed limit
      {"--dt 3e-5", "Rayleigh"},  // 22 % of the Rayleigh time of the default grains
      {"--blocks 1", "--blocks"},
      {"--blocks 101", "--blocks"},
      {"--blocks 30 --measure 0.1", "--blocks"},  // 0.1 s gives 19 profile samples: fewer than the blocks
      {"--threads 0", "--threads"},
      {"--measure", "--measure"},  // missing value
      // each within its own range, absurd together: a mass that underflows, over 1e12 steps,
      // a layer beyond the machine's memory
      {"--diameter 1e-300", "--diameter"},
      {"--E 1e300", "--E"},
      {"--max-transient 1e300", "--max-transient"},
      {"--dt 1e-300", "--dt"},
      {"--lx 10000 --ly 10000 --H 10000", "--lx"},
      // the user's flag in the message, not the library's name
      {"--E -1", "--E ="},
      {"--nu 0.7", "--nu ="},
      {"--theta 20 --theta 30", "given twice"},
      {"--restart ''", "--restart"},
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

TEST_CASE("a dt between the 10 % guideline and the 20 % refusal limit runs, with a warning giving dt and its % of T_R") {
  const std::string out = workdir() + "/dt_warned";
  fs::remove_all(out);
  // 2.5e-5 s is 18.3 % of the Rayleigh time 1.368e-4 s of the default grains
  const auto r = run_command(exe + " --lx 4 --ly 4 --H 2 --dt 2.5e-5 --stop-at-step 10 --quiet --no-plots --out " + out);
  INFO(r.output);
  CHECK(r.exit_code == 130);  // stopped as asked, not refused
  CHECK(r.output.find("warning: dt = 2.5e-05 s is 18.") != std::string::npos);
  CHECK(r.output.find("Rayleigh time") != std::string::npos);
  const auto quiet = run_command(exe + " --lx 4 --ly 4 --H 2 --dt 1e-5 --stop-at-step 10 --quiet --no-plots --overwrite --out " + out);
  CHECK(quiet.output.find("warning") == std::string::npos);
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
  CHECK(r.output.find("--blocks N") != std::string::npos);
  CHECK(r.output.find("refused above 20 %") != std::string::npos);
}

TEST_CASE("a run stopped mid-measurement and restarted from its checkpoint, on 2 threads, gives identical outputs") {
  const std::string common =
      " --lx 6 --ly 6 --H 6 --tilt-duration 0.1 --max-transient 0.3 --measure 0.1 --dump-every 0.03 --no-plots --quiet";
  const std::string a = workdir() + "/straight", b = workdir() + "/restarted";
  fs::remove_all(a);
  fs::remove_all(b);
  REQUIRE(run_command(exe + common + " --out " + a).exit_code == 0);
  // stop half way through the 0.1 s measurement phase
  const std::string js = read_file(a + "/summary.json");
  const double dt = json_number(js, {"parameters", "dt_s"});
  const auto stop = static_cast<std::uint64_t>(json_number(js, {"performance", "steps"})) -
                    static_cast<std::uint64_t>(0.05 / dt + 0.5);
  const auto stopped = run_command(exe + common + " --out " + b + " --stop-at-step " + std::to_string(stop));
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
  // the ParaView frames: the same collection, and each frame the same bytes
  CHECK(read_file(a + "/frames.pvd") == read_file(b + "/frames.pvd"));
  std::size_t frames = 0;
  for (const auto& f : fs::directory_iterator(a + "/frames")) {
    CAPTURE(f.path().filename().string());
    CHECK(read_file(f.path().string()) == read_file(b + "/frames/" + f.path().filename().string()));
    ++frames;
  }
  // every 0.03 s of the 0.1 s measurement, and the final frame (0.1 s is not a whole number of
  // schedule steps)
  const auto every = static_cast<std::uint64_t>(0.03 / dt + 0.5), total = static_cast<std::uint64_t>(0.1 / dt + 0.5);
  REQUIRE(total % every != 0);
  CHECK(frames == total / every + 1);
  CHECK(frames == 4);
  // the summary (block error bars included) is the same apart from the wall time, the count of
  // restarts and the thread count
  auto run_independent = [](const std::string& json) {
    std::string kept, line;
    std::istringstream in(json);
    while (std::getline(in, line))
      if (line.find("wall_time_s") == std::string::npos && line.find("steps_per_s") == std::string::npos &&
          line.find("\"restarts\"") == std::string::npos && line.find("\"threads\"") == std::string::npos)
        kept += line + '\n';
    return kept;
  };
  const std::string sa = read_file(a + "/summary.json"), sb = read_file(b + "/summary.json");
  CHECK(run_independent(sa) == run_independent(sb));
  CHECK(sa.find("\"mu_bulk_error\"") != std::string::npos);
  CHECK(json_raw(read_file(b + "/summary.json"), {"protocol", "restarts"}) == "1");
  CHECK_FALSE(fs::exists(b + "/checkpoint.ckpt"));  // a finished run removes its checkpoint
}

TEST_CASE("--contact consistent runs the consistent composition, says so, and restarts from its own checkpoint") {
  const std::string common =
      " --lx 6 --ly 6 --H 6 --tilt-duration 0.1 --max-transient 0.3 --measure 0.1 --no-plots --quiet --overwrite";
  const std::string l = workdir() + "/contact_liggghts", c = workdir() + "/contact_consistent",
                    r = workdir() + "/contact_restarted";
  REQUIRE(run_command(exe + common + " --out " + l).exit_code == 0);
  REQUIRE(run_command(exe + common + " --contact consistent --out " + c).exit_code == 0);
  CHECK(json_raw(read_file(l + "/summary.json"), {"parameters", "contact"}) == "liggghts");
  CHECK(json_raw(read_file(c + "/summary.json"), {"parameters", "contact"}) == "consistent");
  // the same base and fill, another force law: the trajectories part
  CHECK(read_file(l + "/profiles.csv") != read_file(c + "/profiles.csv"));
  // its checkpoint is found among the compositions' kinds and continues it, not the LIGGGHTS one
  fs::remove_all(r);
  CHECK(run_command(exe + common + " --contact consistent --out " + r + " --stop-at-step 30000").exit_code == 130);
  const auto resumed = run_command(exe + " --restart " + r + "/checkpoint.ckpt --quiet --no-plots");
  INFO(resumed.output);
  REQUIRE(resumed.exit_code == 0);
  CHECK(read_file(c + "/profiles.csv") == read_file(r + "/profiles.csv"));
  const auto bad = run_command(exe + common + " --contact hooke --out " + workdir() + "/contact_bad");
  CHECK(bad.exit_code == 2);
  CHECK(bad.output.find("--contact") != std::string::npos);
  CHECK(bad.output.find("liggghts or consistent") != std::string::npos);
}

TEST_CASE("the MSD and correlation lag times are in the sampling interval actually used: --corr-every in whole steps") {
  // 1e-4 s is 7.31 steps of the default dt: sampled every 7 steps, 4 % less than requested
  const std::string out = workdir() + "/corr_interval";
  const std::string js = run_small(out, "--corr-every 1e-4");
  const double dt = json_number(js, {"parameters", "dt_s"});
  const double interval = json_number(js, {"microscopic", "sample_every_s"});
  REQUIRE(std::floor(1e-4 / dt + 0.5) == 7);
  CHECK(interval == doctest::Approx(7 * dt).epsilon(1e-12));
  // msd.csv: the first rows are lags of 1, 2, 3 ... samples
  std::istringstream msd(read_file(out + "/msd.csv"));
  std::string line;
  std::getline(msd, line);
  std::getline(msd, line);  // header
  std::vector<double> t;
  while (std::getline(msd, line) && t.size() < 4) t.push_back(std::stod(line.substr(0, line.find(','))));
  REQUIRE(t.size() == 4);
  for (std::size_t k = 0; k < t.size(); ++k) {
    CAPTURE(k);
    if (t[k] > 0) CHECK(std::fmod(t[k] / interval + 0.5, 1.0) == doctest::Approx(0.5).epsilon(1e-9));
  }
  CHECK(t.back() > 0);
  CHECK(t.back() == doctest::Approx(std::floor(t.back() / interval + 0.5) * 7 * dt).epsilon(1e-12));
}

TEST_CASE("the ParaView frames (.pvd + .vtu) read back with meshio: every grain with its data") {
  const std::string out = workdir() + "/vtu";
  const std::string js = run_small(out, "--dump-every 0.04");
  // frames every 0.04 s of the 0.1 s measurement, and the final one (0.1 s is no whole number of
  // 0.04 s schedules in steps either)
  const double dt = json_number(js, {"parameters", "dt_s"});
  const auto every = static_cast<std::uint64_t>(0.04 / dt + 0.5), total = static_cast<std::uint64_t>(0.1 / dt + 0.5);
  REQUIRE(total % every != 0);
  const auto expected_frames = static_cast<long>(total / every + 1);
  CHECK(expected_frames == 3);
  // the LAMMPS dump carries each frame's time (ITEM: TIME, as LAMMPS's dump_modify time yes)
  const std::string dump = read_file(out + "/dump.lammpstrj");
  CHECK(count_of(dump, "ITEM: TIMESTEP\n") == 3);
  CHECK(count_of(dump, "ITEM: TIME\n") == 3);
  const double last_time = std::stod(dump.substr(dump.rfind("ITEM: TIME\n") + 11));
  CHECK(last_time == doctest::Approx(json_number(js, {"protocol", "end_s"})).epsilon(1e-9));
  const auto grains = static_cast<long>(json_number(js, {"system", "mobile_grains"}) + json_number(js, {"system", "base_grains"}));
  // meshio (python3-meshio) is an independent reader of VTK's XML formats: it must find the
  // frames the collection lists, each with every grain as a vertex, its data arrays, the glued
  // base grains and plausible contact counts
  const std::string script =
      "import meshio, sys, xml.etree.ElementTree as ET\n"
      "d = sys.argv[1]\n"
      "files = [e.get('file') for e in ET.parse(d + '/frames.pvd').getroot().iter('DataSet')]\n"
      "print('frames', len(files))\n"
      "for f in files:\n"
      "    m = meshio.read(d + '/' + f)\n"
      "    pd = m.point_data\n"
      "    print('grains', len(m.points), m.cells[0].type, len(m.cells[0].data))\n"
      "    print('arrays', ' '.join(sorted(pd)))\n"
      "    print('glued', int(pd['glued'].sum()), 'radius', float(pd['radius'].min()), float(pd['radius'].max()))\n"
      "    print('contacts', float(pd['contacts'].mean()), 'speed', float((pd['velocity'] ** 2).sum(axis=1).max() ** 0.5))\n";
  { std::ofstream(out + "/read_vtu.py") << script; }
  const auto py = run_command("/usr/bin/python3 " + out + "/read_vtu.py " + out);
  INFO(py.output);
  REQUIRE(py.exit_code == 0);  // (apt-get install python3-meshio)
  std::istringstream in(py.output);
  std::string word, line;
  long nframes = 0;
  in >> word >> nframes;
  CHECK(word == "frames");
  CHECK(nframes == expected_frames);
  std::getline(in, line);
  for (long k = 0; k < nframes; ++k) {
    CAPTURE(k);
    long n = 0, cells = 0, glued = 0;
    std::string type, arrays;
    double rmin = 0, rmax = 0, mean_contacts = 0, vmax = 0;
    in >> word >> n >> type >> cells;
    CHECK(n == grains);
    CHECK(type == "vertex");
    CHECK(cells == grains);
    std::getline(in, line);
    std::getline(in, arrays);
    CHECK(arrays == "arrays contacts glued id radius spin velocity");
    in >> word >> glued >> word >> rmin >> rmax;
    CHECK(glued == static_cast<long>(json_number(js, {"system", "base_grains"})));
    CHECK(rmin == doctest::Approx(0.5e-3));
    CHECK(rmax == doctest::Approx(0.5e-3));
    in >> word >> mean_contacts >> word >> vmax;
    CHECK(mean_contacts > 2);  // a dense flowing layer: several contacts per grain
    CHECK(mean_contacts < 12);
    CHECK(vmax > 0.01);  // it flows
    CHECK(vmax < 5);
    std::getline(in, line);
  }
}

TEST_CASE("a measurement that ends on a dump step writes that frame once") {
  // --dump-every = --measure: the schedule's only frame is the final one
  const std::string out = workdir() + "/dump_once";
  run_small(out, "--dump-every 0.1");
  const std::string dump = read_file(out + "/dump.lammpstrj");
  CHECK(count_of(dump, "ITEM: TIMESTEP\n") == 1);
  CHECK(count_of(read_file(out + "/frames.pvd"), "<DataSet ") == 1);
}

TEST_CASE("a corrupted or foreign checkpoint is refused with a clear error") {
  const std::string dir = workdir() + "/badckpt";
  fs::create_directories(dir);
  { std::ofstream(dir + "/junk.ckpt") << "this is not a checkpoint"; }
  const auto r = run_command(exe + " --restart " + dir + "/junk.ckpt --quiet");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("not a rheodem checkpoint") != std::string::npos);
  // a checkpoint of the previous layout (no block sums) is refused by its kind, not misread
  {
    const auto framed = rheodem::io::frame_checkpoint("rheodem-incline/2/" + FrictionalKind::kind(), {1, 2, 3});
    std::ofstream(dir + "/old.ckpt", std::ios::binary).write(reinterpret_cast<const char*>(framed.data()),
                                                           static_cast<std::streamsize>(framed.size()));
  }
  const auto old = run_command(exe + " --restart " + dir + "/old.ckpt --quiet");
  CHECK(old.exit_code == 2);
  CHECK(old.output.find("written by 'rheodem-incline/2/") != std::string::npos);
  auto write_framed = [&](const std::string& file, const std::string& kind, const std::vector<std::uint8_t>& payload) {
    const auto framed = rheodem::io::frame_checkpoint(kind, payload);
    std::ofstream(dir + "/" + file, std::ios::binary)
        .write(reinterpret_cast<const char*>(framed.data()), static_cast<std::streamsize>(framed.size()));
  };
  // a frame of a known kind around an empty payload: a clean refusal (it read past the kinds once)
  write_framed("empty.ckpt", "rheodem-incline/4/" + ConsistentFrictionlessKind::kind(), {});
  const auto empty = run_command(exe + " --restart " + dir + "/empty.ckpt --quiet");
  CHECK(empty.exit_code == 2);
  CHECK(empty.output.find("empty.ckpt") != std::string::npos);
  // a LIGGGHTS-exact state whose stored arguments were edited to ask for the consistent law
  // (the checksum recomputed): refused, not continued in another physics
  rheodem::io::ByteWriter w;
  w.put<std::uint64_t>(2);
  w.put_string("--contact");
  w.put_string("consistent");
  write_framed("edited.ckpt", "rheodem-incline/4/" + FrictionalKind::kind(), w.bytes());
  const auto edited = run_command(exe + " --restart " + dir + "/edited.ckpt --quiet");
  CHECK(edited.exit_code == 2);
  CHECK(edited.output.find("an edited checkpoint") != std::string::npos);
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

TEST_CASE("plots: each figure as PNG and PDF; a plot script that fails is reported in its own words") {
  const std::string out = workdir() + "/plots", small = " --lx 6 --ly 6 --H 6 --tilt-duration 0.1 --max-transient 0.3 --measure 0.1";
  fs::remove_all(out);
  const auto r = run_command(exe + small + " --quiet --out " + out + "/drawn");  // with plots
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  if (r.output.find("plots skipped: no python3") != std::string::npos) {
    MESSAGE("no python3 with numpy and matplotlib here: the plots are not checked");
    return;
  }
  CHECK(r.output.find("warning") == std::string::npos);
  for (const char* f : {"snapshot", "profiles", "timeseries", "msd_vacf"}) {
    CAPTURE(f);
    CHECK(fs::file_size(out + "/drawn/" + f + ".png") > 10000);
    CHECK(read_file(out + "/drawn/" + f + ".pdf").rfind("%PDF", 0) == 0);
  }
  // a python3 first on PATH that breaks profiles.csv, then runs the real script on it
  fs::create_directories(out + "/bin");
  {
    std::ofstream py(out + "/bin/python3");
    py << "#!/bin/sh\nif [ \"$1\" != -c ]; then printf 'z_over_d_from_base,phi\\n1,2,3\\n' > \"$2/profiles.csv\"; fi\n"
          "exec /usr/bin/python3 \"$@\"\n";
  }
  fs::permissions(out + "/bin/python3", fs::perms::owner_all);
  const auto b = run_command("PATH=" + out + "/bin:\"$PATH\" " + exe + small + " --quiet --out " + out + "/broken");
  INFO(b.output);
  CHECK(b.exit_code == 0);  // the run's outputs are complete
  CHECK(count_of(b.output, "plot_incline.py: error: profiles: ValueError: " + out + "/broken/profiles.csv") == 2);  // its message, repeated by the program
  CHECK(b.output.find("incline: warning: the plots failed (plot_incline.py exit status 1): plot_incline.py: error: profiles:") !=
        std::string::npos);
  CHECK(b.output.find("matplotlib") == std::string::npos);
  CHECK(fs::exists(out + "/broken/timeseries.pdf"));  // the other figures are drawn
}

namespace {
// The stored arguments of an incline checkpoint and the rest of its payload.
struct SavedCheckpoint {
  std::string kind;
  std::vector<std::string> args;
  std::vector<std::uint8_t> rest;
};
SavedCheckpoint read_saved(const std::string& path) {
  const auto file = rheodem::io::read_file_bytes(path);
  rheodem::io::ByteReader head(file.data() + sizeof(rheodem::io::checkpoint_magic),
                               file.size() - sizeof(rheodem::io::checkpoint_magic), path);
  head.get<std::uint32_t>();
  SavedCheckpoint s;
  s.kind = head.get_string();
  const auto payload = rheodem::io::unframe_checkpoint(file, s.kind, path);
  rheodem::io::ByteReader r(payload.data(), payload.size(), path);
  const auto n = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < n; ++k) s.args.push_back(r.get_string());
  s.rest.assign(payload.end() - static_cast<std::ptrdiff_t>(r.remaining()), payload.end());
  return s;
}
void write_saved(const std::string& path, const SavedCheckpoint& s) {
  rheodem::io::ByteWriter w;
  w.put<std::uint64_t>(s.args.size());
  for (const auto& a : s.args) w.put_string(a);
  std::vector<std::uint8_t> payload = w.bytes();
  payload.insert(payload.end(), s.rest.begin(), s.rest.end());
  const auto framed = rheodem::io::frame_checkpoint(s.kind, payload);
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(framed.data()), static_cast<std::streamsize>(framed.size()));
}
// A checkpoint rewritten without its stored --dt, as a version that did not store it wrote it.
void drop_stored_dt(const std::string& path) {
  SavedCheckpoint s = read_saved(path);
  const auto d = std::find(s.args.begin(), s.args.end(), "--dt");
  REQUIRE(d != s.args.end());
  s.args.erase(d, d + 2);
  write_saved(path, s);
}
}  // namespace

TEST_CASE("a checkpoint stores the dt it runs at; one without it (an older version's, whose default was 5 % or 10 %) restarts at the dt its clock ran at") {
  const std::string common = " --lx 6 --ly 6 --H 6 --tilt-duration 0.1 --max-transient 0.3 --measure 0.1 --no-plots --quiet --overwrite";
  const std::string a = workdir() + "/dt5_straight", b = workdir() + "/dt5_legacy", c = workdir() + "/dt_default";
  // the default dt's checkpoint names it, to the bit
  fs::remove_all(c);
  CHECK(run_command(exe + common + " --out " + c + " --stop-at-step 2000").exit_code == 130);
  const SavedCheckpoint fresh = read_saved(c + "/checkpoint.ckpt");
  const auto at = std::find(fresh.args.begin(), fresh.args.end(), "--dt");
  REQUIRE(at != fresh.args.end());
  REQUIRE(at + 1 != fresh.args.end());
  const double dt_default = std::stod(*(at + 1));
  CHECK(dt_default == json_number(read_file(c + "/summary.json"), {"parameters", "dt_s"}));
  // a run straight, and stopped with its checkpoint rewritten without --dt, as an older version
  // wrote it: the restart must end where the straight run does
  auto legacy_restart = [&](const std::string& args, const std::string& straight, const std::string& stopped) {
    REQUIRE(run_command(exe + args + " --out " + straight).exit_code == 0);
    fs::remove_all(stopped);
    CHECK(run_command(exe + args + " --out " + stopped + " --stop-at-step 20000").exit_code == 130);
    drop_stored_dt(stopped + "/checkpoint.ckpt");
    const auto resumed = run_command(exe + " --restart " + stopped + "/checkpoint.ckpt --quiet --no-plots");
    INFO(resumed.output);
    REQUIRE(resumed.exit_code == 0);
    CHECK(resumed.output.find("its clock says dt") != std::string::npos);
    CHECK(read_file(straight + "/profiles.csv") == read_file(stopped + "/profiles.csv"));
    return json_number(read_file(stopped + "/summary.json"), {"parameters", "dt_s"});
  };
  // at 5 % of the limiting time (the older default) it restarts at 5 %, at the default at the default
  char five[32];
  std::snprintf(five, sizeof five, "%.17g", 0.5 * dt_default);
  CHECK(legacy_restart(common + " --dt " + five, a, b) == 0.5 * dt_default);
  CHECK(legacy_restart(common, workdir() + "/dt10_straight", workdir() + "/dt10_legacy") == dt_default);
  // --dt 0 asks for the default: the checkpoint stores the dt that default gave, not the 0
  const std::string z = workdir() + "/dt_zero";
  fs::remove_all(z);
  CHECK(run_command(exe + common + " --dt 0 --out " + z + " --stop-at-step 2000").exit_code == 130);
  const SavedCheckpoint zero = read_saved(z + "/checkpoint.ckpt");
  const auto zd = std::find(zero.args.begin(), zero.args.end(), "--dt");
  REQUIRE(zd != zero.args.end());
  REQUIRE(zd + 1 != zero.args.end());
  CHECK(std::stod(*(zd + 1)) == dt_default);
  // a checkpoint without --dt written at step 0, where its clock cannot tell: the default, said so
  const std::string s0 = workdir() + "/dt_step0";
  fs::remove_all(s0);
  CHECK(run_command(exe + common + " --out " + s0 + " --stop-at-step 0").exit_code == 130);
  drop_stored_dt(s0 + "/checkpoint.ckpt");
  const auto resumed0 = run_command(exe + " --restart " + s0 + "/checkpoint.ckpt --quiet --no-plots --stop-at-step 10");
  INFO(resumed0.output);
  CHECK(resumed0.exit_code == 130);
  CHECK(resumed0.output.find("written at step 0") != std::string::npos);
}
