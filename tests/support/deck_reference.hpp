#pragma once
// rheodem's side of a comparison with an exported deck (io/grain_data.hpp): the deck's data file
// read back into a simulator, and the mean velocity of the flowing grains per dump frame.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "rheodem/io/lammps_dump_reader.hpp"
#include "rheodem/rheodem.hpp"

namespace rheodem_test {

// The rows of a data file (type 2: glued), by atom id, and its x, y box.
struct DeckData {
  struct Row {
    double type = 0, diameter = 0, density = 0;
    rheodem::Vec3 x = rheodem::Vec3::Zero(), v = rheodem::Vec3::Zero(), omega = rheodem::Vec3::Zero();
  };
  std::map<long, Row> rows;
  rheodem::Vec3 lo = rheodem::Vec3::Zero(), hi = rheodem::Vec3::Zero();
};

inline DeckData read_deck_data(const std::filesystem::path& data) {
  std::ifstream in(data);
  REQUIRE(in.good());
  DeckData d;
  std::string line, section;
  while (std::getline(in, line)) {
    if (line == "Atoms" || line == "Velocities") section = line;
    std::istringstream s(line);
    double a[7];
    if (line.find("xlo xhi") != std::string::npos) s >> d.lo[0] >> d.hi[0];
    if (line.find("ylo yhi") != std::string::npos) s >> d.lo[1] >> d.hi[1];
    if (!(s >> a[0] >> a[1] >> a[2] >> a[3] >> a[4] >> a[5] >> a[6])) continue;
    auto& r = d.rows[static_cast<long>(a[0])];
    if (section == "Atoms") r.type = a[1], r.diameter = a[2], r.density = a[3], r.x = rheodem::Vec3(a[4], a[5], a[6]);
    else r.v = rheodem::Vec3(a[1], a[2], a[3]), r.omega = rheodem::Vec3(a[4], a[5], a[6]);
  }
  return d;
}

// The grains of a data file in a store: mobile grains first (a store keeps them before the frozen
// ones), each group in id order, so rheodem id k is the k-th mobile grain, then the glued ones.
// Also returns, by rheodem id, the deck's atom id.
inline rheodem::ParticleStore deck_store(const DeckData& d, std::vector<long>* atom_id = nullptr) {
  rheodem::ParticleStore st;
  for (int glued = 0; glued < 2; ++glued)
    for (const auto& [id, r] : d.rows)
      if ((r.type == 2) == (glued == 1)) {
        st.add({.x = r.x, .v = r.v, .omega = r.omega, .radius = 0.5 * r.diameter, .density = r.density, .frozen = glued == 1});
        if (atom_id) atom_id->push_back(id);
      }
  return st;
}

struct FrameMean {
  std::uint64_t step;
  double vx, sigma_vx;  // mean velocity of the flowing grains and the spread of theirs
  std::size_t n;
};
// glued: the column and value that mark the base grains
inline std::vector<FrameMean> frame_means(const std::filesystem::path& dump, const std::string& column, double glued) {
  rheodem::io::DumpReader r(dump);
  rheodem::io::DumpFrame f;
  std::vector<FrameMean> out;
  while (r.next(f)) {
    const auto& mark = *f.column(column);
    const auto& vx = *f.column("vx");
    double s = 0, s2 = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < f.atoms; ++i)
      if (mark[i] != glued) s += vx[i], s2 += vx[i] * vx[i], ++n;
    out.push_back({f.timestep, s / n, std::sqrt(s2 / n - (s / n) * (s / n)), n});
  }
  return out;
}

}  // namespace rheodem_test
