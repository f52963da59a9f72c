// The LAMMPS/LIGGGHTS dump reader: rheodem's own dump reads back value for value (to the printed
// digits), foreign layouts (column order and subset, scaled coordinates, ITEM: TIME, a LIGGGHTS
// dump written by LIGGGHTS itself) read as they are meant, and bad input is an error naming the
// frame, the line and the column, after the good frames before it.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "rheodem/io/lammps_dump.hpp"
#include "rheodem/io/lammps_dump_reader.hpp"
#include "rheodem/rheodem.hpp"
#include "support/liggghts_runner.hpp"

using namespace rheodem;
namespace fs = std::filesystem;

namespace {
fs::path workdir() {
  const char* w = std::getenv("RHEODEM_TEST_WORKDIR");
  const fs::path d = fs::path(w ? w : "/tmp/rheodem_test_work") / "dump_reader";
  fs::create_directories(d);
  return d;
}
fs::path write(const std::string& name, const std::string& text) {
  const fs::path p = workdir() / name;
  std::ofstream(p) << text;
  return p;
}
std::string error_of(const fs::path& p, std::size_t* good = nullptr) {
  io::DumpReader r(p);
  io::DumpFrame f;
  std::size_t n = 0;
  try {
    while (r.next(f)) ++n;
  } catch (const io::DumpError& e) {
    if (good) *good = n;
    return e.what();
  }
  if (good) *good = n;
  return "";
}
const char* const header =
    "ITEM: TIMESTEP\n10\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp ff\n0 2\n0 4\n-1 1\n";
}  // namespace

TEST_CASE("rheodem's own dump reads back: ids, types, radii, positions, velocities, spins, time, box") {
  ParticleStore s;
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0, 1);
  for (int k = 0; k < 50; ++k)
    s.add({.x = Vec3(u(rng), u(rng), u(rng)) * 5e-3, .v = Vec3(u(rng) - 0.5, u(rng), u(rng)), .omega = Vec3(u(rng), 3 * u(rng), -u(rng)),
           .radius = 0.4e-3 + 0.2e-3 * u(rng)});
  for (int k = 0; k < 7; ++k) s.image[static_cast<std::size_t>(k)] = {k - 3, 2, 0};  // some grains crossed x and y
  boundary::Box box{Vec3::Zero(), Vec3(5e-3, 5e-3, 0), {true, true, false}};
  const fs::path p = workdir() / "own.lammpstrj";
  {
    std::ofstream o(p);
    io::write_lammps_dump_frame(o, s, box, 0.0, 6e-3, 100, 0.125, [](std::uint32_t id) { return id; });
    io::write_lammps_dump_frame(o, s, box, 0.0, 6e-3, 200, NAN, [](std::uint32_t id) { return id; });
  }
  io::DumpReader r(p);
  io::DumpFrame f;
  REQUIRE(r.next(f));
  CHECK(f.timestep == 100);
  CHECK(f.time == 0.125);
  CHECK(f.atoms == 50);
  CHECK(f.periodic[0]);
  CHECK(f.periodic[1]);
  CHECK_FALSE(f.periodic[2]);
  CHECK(f.hi[0] == doctest::Approx(5e-3));
  CHECK(f.hi[2] == doctest::Approx(6e-3));
  const auto x = f.positions(false), xu = f.positions(true), v = f.vectors("vx", "vy", "vz"),
             w = f.vectors("omegax", "omegay", "omegaz");
  const auto r_ = f.radii();
  REQUIRE(x.size() == 50);
  REQUIRE(r_.size() == 50);
  for (std::size_t i = 0; i < 50; ++i) {
    CAPTURE(i);
    CHECK((*f.column("id"))[i] == i + 1);
    CHECK((x[i] - s.x[i]).norm() < 1e-14);  // %.12g of values ~1e-3
    const Vec3 unwrapped = s.x[i] + Vec3(s.image[i][0] * 5e-3, s.image[i][1] * 5e-3, 0);
    CHECK((xu[i] - unwrapped).norm() < 1e-13);
    CHECK((v[i] - s.v[i]).norm() < 1e-8 * s.v[i].norm() + 1e-15);
    CHECK((w[i] - s.omega[i]).norm() < 1e-8 * s.omega[i].norm() + 1e-15);
    CHECK(r_[i] == doctest::Approx(s.radius[i]).epsilon(1e-8));
  }
  REQUIRE(r.next(f));
  CHECK(f.timestep == 200);
  CHECK(std::isnan(f.time));
  CHECK_FALSE(r.next(f));
  CHECK(r.frames_read() == 2);
}

TEST_CASE("a foreign layout: any column order and subset, scaled coordinates, diameters") {
  const auto p = write("subset.dump", std::string(header) + "ITEM: ATOMS vz id zs type xs ys diameter\n" +
                                          "0.5 7 0.25 2 0.5 0.75 0.002\n-1 8 1 1 0 0.5 0.001\n");
  io::DumpReader r(p);
  io::DumpFrame f;
  REQUIRE(r.next(f));
  CHECK(f.columns == std::vector<std::string>{"vz", "id", "zs", "type", "xs", "ys", "diameter"});
  const auto x = f.positions();
  REQUIRE(x.size() == 2);
  CHECK(x[0] == Vec3(1.0, 3.0, -0.5));  // lo + fraction (hi - lo)
  CHECK(x[1] == Vec3(0.0, 2.0, 1.0));
  CHECK(f.radii() == std::vector<double>{0.001, 0.0005});
  CHECK((*f.column("vz"))[1] == -1);
  CHECK(f.vectors("vx", "vy", "vz").empty());  // only vz: no velocity vectors, not zeros
  CHECK_FALSE(f.has("vx"));
  // a dump without any x column has no positions (an empty list, for the caller to report)
  const auto q = write("nox.dump", std::string(header) + "ITEM: ATOMS id y z\n1 0 0\n2 1 1\n");
  io::DumpReader rq(q);
  REQUIRE(rq.next(f));
  CHECK(f.positions().empty());
}

TEST_CASE("an error says whether the file ended inside the frame (cut off) or the frame is malformed") {
  const std::string good = std::string(header) + "ITEM: ATOMS id x y z\n1 0 0 0\n2 1 1 1\n";
  auto cut_off = [](const fs::path& p) {
    io::DumpReader r(p);
    io::DumpFrame f;
    try {
      while (r.next(f)) {
      }
    } catch (const io::DumpError& e) {
      return e.cut_off();
    }
    FAIL("no error");
    return false;
  };
  CHECK(cut_off(write("cut_rows.dump", good + std::string(header) + "ITEM: ATOMS id x y z\n1 0 0 0\n")));
  CHECK(cut_off(write("cut_head.dump", good + "ITEM: TIMESTEP\n20\nITEM: NUMB")));
  // the last row without its newline: digits may be missing ("1 0.25" cut to "1 0.2")
  CHECK(cut_off(write("cut_digits.dump", good + std::string(header) + "ITEM: ATOMS id x y z\n1 0 0 0\n2 1 1 0.2")));
  CHECK_FALSE(cut_off(write("malformed.dump", good + std::string(header) + "ITEM: ATOMS id x y z\n1 0 zz 0\n2 1 1 1\n")));
  CHECK_FALSE(cut_off(write("short_row.dump", good + std::string(header) + "ITEM: ATOMS id x y z\n1 0 0\n2 1 1 1\n")));
}

TEST_CASE("bad frames are errors naming the frame, the line and the column; the frames before them are read") {
  const std::string good = std::string(header) + "ITEM: ATOMS id x y z\n1 0 0 0\n2 1 1 1\n";
  std::size_t frames = 0;
  // truncated in the third frame's rows
  auto e = error_of(write("trunc.dump", good + good + std::string(header) + "ITEM: ATOMS id x y z\n1 0 0 0\n"), &frames);
  CHECK(frames == 2);
  CHECK(e.find("frame 3") != std::string::npos);
  CHECK(e.find("2 atoms announced, 1 present") != std::string::npos);
  // truncated in the header
  e = error_of(write("trunc_head.dump", good + "ITEM: TIMESTEP\n20\nITEM: NUMBER OF ATOMS\n"), &frames);
  CHECK(frames == 1);
  CHECK(e.find("frame 2") != std::string::npos);
  CHECK(e.find("the number of atoms") != std::string::npos);
  // a value that is not a number: its column, frame and line
  e = error_of(write("nan.dump", good + std::string(header) + "ITEM: ATOMS id x y z\n1 0 zz 0\n2 1 1 1\n"), &frames);
  CHECK(frames == 1);
  CHECK(e.find("frame 2, line 21") != std::string::npos);  // 11 lines of frame 1, 8 of header, ATOMS, the row
  CHECK(e.find("column 'y'") != std::string::npos);
  // short and long rows
  CHECK(error_of(write("short.dump", std::string(header) + "ITEM: ATOMS id x y z\n1 0 0\n2 1 1 1\n")).find("has 3 values") !=
        std::string::npos);
  CHECK(error_of(write("long.dump", std::string(header) + "ITEM: ATOMS id x y z\n1 0 0 0 9\n2 1 1 1\n"))
            .find("more values than the header's 4 columns") != std::string::npos);
  // a triclinic box, a column named twice, something that is not a dump
  CHECK(error_of(write("tri.dump", "ITEM: TIMESTEP\n1\nITEM: NUMBER OF ATOMS\n0\nITEM: BOX BOUNDS xy xz yz pp pp pp\n0 1 0\n"
                                   "0 1 0\n0 1 0\nITEM: ATOMS id\n"))
            .find("triclinic") != std::string::npos);
  CHECK(error_of(write("twice.dump", std::string(header) + "ITEM: ATOMS id x x\n1 0 0\n2 1 1\n")).find("'x' appears twice") !=
        std::string::npos);
  CHECK(error_of(write("csv.dump", "t,x\n0,1\n")).find("expected ITEM: TIMESTEP") != std::string::npos);
  CHECK_THROWS_AS(io::DumpReader{workdir()}, io::DumpError);  // a directory
  CHECK_THROWS_AS(io::DumpReader{workdir() / "missing.dump"}, io::DumpError);
}

TEST_CASE("a dump written by LIGGGHTS itself reads as the LIGGGHTS comparison's own parser reads it") {
  if (!rheodem_test::liggghts_available()) {
    MESSAGE("liggghts not installed (apt-get install liggghts): skipped");
    return;
  }
  rheodem_test::Scenario sc;  // two grains meeting obliquely, spinning: paper grains, Hertz + history
  sc.name = "dump_reader";
  sc.youngs_modulus = {1e6};
  sc.poisson_ratio = {0.3};
  sc.restitution = {0.5};
  sc.friction = {0.5};
  sc.rolling_friction = {0.01};
  sc.rolling_viscous_damping = {0.3};
  sc.box_lo = {-5e-3, -5e-3, -5e-3};
  sc.box_hi = {5e-3, 5e-3, 5e-3};
  sc.nsteps = 40;
  sc.grains = {{.id = 1, .x = {-0.52e-3, 0, 0}, .v = {0.5, 0.1, 0}, .omega = {0, 0, 30}},
               {.id = 2, .x = {0.52e-3, 0.05e-3, 0}, .v = {-0.5, 0, 0}}};
  const auto rows = rheodem_test::run_liggghts(sc, (workdir() / "liggghts").string());
  io::DumpReader r(workdir() / "liggghts" / "dump.trace");
  io::DumpFrame f;
  std::size_t k = 0, frames = 0;
  while (r.next(f)) {
    ++frames;
    const auto x = f.positions(false), v = f.vectors("vx", "vy", "vz");
    REQUIRE(x.size() == f.atoms);
    REQUIRE(v.size() == f.atoms);
    for (std::size_t i = 0; i < f.atoms; ++i, ++k) {
      REQUIRE(k < rows.size());
      for (int a = 0; a < 3; ++a) {
        CHECK(x[i][a] == rows[k].x[static_cast<std::size_t>(a)]);
        CHECK(v[i][a] == rows[k].v[static_cast<std::size_t>(a)]);
      }
    }
  }
  CHECK(frames == static_cast<std::size_t>(sc.nsteps + 1));
  CHECK(k == rows.size());
}

TEST_CASE("a dump local frame (pairs of LIGGGHTS 3.8's compute pair/gran/local pos id force) reads row by row") {
  // as LIGGGHTS 3.8 wrote it (header with a trailing blank, 6 digits)
  const std::string pairs =
      "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ENTRIES\n2\nITEM: BOX BOUNDS pp pp ff\n0 0.004\n0 0.004\n0 0.01\n"
      "ITEM: ENTRIES c_pc[1] c_pc[2] c_pc[3] c_pc[4] c_pc[5] c_pc[6] c_pc[7] c_pc[8] c_pc[9] c_pc[10] c_pc[11] c_pc[12] \n"
      "0.0001 0.002 0.0021 0.0039 0.002 0.002 4 3 1 0.224133 0 0.112066 \n"
      "0.002 0.002 0.002 0.0023 0.002 0.00295 1 2 0 -2.54018e-05 0 -8.04392e-05 \n";
  io::DumpReader r(write("pairs.dump", pairs + pairs));
  io::DumpFrame f;
  REQUIRE(r.next(f));
  CHECK(f.local);
  CHECK(f.atoms == 2);
  REQUIRE(f.columns.size() == 12);
  CHECK(f.columns[6] == "c_pc[7]");
  CHECK((*f.column("c_pc[7]"))[1] == 1);
  CHECK((*f.column("c_pc[12]"))[1] == -8.04392e-05);
  CHECK(f.periodic[0]);
  CHECK_FALSE(f.periodic[2]);
  CHECK(f.positions().empty());  // no atom positions in a pair dump
  REQUIRE(r.next(f));
  CHECK_FALSE(r.next(f));
  // an entries frame needs ITEM: ENTRIES; a truncated one counts entries
  const std::string head = "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ENTRIES\n2\nITEM: BOX BOUNDS pp pp ff\n0 1\n0 1\n0 1\n";
  CHECK(error_of(write("pairs_atoms.dump", head + "ITEM: ATOMS id x\n1 0\n2 0\n")).find("expected ITEM: ENTRIES") != std::string::npos);
  CHECK(error_of(write("pairs_trunc.dump", head + "ITEM: ENTRIES a b\n1 0\n")).find("2 entries announced, 1 present") !=
        std::string::npos);
}
