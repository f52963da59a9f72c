// Golden state: a hash of every grain's position, velocity, spin, force and torque after a fixed
// run of four configurations, on 1 and on 2 threads. The hashes were recorded on the engine
// whose results the incline runs in docs/ were computed with; a change of the engine that is meant
// to keep every bit (a refactor, a faster kernel) must leave them unchanged. A change meant to
// alter results (a new default, a fixed bug) updates them in the same commit and says so.
//
// The bits depend on the compiler, its optimisation and the vector instructions it may use
// (-march=native: AVX-512 and FMA contraction on the machine that recorded them), so the
// hashes are compared only in a build with the recording build's signature; any other build
// (the sanitizers' clang, another CPU) still checks that 1 and 2 threads give the same bits.
//
// The configurations cover the production paths: the paper's frictional incline (rough glued base,
// Hertz + history + cdt, batched kernels), the frictionless incline, and a polydisperse frictional
// layer between two flat walls (wall contacts with history, radii of a 10 % spread).
#include <doctest/doctest.h>

#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "rheodem/rheodem.hpp"
#include "rheodem/setup/incline.hpp"

using namespace rheodem;

namespace {

// FNV-1a over the bytes of each grain's state, in grain-id order (storage order follows the
// cell sort, which is an implementation detail; the physics is per grain).
template <class Sim>
std::uint64_t state_hash(const Sim& sim) {
  const auto& p = sim.particles();
  std::vector<std::size_t> at(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) at[p.id[k]] = k;
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&](const Vec3& v) {
    unsigned char b[sizeof(double) * 3];
    const double d[3] = {v[0], v[1], v[2]};
    std::memcpy(b, d, sizeof b);
    for (unsigned char c : b) h = (h ^ c) * 1099511628211ULL;
  };
  for (std::size_t k : at) {
    mix(p.x[k]);
    mix(p.v[k]);
    mix(p.omega[k]);
    mix(p.force[k]);
    mix(p.torque[k]);
  }
  return h;
}

setup::GrainParams paper_grains(bool frictional) {
  setup::GrainParams g;
  if (!frictional) g.mu_s = g.mu_r = 0;
  return g;
}

// The incline program's setup on a 6 d x 6 d base, H_i = 6 d, tilted to 24 deg from the start.
template <class Sim>
Sim make_incline(bool frictional, int threads) {
  const auto g = paper_grains(frictional);
  const double dt = 6.84e-6, lx = 6 * g.diameter, ly = 6 * g.diameter;
  const auto base = setup::make_rough_base(g, lx, ly, 7, dt);
  boundary::PeriodicXY b(Vec3::Zero(), Vec3(lx, ly, 0));
  b.set_incline(setup::standard_gravity, 24 * M_PI / 180);
  b.add_wall({0.0, +1, 0});
  return Sim(setup::make_layer(g, setup::Geometry{6, 6, 6}, base, 7), MaterialTable(g.material(), g.pair()), b,
             SimulatorOptions{.dt = dt, .skin = 0.1 * g.diameter, .threads = threads, .time_phases = true});
}

// 288 grains of radii 0.45-0.55 mm on a square lattice between a floor and a ceiling 7 mm apart,
// with random velocities and spins, under gravity tilted by 30 deg.
presets::FrictionalHertz make_walled(int threads) {
  ParticleStore s;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b)
      for (int c = 0; c < 8; ++c)
        s.add({.x = Vec3(a + 0.5, b + 0.5, c + 0.6) * 1.05e-3, .v = Vec3(u(rng), u(rng), u(rng)) * 0.2,
               .omega = Vec3(u(rng), u(rng), u(rng)) * 50, .radius = 0.5e-3 * (1 + 0.1 * u(rng))});
  boundary::PeriodicXY b(Vec3::Zero(), Vec3(6.3e-3, 6.3e-3, 0));
  b.set_incline(setup::standard_gravity, 30 * M_PI / 180);
  b.add_wall({0.0, +1, 0});
  b.add_wall({9.5e-3, -1, 0});
  return presets::FrictionalHertz(std::move(s), MaterialTable(Material{}, PairProps{0.5, 0.5, 0.01, 0}), b,
                                  SimulatorOptions{.dt = 5e-6, .skin = 0.05e-3, .threads = threads, .time_phases = true});
}

// What decides the bits: compiler, build type, flags (tests/CMakeLists.txt) and the vector
// instructions -march=native gave.
std::string build_signature() {
  std::string s = RHEODEM_BUILD_SIGNATURE;
#if defined(__AVX512F__)
  s += " avx512";
#elif defined(__AVX2__)
  s += " avx2";
#endif
#if defined(__FMA__)
  s += " fma";
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  s += " sanitized";
#endif
  return s;
}
const std::string recorded_signature = "GNU 12.2.0 Release native=ON flags=[] defs=[RHEODEM_HAVE_OPENMP=1] avx512 fma";

// The state hashes of `make(1)` and `make(2)` after `steps` steps (each run also checks that it
// is a dense packing and that its second thread did work).
struct GoldenHashes {
  std::uint64_t one_thread = 0, two_threads = 0;
};
template <class Make>
GoldenHashes golden_hashes(Make make, std::size_t steps, const std::string& what) {
  GoldenHashes g;
  for (int threads : {1, 2}) {
    CAPTURE(threads);
    auto sim = make(threads);
    sim.run(steps - 1);
    sim.record_contacts(true);
    sim.run(1);
    const std::uint64_t h = state_hash(sim);
    // printed so that a deliberate change of the results can record the new value
    std::printf("golden %s, %d thread(s): 0x%016" PRIx64 " (%zu contacts)\n", what.c_str(), threads, h,
                sim.contacts().size());
    // a dense packing by then: the hash covers the contact forces, not a free fall
    CHECK(sim.contacts().size() > sim.particles().n_mobile());
#ifdef RHEODEM_HAVE_OPENMP
    // the second thread did its share of the pair passes (time_phases only times: same bits)
    if (threads == 2) CHECK(sim.phase_times().gather[1] > 0);
#endif
    (threads == 1 ? g.one_thread : g.two_threads) = h;
  }
  return g;
}
// Whether this build can reproduce the recorded bits (else only 1 against 2 threads is checked).
bool recorded_build() {
  if (build_signature() == recorded_signature) return true;
  MESSAGE("golden hash not compared: this build is '" << build_signature() << "', the hashes are of '"
                                                      << recorded_signature << "'");
  return false;
}

}  // namespace

TEST_CASE("golden: the frictional incline (LIGGGHTS-exact) after 10000 steps, 1 and 2 threads") {
  const auto g = golden_hashes([](int t) { return make_incline<presets::FrictionalHertz>(true, t); }, 10000,
                               "frictional incline");
  CHECK(g.two_threads == g.one_thread);
  if (recorded_build()) CHECK(g.one_thread == 0x64588fbd5eb01d2fULL);
}

TEST_CASE("golden: the frictionless incline after 10000 steps, 1 and 2 threads") {
  const auto g = golden_hashes([](int t) { return make_incline<presets::FrictionlessHertz>(false, t); }, 10000,
                               "frictionless incline");
  CHECK(g.two_threads == g.one_thread);
  if (recorded_build()) CHECK(g.one_thread == 0xca798c4570259df3ULL);
}

TEST_CASE("golden: a polydisperse frictional layer between two walls after 10000 steps, 1 and 2 threads") {
  const auto g = golden_hashes(make_walled, 10000, "walls + polydisperse");
  CHECK(g.two_threads == g.one_thread);
  if (recorded_build()) CHECK(g.one_thread == 0x951e3e8d406435f6ULL);
}

TEST_CASE("golden: the consistent composition's frictional incline after 10000 steps, 1 and 2 threads") {
  const auto g = golden_hashes([](int t) { return make_incline<presets::ConsistentHertz>(true, t); }, 10000,
                               "consistent incline");
  CHECK(g.two_threads == g.one_thread);
  // (recorded on the batched path, which this composition takes since it has batch kernels;
  // contact/test_batch checks that path against the scalar one to rounding)
  if (recorded_build()) CHECK(g.one_thread == 0x00ecdbad422f73a2ULL);
}
