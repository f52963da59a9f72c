// The other per-grain kernels of a run: neighbour-list build (ns per grain), integration (ns per
// grain and step), profile binning and the time correlators (ns per grain-sample). The grains are
// a jittered dense packing (phi ~ 0.6) in a periodic box, the state of a dense flow as far as these
// kernels are concerned. Also the cost of an empty OpenMP parallel region (a step has two).
//   build/bench/bench_kernels [--benchmark_filter=...]   (argument: grains)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <numeric>

#include <cmath>
#include <random>
#include <vector>

#ifdef RHEODEM_HAVE_OPENMP
#include <omp.h>
#endif

#include "rheodem/analysis/correlator.hpp"
#include "rheodem/analysis/msd.hpp"
#include "rheodem/analysis/profile_binning.hpp"
#include "rheodem/rheodem.hpp"

using namespace rheodem;

namespace {
constexpr double kD = 1e-3;

// n grains on a simple-cubic lattice of spacing 0.95 d (phi ~ 0.6), jittered by 0.02 d, with
// random velocities and spins; the box is periodic in x and y.
struct Packing {
  ParticleStore s;
  double lx = 0, lz = 0;
  boundary::PeriodicXY box() const { return boundary::PeriodicXY(Vec3::Zero(), Vec3(lx, lx, 0)); }
};
Packing packing(std::size_t n) {
  Packing p;
  const auto side = static_cast<std::size_t>(std::ceil(std::cbrt(static_cast<double>(n))));
  const double a = 0.95 * kD;
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-1, 1);
  for (std::size_t k = 0; k < n; ++k) {
    const double x = (k % side + 0.5) * a, y = ((k / side) % side + 0.5) * a, z = (k / (side * side) + 0.5) * a;
    p.s.add({.x = Vec3(x, y, z) + 0.02 * kD * Vec3(u(rng), u(rng), u(rng)),
             .v = Vec3(u(rng), u(rng), u(rng)) * 0.05, .omega = Vec3(u(rng), u(rng), u(rng)) * 50,
             .radius = 0.5 * kD});
  }
  p.lx = side * a;
  p.lz = (static_cast<double>(n) / (side * side) + 1) * a;
  return p;
}

void per_grain(benchmark::State& state, std::size_t n) {
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * n));
  state.counters["ns_per_grain"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// Cell grid + half Verlet list with skin 0.1 d (what a rebuild costs, without the sort and the
// history carry-over). cell_order 0: grains in lattice order; 1: in cell order, as the
// simulator keeps them (the build scans index ranges); 2: in cell order, scanned cell by cell
// (scan_ranges = false, the path before the range scan).
void BM_neighbor_build(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const bool cell_order = state.range(1) != 0;
  auto p = packing(n);
  const auto box = p.box();
  neighbor::CellGrid grid;
  neighbor::VerletList<3> list;
  list.scan_ranges = state.range(1) != 2;
  const double range = kD + 0.1 * kD;
  if (cell_order) {  // as the simulator keeps its grains: the build then skips lower cells' grains unseen
    grid.build(p.s, box.domain(), range);
    std::vector<std::uint32_t> perm(n);
    std::iota(perm.begin(), perm.end(), 0u);
    std::stable_sort(perm.begin(), perm.end(), [&](std::uint32_t a, std::uint32_t b) {
      return std::pair(p.s.is_frozen(a), grid.cell_of(a)) < std::pair(p.s.is_frozen(b), grid.cell_of(b));
    });
    p.s.permute(perm);
  }
  for (auto _ : state) {
    grid.build(p.s, box.domain(), range);
    list.build(p.s, box, grid, 0.1 * kD);
    benchmark::DoNotOptimize(list.partner.data());
  }
  per_grain(state, n);
  state.counters["pairs_per_grain"] = static_cast<double>(list.pair_count()) / static_cast<double>(n);
  state.counters["cell_sorted"] = grid.cell_sorted() ? 1 : 0;
}

// One velocity-Verlet step's two half kicks and the drift.
void BM_integrate(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  auto p = packing(n);
  for (std::size_t i = 0; i < n; ++i) p.s.force[i] = Vec3(1e-6, -2e-6, -1.3e-5);
  const integrate::VelocityVerlet vv;
  for (auto _ : state) {
    vv.kick_drift(p.s, 1e-9);
    vv.kick(p.s, 1e-9);
    benchmark::DoNotOptimize(p.s.x.data());
  }
  per_grain(state, n);
}

// One profile sample (grains only: density, velocity, velocity variance per slab of width d).
void BM_profile_sample(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  auto p = packing(n);
  analysis::ProfileBinner bins({.z_lo = 0, .z_hi = p.lz, .lx = p.lx, .ly = p.lx, .d = kD, .width = 0, .z_base = {}});
  for (auto _ : state) {
    bins.add_sample(p.s.x, p.s.v, p.s.radius, p.s.mass);
    benchmark::DoNotOptimize(bins.samples());
  }
  per_grain(state, n);
}

// One sample into the velocity autocorrelation (multiple-tau, 12 levels) and the MSD accumulator.
void BM_vacf_sample(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  auto p = packing(n);
  analysis::MultipleTauCorrelator vacf(n, 1e-3);
  std::vector<real> w(n);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0, 1);
  for (auto& x : w) x = g(rng);
  for (auto _ : state) {
    vacf.add(w);
    benchmark::DoNotOptimize(w.data());
  }
  per_grain(state, n);
}

void BM_msd_sample(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  auto p = packing(n);
  analysis::MsdAccumulator msd(n, 1e-3);
  for (auto _ : state) {
    msd.add(p.s.x);
    benchmark::DoNotOptimize(p.s.x.data());
  }
  per_grain(state, n);
}

#ifdef RHEODEM_HAVE_OPENMP
// An empty parallel region of all cores: the fork and join that each of a step's two regions
// pays (argument: threads).
void BM_omp_region(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  std::vector<int> seen(static_cast<std::size_t>(threads) * 16);
  for (auto _ : state) {
#pragma omp parallel num_threads(threads)
    seen[static_cast<std::size_t>(omp_get_thread_num()) * 16] += 1;
  }
  benchmark::DoNotOptimize(seen.data());
}
#endif
}  // namespace

#ifdef RHEODEM_HAVE_OPENMP
BENCHMARK(BM_omp_region)->Arg(std::max(2, omp_get_num_procs()))->Unit(benchmark::kMicrosecond);
#endif
BENCHMARK(BM_neighbor_build)
    ->ArgsProduct({{10000, 100000}, {0, 1, 2}})
    ->ArgNames({"n", "cell_order"})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_integrate)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_profile_sample)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_vacf_sample)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_msd_sample)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
