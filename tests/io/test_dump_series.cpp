// DumpSeries and the pattern expansion: natural order of names, patterns only in the file name,
// repeated timesteps skipped and counted, a timestep going back refused, a frame cut off by the end
// of its file skipped and reported, a gzip file refused with its reason in a build without zlib.
#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "rheodem/io/dump_series.hpp"

namespace fs = std::filesystem;
using namespace rheodem::io;

namespace {
std::string frame(std::uint64_t step, double z) {
  return "ITEM: TIMESTEP\n" + std::to_string(step) + "\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp pp ff\n0 1\n0 1\n0 1\n"
         "ITEM: ATOMS id z\n1 " + std::to_string(z) + "\n";
}
fs::path scratch() {
  const char* w = std::getenv("RHEODEM_TEST_WORKDIR");
  const fs::path p = fs::path(w ? w : "/tmp/rheodem_test_work") / "dump_series";
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}
void write(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
}
std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const DumpError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("natural order: digit runs compare as numbers") {
  CHECK(natural_less("dump.2.txt", "dump.10.txt"));
  CHECK_FALSE(natural_less("dump.10.txt", "dump.2.txt"));
  CHECK(natural_less("dump.9", "dump.10"));
  CHECK(natural_less("a.1", "b.0"));
  CHECK(natural_less("dump", "dump.1"));
  CHECK_FALSE(natural_less("dump.5", "dump.5"));
}

TEST_CASE("a pattern names the matching files of its directory in natural order; errors name the argument") {
  const fs::path d = scratch();
  for (const char* n : {"f.10.dump", "f.2.dump", "f.1.dump", "g.1.dump"}) write(d / n, frame(1, 0.5));
  const auto files = expand_dump_paths({(d / "f.*.dump").string()});
  REQUIRE(files.size() == 3);
  CHECK(files[0].filename() == "f.1.dump");
  CHECK(files[1].filename() == "f.2.dump");
  CHECK(files[2].filename() == "f.10.dump");
  CHECK(expand_dump_paths({(d / "g.1.dump").string(), (d / "f.?.dump").string()}).size() == 3);  // in the order given
  CHECK(message_of([&] { expand_dump_paths({(d / "h.*").string()}); }).find("matches no file") != std::string::npos);
  CHECK(message_of([&] { expand_dump_paths({(d / "*" / "x.dump").string()}); }).find("directory") != std::string::npos);
  CHECK(message_of([&] { expand_dump_paths({(d / "missing.dump").string()}); }).find("missing.dump") != std::string::npos);
}

TEST_CASE("a series: frames across files in order, a repeated timestep skipped, a timestep going back refused") {
  const fs::path d = scratch();
  write(d / "a.dump", frame(100, 0.1) + frame(200, 0.2));
  write(d / "b.dump", frame(200, 0.2) + frame(300, 0.3));  // a restart that dumps its first step again
  DumpSeries s({d / "a.dump", d / "b.dump"});
  DumpFrame f;
  std::vector<std::uint64_t> steps;
  while (s.next(f)) steps.push_back(f.timestep);
  CHECK(steps == std::vector<std::uint64_t>{100, 200, 300});
  CHECK(s.repeats() == 1);
  CHECK(s.frames() == 3);
  CHECK(s.bytes_read() == s.total_bytes());

  DumpSeries back({d / "b.dump", d / "a.dump"});
  const std::string why = message_of([&] {
    while (back.next(f)) {
    }
  });
  CHECK(why.find("a.dump") != std::string::npos);
  CHECK(why.find("time order") != std::string::npos);
}

TEST_CASE("a frame cut off by the end of its file is skipped and reported; the frames before it stand") {
  const fs::path d = scratch();
  const std::string third = frame(300, 0.3);
  // cut inside a row (no newline at the end), after the header of a frame whose rows are missing,
  // and inside the header: each the end of a run killed while writing
  const std::string cuts[] = {third.substr(0, third.size() - 3), third.substr(0, third.find("ITEM: ATOMS")) + "ITEM: ATOMS id z\n",
                              third.substr(0, 30)};
  for (const auto& cut : cuts) {
    CAPTURE(cut);
    write(d / "a.dump", frame(100, 0.1));
    write(d / "b.dump", frame(200, 0.2) + cut);
    DumpSeries s({d / "a.dump", d / "b.dump"});
    DumpFrame f;
    std::vector<std::uint64_t> steps;
    while (s.next(f)) steps.push_back(f.timestep);
    CHECK(steps == std::vector<std::uint64_t>{100, 200});
    REQUIRE(s.cut_off().size() == 1);
    CHECK(s.cut_off()[0].find("b.dump: frame 2") != std::string::npos);
    CHECK(s.bytes_read() == s.total_bytes());
  }
  // a complete frame that is malformed is no cut: still an error
  std::string bad = frame(300, 0.3);
  bad.replace(bad.rfind("1 "), 2, "x ");
  write(d / "b.dump", frame(200, 0.2) + bad);
  DumpSeries s({d / "b.dump"});
  DumpFrame f;
  CHECK(message_of([&] {
          while (s.next(f)) {
          }
        }).find("frame 2") != std::string::npos);
  CHECK(s.cut_off().empty());
}

#if !defined(RHEODEM_HAVE_ZLIB)
TEST_CASE("without zlib a .gz file is refused when the series is made, saying why") {
  const fs::path d = scratch();
  write(d / "x.dump.gz", "not read");
  const std::string why = message_of([&] { DumpSeries s({d / "x.dump.gz"}); });
  CHECK(why.find("zlib") != std::string::npos);
}
#endif
