// rheodem-analyse on dumps written by LIGGGHTS 3.8 itself: a pile settled on a glued base (type
// 2), one atom file and one pair file (compute pair/gran/local pos id force + dump local) per
// frame. The contact stress binned from LIGGGHTS's pairs must carry the weight of the grains above
// (P equal to the hydrostatic pressure from phi) and no shear: this checks the pair layout, the
// side of the force and the periodic branch vectors on real data. Skipped (status 77) without
// LIGGGHTS.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <vector>

#include "support/liggghts_runner.hpp"
#include "support/run_command.hpp"
#include "support/summary_json.hpp"

using namespace rheodem_test;
namespace fs = std::filesystem;

namespace {
const std::string analyse = RHEODEM_ANALYSE_EXE;

// 6 d x 6 d periodic box, a square base of 36 glued grains, 10 layers of 36 grains dropped on it
// (jittered so they do not stack in columns), 0.3 s to settle, then 6 frames 0.01 s apart.
std::string pile_script() {
  const double d = 1e-3;
  const int n = 6;
  std::ostringstream o;
  o << "atom_style granular\natom_modify map array\nboundary p p f\nnewton off\ncommunicate single vel yes\nunits si\n"
    << "region domain block 0 " << n * d << " 0 " << n * d << " 0 " << 20 * d << " units box\ncreate_box 2 domain\n"
    << "neighbor 0.0002 bin\nneigh_modify delay 0\nsoft_particles yes\n"
    << "fix m_E all property/global youngsModulus peratomtype 1e6 1e6\n"
    << "fix m_nu all property/global poissonsRatio peratomtype 0.3 0.3\n"
    << "fix m_e all property/global coefficientRestitution peratomtypepair 2 0.5 0.5 0.5 0.5\n"
    << "fix m_mu all property/global coefficientFriction peratomtypepair 2 0.5 0.5 0.5 0.5\n"
    << "pair_style gran model hertz tangential history\npair_coeff * *\n";
  char line[160];
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      std::snprintf(line, sizeof line, "create_atoms 2 single %.9g %.9g %.9g units box\n", (a + 0.5) * d, (b + 0.5) * d, 0.5 * d);
      o << line;
    }
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.04 * d, 0.04 * d);
  for (int k = 0; k < 10; ++k)
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) {
        std::snprintf(line, sizeof line, "create_atoms 1 single %.9g %.9g %.9g units box\n", (a + 0.5) * d + jitter(rng),
                      (b + 0.5) * d + jitter(rng), (2 + 1.2 * k) * d);
        o << line;
      }
  o << "set group all diameter 0.001 density 2500\ngroup base type 2\ngroup flow type 1\n"
    << "fix gravi all gravity 9.81 vector 0 0 -1\nfix integr flow nve/sphere\nfix glue base freeze\n"
    << "timestep 1e-5\nthermo 10000\ncompute pc all pair/gran/local pos id force\nrun 30000\n"
    << "dump da all custom 1000 atoms.*.dump id type x y z vx vy vz radius\n"
    << "dump dp all local 1000 pairs.*.dump";
  for (int c = 1; c <= 12; ++c) o << " c_pc[" << c << "]";
  o << "\nrun 5000\n";
  return o.str();
}

}  // namespace

TEST_CASE("LIGGGHTS's own atom and pair dumps: the binned contact stress carries the weight of the pile") {
  if (!liggghts_available()) {
    std::fprintf(stderr, "\n*** SKIPPED: LIGGGHTS not found (apt-get install liggghts). The analysis of LIGGGHTS's "
                         "dumps did NOT run. ***\n\n");
    std::exit(77);
  }
  const char* w = std::getenv("RHEODEM_TEST_WORKDIR");
  const fs::path dir = fs::absolute(fs::path(w ? w : "/tmp/rheodem_test_work") / "analyse_liggghts");
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    std::ofstream(dir / "in.pile") << pile_script();
  }
  const std::string exe = liggghts_detail::liggghts_executable();
  const auto run = run_command("cd " + liggghts_detail::shell_quote(dir.string()) + " && " + liggghts_detail::shell_quote(exe) +
                               " -in in.pile -log log.liggghts > screen.txt");
  INFO(read_file((dir / "log.liggghts").string()).substr(0, 4000));
  REQUIRE(run.exit_code == 0);
  const std::string out = (dir / "out").string();
  const auto r = run_command(analyse + " --theta 0 --density 2500 --glued-type 2 --dt 1e-5 --no-plots --quiet --out " + out +
                             " --contacts '" + (dir / "pairs.*.dump").string() + "' '" + (dir / "atoms.*.dump").string() + "'");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string js = read_file(out + "/summary.json");
  CHECK(json_number(js, {"input", "frames"}) == 6);
  CHECK(json_number(js, {"input", "contact_frames"}) == 6);
  CHECK(json_number(js, {"system", "base_grains"}) == 36);
  CHECK(json_number(js, {"system", "mobile_grains"}) == 360);
  const double h = json_number(js, {"results", "H_d"});
  CHECK(h > 7);
  // in the bulk (1 d above the base to 2 d below the surface) sigma_zz from the pairs is the
  // weight above: within 5 % (the slab average of a plane stress against its value at the centre,
  // LIGGGHTS's 6 printed digits, a pile not quite at rest); a force on the wrong grain or a branch
  // across the box would change its sign or size
  const auto p = read_csv(out + "/profiles.csv");
  int slabs = 0;
  for (std::size_t k = 0; k < p.at("z_m").size(); ++k) {
    const double zb = p.at("z_over_d_from_base")[k];
    if (zb < 1 || zb > h - 2) continue;
    CAPTURE(zb);
    CHECK(std::abs(p.at("P_Pa")[k] / p.at("P_hydrostatic_Pa")[k] - 1) < 0.05);
    ++slabs;
  }
  CHECK(slabs >= 4);
  // a pile at rest on a level base: no shear stress
  CHECK(std::abs(json_number(js, {"results", "mu_bulk"})) < 0.01);
}
