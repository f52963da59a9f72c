// The I/O guarantees the programs build on: atomic writes that fail loudly and keep the previous
// file, reads that refuse what is not a regular file, programs run without a shell, and one
// writer per directory.
#include <doctest/doctest.h>
#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "rheodem/io/atomic_file.hpp"
#include "rheodem/io/directory_lock.hpp"
#include "rheodem/io/process.hpp"

using namespace rheodem;
namespace fs = std::filesystem;

namespace {
fs::path workdir(const std::string& name) {
  const char* w = std::getenv("RHEODEM_TEST_WORKDIR");
  const fs::path d = fs::path(w ? w : "/tmp/rheodem_test_work") / "safe_io" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}
}  // namespace

TEST_CASE("an atomic write replaces the file whole, or fails naming it and leaves the previous file") {
  const fs::path d = workdir("atomic");
  io::AtomicTextFile f(d / "a.csv");
  f << "x,y\n1,2\n";
  f.commit();
  CHECK(slurp(d / "a.csv") == "x,y\n1,2\n");
  CHECK_FALSE(fs::exists(d / "a.csv.tmp"));
  // the temporary file cannot be made (a directory is in its place): even root cannot write it
  fs::create_directories(d / "a.csv.tmp" / "x");
  io::AtomicTextFile g(d / "a.csv");
  g << "new\n";
  try {
    g.commit();
    FAIL("the write must fail");
  } catch (const io::OutputError& e) {
    CHECK(std::string(e.what()).find("a.csv") != std::string::npos);
  }
  CHECK(slurp(d / "a.csv") == "x,y\n1,2\n");
  // the rename cannot happen (a non-empty directory is where the file should go)
  fs::remove_all(d / "a.csv.tmp");
  fs::create_directories(d / "b.csv" / "x");
  CHECK_THROWS_AS(io::write_file_atomic(d / "b.csv", std::string_view("data")), io::OutputError);
  CHECK_FALSE(fs::exists(d / "b.csv.tmp"));  // no debris
  // a full device: /dev/full accepts the open and fails every write
  if (fs::exists("/dev/full")) {
    const int fd = ::open("/dev/full", O_WRONLY);
    REQUIRE(fd >= 0);
    CHECK_THROWS_WITH_AS(io::detail::write_all(fd, "abc", 3, "/dev/full"), doctest::Contains("No space left"), io::OutputError);
    ::close(fd);
  }
  // a text never committed writes nothing
  { io::AtomicTextFile h(d / "never.csv"); h << "lost"; }
  CHECK_FALSE(fs::exists(d / "never.csv"));
}

TEST_CASE("a read refuses a directory, a FIFO and a device at once, and a file over the size bound") {
  const fs::path d = workdir("read");
  REQUIRE(::mkfifo((d / "fifo").c_str(), 0600) == 0);
  auto message = [](const fs::path& p, std::uint64_t max = 1 << 20) {
    try {
      io::read_regular_file(p, max, "input");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("read");
  };
  CHECK(message(d).find("is a directory") != std::string::npos);
  CHECK(message(d / "fifo").find("is a FIFO") != std::string::npos);  // returns at once: O_NONBLOCK
  CHECK(message("/dev/zero").find("is a character device") != std::string::npos);
  CHECK(message(d / "missing").find("cannot open input") != std::string::npos);
  { std::ofstream(d / "ten") << "0123456789"; }
  CHECK(message(d / "ten", 9).find("10 bytes, more than the 9 allowed") != std::string::npos);
  CHECK(io::read_regular_file(d / "ten", 10).size() == 10);
}

TEST_CASE("a program gets its arguments as they are, with no shell between") {
  const fs::path d = workdir("spawn");
  const std::string name = (d / "a'; touch b; '$(touch c)").string();
  const auto r = io::run_program({"touch", name});
  CHECK(r.started);
  CHECK(r.exit_code == 0);
  CHECK(fs::exists(name));
  CHECK_FALSE(fs::exists(d / "b"));
  CHECK_FALSE(fs::exists(d / "c"));
  CHECK(fs::exists(fs::path(name).parent_path()));
  CHECK(io::run_program({"false"}).exit_code == 1);
  const auto missing = io::run_program({"rheodem-no-such-program"});
  CHECK_FALSE(missing.started);
  // in a working directory of its own: a relative name lands there, not in ours
  fs::create_directories(d / "sub");
  CHECK(io::run_program({"touch", "relative"}, false, d / "sub").exit_code == 0);
  CHECK(fs::exists(d / "sub" / "relative"));
  CHECK_FALSE(fs::exists("relative"));
  CHECK_FALSE(io::run_program({"touch", "x"}, false, d / "no-such-dir").started);
}

TEST_CASE("a program's stderr can be read back, its exit status kept, for reporting its own message") {
  const auto r = io::run_program_capturing_stderr({"sh", "-c", "echo to-stdout; echo first >&2; echo 'why it failed' >&2; exit 3"});
  CHECK(r.result.started);
  CHECK(r.result.exit_code == 3);
  CHECK(r.err == "first\nwhy it failed\n");
  CHECK(io::run_program_capturing_stderr({"true"}).err.empty());
  CHECK_FALSE(io::run_program_capturing_stderr({"rheodem-no-such-program"}).result.started);
}

TEST_CASE("a directory has one writer at a time, and a lock ends with its holder") {
  const fs::path d = workdir("lock");
  {
    io::DirectoryLock first(d);
    try {
      io::DirectoryLock second(d);
      FAIL("a second lock must be refused");
    } catch (const std::runtime_error& e) {
      CHECK(std::string(e.what()).find("another run is writing into") != std::string::npos);
    }
  }
  CHECK_NOTHROW(io::DirectoryLock again(d));
}
