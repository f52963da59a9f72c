#pragma once
// Reader of LAMMPS/LIGGGHTS text dumps (`dump custom`, `dump atom`): any column order and any
// subset, wrapped (x), unwrapped (xu) or scaled (xs, xsu) coordinates, orthogonal boxes with
// their periodicity flags, an optional ITEM: TIME, many frames per file. Frames are read one at a
// time: a truncated or malformed frame is an error naming the file, the frame (1-based) and the
// line, and the frames before it have been returned intact; the error says whether the file
// ended inside the frame (cut_off(): a run killed while writing it). rheodem's own dump
// (io/lammps_dump.hpp) reads back through it. `dump local` frames (ITEM: NUMBER OF ENTRIES,
// ITEM: ENTRIES; e.g. LIGGGHTS's compute pair/gran/local) read the same way, with `local` set and
// one row per entry. docs/foreign-dumps.md has an example.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "rheodem/core/vec.hpp"

namespace rheodem::io {

class DumpError : public std::runtime_error {
 public:
  explicit DumpError(const std::string& what, bool cut_off = false) : std::runtime_error(what), cut_off_(cut_off) {}
  // The file ended inside the frame (its last line incomplete or missing), rather than a
  // complete frame that is malformed.
  bool cut_off() const { return cut_off_; }

 private:
  bool cut_off_ = false;
};

struct DumpFrame {
  std::uint64_t timestep = 0;
  double time = NAN;                     // ITEM: TIME, NaN when the dump has none
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  bool periodic[3] = {false, false, false};
  std::size_t atoms = 0;                 // rows: atoms, or entries of a `dump local` frame
  bool local = false;                    // a `dump local` frame (ITEM: ENTRIES)
  std::vector<std::string> columns;      // as named in ITEM: ATOMS (or ITEM: ENTRIES)
  std::vector<std::vector<double>> values;  // values[c][atom], in file order

  // The column's values, or nullptr when the dump does not have it.
  const std::vector<double>* column(const std::string& name) const {
    for (std::size_t c = 0; c < columns.size(); ++c)
      if (columns[c] == name) return &values[c];
    return nullptr;
  }
  bool has(const std::string& name) const { return column(name) != nullptr; }

  // Positions: unwrapped where the dump has them (xu, or scaled xsu), else wrapped (x, or
  // scaled xs). Empty when none of these exists for all three axes.
  std::vector<Vec3> positions(bool unwrapped = true) const {
    std::vector<Vec3> x(atoms);
    for (int k = 0; k < 3; ++k) {
      const std::string a(1, "xyz"[k]);
      std::vector<std::string> names = {a + "u", a + "su", a, a + "s"};
      if (!unwrapped) std::swap_ranges(names.begin(), names.begin() + 2, names.begin() + 2);
      const std::vector<double>* col = nullptr;
      bool scaled = false;
      for (const auto& name : names)
        if ((col = column(name))) {
          scaled = name[1] == 's';  // xs, xsu: fractions of the box
          break;
        }
      if (!col) return {};
      for (std::size_t i = 0; i < atoms; ++i) x[i][k] = scaled ? lo[k] + (*col)[i] * (hi[k] - lo[k]) : (*col)[i];
    }
    return x;
  }
  // Three columns as vectors (e.g. "vx", "vy", "vz"); empty when any is missing.
  std::vector<Vec3> vectors(const std::string& a, const std::string& b, const std::string& c) const {
    const auto *x = column(a), *y = column(b), *z = column(c);
    if (!x || !y || !z) return {};
    std::vector<Vec3> v(atoms);
    for (std::size_t i = 0; i < atoms; ++i) v[i] = Vec3((*x)[i], (*y)[i], (*z)[i]);
    return v;
  }
  // Radii from a radius or a diameter column; empty when neither exists.
  std::vector<double> radii() const {
    if (const auto* r = column("radius")) return *r;
    std::vector<double> r;
    if (const auto* d = column("diameter"))
      for (double v : *d) r.push_back(0.5 * v);
    return r;
  }
};

class DumpReader {
 public:
  explicit DumpReader(const std::filesystem::path& path) : path_(path.string()) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
      throw DumpError(path_ + ": not a regular file (a dump is a text file)");
    file_.open(path);
    if (!file_) throw DumpError(path_ + ": cannot open");
  }
  // From a stream the caller keeps alive (a decompressed file, a test's text); name: for messages.
  DumpReader(std::istream& in, std::string name) : path_(std::move(name)), in_(&in) {}

  // Reads the next frame into f; false at the end of the file (no frame begun).
  bool next(DumpFrame& f) {
    std::string line;
    if (!getline(line)) return false;
    while (line.empty())  // blank lines between frames
      if (!getline(line)) return false;
    ++frame_;
    f = DumpFrame{};
    if (line == "ITEM: TIME") {
      f.time = number(need(line, "the time after ITEM: TIME"), "ITEM: TIME");
      need(line, "ITEM: TIMESTEP");
    }
    if (line != "ITEM: TIMESTEP") fail("expected ITEM: TIMESTEP, found '" + shorten(line) + "'");
    f.timestep = integer(need(line, "the timestep"), "ITEM: TIMESTEP");
    need(line, "ITEM: NUMBER OF ATOMS");
    f.local = line == "ITEM: NUMBER OF ENTRIES";
    if (line != "ITEM: NUMBER OF ATOMS" && !f.local)
      fail("expected ITEM: NUMBER OF ATOMS (or ENTRIES), found '" + shorten(line) + "'");
    const std::string rows = f.local ? "ITEM: ENTRIES" : "ITEM: ATOMS";
    f.atoms = integer(need(line, f.local ? "the number of entries" : "the number of atoms"), "ITEM: NUMBER OF " + rows.substr(6));
    need(line, "ITEM: BOX BOUNDS");
    if (line.rfind("ITEM: BOX BOUNDS", 0) != 0) fail("expected ITEM: BOX BOUNDS, found '" + shorten(line) + "'");
    {
      std::istringstream flags(line.substr(16));
      std::vector<std::string> w;
      for (std::string s; flags >> s;) w.push_back(s);
      if (!w.empty() && w[0] == "xy") fail("a triclinic box (xy xz yz): only orthogonal boxes are read");
      for (int k = 0; k < 3 && k < static_cast<int>(w.size()); ++k) f.periodic[k] = w[static_cast<std::size_t>(k)] == "pp";
    }
    for (int k = 0; k < 3; ++k) {
      std::istringstream b(need(line, "the box bounds"));
      std::string lo, hi, extra;
      if (!(b >> lo >> hi)) fail("box bounds need two numbers, found '" + shorten(line) + "'");
      if (b >> extra) fail("a triclinic box (a third number in the bounds): only orthogonal boxes are read");
      f.lo[k] = number(lo, "ITEM: BOX BOUNDS"), f.hi[k] = number(hi, "ITEM: BOX BOUNDS");
    }
    need(line, rows);
    if (line.rfind(rows, 0) != 0) fail("expected " + rows + ", found '" + shorten(line) + "'");
    {
      std::istringstream h(line.substr(rows.size()));
      for (std::string s; h >> s;) {
        for (const auto& c : f.columns)
          if (c == s) fail("column '" + s + "' appears twice in " + rows);
        f.columns.push_back(s);
      }
      if (f.columns.empty()) fail(rows + " names no columns");
    }
    f.values.assign(f.columns.size(), {});
    for (auto& v : f.values) v.reserve(std::min<std::size_t>(f.atoms, 4096));  // (a count is not trusted)
    for (std::size_t a = 0; a < f.atoms; ++a) {
      if (!getline(line))
        fail("truncated: " + std::to_string(f.atoms) + (f.local ? " entries" : " atoms") + " announced, " + std::to_string(a) + " present");
      const char* p = line.data();
      const char* const end = line.data() + line.size();
      for (std::size_t c = 0; c < f.columns.size(); ++c) {
        while (p < end && (*p == ' ' || *p == '\t')) ++p;
        double v = 0;
        const auto [q, ec] = std::from_chars(p, end, v);
        if (ec != std::errc() || (q < end && *q != ' ' && *q != '\t' && *q != '\r'))
          fail(p >= end ? (f.local ? "row of entry " : "row of atom ") + std::to_string(a + 1) + " has " + std::to_string(c) + " values, the header names " +
                              std::to_string(f.columns.size())
                        : "column '" + f.columns[c] + "': '" + shorten(std::string(p, std::min(end, p + 24))) + "' is not a number");
        f.values[c].push_back(v);
        p = q;
      }
      while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
      if (p != end) fail((f.local ? "row of entry " : "row of atom ") + std::to_string(a + 1) + " has more values than the header's " +
                         std::to_string(f.columns.size()) + " columns");
    }
    // every row a dump writer writes ends in a newline: a last row without one may have lost digits
    if (f.atoms > 0 && in_->eof()) fail("truncated: the last row has no end of line (the file ends inside it)");
    return true;
  }
  std::size_t frames_read() const { return frame_; }
  const std::string& path() const { return path_; }

 private:
  bool getline(std::string& line) {
    if (!std::getline(*in_, line)) return false;
    ++line_;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return true;
  }
  const std::string& need(std::string& line, const std::string& what) {
    if (!getline(line)) fail("truncated: the file ends where " + what + " should be");
    return line;
  }
  // (at the end of the stream the line just read had no newline, or no line was left: the frame
  // was cut off where the file ends)
  [[noreturn]] void fail(const std::string& why) const {
    throw DumpError(path_ + ": frame " + std::to_string(frame_) + ", line " + std::to_string(line_) + ": " + why, in_->eof());
  }
  static std::string shorten(const std::string& s) { return s.size() > 60 ? s.substr(0, 60) + "..." : s; }
  double number(const std::string& s, const std::string& what) const {
    double v = 0;
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || p != s.data() + s.size()) fail(what + ": '" + shorten(s) + "' is not a number");
    return v;
  }
  std::uint64_t integer(const std::string& s, const std::string& what) const {
    std::uint64_t v = 0;
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || p != s.data() + s.size()) fail(what + ": '" + shorten(s) + "' is not a whole number");
    return v;
  }

  std::string path_;
  std::ifstream file_;
  std::istream* in_ = &file_;
  std::size_t frame_ = 0, line_ = 0;
};

}  // namespace rheodem::io
