// The incline program under hostile conditions: paths that a shell would run, checkpoints that
// are not files or lie about their sizes, writes that fail, directories holding another run,
// restarts from every phase and from another directory, and input whose derived quantities are
// absurd. Each case states what must hold; docs/reliability.md lists the guarantees.
#include <doctest/doctest.h>
#include <sched.h>
#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>

#include "rheodem/io/checkpoint.hpp"
#include "support/run_command.hpp"
#include "support/summary_json.hpp"

using namespace rheodem_test;
namespace fs = std::filesystem;

namespace {
std::string workdir() {
  const char* w = std::getenv("RHEODEM_TEST_WORKDIR");
  return fs::absolute(std::string(w ? w : "/tmp/rheodem_test_work") + "/incline_reliability").string();
}
const std::string exe = fs::absolute(RHEODEM_INCLINE_EXE).string();
// A small run (about 95k steps: settle to about 22k, tilt 14.6k, transient 43.9k, measure 14.6k).
const std::string small = " --lx 6 --ly 6 --H 6 --tilt-duration 0.1 --max-transient 0.3 --measure 0.1 --dump-every 0.02 --quiet";
const char* const outputs[] = {"profiles.csv", "dump.lammpstrj", "timeseries.csv", "msd.csv", "vacf.csv",
                               "slabs_microscopic.csv", "base.csv"};

// The straight run every restart is compared with (made once).
const std::string& straight() {
  static const std::string dir = [] {
    const std::string d = workdir() + "/straight";
    fs::remove_all(d);
    const auto r = run_command(exe + small + " --no-plots --out " + d);
    if (r.exit_code != 0) throw std::runtime_error("the straight run failed: " + r.output);
    return d;
  }();
  return dir;
}
// A step inside a phase of the straight run, from its summary: the phases' lengths depend on
// the trajectory, which the compiler's floating-point choices (a sanitizer build) change.
std::string step_after(const char* object, const char* key, double seconds_after) {
  const std::string js = read_file(straight() + "/summary.json");
  const double dt = json_number(js, {"parameters", "dt_s"});
  return std::to_string(static_cast<long long>((json_number(js, {object, key}) + seconds_after) / dt));
}
void check_same_outputs(const std::string& dir) {
  for (const char* f : outputs) {
    CAPTURE(f);
    CHECK(read_file(straight() + "/" + f) == read_file(dir + "/" + f));
  }
  CHECK(json_raw(read_file(straight() + "/summary.json"), {"results", "mu_bulk"}) ==
        json_raw(read_file(dir + "/summary.json"), {"results", "mu_bulk"}));
}
// Rewrites the --out stored in a checkpoint (a forged file with a valid checksum).
void forge_stored_out(const std::string& ckpt, const std::string& kind, const std::string& new_out) {
  using namespace rheodem::io;
  const auto payload = unframe_checkpoint(read_file_bytes(ckpt), kind);
  ByteReader r(payload.data(), payload.size());
  std::vector<std::string> args(r.get<std::uint64_t>());
  for (auto& a : args) a = r.get_string();
  for (std::size_t k = 0; k + 1 < args.size(); ++k)
    if (args[k] == "--out") args[k + 1] = new_out;
  ByteWriter w;
  w.put<std::uint64_t>(args.size());
  for (const auto& a : args) w.put_string(a);
  std::vector<std::uint8_t> bytes = w.bytes();
  const std::size_t rest = payload.size() - r.remaining();
  bytes.insert(bytes.end(), payload.begin() + static_cast<std::ptrdiff_t>(rest), payload.end());
  write_file_atomic(ckpt, frame_checkpoint(kind, bytes));
}
// The test's own shell must pass the name through untouched.
std::string shell_quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
std::string stored_kind(const std::string& ckpt) {
  const auto f = rheodem::io::read_file_bytes(ckpt);
  rheodem::io::ByteReader r(f.data() + 12, f.size() - 12);
  r.get<std::uint32_t>();
  return r.get_string();
}
}  // namespace

TEST_CASE("an output path with shell syntax is a path: nothing in it is ever run") {
  const std::string base = workdir() + "/shell";
  fs::remove_all(base);
  fs::create_directories(base);
  // the program runs in `base`; a shell would run `touch PWNED` from these names
  const std::string evil = "q'; touch PWNED; '$(touch PWNED2)";
  const auto r = run_command("cd " + base + " && " + exe + small + " --stop-at-step 30000 --out " + shell_quoted(evil));
  INFO(r.output);
  CHECK(r.exit_code == 130);
  REQUIRE(fs::exists(base + "/" + evil + "/checkpoint.ckpt"));
  // a checkpoint whose stored --out was edited: the run continues next to its checkpoint
  const std::string ckpt = base + "/" + evil + "/checkpoint.ckpt";
  forge_stored_out(ckpt, stored_kind(ckpt), "x'; touch PWNED3; '");
  const auto resumed = run_command("cd " + base + " && " + exe + " --restart " + shell_quoted(ckpt) + " --quiet");  // with plots
  INFO(resumed.output);
  CHECK(resumed.exit_code == 0);
  CHECK(fs::exists(base + "/" + evil + "/summary.json"));
  for (const char* f : {"PWNED", "PWNED2", "PWNED3"}) CHECK_FALSE(fs::exists(base + "/" + f));
  CHECK_FALSE(fs::exists(base + "/x'; touch PWNED3; '"));
}

TEST_CASE("a checkpoint that is not a regular file, or lies about its size, is refused at once with its name") {
  const std::string dir = workdir() + "/notfiles";
  fs::remove_all(dir);
  fs::create_directories(dir + "/a_directory");
  REQUIRE(::mkfifo((dir + "/a_fifo").c_str(), 0600) == 0);
  struct Case {
    std::string path, must_mention;
  };
  for (const Case& c : {Case{"/dev/zero", "character device"}, Case{dir + "/a_fifo", "FIFO"},
                        Case{dir + "/a_directory", "directory"}}) {
    CAPTURE(c.path);
    const auto r = run_command("timeout 20 " + exe + " --restart " + c.path + " --quiet");  // (a read of /dev/zero never ends)
    CHECK(r.exit_code == 2);
    CHECK(r.output.find(c.path) != std::string::npos);
    CHECK(r.output.find(c.must_mention) != std::string::npos);
  }
  // a forged grain count (with a valid checksum) is refused before anything is allocated for it
  const std::string run = dir + "/run";
  REQUIRE(run_command(exe + small + " --no-plots --stop-at-step 0 --out " + run).exit_code == 130);
  using namespace rheodem::io;
  const std::string ckpt = run + "/checkpoint.ckpt", kind = stored_kind(ckpt);
  auto payload = unframe_checkpoint(read_file_bytes(ckpt), kind);
  ByteReader r(payload.data(), payload.size());
  for (auto n = r.get<std::uint64_t>(); n > 0; --n) r.get_string();
  const std::size_t at = payload.size() - r.remaining();
  const std::uint64_t forged = 99'999'999;  // about 20 GB of grains
  std::memcpy(payload.data() + at, &forged, sizeof forged);
  write_file_atomic(ckpt, frame_checkpoint(kind, payload));
  const auto refused = run_command(exe + " --restart " + ckpt + " --quiet --no-plots");
  CHECK(refused.exit_code == 2);
  CHECK(refused.output.find("corrupted grain counts") != std::string::npos);
}

TEST_CASE("a failed final write is an error naming the file; the previous files and the checkpoint survive it") {
  const std::string dir = workdir() + "/failwrite";
  fs::remove_all(dir);
  fs::create_directories(dir);
  { std::ofstream(dir + "/summary.json") << "{\"previous\": 1}\n"; }
  { std::ofstream(dir + "/profiles.csv") << "previous profiles\n"; }
  // a directory where the temporary file must go: no write can create it, not even as root
  fs::create_directories(dir + "/profiles.csv.tmp/blocker");
  const auto r = run_command(exe + small + " --no-plots --overwrite --out " + dir);
  INFO(r.output);
  CHECK(r.exit_code == 1);
  CHECK(r.output.find("profiles.csv") != std::string::npos);
  CHECK(r.output.find("outputs in") == std::string::npos);
  CHECK(read_file(dir + "/profiles.csv") == "previous profiles\n");  // the failed write kept it
  // --overwrite removed the previous summary at the start: no summary describes files it did not write
  CHECK_FALSE(fs::exists(dir + "/summary.json"));
  REQUIRE(fs::exists(dir + "/checkpoint.ckpt"));  // the finished run can still write its outputs
  fs::remove_all(dir + "/profiles.csv.tmp");
  const auto finished = run_command(exe + " --restart " + dir + "/checkpoint.ckpt --quiet --no-plots");
  INFO(finished.output);
  CHECK(finished.exit_code == 0);
  check_same_outputs(dir);
  CHECK_FALSE(fs::exists(dir + "/checkpoint.ckpt"));
}

TEST_CASE("a symlink planted where a temporary file goes is replaced, never written through") {
  const std::string dir = workdir() + "/symlink";
  fs::remove_all(dir);
  fs::create_directories(dir);
  { std::ofstream(dir + "/victim") << "precious\n"; }
  fs::create_directories(dir + "/run2");
  fs::create_symlink(dir + "/victim", dir + "/run2/summary.json.tmp");
  CHECK(run_command(exe + small + " --no-plots --stop-at-step 0 --out " + dir + "/run2").exit_code == 130);
  CHECK(read_file(dir + "/victim") == "precious\n");
  CHECK_FALSE(fs::is_symlink(dir + "/run2/summary.json"));
}

TEST_CASE("a checkpoint under another name, or an overwritten run's checkpoint, cannot continue over a run") {
  const std::string a = workdir() + "/other_a", b = workdir() + "/other_b";
  fs::remove_all(a);
  fs::remove_all(b);
  REQUIRE(run_command(exe + small + " --no-plots --stop-at-step 200 --out " + a).exit_code == 130);
  REQUIRE(run_command(exe + small + " --no-plots --theta 25 --stop-at-step 200 --out " + b).exit_code == 130);
  const auto b_ckpt = read_file(b + "/checkpoint.ckpt");
  fs::copy_file(a + "/checkpoint.ckpt", b + "/from_a.ckpt");
  const auto r = run_command(exe + " --restart " + b + "/from_a.ckpt --quiet --no-plots --stop-at-step 400");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("only from the checkpoint.ckpt in its own directory") != std::string::npos);
  CHECK(read_file(b + "/checkpoint.ckpt") == b_ckpt);
  // an --overwrite run removes the old run's checkpoint first: a fault or kill later cannot
  // leave the old checkpoint beside the new dump
  const auto o = run_command(exe + small + " --no-plots --overwrite --checkpoint-every 0 --stop-at-step 100 --out " + b);
  CHECK(o.exit_code == 130);
  CHECK(read_file(b + "/checkpoint.ckpt") != b_ckpt);
}

TEST_CASE("a restart from another directory writes next to its checkpoint; a dump shorter than recorded is refused") {
  const std::string base = workdir() + "/cwd";
  fs::remove_all(base);
  fs::create_directories(base + "/a");
  fs::create_directories(base + "/b");
  const std::string measuring = step_after("protocol", "measure_start_s", 0.07);  // after 3 dump frames
  REQUIRE(run_command("cd " + base + "/a && " + exe + small + " --no-plots --stop-at-step " + measuring + " --out rel")
              .exit_code == 130);
  { std::ofstream(base + "/a/rel/checkpoint.ckpt.tmp") << "left by a killed write"; }
  const auto r = run_command("cd " + base + "/b && " + exe + " --restart ../a/rel/checkpoint.ckpt --quiet --no-plots");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK_FALSE(fs::exists(base + "/b/rel"));
  CHECK_FALSE(fs::exists(base + "/a/rel/checkpoint.ckpt.tmp"));
  check_same_outputs(base + "/a/rel");
  // the dump cut short (moved, truncated): a restart would pad it with zeros, so it refuses
  const std::string c = base + "/c";
  REQUIRE(run_command(exe + small + " --no-plots --stop-at-step " + measuring + " --out " + c).exit_code == 130);
  const auto len = fs::file_size(c + "/dump.lammpstrj");
  REQUIRE(len > 100);
  fs::resize_file(c + "/dump.lammpstrj", len / 2);
  const auto refused = run_command(exe + " --restart " + c + "/checkpoint.ckpt --quiet --no-plots");
  CHECK(refused.exit_code != 0);
  CHECK(refused.output.find("dump.lammpstrj") != std::string::npos);
  CHECK(fs::file_size(c + "/dump.lammpstrj") == len / 2);
  CHECK(fs::exists(c + "/checkpoint.ckpt"));
}

TEST_CASE("a directory holding a resumable run, or one that another run is writing, is not written by a fresh run") {
  const std::string dir = workdir() + "/occupied";
  fs::remove_all(dir);
  REQUIRE(run_command(exe + small + " --no-plots --stop-at-step 20000 --out " + dir).exit_code == 130);
  fs::remove(dir + "/summary.json");  // only the checkpoint tells that a run lives here
  const auto ckpt = read_file(dir + "/checkpoint.ckpt");
  const auto r = run_command(exe + small + " --no-plots --out " + dir);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("--restart " + dir + "/checkpoint.ckpt") != std::string::npos);
  CHECK(read_file(dir + "/checkpoint.ckpt") == ckpt);
  // two runs at once into one directory: the second is refused while the first runs
  const std::string two = workdir() + "/two";
  fs::remove_all(two);
  // the second starts once the first holds the lock (flock -n fails then), at most 20 s later
  const std::string lock = two + "/.rheodem.lock";
  const auto both = run_command("{ " + exe + small + " --no-plots --out " + two + " & for i in $(seq 400); do [ -e " + lock +
                                " ] && ! flock -n " + lock + " true && break; sleep 0.05; done; " + exe + small +
                                " --no-plots --overwrite --out " + two + "; echo \"second=$?\"; wait; }");
  INFO(both.output);
  CHECK(both.output.find("another run is writing into") != std::string::npos);
  CHECK(both.output.find("second=2") != std::string::npos);
}

TEST_CASE("stopped in any phase, at steps that are no multiple of the chunk sizes, a run restarts bit-identically") {
  // before the first step; step 1234 of the settle phase (about 22000 steps long); 7 steps into
  // the tilt; 1001 into the transient; 5001 into the measurement (phases of the straight run)
  const std::string tilt = step_after("system", "settle_time_s", 0), transient = step_after("protocol", "tilt_end_s", 0),
                    measure = step_after("protocol", "measure_start_s", 0);
  const auto plus = [](const std::string& a, long long k) { return std::to_string(std::stoll(a) + k); };
  for (const std::string& step : {std::string("0"), std::string("1234"), plus(tilt, 7), plus(transient, 1001), plus(measure, 5001)}) {
    CAPTURE(step);
    const std::string dir = workdir() + "/phase_" + step;
    fs::remove_all(dir);
    REQUIRE(run_command(exe + small + " --no-plots --stop-at-step " + step + " --out " + dir).exit_code == 130);
    const auto r = run_command(exe + " --restart " + dir + "/checkpoint.ckpt --quiet --no-plots");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    check_same_outputs(dir);
  }
}

TEST_CASE("a run stopped by a fault exits 3 with its outputs up to the fault and the fault in its summary") {
  // grains so soft that the tilted flow overlaps them beyond the limit within a fraction of a second
  const std::string d = workdir() + "/fault";
  fs::remove_all(d);
  const auto r = run_command(exe + " --E 30000 --H 6 --lx 6 --ly 6 --theta 40 --tilt-duration 0.05 --max-transient 2"
                                   " --measure 0.2 --no-plots --quiet --out " + d);
  CAPTURE(r.output);
  CHECK(r.exit_code == 3);
  CHECK(r.output.find("run stopped: overlap") != std::string::npos);
  CHECK(r.output.find("partial outputs up to the fault written") != std::string::npos);
  const std::string js = read_file(d + "/summary.json");
  CHECK(js.find("\"fault\": \"overlap of grains") != std::string::npos);
  CHECK(js.find("\"interrupted\": true") != std::string::npos);
  CHECK(read_file(d + "/timeseries.csv").size() > 100);
  // the fault's message stays the last line: a job list reads it there
  CHECK(r.output.find("transient: H =") == std::string::npos);
  CHECK(r.output.find("the limit is --max-overlap, here 0.3") != std::string::npos);
  CHECK(json_number(js, {"parameters", "max_overlap_fraction"}) == 0.3);
}

TEST_CASE("--max-overlap sets the overlap that stops a run, within (0, 1]") {
  const std::string soft = " --E 30000 --H 6 --lx 6 --ly 6 --theta 40 --tilt-duration 0.05 --max-transient 2 --measure 0.2"
                           " --no-plots --quiet";
  const std::string a = workdir() + "/overlap_default", b = workdir() + "/overlap_raised";
  fs::remove_all(a);
  fs::remove_all(b);
  REQUIRE(run_command(exe + soft + " --out " + a).exit_code == 3);
  const auto raised = run_command(exe + soft + " --max-overlap 0.6 --out " + b);
  CAPTURE(raised.output);
  REQUIRE(raised.exit_code == 3);
  // the same flow goes on past the default's stop, to the raised limit
  const std::string fa = read_file(a + "/summary.json"), fb = read_file(b + "/summary.json");
  std::smatch ma, mb;
  const std::regex at_step(R"(above the limit of ([0-9.]+) %)"), steps(R"(at step ([0-9]+))");
  REQUIRE(std::regex_search(fb, mb, at_step));
  CHECK(mb[1].str() == "60");
  REQUIRE(std::regex_search(fa, ma, steps));
  REQUIRE(std::regex_search(fb, mb, steps));
  CHECK(std::stoll(mb[1].str()) > std::stoll(ma[1].str()));
  CHECK(json_number(fb, {"parameters", "max_overlap_fraction"}) == 0.6);
  // outside (0, 1]: refused before anything is written, naming the flag and the range
  for (const char* bad : {"0", "1.5", "-0.1"}) {
    const std::string c = workdir() + "/overlap_bad";
    fs::remove_all(c);
    const auto r = run_command(exe + soft + " --max-overlap " + bad + " --out " + c);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("--max-overlap") != std::string::npos);
    CHECK(r.output.find("allowed: (0, 1]") != std::string::npos);
    CHECK(!fs::exists(c));
  }
}

TEST_CASE("a limit printed in a message, passed back as the value, is accepted") {
  // (the absurd derived quantities, repeated flags and empty values are in test_incline's table)
  // a limit printed in a message, passed back as the value, is accepted
  const auto big = run_command(exe + " --dt 1e-3 --quiet --no-plots --out " + workdir() + "/bad");
  std::smatch m;
  const std::string text = big.output;
  REQUIRE(std::regex_search(text, m, std::regex(R"(allowed: \(0, ([0-9.e+-]+)\] s)")));
  const std::string out = workdir() + "/limit";
  fs::remove_all(out);
  const auto at_limit = run_command(exe + small + " --no-plots --stop-at-step 0 --dt " + m[1].str() + " --out " + out);
  INFO(at_limit.output);
  CHECK(at_limit.exit_code == 130);
  // and a lower limit: the smallest dt for the run's step budget (a value that rounds badly)
  const auto tiny = run_command(exe + " --max-transient 0.9 --dt 1e-300 --quiet --no-plots --out " + out + "_tiny");
  REQUIRE(std::regex_search(tiny.output, m, std::regex(R"(allowed: >= ([0-9.e+-]+) s)")));
  const auto passed_back = run_command(exe + " --max-transient 0.9 --dt " + m[1].str() + " --help");
  CHECK(passed_back.exit_code == 0);
}

TEST_CASE("more threads than the cores the process may use are reduced to those cores, with a warning") {
  const std::string out = workdir() + "/cores";
  fs::remove_all(out);
  cpu_set_t set;
  CPU_ZERO(&set);
  REQUIRE(sched_getaffinity(0, sizeof set, &set) == 0);
  int first = 0;
  while (!CPU_ISSET(first, &set)) ++first;
  const auto r = run_command("taskset -c " + std::to_string(first) + " " + exe + small +
                             " --no-plots --threads 3 --stop-at-step 0 --out " + out);
  INFO(r.output);
  CHECK(r.exit_code == 130);
  CHECK(r.output.find("--threads 3 is more than the 1 cores this process may use: running with 1") != std::string::npos);
  CHECK(json_raw(read_file(out + "/summary.json"), {"parameters", "threads"}) == "1");
}
