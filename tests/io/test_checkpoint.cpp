// Checkpoints: a run of 2N steps and a run of N steps + checkpoint + restart + N steps give
// bit-identical states; bad files (truncated, corrupted, wrong version, foreign) are refused with a
// clear error and never crash.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <random>

#include "rheodem/rheodem.hpp"
#include "support/same_state.hpp"

using namespace rheodem;
namespace fs = std::filesystem;

namespace {
using Frictional = presets::FrictionalHertz;

std::string workdir() {
  const char* w = std::getenv("RHEODEM_TEST_WORKDIR");
  const std::string d = std::string(w ? w : "/tmp/rheodem_test_work") + "/checkpoint";
  fs::create_directories(d);
  return d;
}

// A small flowing system: grains falling on a glued layer under tilted gravity, so contacts,
// histories, rebuilds and re-sorts all happen. one_size: every grain of the glued grains' size.
ParticleStore grains(bool one_size = false) {
  ParticleStore s;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b) s.add({.x = Vec3((a + 0.5) * 1e-3, (b + 0.5) * 1e-3, 0.5e-3), .frozen = true});
  for (int k = 0; k < 120; ++k)
    s.add({.x = Vec3(u(rng) * 6e-3, u(rng) * 6e-3, 1.2e-3 + k * 0.05e-3), .v = Vec3(0.1, 0, -0.2),
           .radius = one_size ? 0.5e-3 : 0.45e-3 + 0.1e-3 * u(rng)});
  return s;
}
boundary::PeriodicXY tilted() {
  boundary::PeriodicXY b(Vec3::Zero(), Vec3(6e-3, 6e-3, 0));
  b.set_incline(9.81, 0.5);
  return b;
}
const MaterialTable mats(Material{1e6, 0.3, 2500}, PairProps{0.5, 0.5, 0.01, 0});
// The random start overlaps grains heavily (they fly apart): the overlap fault is off, since this
// test is about the state, not the physics.
const SimulatorOptions opts{.dt = 5e-6, .skin = 0.1e-3, .max_overlap_fraction = INFINITY};


std::string error_of(auto&& f) {
  try {
    f();
  } catch (const io::CheckpointError& e) {
    return e.what();
  }
  return "no error";
}
}  // namespace

namespace {
// Runs 2n steps straight through, and n steps + checkpoint + `resumed` loading it + n more;
// checks that both end in the same state and returns the straight run.
Frictional check_restart(Frictional& resumed, std::size_t n, const std::string& name) {
  const std::string path = workdir() + "/" + name;
  Frictional straight(grains(), mats, tilted(), opts);
  straight.run(2 * n);
  Frictional first(grains(), mats, tilted(), opts);
  first.run(n);
  first.save_checkpoint(path);
  resumed.load_checkpoint(path);
  CHECK(resumed.time() == first.time());
  resumed.run(n);
  rheodem_test::check_same_state(straight, resumed);
  CHECK(straight.time() == resumed.time());
  CHECK(straight.step_count() == resumed.step_count());
  return straight;
}
}  // namespace

TEST_CASE("restart from a checkpoint continues bit-identically") {
  Frictional second(ParticleStore::placeholder(grains().size(), grains().n_mobile()), mats,
                    boundary::PeriodicXY(Vec3::Zero(), Vec3(6e-3, 6e-3, 0)), opts);
  const Frictional straight = check_restart(second, 2000, "run.ckpt");
  CHECK(straight.rebuild_count() > 20);  // the interval saw rebuilds (and re-sorts) after the restart
}

TEST_CASE("a simulator of one-size grains that loads a checkpoint of mixed sizes uses the loaded sizes") {
  // The pair passes take one-size grains' radius and mass from constants (find_uniform); they
  // must follow the loaded grains, not the ones the simulator held before.
  Frictional other(grains(true), mats, tilted(), opts);
  other.run(10);
  check_restart(other, 300, "mixed.ckpt");
  const auto [rmin, rmax] = std::minmax_element(other.particles().radius.begin(), other.particles().radius.end());
  CHECK(*rmax > 1.05 * *rmin);  // it now holds the mixed sizes it loaded
}

TEST_CASE("bad checkpoint files give a clear error") {
  const std::string dir = workdir();
  Frictional sim(grains(), mats, tilted(), opts);
  sim.run(500);
  sim.save_checkpoint(dir + "/good.ckpt");
  const auto good = io::read_file_bytes(dir + "/good.ckpt");
  auto load = [&](const std::vector<std::uint8_t>& bytes) {
    io::write_file_atomic(dir + "/bad.ckpt", bytes);
    Frictional target(grains(), mats, tilted(), opts);
    target.load_checkpoint(dir + "/bad.ckpt");
  };
  CHECK(error_of([&] { load(good); }) == "no error");
  // truncated anywhere: header, payload, checksum
  for (std::size_t cut : {std::size_t{0}, std::size_t{5}, std::size_t{20}, good.size() / 2, good.size() - 1}) {
    CAPTURE(cut);
    const std::string e = error_of([&] { load(std::vector<std::uint8_t>(good.begin(), good.begin() + cut)); });
    CHECK(e != "no error");
  }
  // a flipped byte in the payload
  auto corrupted = good;
  corrupted[good.size() / 2] ^= 0x40;
  CHECK(error_of([&] { load(corrupted); }).find("checksum") != std::string::npos);
  // not a checkpoint at all
  CHECK(error_of([&] { load(std::vector<std::uint8_t>(100, 'x')); }).find("not a rheodem checkpoint") != std::string::npos);
  // another format version
  auto version = good;
  version[12] = 99;
  CHECK(error_of([&] { load(version); }).find("format version 99") != std::string::npos);
  // another composition: a frictional checkpoint into a frictionless simulator
  const std::string foreign = error_of([&] {
    presets::FrictionlessHertz other(grains(), mats, tilted(), opts);
    other.load_checkpoint(dir + "/good.ckpt");
  });
  CHECK(foreign.find("history+cdt") != std::string::npos);
  // another system size
  const std::string size = error_of([&] {
    Frictional other(ParticleStore::placeholder(10, 5), mats, tilted(), opts);
    other.load_checkpoint(dir + "/good.ckpt");
  });
  CHECK(size.find("grains") != std::string::npos);
  // a missing file
  CHECK(error_of([&] {
          Frictional other(grains(), mats, tilted(), opts);
          other.load_checkpoint(dir + "/does_not_exist.ckpt");
        }).find("cannot open") != std::string::npos);
}

TEST_CASE("a state with a non-finite reference position is refused before use, and the simulator stays as it was") {
  Frictional sim(grains(), mats, tilted(), opts);
  sim.run(500);
  io::ByteWriter w;
  sim.write_state(w);
  std::vector<std::uint8_t> bytes = w.bytes();
  // find the reference positions: after the counts, the twelve grain fields and the list
  io::ByteReader scan(bytes.data(), bytes.size());
  scan.get<std::uint64_t>(), scan.get<std::uint64_t>();
  for (int k = 0; k < 5; ++k) scan.get_vector<Vec3>();
  for (int k = 0; k < 4; ++k) scan.get_vector<real>();
  scan.get_vector<std::uint32_t>(), scan.get_vector<std::uint32_t>(), scan.get_vector<Vec3i>();
  scan.get_vector<std::uint32_t>(), scan.get_vector<std::uint32_t>(), scan.get_vector<real>();
  const std::size_t at = bytes.size() - scan.remaining() + sizeof(std::uint64_t) + 2 * sizeof(real);  // z of the first one
  const real inf = INFINITY;
  std::memcpy(bytes.data() + at, &inf, sizeof inf);
  // the target has run on its own: after the refusal it must go on exactly as an untouched copy
  Frictional target(grains(), mats, tilted(), opts);
  target.run(300);
  Frictional untouched = target;
  const std::string e = error_of([&] {
    io::ByteReader r(bytes.data(), bytes.size());
    target.read_state(r);
  });
  CHECK(e.find("non-finite") != std::string::npos);
  target.run(200);
  untouched.run(200);
  rheodem_test::check_same_state(untouched, target);
  CHECK(target.step_count() == untouched.step_count());
}

TEST_CASE("random corruption never crashes the reader") {
  const std::string dir = workdir();
  Frictional sim(grains(), mats, tilted(), opts);
  sim.run(200);
  sim.save_checkpoint(dir + "/good2.ckpt");
  const auto good = io::read_file_bytes(dir + "/good2.ckpt");
  std::mt19937_64 rng(9);
  int refused = 0;
  for (int trial = 0; trial < 200; ++trial) {
    auto bytes = good;
    const int flips = 1 + trial % 4;
    for (int f = 0; f < flips; ++f) bytes[rng() % bytes.size()] ^= static_cast<std::uint8_t>(1 + rng() % 255);
    if (trial % 3 == 0) bytes.resize(rng() % bytes.size());
    try {
      const auto payload = io::unframe_checkpoint(bytes, Frictional::kind());
      Frictional target(grains(), mats, tilted(), opts);
      io::ByteReader r(payload.data(), payload.size());
      target.read_state(r);
    } catch (const io::CheckpointError&) {
      ++refused;
    }
  }
  CHECK(refused == 200);  // every corruption is caught (checksum or structure)
}
