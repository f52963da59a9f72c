// Two versions of the engine in one process, on the same state: the working tree's headers
// (namespace rheodem) against an earlier commit's, renamed to namespace rheodem_old by
// ab_engines.sh. They run alternating segments of steps, so both meet the same machine: on the
// project's 2-core virtual machine one core can run 30-40 % slower than the other for minutes,
// and two separate processes seconds apart differed by up to 15 %, while this resolves about 1 %.
//
// usage (through ab_engines.sh): ab_engines STATE.ckpt [--rounds R] [--seg S] [--threads T] [--core C] [--phases]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <sched.h>

#include "rheodem/setup/protocol.hpp"
#include "rheodem_old/setup/protocol.hpp"

namespace {
struct Args {
  std::string state;
  int rounds = 12, threads = 2, core = -1;
  long seg = 250;
  double l = 20, h = 20;
  bool prepare = false;
  bool phases = false;  // time both engines' phases (SimulatorOptions::time_phases) and print them
};

template <class Sim>
double seconds(Sim& s, long n) {
  const auto t0 = std::chrono::steady_clock::now();
  s.run(static_cast<std::size_t>(n));
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The inclined flow of bench/vs_liggghts, built with either version's namespace N, on the new
// version's rough base (making a base settles grains, and an engine whose bits differ keeps
// other grains: the state file would then not fit the other engine's store).
#define RHEODEM_AB_MAKE(N)                                                                                   \
  [&](int threads) {                                                                                         \
    N::setup::GrainParams g;                                                                                 \
    const double dt = N::setup::checked_time_step(g, 0, 3.0);                                                \
    N::setup::RoughBase base;                                                                                \
    base.grains = new_base.grains, base.coverage = new_base.coverage, base.top_z = new_base.top_z;           \
    base.roughness_rms = new_base.roughness_rms, base.mean_gap = new_base.mean_gap;                          \
    N::boundary::PeriodicXY box(N::Vec3::Zero(), N::Vec3(a.l * g.diameter, a.l * g.diameter, 0));            \
    box.set_gravity(N::Vec3(0, 0, -N::setup::standard_gravity));                                             \
    box.add_wall({0.0, +1, 0});                                                                              \
    return N::Simulator<N::contact::Hertz, N::presets::FrictionalFriction, N::boundary::PeriodicXY>(         \
        N::setup::make_layer(g, {a.l, a.l, a.h}, base, 2), N::MaterialTable(g.material(), g.pair()), box,    \
        N::SimulatorOptions{.dt = dt, .skin = 0.1 * g.diameter, .threads = threads, .time_phases = a.phases}); \
  }
}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int k = 1; k < argc; ++k) {
    const std::string s = argv[k];
    auto next = [&] {
      if (k + 1 >= argc) {
        std::fprintf(stderr, "ab_engines: %s needs a value\n", s.c_str());
        std::exit(2);
      }
      return std::string(argv[++k]);
    };
    if (s == "--rounds") a.rounds = std::stoi(next());
    else if (s == "--seg") a.seg = std::stol(next());
    else if (s == "--threads") a.threads = std::stoi(next());
    else if (s == "--core") a.core = std::stoi(next());
    else if (s == "--prepare") a.prepare = true;
    else if (s == "--phases") a.phases = true;
    else if (!s.empty() && s[0] != '-') a.state = s;
    else {
      std::fprintf(stderr, "usage: ab_engines STATE.ckpt [--prepare] [--rounds R] [--seg S] [--threads T] [--core C] [--phases]\n");
      return 2;
    }
  }
  if (a.state.empty() || a.rounds < 1 || a.rounds > 1000 || a.seg < 1 || a.threads < 1) {
    std::fprintf(stderr, "ab_engines: a state file is needed; --rounds in [1, 1000], --seg and --threads at least 1\n");
    return 2;
  }
  const rheodem::setup::RoughBase new_base = [&] {
    rheodem::setup::GrainParams g;
    return rheodem::setup::make_rough_base(g, a.l * g.diameter, a.l * g.diameter, 1, rheodem::setup::checked_time_step(g, 0, 3.0));
  }();
  auto make_new = RHEODEM_AB_MAKE(rheodem);
  auto make_old = RHEODEM_AB_MAKE(rheodem_old);
  if (a.prepare) {  // the flow of vs_liggghts: settled, 0.1 s at 30 deg, then held at 24 deg
    auto prep = make_new(0);
    rheodem::setup::GrainParams g;
    rheodem::setup::settle(prep, g, 1e-5, 1.0);
    prep.boundary().set_incline(rheodem::setup::standard_gravity, rheodem::setup::deg2rad(30));
    prep.run(static_cast<std::size_t>(0.1 / prep.options().dt));
    prep.boundary().set_incline(rheodem::setup::standard_gravity, rheodem::setup::deg2rad(24));
    prep.save_checkpoint(a.state);
    std::printf("state written to %s\n", a.state.c_str());
    return 0;
  }
  auto oldsim = make_old(a.threads);
  auto newsim = make_new(a.threads);
  oldsim.load_checkpoint(a.state);
  newsim.load_checkpoint(a.state);
  if (a.core >= 0) {
    cpu_set_t only;
    CPU_ZERO(&only);
    CPU_SET(a.core, &only);
    if (sched_setaffinity(0, sizeof only, &only) != 0) std::fprintf(stderr, "ab_engines: could not pin to core %d\n", a.core);
  }
  oldsim.run(200);  // warm both: caches, the thread split
  newsim.run(200);
  const double grain_steps = static_cast<double>(oldsim.particles().n_mobile()) * static_cast<double>(a.seg);
  std::vector<double> ratio;
  double t_old = 0, t_new = 0;
  for (int k = 0; k < a.rounds; ++k) {  // alternate which goes first
    double to, tn;
    if (k % 2) tn = seconds(newsim, a.seg), to = seconds(oldsim, a.seg);
    else to = seconds(oldsim, a.seg), tn = seconds(newsim, a.seg);
    t_old += to, t_new += tn;
    ratio.push_back(to / tn);
  }
  std::sort(ratio.begin(), ratio.end());
  bool same = true;  // the same physics, bit for bit, unless the change meant to alter it
  const auto& po = oldsim.particles();
  const auto& pn = newsim.particles();
  for (std::size_t i = 0; i < po.size() && same; ++i)
    for (int c = 0; c < 3; ++c) same = same && po.x[i][c] == pn.x[i][c] && po.v[i][c] == pn.v[i][c];
  std::printf("%d thread(s)%s, %d rounds of %ld steps: old %.3e, new %.3e p-steps/s; new/old %.4f "
              "(per round: median %.4f, min %.4f, max %.4f; new faster in %ld of %d); same bits: %s\n",
              a.threads, a.core >= 0 ? (" on core " + std::to_string(a.core)).c_str() : "", a.rounds, a.seg,
              grain_steps * a.rounds / t_old, grain_steps * a.rounds / t_new, t_old / t_new, ratio[ratio.size() / 2],
              ratio.front(), ratio.back(), static_cast<long>(std::count_if(ratio.begin(), ratio.end(), [](double r) { return r > 1; })),
              a.rounds, same ? "yes" : "no");
  if (a.phases) {  // per thread, s over all rounds and the warm-up: pair passes / per-grain phases / waits
    auto show = [&](const char* name, const auto& p) {
      std::printf("  %s phases: integrate %.3f, rebuild check %.3f, rebuild %.3f, forces %.3f; per thread pairs / grains / waits:",
                  name, p.integrate, p.rebuild_check, p.rebuild, p.forces);
      for (int t = 0; t < a.threads && t < 64; ++t) {
        const auto u = static_cast<std::size_t>(t);
        double grains = p.grains[u], waits = p.pair_wait[u] + p.grain_wait[u];
        if constexpr (requires { p.check_grains; }) grains += p.check_grains[u], waits += p.check_wait[u];
        std::printf(" %.3f / %.3f / %.3f", p.gather[u] + p.contacts[u], grains, waits);
      }
      std::printf("\n");
    };
    show("old", oldsim.phase_times());
    show("new", newsim.phase_times());
  }
}
