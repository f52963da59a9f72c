#pragma once
// Runs a rheodem_test::Scenario in LIGGGHTS (tested with LIGGGHTS-PUBLIC 3.8.0, Debian package
// `liggghts`) and returns its full-precision per-step trace, so rheodem can be compared with
// LIGGGHTS step by step. Header-only, C++20, std only; it does not depend on rheodem.
//
//   liggghts_available()            true if a LIGGGHTS executable can be found (RHEODEM_LIGGGHTS
//                                   overrides the executable; otherwise `liggghts` on PATH)
//   liggghts_input(scenario, dump)  the LIGGGHTS input script text
//   run_liggghts(scenario, workdir) writes workdir/in.scenario, runs LIGGGHTS, parses the dump;
//                                   rows ordered by (step, id); step 0 = state after setup
//   parse_lammps_dump(path)         parses a `dump custom` file with the columns below
//
// Dump columns: id x y z vx vy vz fx fy fz omegax omegay omegaz tqx tqy tqz, every step, written
// with "%d %.17g ..." so doubles round-trip exactly. Behaviour of LIGGGHTS 3.8 worth knowing:
//   * the step-0 row holds the setup forces/torques (pair forces of the initial positions and
//     velocities, plus gravity); the tangential/rolling histories are not advanced in setup.
//   * `fix freeze` zeroes the force and torque of the frozen grains in the dump, but does not
//     touch their velocities: a frozen grain keeps (and the contact sees) its initial v and omega.
//   * dumped velocities are end-of-step values (after the second half kick).
#include "liggghts_scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace rheodem_test {

namespace liggghts_detail {

inline std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

inline std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += "'\\''";
    else out += c;
  }
  out += "'";
  return out;
}

inline bool is_executable_file(const std::filesystem::path& p) {
  std::error_code ec;
  auto st = std::filesystem::status(p, ec);
  if (ec || !std::filesystem::is_regular_file(st)) return false;
  using std::filesystem::perms;
  return (st.permissions() & (perms::owner_exec | perms::group_exec | perms::others_exec)) !=
         perms::none;
}

// Resolves `name` (a path if it contains '/', else searched on PATH); empty if not found.
inline std::string find_executable(const std::string& name) {
  if (name.empty()) return {};
  if (name.find('/') != std::string::npos) return is_executable_file(name) ? name : std::string{};
  const char* path_env = std::getenv("PATH");
  if (!path_env) return {};
  std::string_view path(path_env);
  std::size_t start = 0;
  while (start <= path.size()) {
    std::size_t end = path.find(':', start);
    if (end == std::string_view::npos) end = path.size();
    const std::string_view part = path.substr(start, end - start);
    // (a path, not a string assigned ".": GCC 12 warns falsely (-Wrestrict) on that assignment)
    const std::filesystem::path cand = (part.empty() ? std::filesystem::path(".") : std::filesystem::path(part)) / name;
    if (is_executable_file(cand)) return cand.string();
    start = end + 1;
  }
  return {};
}

inline std::string liggghts_executable() {
  if (const char* env = std::getenv("RHEODEM_LIGGGHTS"); env && *env) return find_executable(env);
  return find_executable("liggghts");
}

inline std::string tail_of_file(const std::filesystem::path& p, std::size_t nlines) {
  std::ifstream in(p);
  if (!in) return "<" + p.string() + " not readable>\n";
  std::deque<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    if (line.find("mca_base_component_repository_open") != std::string::npos) continue;
    lines.push_back(line);
    if (lines.size() > nlines) lines.pop_front();
  }
  std::string out;
  for (auto& l : lines) out += l + "\n";
  return out;
}

inline void check_matrix(const std::vector<double>& m, int ntypes, const char* what) {
  if (m.size() != static_cast<std::size_t>(ntypes) * static_cast<std::size_t>(ntypes))
    throw std::invalid_argument(std::string("liggghts_input: ") + what + " must have ntypes*ntypes entries");
}

inline void check_vector(const std::vector<double>& m, int ntypes, const char* what) {
  if (m.size() != static_cast<std::size_t>(ntypes))
    throw std::invalid_argument(std::string("liggghts_input: ") + what + " must have ntypes entries");
}

inline std::string join(const std::vector<double>& v) {
  std::string s;
  for (double x : v) (s += ' ') += fmt(x);  // (not " " + str: GCC 12's false -Wrestrict)
  return s;
}

// "model hertz tangential history [rolling_friction cdt]" -- shared by pair_style and wall/gran.
inline std::string model_keywords(const Scenario& s) {
  std::string k = "model " + s.normal_model + " tangential " + s.tangential_model;
  if (s.rolling_model != "off" && !s.rolling_model.empty()) k += " rolling_friction " + s.rolling_model;
  return k;
}

}  // namespace liggghts_detail

inline bool liggghts_available() { return !liggghts_detail::liggghts_executable().empty(); }

inline std::string liggghts_input(const Scenario& s, const std::string& dump_path) {
  using liggghts_detail::fmt;
  using liggghts_detail::join;
  const int nt = s.ntypes;
  if (nt < 1) throw std::invalid_argument("liggghts_input: ntypes must be >= 1");
  if (s.normal_model != "hertz" && s.normal_model != "hooke")
    throw std::invalid_argument("liggghts_input: normal_model must be hertz or hooke");
  if (s.tangential_model != "history" && s.tangential_model != "no_history")
    throw std::invalid_argument("liggghts_input: tangential_model must be history or no_history");
  const bool rolling = !s.rolling_model.empty() && s.rolling_model != "off";
  if (rolling && s.rolling_model != "cdt" && s.rolling_model != "epsd")
    throw std::invalid_argument("liggghts_input: rolling_model must be off, cdt or epsd");
  liggghts_detail::check_vector(s.youngs_modulus, nt, "youngs_modulus");
  liggghts_detail::check_vector(s.poisson_ratio, nt, "poisson_ratio");
  liggghts_detail::check_matrix(s.restitution, nt, "restitution");
  liggghts_detail::check_matrix(s.friction, nt, "friction");
  if (rolling) liggghts_detail::check_matrix(s.rolling_friction, nt, "rolling_friction");
  if (s.rolling_model == "epsd")
    liggghts_detail::check_matrix(s.rolling_viscous_damping, nt, "rolling_viscous_damping");
  if (s.grains.empty()) throw std::invalid_argument("liggghts_input: no grains");
  if (s.wall.enabled && (s.wall.type < 1 || s.wall.type > nt))
    throw std::invalid_argument("liggghts_input: wall type out of range");
  for (const auto& g : s.grains)
    if (g.type < 1 || g.type > nt) throw std::invalid_argument("liggghts_input: grain type out of range");

  std::ostringstream o;
  o << "# rheodem_test scenario: " << s.name << "\n";
  o << "atom_style granular\n";
  o << "atom_modify map array\n";
  o << "boundary " << (s.periodic[0] ? "p" : "f") << " " << (s.periodic[1] ? "p" : "f") << " "
    << (s.periodic[2] ? "p" : "f") << "\n";
  o << "newton off\n";
  o << "communicate single vel yes\n";
  o << "units si\n";
  o << "region domain block " << fmt(s.box_lo[0]) << " " << fmt(s.box_hi[0]) << " " << fmt(s.box_lo[1])
    << " " << fmt(s.box_hi[1]) << " " << fmt(s.box_lo[2]) << " " << fmt(s.box_hi[2]) << " units box\n";
  o << "create_box " << nt << " domain\n";
  o << "neighbor " << fmt(s.skin) << " bin\n";
  o << "neigh_modify delay 0\n";
  o << "soft_particles yes\n";
  if (std::any_of(s.youngs_modulus.begin(), s.youngs_modulus.end(), [](double e) { return e > 1e9; }))
    o << "hard_particles yes\n";

  o << "fix m_E all property/global youngsModulus peratomtype" << join(s.youngs_modulus) << "\n";
  o << "fix m_nu all property/global poissonsRatio peratomtype" << join(s.poisson_ratio) << "\n";
  o << "fix m_e all property/global coefficientRestitution peratomtypepair " << nt << join(s.restitution) << "\n";
  o << "fix m_mu all property/global coefficientFriction peratomtypepair " << nt << join(s.friction) << "\n";
  if (rolling)
    o << "fix m_mur all property/global coefficientRollingFriction peratomtypepair " << nt
      << join(s.rolling_friction) << "\n";
  if (s.rolling_model == "epsd")
    o << "fix m_etar all property/global coefficientRollingViscousDamping peratomtypepair " << nt
      << join(s.rolling_viscous_damping) << "\n";
  if (s.normal_model == "hooke")
    o << "fix m_vc all property/global characteristicVelocity scalar " << fmt(s.characteristic_velocity) << "\n";

  const std::string model = liggghts_detail::model_keywords(s);
  o << "pair_style gran " << model << "\n";
  o << "pair_coeff * *\n";

  // Grains: create at the exact position, then set the per-atom properties. create_atoms numbers
  // atoms 1..N in creation order, so grains are created in id order and ids must be 1..N.
  // diameter must come before density (set density computes the mass from the current radius).
  std::vector<const ScenarioGrain*> by_id;
  for (const auto& g : s.grains) by_id.push_back(&g);
  std::sort(by_id.begin(), by_id.end(), [](auto* a, auto* b) { return a->id < b->id; });
  for (std::size_t i = 0; i < by_id.size(); ++i)
    if (by_id[i]->id != static_cast<int>(i) + 1)
      throw std::invalid_argument("liggghts_input: grain ids must be 1..N (each once)");
  for (const ScenarioGrain* gp : by_id) {
    const auto& g = *gp;
    o << "create_atoms " << g.type << " single " << fmt(g.x[0]) << " " << fmt(g.x[1]) << " " << fmt(g.x[2])
      << " units box\n";
  }
  for (const auto& g : s.grains) {
    o << "set atom " << g.id << " type " << g.type << " diameter " << fmt(2.0 * g.radius) << " density "
      << fmt(g.density) << " x " << fmt(g.x[0]) << " y " << fmt(g.x[1]) << " z " << fmt(g.x[2]) << " vx "
      << fmt(g.v[0]) << " vy " << fmt(g.v[1]) << " vz " << fmt(g.v[2]) << " omegax " << fmt(g.omega[0])
      << " omegay " << fmt(g.omega[1]) << " omegaz " << fmt(g.omega[2]) << "\n";
  }

  const double gmag =
      std::sqrt(s.gravity[0] * s.gravity[0] + s.gravity[1] * s.gravity[1] + s.gravity[2] * s.gravity[2]);
  if (gmag > 0.0)
    o << "fix gravi all gravity " << fmt(gmag) << " vector " << fmt(s.gravity[0] / gmag) << " "
      << fmt(s.gravity[1] / gmag) << " " << fmt(s.gravity[2] / gmag) << "\n";

  if (s.wall.enabled)
    o << "fix wall all wall/gran " << model << " primitive type " << s.wall.type << " zplane " << fmt(s.wall.z0)
      << "\n";

  std::string frozen_ids, mobile_ids;
  for (const auto& g : s.grains) ((g.frozen ? frozen_ids : mobile_ids) += ' ') += std::to_string(g.id);
  if (!frozen_ids.empty()) o << "group frozen id" << frozen_ids << "\n";
  if (!mobile_ids.empty()) {
    o << "group mobile id" << mobile_ids << "\n";
    o << "fix integr mobile nve/sphere\n";
  }
  if (!frozen_ids.empty()) o << "fix glue frozen freeze\n";

  o << "timestep " << fmt(s.dt) << "\n";
  o << "thermo " << std::max(1, s.nsteps) << "\n";
  o << "dump trace all custom 1 " << dump_path
    << " id x y z vx vy vz fx fy fz omegax omegay omegaz tqx tqy tqz\n";
  o << "dump_modify trace format \"%d";
  for (int i = 0; i < 15; ++i) o << " %.17g";
  o << "\" sort id\n";
  o << "run " << s.nsteps << "\n";
  return o.str();
}

inline std::vector<TraceRow> parse_lammps_dump(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("parse_lammps_dump: cannot open " + path);
  std::vector<TraceRow> rows;
  std::string line;
  long step = -1;
  long lineno = 0;
  enum class Expect { None, Step, Natoms, Box, Atoms } expect = Expect::None;
  std::vector<int> col;  // column index -> field slot (0 id, 1..15 data), -1 ignored
  while (std::getline(in, line)) {
    ++lineno;
    if (line.rfind("ITEM:", 0) == 0) {
      if (line.rfind("ITEM: TIMESTEP", 0) == 0) expect = Expect::Step;
      else if (line.rfind("ITEM: NUMBER OF ATOMS", 0) == 0) expect = Expect::Natoms;
      else if (line.rfind("ITEM: BOX BOUNDS", 0) == 0) expect = Expect::Box;
      else if (line.rfind("ITEM: ATOMS", 0) == 0) {
        expect = Expect::Atoms;
        static const char* names[16] = {"id", "x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz",
                                        "omegax", "omegay", "omegaz", "tqx", "tqy", "tqz"};
        std::istringstream hs(line.substr(11));
        std::string name;
        col.clear();
        std::vector<bool> seen(16, false);
        while (hs >> name) {
          int slot = -1;
          for (int k = 0; k < 16; ++k)
            if (name == names[k]) slot = k;
          if (slot >= 0) seen[slot] = true;
          col.push_back(slot);
        }
        for (int k = 0; k < 16; ++k)
          if (!seen[k])
            throw std::runtime_error("parse_lammps_dump: " + path + ": column " + names[k] + " missing");
      } else expect = Expect::None;
      continue;
    }
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    switch (expect) {
      case Expect::Step:
        step = std::stol(line);
        expect = Expect::None;
        break;
      case Expect::Atoms: {
        std::istringstream ls(line);
        TraceRow r;
        r.step = step;
        std::string tok;
        std::size_t c = 0;
        for (; ls >> tok; ++c) {
          if (c >= col.size()) break;
          int slot = col[c];
          if (slot < 0) continue;
          if (slot == 0) {
            r.id = std::stoi(tok);
            continue;
          }
          double v = std::strtod(tok.c_str(), nullptr);
          int k = (slot - 1) % 3;
          switch ((slot - 1) / 3) {
            case 0: r.x[k] = v; break;
            case 1: r.v[k] = v; break;
            case 2: r.f[k] = v; break;
            case 3: r.omega[k] = v; break;
            default: r.torque[k] = v; break;
          }
        }
        if (c < col.size())
          throw std::runtime_error("parse_lammps_dump: " + path + ": short row at line " +
                                   std::to_string(lineno));
        rows.push_back(r);
        break;
      }
      default:
        break;  // number of atoms, box bounds: not needed
    }
  }
  std::stable_sort(rows.begin(), rows.end(), [](const TraceRow& a, const TraceRow& b) {
    return a.step != b.step ? a.step < b.step : a.id < b.id;
  });
  return rows;
}

inline std::vector<TraceRow> run_liggghts(const Scenario& s, const std::string& workdir) {
  namespace fs = std::filesystem;
  const std::string exe = liggghts_detail::liggghts_executable();
  if (exe.empty()) throw std::runtime_error("run_liggghts: no liggghts executable (PATH or RHEODEM_LIGGGHTS)");
  fs::create_directories(workdir);
  const fs::path dir = fs::absolute(workdir);
  const fs::path input = dir / "in.scenario", log = dir / "log.liggghts", screen = dir / "screen.txt",
                 out = dir / "stdout.txt", dump = dir / "dump.trace", rcfile = dir / "exitcode.txt";
  for (const auto& p : {log, screen, out, dump, rcfile}) {
    std::error_code ec;
    fs::remove(p, ec);
  }
  {
    std::ofstream f(input);
    if (!f) throw std::runtime_error("run_liggghts: cannot write " + input.string());
    f << liggghts_input(s, dump.string());
    if (!f) throw std::runtime_error("run_liggghts: cannot write " + input.string());
  }
  using liggghts_detail::shell_quote;
  // stdbuf (coreutils) keeps error messages from being lost behind the MPI abort banner.
  const std::string unbuffer = liggghts_detail::find_executable("stdbuf").empty() ? "" : "stdbuf -o0 -e0 ";
  const std::string run = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " + unbuffer +
                          shell_quote(exe) + " -in in.scenario -log log.liggghts -screen screen.txt -nocite";
  const std::string cmd = "cd " + shell_quote(dir.string()) + " && { " + run + " < /dev/null > stdout.txt 2>&1; echo $? > exitcode.txt; }";
  const int sys_rc = std::system(cmd.c_str());
  int rc = -1;
  {
    std::ifstream f(rcfile);
    if (!(f >> rc)) rc = -1;
  }
  auto failure = [&](const std::string& why) {
    std::string msg = "run_liggghts: " + why + "\n  command: " + cmd + "\n  exit code: " + std::to_string(rc) +
                      " (system() returned " + std::to_string(sys_rc) + ")\n";
    msg += "--- tail of " + screen.string() + " ---\n" + liggghts_detail::tail_of_file(screen, 20);
    msg += "--- tail of " + out.string() + " ---\n" + liggghts_detail::tail_of_file(out, 20);
    return std::runtime_error(msg);
  };
  if (sys_rc != 0 || rc != 0) throw failure("liggghts failed");
  {
    // LIGGGHTS normally aborts (non-zero exit) on ERROR, but be strict.
    std::ifstream f(screen);
    std::string line;
    while (std::getline(f, line))
      if (line.rfind("ERROR", 0) == 0) throw failure("liggghts reported an error");
  }
  std::vector<TraceRow> rows = parse_lammps_dump(dump.string());
  const std::size_t expected = static_cast<std::size_t>(s.nsteps + 1) * s.grains.size();
  if (rows.size() != expected)
    throw failure("dump has " + std::to_string(rows.size()) + " rows, expected " + std::to_string(expected) +
                  " (grain lost?)");
  return rows;
}

}  // namespace rheodem_test
