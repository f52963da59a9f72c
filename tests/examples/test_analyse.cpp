// rheodem-analyse end to end: on the dump of a short incline run it gives the incline's own
// profile numbers for the same frames; on a foreign-style dump (some columns only, glued grains
// by type, one file per frame, no times, gzip) the same numbers again; without contacts mu and I
// are null with a reason; bad input is refused, naming the flag, column or frame, before
// anything is written; with a pair dump the contact stress gives P and mu.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "rheodem/setup/protocol.hpp"
#include "support/run_command.hpp"
#include "support/summary_json.hpp"

using namespace rheodem_test;
namespace fs = std::filesystem;

namespace {
std::string workdir() {
  const char* w = std::getenv("RHEODEM_TEST_WORKDIR");
  return std::string(w ? w : "/tmp/rheodem_test_work") + "/analyse";
}
const std::string incline = RHEODEM_INCLINE_EXE;
const std::string analyse = RHEODEM_ANALYSE_EXE;

// A short incline run whose dump frames are exactly its profile samples: --dt 1e-5 makes 500
// steps per sample and 20 samples in 0.1 s (its last frame is written twice: the dump's final
// frame repeats the last sample's step).
const std::string& incline_run() {
  static const std::string out = [] {
    const std::string o = workdir() + "/incline";
    const auto r = run_command(incline + " --lx 6 --ly 6 --H 6 --tilt-duration 0.1 --max-transient 0.3 --measure 0.1 --dt 1e-5 "
                                         "--sample-every 0.005 --dump-every 0.005 --no-plots --quiet --overwrite --out " + o);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    return o;
  }();
  return out;
}

// The frames of a dump as text blocks (each from its ITEM: TIME or ITEM: TIMESTEP line).
std::vector<std::string> frames_of(const std::string& dump) {
  std::vector<std::string> f;
  std::istringstream in(read_file(dump));
  std::string line, cur;
  while (std::getline(in, line)) {
    // a frame begins at ITEM: TIME, or at ITEM: TIMESTEP where the block has one already
    const bool begins = line == "ITEM: TIME" || (line == "ITEM: TIMESTEP" && cur.find("ITEM: TIMESTEP") != std::string::npos);
    if (begins && !cur.empty()) {
      f.push_back(cur);
      cur.clear();
    }
    cur += line + "\n";
  }
  if (!cur.empty()) f.push_back(cur);
  return f;
}

// A frame rewritten as a foreign code would write it: columns id type z vx vy vz, glued grains
// of type 2 (rheodem's mobile column dropped), no ITEM: TIME.
std::string foreign_frame(const std::string& frame) {
  std::istringstream in(frame);
  std::string line, out;
  std::vector<std::string> cols;
  bool atoms = false, skip_time = false;
  while (std::getline(in, line)) {
    if (line == "ITEM: TIME") {
      skip_time = true;
      continue;
    }
    if (skip_time) {
      skip_time = false;
      continue;
    }
    if (line.rfind("ITEM: ATOMS", 0) == 0) {
      std::istringstream h(line.substr(11));
      for (std::string c; h >> c;) cols.push_back(c);
      out += "ITEM: ATOMS id type z vx vy vz\n";
      atoms = true;
      continue;
    }
    if (!atoms) {
      out += line + "\n";
      continue;
    }
    std::istringstream r(line);
    std::map<std::string, std::string> v;
    for (const auto& c : cols) r >> v[c];
    out += v["id"] + " " + (v["mobile"] == "0" ? "2" : "1") + " " + v["z"] + " " + v["vx"] + " " + v["vy"] + " " + v["vz"] + "\n";
  }
  return out;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  REQUIRE(f.good());
}

// Relative agreement to the dump's printed digits (positions 12, velocities and radii 9).
void check_close(double a, double b, double rel = 1e-6) {
  CHECK(std::isfinite(a));
  CHECK(std::abs(a - b) <= rel * std::max(std::abs(b), 1e-300) + 1e-15);
}
}  // namespace

TEST_CASE("on the incline's own dump, rheodem-analyse gives the incline's profile numbers; mu and I are null with a reason") {
  const std::string run = incline_run();
  const std::string out = workdir() + "/same";
  fs::remove_all(out);
  const auto r = run_command(analyse + " --theta 24 --density 2500 --no-plots --quiet --out " + out + " " + run + "/dump.lammpstrj");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string mine = read_file(out + "/summary.json"), theirs = read_file(run + "/summary.json");
  // every frame once (the incline writes a measurement's last frame once): the 20 frames are its 20 samples
  CHECK(json_number(mine, {"input", "repeated_frames_skipped"}) == 0);
  CHECK(json_number(mine, {"results", "profile_samples"}) == json_number(theirs, {"results", "profile_samples"}));
  CHECK(json_number(mine, {"system", "base_top_m"}) == doctest::Approx(json_number(theirs, {"system", "base_top_m"})).epsilon(1e-9));
  for (const char* key : {"H_d", "phi_bulk", "gammadot_bulk_per_s", "dvx2_bulk_m2_per_s2", "v_surface_m_per_s", "H_d_error",
                          "phi_bulk_error", "gammadot_bulk_per_s_error", "v_surface_m_per_s_error"}) {
    CAPTURE(key);
    check_close(json_number(mine, {"results", key}), json_number(theirs, {"results", key}));
  }
  check_close(json_number(mine, {"results", "bagnold", "A_per_sqrt_m_s"}), json_number(theirs, {"results", "bagnold", "A_per_sqrt_m_s"}));
  check_close(json_number(mine, {"microscopic", "lc_over_d"}), json_number(theirs, {"microscopic", "lc_over_d"}));
  // no contacts in a dump: no stress-based mu or I, said in the summary and on stderr
  CHECK(json_raw(mine, {"results", "mu_bulk"}) == "null");
  CHECK(json_raw(mine, {"results", "I_bulk"}) == "null");
  CHECK(json_raw(mine, {"results", "mu_bulk_reason"}).find("contact") != std::string::npos);
  CHECK(json_raw(mine, {"unavailable", "results.mu_bulk"}).find("contact") != std::string::npos);
  CHECK(r.output.find("not computed: results.mu_bulk") != std::string::npos);
  // the hydrostatic I stands in for the stress-based one: within 10 % in a steady layer
  const double i_hyd = json_number(mine, {"results", "I_bulk_hydrostatic"}), i = json_number(theirs, {"results", "I_bulk"});
  CHECK(std::abs(i_hyd / i - 1) < 0.1);
  // the profiles, slab by slab; stress columns that need contacts are NaN, the kinetic one is kept
  const auto a = read_csv(out + "/profiles.csv"), b = read_csv(run + "/profiles.csv");
  REQUIRE(a.at("z_m").size() == b.at("z_m").size());
  for (const char* col : {"z_m", "phi", "vx_m_per_s", "dvx2_m2_per_s2", "szz_kinetic_Pa", "P_hydrostatic_Pa", "z_over_d_from_base"})
    for (std::size_t k = 0; k < a.at(col).size(); ++k) {
      CAPTURE(col);
      CAPTURE(k);
      const double x = a.at(col)[k], y = b.at(col)[k];
      if (std::isnan(y)) CHECK(std::isnan(x));
      else CHECK(std::abs(x - y) <= 1e-6 * std::abs(y) + 1e-12);
    }
  for (double v : a.at("mu")) CHECK(std::isnan(v));
  for (double v : a.at("P_Pa")) CHECK(std::isnan(v));
  for (const char* f : {"msd.csv", "vacf.csv", "slabs_microscopic.csv"}) CHECK(fs::exists(out + "/" + f));
}

TEST_CASE("a foreign-style dump series: some columns only, glued grains by type, one file per frame, no times, gzip") {
  const std::string run = incline_run();
  const std::string dir = workdir() + "/foreign", out = workdir() + "/foreign_out";
  fs::remove_all(dir);
  fs::remove_all(out);
  fs::create_directories(dir);
  const auto frames = frames_of(run + "/dump.lammpstrj");
  REQUIRE(frames.size() == 20);
  // frame.1.dump ... frame.20.dump: only natural order puts frame.10 after frame.9
  for (std::size_t k = 0; k < frames.size(); ++k) write_text(dir + "/frame." + std::to_string(k + 1) + ".dump", foreign_frame(frames[k]));
  const std::string common = " --theta 24 --density 2500 --no-plots --quiet --overwrite";
  const auto r = run_command(analyse + common + " --glued-type 2 --diameter 1e-3 --dt 1e-5 --out " + out + " '" + dir + "/frame.*.dump'");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string mine = read_file(out + "/summary.json"), theirs = read_file(run + "/summary.json");
  CHECK(json_number(mine, {"input", "frames"}) == 20);
  CHECK(json_number(mine, {"system", "base_grains"}) > 0);
  for (const char* key : {"H_d", "phi_bulk", "v_surface_m_per_s", "gammadot_bulk_per_s"}) {
    CAPTURE(key);
    check_close(json_number(mine, {"results", key}), json_number(theirs, {"results", key}));
  }
  // times from the timesteps and --dt: the correlations are computed, at the dump interval
  CHECK(json_number(mine, {"microscopic", "samples"}) == 20);
  check_close(json_number(mine, {"microscopic", "sample_every_s"}), 0.005, 1e-9);
  // without --dt the frames have no times: no correlations, and the reason says what to give
  const auto r2 = run_command(analyse + common + " --glued-type 2 --diameter 1e-3 --out " + out + " '" + dir + "/frame.*.dump'");
  CHECK(r2.exit_code == 0);
  CHECK(json_raw(read_file(out + "/summary.json"), {"unavailable", "microscopic.D_z_msd_m2_per_s"}).find("--dt") != std::string::npos);
#ifdef RHEODEM_ANALYSE_ZLIB
  // the incline's dump gzip-compressed gives the plain dump's numbers, to the last digit
  const std::string gz = dir + "/dump.lammpstrj.gz";
  if (run_command("gzip -c '" + run + "/dump.lammpstrj' > '" + gz + "'").exit_code == 0) {
    REQUIRE(run_command(analyse + common + " --out " + out + " '" + run + "/dump.lammpstrj'").exit_code == 0);
    const std::string plain = read_file(out + "/summary.json");
    const auto r3 = run_command(analyse + common + " --out " + out + " '" + gz + "'");
    INFO(r3.output);
    REQUIRE(r3.exit_code == 0);
    const std::string zipped = read_file(out + "/summary.json");
    CHECK(json_number(zipped, {"input", "frames"}) == 20);
    for (const char* key : {"H_d", "phi_bulk", "v_surface_m_per_s", "gammadot_bulk_per_s", "phi_bulk_error"}) {
      CAPTURE(key);
      CHECK(json_raw(zipped, {"results", key}) == json_raw(plain, {"results", key}));
    }
  }
#endif
}

TEST_CASE("bad input gives a clear error naming the flag, column or frame, exit code 2, and writes nothing") {
  const std::string run = incline_run();
  const std::string dir = workdir() + "/bad";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto frames = frames_of(run + "/dump.lammpstrj");
  REQUIRE(frames.size() > 3);
  const std::string dump = run + "/dump.lammpstrj";
  {  // frame 3 with a value that is not a number
    std::string f3 = frames[2];
    const auto at = f3.find('\n', f3.find("ITEM: ATOMS")) + 1;
    f3.replace(f3.find(' ', at) + 1, 1, "abc ");
    write_text(dir + "/bad_value.dump", frames[0] + frames[1] + f3);
  }
  write_text(dir + "/cut_only.dump", frames[0].substr(0, frames[0].size() / 2));
  {  // no height column
    std::string f = frames[0];
    const auto at = f.find("ITEM: ATOMS");
    f.replace(at, f.find('\n', at) - at, "ITEM: ATOMS id type mobile radius x y q xu yu zu vx vy vz omegax omegay omegaz fx fy fz");
    f.replace(f.find(" zu "), 4, " qu ");
    write_text(dir + "/no_z.dump", f);
  }
  write_text(dir + "/early.dump", frames[0]);
  write_text(dir + "/late.dump", frames[5]);
  struct Case {
    std::string args, must_mention;
  };
  const std::string ok = " --density 2500 ";
  const Case cases[] = {
      {"--theta 95" + ok + dump, "--theta"},
      {"--theta 24 --bogus 1" + ok + dump, "--bogus"},
      {"--theta 24 --bin-width 0" + ok + dump, "--bin-width"},
      {"--theta 24 --blocks 1" + ok + dump, "[2, 100]"},
      {"--theta 24 --diameter -1" + ok + dump, "--diameter"},
      {"--theta 24 --glued-type -1" + ok + dump, "--glued-type"},
      {"--theta 24 " + dump, "--density"},  // no mass column, no --density
      {"--theta 24" + ok, "DUMP"},
      {"--theta 24" + ok + dir + "/missing.dump", "missing.dump"},
      {"--theta 24" + ok + "'" + dir + "/none*.dump'", "matches no file"},
      {"--theta 24" + ok + dir + "/bad_value.dump", "frame 3"},
      {"--theta 24" + ok + dir + "/cut_only.dump", "no complete frame"},
      {"--theta 24" + ok + dir + "/no_z.dump", "height column"},
      {"--theta 24 --glued-type 2" + ok + dir + "/no_z.dump", "height column"},
      {"--theta 24" + ok + dir + "/late.dump " + dir + "/early.dump", "time order"},
  };
  for (const auto& c : cases) {
    const std::string out = dir + "/out";
    fs::remove_all(out);
    const auto r = run_command(analyse + " --quiet --no-plots --out " + out + " " + c.args);
    CAPTURE(c.args);
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find(c.must_mention) != std::string::npos);
    CHECK(!fs::exists(out));
  }
  {  // bad value: the message names the column and the value
    const auto r = run_command(analyse + " --quiet --no-plots --theta 24" + ok + "--out " + dir + "/out " + dir + "/bad_value.dump");
    CHECK(r.output.find("column 'type'") != std::string::npos);
    CHECK(r.output.find("abc") != std::string::npos);
  }
  {  // --glued-type needs a type column
    std::string f = foreign_frame(frames[0]);
    f.replace(f.find("id type z"), 9, "id kind z");
    write_text(dir + "/no_type.dump", f);
    const auto r = run_command(analyse + " --quiet --no-plots --theta 24 --diameter 1e-3 --glued-type 2" + ok + "--out " + dir +
                               "/out " + dir + "/no_type.dump");
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("type column") != std::string::npos);
  }
  {  // results are not overwritten without --overwrite
    const std::string out = dir + "/kept";
    fs::remove_all(out);
    REQUIRE(run_command(analyse + " --quiet --no-plots --theta 24" + ok + "--out " + out + " " + dump).exit_code == 0);
    const std::string before = read_file(out + "/summary.json");
    const auto r = run_command(analyse + " --quiet --no-plots --theta 20" + ok + "--out " + out + " " + dump);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("--overwrite") != std::string::npos);
    CHECK(read_file(out + "/summary.json") == before);
  }
}

TEST_CASE("a dump whose last frame is cut off: the frame and file are named, the frames before it analysed") {
  const std::string run = incline_run();
  const std::string dir = workdir() + "/cut";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto frames = frames_of(run + "/dump.lammpstrj");
  REQUIRE(frames.size() > 6);
  std::string first6;
  for (int k = 0; k < 6; ++k) first6 += frames[static_cast<std::size_t>(k)];
  write_text(dir + "/whole.dump", first6);
  // a run killed while writing its 7th frame: cut in the middle of a row
  write_text(dir + "/cut.dump", first6 + frames[6].substr(0, frames[6].size() / 2));
  const auto whole = run_command(analyse + " --theta 24 --density 2500 --no-plots --quiet --out " + dir + "/whole " + dir + "/whole.dump");
  const auto cut = run_command(analyse + " --theta 24 --density 2500 --no-plots --quiet --out " + dir + "/out " + dir + "/cut.dump");
  INFO(cut.output);
  REQUIRE(whole.exit_code == 0);
  REQUIRE(cut.exit_code == 0);
  CHECK(cut.output.find(dir + "/cut.dump: frame 7") != std::string::npos);
  const std::string a = read_file(dir + "/out/summary.json"), b = read_file(dir + "/whole/summary.json");
  CHECK(json_number(a, {"input", "frames"}) == 6);
  const auto listed = a.find("\"cut_off_frames_skipped\"");
  REQUIRE(listed != std::string::npos);
  CHECK(a.find("cut.dump: frame 7", listed) < a.find("\"first_timestep\"", listed));
  // the six whole frames, and nothing of the seventh
  for (const char* key : {"H_d", "phi_bulk", "v_surface_m_per_s", "gammadot_bulk_per_s"}) {
    CAPTURE(key);
    CHECK(json_raw(a, {"results", key}) == json_raw(b, {"results", key}));
  }
}

TEST_CASE("rheodem-analyse --help lists the flags") {
  const auto r = run_command(analyse + " --help");
  CHECK(r.exit_code == 0);
  for (const char* f : {"--theta", "--diameter", "--density", "--glued-type", "--dt", "--out", "--overwrite"}) CHECK(r.output.find(f) != std::string::npos);
}

namespace {
// A static simple-cubic stack (2 x 2 columns, n layers of diameter d, slabs aligned with the
// layers) whose vertical contacts carry the weight of the grains above and a shear force -mu_in
// times it, in LIGGGHTS's pair dump layout; the velocities shear at rate gd.
struct Stack {
  int n = 8;
  double d = 1e-3, rho = 2500, mu_in = 0.3, gd = 10;
};
void write_stack(const Stack& s, const std::string& dir, std::uint64_t pair_step_shift = 0) {
  const double m = s.rho * M_PI / 6 * s.d * s.d * s.d, g = rheodem::setup::standard_gravity;
  auto id = [](int a, int b, int k) { return k * 4 + a * 2 + b + 1; };
  char buf[512];
  std::snprintf(buf, sizeof buf, "ITEM: BOX BOUNDS pp pp ff\n0 %.17g\n0 %.17g\n0 %.17g\n", 2 * s.d, 2 * s.d, (s.n + 2) * s.d);
  const std::string box = buf;
  std::string atoms, pairs;
  for (std::uint64_t step : {0, 100, 200}) {
    atoms += "ITEM: TIMESTEP\n" + std::to_string(step) + "\nITEM: NUMBER OF ATOMS\n" + std::to_string(4 * s.n) + "\n" + box +
             "ITEM: ATOMS id type x y z vx vy vz radius\n";
    for (int k = 0; k < s.n; ++k)
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b) {
          std::snprintf(buf, sizeof buf, "%d 1 %.17g %.17g %.17g %.17g 0 0 %.17g\n", id(a, b, k), (a + 0.5) * s.d, (b + 0.5) * s.d,
                        (k + 0.5) * s.d, s.gd * (k + 0.5) * s.d, s.d / 2);
          atoms += buf;
        }
    pairs += "ITEM: TIMESTEP\n" + std::to_string(step + pair_step_shift) + "\nITEM: NUMBER OF ENTRIES\n" + std::to_string(4 * (s.n - 1)) +
             "\n" + box + "ITEM: ENTRIES c_pc[1] c_pc[2] c_pc[3] c_pc[4] c_pc[5] c_pc[6] c_pc[7] c_pc[8] c_pc[9] c_pc[10] c_pc[11] c_pc[12]\n";
    for (int k = 0; k + 1 < s.n; ++k)
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b) {
          const double f = (s.n - 1 - k) * m * g;  // on the upper grain (id1), from the one below
          std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g %.17g %.17g %.17g %d %d 0 %.17g 0 %.17g\n", (a + 0.5) * s.d,
                        (b + 0.5) * s.d, (k + 1.5) * s.d, (a + 0.5) * s.d, (b + 0.5) * s.d, (k + 0.5) * s.d, id(a, b, k + 1),
                        id(a, b, k), -s.mu_in * f, f);
          pairs += buf;
        }
  }
  write_text(dir + "/atoms.dump", atoms);
  write_text(dir + "/pairs.dump", pairs);
}
}  // namespace

TEST_CASE("with a pair dump the contact stress is binned: on a static stack P is the weight above and mu the force ratio") {
  const Stack s;
  const std::string dir = workdir() + "/stack", out = dir + "/out";
  fs::remove_all(dir);
  fs::create_directories(dir);
  write_stack(s, dir);
  const std::string base = analyse + " --theta 0 --density 2500 --z-base 0 --no-plots --quiet --overwrite --out " + out;
  const auto r = run_command(base + " --contacts " + dir + "/pairs.dump " + dir + "/atoms.dump");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string js = read_file(out + "/summary.json");
  CHECK(json_number(js, {"input", "contact_frames"}) == 3);
  CHECK(json_raw(js, {"input", "contacts"}) == "true");
  // line coarse graining of the contacts against the weight of the grains above (from phi):
  // equal in every slab that holds both halves of its contacts (all above the lowest)
  const auto p = read_csv(out + "/profiles.csv");
  for (int k = 1; k < s.n; ++k) {
    CAPTURE(k);
    CHECK(p.at("P_Pa")[k] > 0);
    CHECK(p.at("P_Pa")[k] == doctest::Approx(p.at("P_hydrostatic_Pa")[k]).epsilon(1e-9));
    CHECK(p.at("mu")[k] == doctest::Approx(s.mu_in).epsilon(1e-9));
  }
  CHECK(json_number(js, {"results", "mu_bulk"}) == doctest::Approx(s.mu_in).epsilon(1e-9));
  CHECK(json_number(js, {"results", "I_bulk"}) == doctest::Approx(json_number(js, {"results", "I_bulk_hydrostatic"})).epsilon(1e-9));
  CHECK(r.output.find("not computed: results.mu_bulk") == std::string::npos);

  // pair frames at other timesteps: no contact stress, and the reason says so
  write_stack(s, dir, 50);
  const auto r2 = run_command(base + " --contacts " + dir + "/pairs.dump " + dir + "/atoms.dump");
  CHECK(r2.exit_code == 0);
  const std::string js2 = read_file(out + "/summary.json");
  CHECK(json_raw(js2, {"results", "mu_bulk"}) == "null");
  CHECK(json_raw(js2, {"results", "mu_bulk_reason"}).find("timesteps") != std::string::npos);
  CHECK(json_number(js2, {"input", "contact_frames_skipped"}) == 3);

  // errors: a layout --contact-columns does not describe, an id1 that is no grain, an atom dump
  // given as the pair dump, a list without a needed name
  write_stack(s, dir);
  std::string pairs = read_file(dir + "/pairs.dump");
  write_text(dir + "/pairs_bad_id.dump", pairs.replace(pairs.find(" 5 1 0 "), 7, " 999 1 0 "));
  const std::string err = dir + "/err";
  struct Case {
    std::string args, must_mention;
  };
  const Case cases[] = {
      {"--contact-columns x1,y1,z1,x2,y2,z2,id1,id2,fx,fy,fz --contacts " + dir + "/pairs.dump", "--contact-columns"},
      {"--contacts " + dir + "/pairs_bad_id.dump", "id1 = 999"},
      {"--contacts " + dir + "/atoms.dump", "not a pair dump"},
      {"--contact-columns x1,y1,z1,x2,y2,z2,id1,fx,fy,fz --contacts " + dir + "/pairs.dump", "id2 is missing"},
      {"--contacts '" + dir + "/none*.dump'", "matches no file"},
  };
  for (const auto& c : cases) {
    fs::remove_all(err);
    const auto e = run_command(analyse + " --theta 0 --density 2500 --quiet --no-plots --out " + err + " " + c.args + " " + dir + "/atoms.dump");
    CAPTURE(c.args);
    INFO(e.output);
    CHECK(e.exit_code == 2);
    CHECK(e.output.find(c.must_mention) != std::string::npos);
    CHECK(!fs::exists(err));
  }
}
