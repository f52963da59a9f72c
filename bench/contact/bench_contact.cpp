// ns per contact of each normal law and friction model, on a fixed set of overlapping
// geometries (a dense-flow mix of overlaps, relative velocities and spins).
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "rheodem/rheodem.hpp"

using namespace rheodem;
using namespace rheodem::contact;

namespace {
std::vector<ContactGeometry> geometries(std::size_t n) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<ContactGeometry> gs(n);
  for (auto& g : gs) {
    g.n = Vec3(u(rng), u(rng), u(rng)).normalized();
    g.overlap = 1e-6 * (1 + u(rng));
    g.r_eff = 0.25e-3;
    g.m_eff = 6.5e-7;
    g.m_i = g.m_j = 1.3e-6;
    g.r_i = g.r_j = 0.5e-3;
    g.c_i = g.c_j = 0.5e-3 - 0.5 * g.overlap;
    g.v_n = 0.01 * u(rng);
    g.v_tr = Vec3(u(rng), u(rng), u(rng)) * 0.01;
    g.v_tr -= g.v_tr.dot(g.n) * g.n;
    g.omega_rel = Vec3(u(rng), u(rng), u(rng)) * 10;
    g.dt = 7e-6;
    g.update_history = true;
    g.is_wall = false;
  }
  return gs;
}

// The paper's grains, one law and friction composition with their mixed parameters, and the
// prepared geometries.
template <class Law, class Friction>
struct Setup {
  Material m{1e6, 0.3, 2500};
  PairProps pp{0.5, 0.5, 0.01, 0.3};
  Law law;
  Friction fr;
  typename Law::Params lp = law.mix(m, m, pp);
  typename Friction::Params fp = fr.mix(m, m, pp);
  std::vector<ContactGeometry> gs = geometries(4096);
};

void count_contacts(benchmark::State& state, std::size_t n) {
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * n));
  state.counters["ns_per_contact"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

template <class Law, class Friction>
void BM_contact(benchmark::State& state) {
  const Setup<Law, Friction> st;
  const auto& [m, pp, law, fr, lp, fp, gs] = st;
  std::vector<real> hist(gs.size() * std::max<std::size_t>(1, Friction::history_size), 0.0);
  for (auto _ : state) {
    for (std::size_t k = 0; k < gs.size(); ++k) {
      const NormalForce nf = law.normal(lp, gs[k]);
      PairForce pf;
      fr.apply(fp, gs[k], nf, std::span<real>(hist.data() + k * Friction::history_size, Friction::history_size), pf);
      benchmark::DoNotOptimize(pf);
      benchmark::DoNotOptimize(nf.fn);
    }
  }
  count_contacts(state, gs.size());
}
// The same contacts through the batched (SIMD) kernels: blocks of ContactBatch::capacity lanes
// filled once from the geometries, then normal + friction stages per block, as the pair loop runs
// them (the gather from grain data and the scatter are not included; bench_step has them).
template <class Law, class Friction>
void BM_contact_batched(benchmark::State& state) {
  using Batch = ContactBatch<Friction::history_size>;
  const Setup<Law, Friction> st;
  const auto& [m, pp, law, fr, lp, fp, gs] = st;
  std::vector<Batch> blocks(gs.size() / Batch::capacity);
  for (std::size_t k = 0; k < gs.size(); ++k) {
    Batch& b = blocks[k / Batch::capacity];
    const std::size_t c = k % Batch::capacity;
    const auto& g = gs[k];
    b.size = Batch::capacity, b.dt = g.dt, b.update_history = true, b.tp[c] = 0;
    b.nx[c] = g.n[0], b.ny[c] = g.n[1], b.nz[c] = g.n[2], b.overlap[c] = g.overlap, b.r_eff[c] = g.r_eff;
    b.m_eff[c] = g.m_eff, b.c_i[c] = g.c_i, b.c_j[c] = g.c_j, b.v_n[c] = g.v_n;
    b.vtx[c] = g.v_tr[0], b.vty[c] = g.v_tr[1], b.vtz[c] = g.v_tr[2];
    b.wx[c] = g.omega_rel[0], b.wy[c] = g.omega_rel[1], b.wz[c] = g.omega_rel[2];
    for (std::size_t q = 0; q < Friction::history_size; ++q) b.hist[q][c] = 0;
  }
  for (auto _ : state) {
    for (Batch& b : blocks) {
      for (std::size_t c = 0; c < Batch::capacity; ++c)
        b.fx[c] = b.fy[c] = b.fz[c] = b.tix[c] = b.tiy[c] = b.tiz[c] = b.tjx[c] = b.tjy[c] = b.tjz[c] = 0;
      law.normal_batch(UniformParams<typename Law::Params>{&lp}, b);
      fr.apply_batch(UniformParams<typename Friction::Params>{&fp}, b, 0);
      benchmark::DoNotOptimize(b.fx[0]);
      benchmark::DoNotOptimize(b.fn[0]);
    }
  }
  count_contacts(state, gs.size());
}

using Sliding = friction::SlidingHistory;
using SlideCdt = friction::Stack<friction::SlidingHistory, friction::RollingCdt>;
using SlideEpsd = friction::Stack<friction::SlidingHistory, friction::RollingEpsd>;
using Consistent = presets::ConsistentFriction;  // capped sliding, incremental spring, lever R, cdt
}  // namespace

BENCHMARK_TEMPLATE(BM_contact, Hertz, friction::None);
BENCHMARK_TEMPLATE(BM_contact, Hertz, Sliding);
BENCHMARK_TEMPLATE(BM_contact, Hertz, SlideCdt);
BENCHMARK_TEMPLATE(BM_contact, Hertz, SlideEpsd);
BENCHMARK_TEMPLATE(BM_contact, Hooke, friction::None);
BENCHMARK_TEMPLATE(BM_contact, Hooke, SlideCdt);
BENCHMARK_TEMPLATE(BM_contact_batched, Hertz, friction::None);
BENCHMARK_TEMPLATE(BM_contact_batched, Hertz, Sliding);
BENCHMARK_TEMPLATE(BM_contact_batched, Hertz, SlideCdt);
BENCHMARK_TEMPLATE(BM_contact, HertzClamped, Consistent);
BENCHMARK_TEMPLATE(BM_contact_batched, HertzClamped, Consistent);
BENCHMARK_MAIN();
