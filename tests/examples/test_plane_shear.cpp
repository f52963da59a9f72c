// plane_shear end to end: a short shear at imposed pressure gives a dense flow whose bulk stress
// balances the wall (sigma_zz = P, mu from the stresses = the wall's -F_x / F_z), with a velocity
// profile between the walls'; bad input is refused before anything is written; the dump holds the
// run's grains and the plots are drawn unless --no-plots.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "rheodem/io/dump_series.hpp"
#include "rheodem/setup/plane_shear.hpp"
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

// Whether the plots can be drawn here: python3 or /usr/bin/python3 imports numpy and matplotlib.
bool have_matplotlib() {
  return run_command("python3 -c 'import numpy, matplotlib' || /usr/bin/python3 -c 'import numpy, matplotlib'").exit_code == 0;
}

// Every frame of a dump, read with the library's reader.
std::vector<rheodem::io::DumpFrame> read_dump(const std::string& path) {
  rheodem::io::DumpSeries series({path});
  std::vector<rheodem::io::DumpFrame> frames;
  for (rheodem::io::DumpFrame f; series.next(f);) frames.push_back(f);
  CHECK(series.repeats() == 0);
  CHECK(series.cut_off().empty());
  return frames;
}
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
  // the plots, where matplotlib is installed
  if (have_matplotlib()) {
    CHECK(fs::file_size(out + "/profiles.png") > 1000);
    CHECK(fs::file_size(out + "/profiles.pdf") > 1000);
  } else {
    MESSAGE("no python3 with numpy and matplotlib: the plots are not checked");
  }
}

TEST_CASE("plane_shear's dump: the final frame holds the run's grains, the walls' glued; --no-plots draws nothing") {
  using namespace rheodem;
  const std::string out = workdir() + "/dump";
  fs::remove_all(out);
  const auto r = run_command(exe + " --lx 6 --ly 6 --H 8 --V 0.4 --transient-strain 2 --measure-strain 2 --quiet --no-plots --out " + out);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(!fs::exists(out + "/profiles.png"));
  CHECK(!fs::exists(out + "/profiles.pdf"));
  const std::string js = read_file(out + "/summary.json");
  const auto frames = read_dump(out + "/dump.lammpstrj");
  REQUIRE(frames.size() == 1);  // without --dump-every: the final frame alone
  const io::DumpFrame& f = frames[0];
  const auto n_mobile = static_cast<std::size_t>(json_number(js, {"system", "mobile_grains"}));
  const auto n_wall = static_cast<std::size_t>(json_number(js, {"system", "wall_grains"}));
  REQUIRE(f.atoms == n_mobile + n_wall);
  CHECK(f.timestep == static_cast<std::uint64_t>(json_number(js, {"run", "steps"})));
  CHECK(f.time == doctest::Approx(json_number(js, {"run", "simulated_s"})).epsilon(1e-15));
  // the cell the run made (the same options and seed make the same cell): ids 1..N in order, the
  // bottom wall where the cell put it, the top wall moved rigidly (along x and z), every mobile
  // grain between the walls
  setup::GrainParams g;
  const real d = g.diameter, lx = 6 * d, ly = 6 * d, dt = json_number(js, {"parameters", "dt_s"});
  const auto n = static_cast<std::size_t>(0.6 * lx * ly * 8 * d / (std::numbers::pi / 6.0 * d * d * d));
  REQUIRE(n == n_mobile);
  const setup::RoughBase base = setup::make_rough_base(g, lx, ly, 1, dt);
  const setup::ShearCell cell = setup::make_shear_cell(g, lx, ly, base, n, 0.3, 1);
  REQUIRE(cell.grains.size() == f.atoms);
  const auto& id = *f.column("id");
  const auto& mobile = *f.column("mobile");
  const auto& radius = *f.column("radius");
  const std::vector<Vec3> xu = f.positions(true);
  std::vector<bool> on_top(f.atoms, false);
  for (const std::uint32_t k : cell.top) on_top[k] = true;
  const auto top0 = cell.top[0];
  const Vec3 shift = xu[top0] - cell.grains.x[top0];  // (the cell's store is in id order: nothing sorted it)
  CHECK(shift[0] > 0);
  std::size_t glued = 0, between = 0;
  for (std::size_t i = 0; i < f.atoms; ++i) {
    CAPTURE(i);
    REQUIRE(id[i] == static_cast<double>(i + 1));
    REQUIRE(cell.grains.id[i] == i);
    CHECK(radius[i] == doctest::Approx(cell.grains.radius[i]).epsilon(1e-8));
    CHECK(mobile[i] == (cell.grains.is_frozen(i) ? 0 : 1));
    if (!cell.grains.is_frozen(i)) continue;
    ++glued;
    const Vec3 expect = cell.grains.x[i] + (on_top[i] ? shift : Vec3::Zero());
    CHECK((xu[i] - expect).norm() < 1e-9 * d);
  }
  CHECK(glued == n_wall);
  // the top wall's surface (the mean bottom of its rough layer's grains) in this frame: the gap
  // near the measurement's mean, every mobile grain between the walls' surfaces (within a grain:
  // some sit in the walls' holes)
  double z_top = 0;
  for (std::size_t k = 0; k < cell.top_layer; ++k) z_top += xu[cell.top[k]][2] - radius[cell.top[k]];
  z_top /= static_cast<double>(cell.top_layer);
  CHECK(std::abs((z_top - cell.bottom_z) / d - json_number(js, {"results", "gap_d"})) < 0.2);
  for (std::size_t i = 0; i < n_mobile; ++i) between += xu[i][2] > cell.bottom_z - d && xu[i][2] < z_top + d;
  CHECK(between == n_mobile);
  // rheodem-analyse reads it: the walls are its glued grains
  const auto a = run_command(std::string(RHEODEM_ANALYSE_EXE) + " --theta 0 --density 2500 --no-plots --out " + out +
                             "/analysed " + out + "/dump.lammpstrj");
  INFO(a.output);
  REQUIRE(a.exit_code == 0);
  const std::string ja = read_file(out + "/analysed/summary.json");
  CHECK(json_number(ja, {"input", "atoms_first_frame"}) == static_cast<double>(f.atoms));
  CHECK(json_number(ja, {"system", "mobile_grains"}) == static_cast<double>(n_mobile));
  CHECK(json_number(ja, {"system", "base_grains"}) == static_cast<double>(n_wall));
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
  // frames every 0.01 s of the measurement: its steps 731, 1462, 2193, and the final one (2917)
  const std::string opts = " --quiet --no-plots --lx 6 --ly 6 --H 8 --V 0.4 --transient-strain 2 --measure-strain 2 --dump-every 0.01";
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
  fs::remove(b + "/copy.ckpt");
  // a dump shorter than the checkpoint recorded (two frames written) is refused
  const std::string c = workdir() + "/short_dump";
  fs::remove_all(c);
  fs::copy(b, c);
  fs::resize_file(c + "/dump.lammpstrj", 100);
  r = run_command(exe + " --quiet --restart " + c + "/checkpoint.ckpt");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("restore the run's dump") != std::string::npos);
  // a frame written after the checkpoint (a run killed later) is dropped by the restart
  {
    std::ofstream d(b + "/dump.lammpstrj", std::ios::app);
    d << "ITEM: TIMESTEP\n99999\n";
  }
  r = run_command(exe + " --quiet --no-plots --restart " + b + "/checkpoint.ckpt");  // (--no-plots goes with --restart)
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(!fs::exists(b + "/profiles.png"));
  CHECK(!fs::exists(b + "/checkpoint.ckpt"));  // a finished run removes it
  const std::string ja = read_file(a + "/summary.json"), jb = read_file(b + "/summary.json");
  CHECK(ja.substr(ja.find("\"results\""), ja.find("\"run\"") - ja.find("\"results\"")) ==
        jb.substr(jb.find("\"results\""), jb.find("\"run\"") - jb.find("\"results\"")));
  CHECK(json_number(ja, {"run", "steps"}) == json_number(jb, {"run", "steps"}));
  CHECK(read_file(a + "/profiles.csv") == read_file(b + "/profiles.csv"));
  // the dump too: each frame once, none lost
  CHECK(read_file(a + "/dump.lammpstrj") == read_file(b + "/dump.lammpstrj"));
  CHECK(read_dump(b + "/dump.lammpstrj").size() == 4);
}
