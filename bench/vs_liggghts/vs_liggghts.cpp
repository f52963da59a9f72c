// Runs the *same* inclined-flow configuration in rheodem and in LIGGGHTS and prints each one's
// mobile particle-steps per second and the ratio, single-threaded and with all cores; checks that
// the two flows agree (mean velocity and kinetic energy of the mobile grains after the run).
//
// Configuration: the paper's frictional grains (Hertz, tangential history, cdt rolling friction,
// E = 1 MPa, mu_s = 0.5, mu_r = 0.01), a base of glued grains on a plate, theta = 24 deg, prepared
// by rheodem (settle, 0.1 s at 30 deg) and handed to both codes as positions, velocities and
// spins with zero contact history; same time step, same skin (0.1 d), same neighbour check.
//
// Each code runs --repeat times, interleaved (rheodem 1 thread, rheodem N threads, LIGGGHTS 1 rank,
// LIGGGHTS N ranks, again...); the ratios are of the medians and the spread is printed, since a
// shared or virtual machine can change speed by tens of percent from one minute to the next.
// The single-thread runs of round k are both pinned to core k mod (cores), so the two codes meet
// on the same core, and the ratio is also printed per core (the cores of a virtual machine can
// differ in speed; --no-pin leaves the placement to the system).
//
// After the rounds, rheodem's parallel efficiency is also measured paired: a 1-thread and an
// N-thread simulator of the same state run in alternating segments in this process, the 1-thread
// one pinned to each core in turn, so both meet the machine in the same state (a core of a virtual
// machine can run 30 % slower for minutes), and the N-thread rate is set against the sum of the
// cores' 1-thread rates (--paired C cycles; 0 skips it). Then, for as many cycles, one 1-thread
// simulator per core runs alone and then all at once: the throughput of independent runs (a
// sweep's jobs), the ceiling of any parallel efficiency on the machine.
//
// usage: vs_liggghts [--l D] [--h D] [--steps N] [--threads N] [--mpi N] [--repeat R] [--paired C] [--workdir DIR] [--no-pin]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <barrier>
#include <thread>

#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include "rheodem/setup/protocol.hpp"

using namespace rheodem;
namespace fs = std::filesystem;
using Sim = Simulator<contact::Hertz, presets::FrictionalFriction, boundary::PeriodicXY>;

namespace {
struct Args {
  double l = 20, h = 20;
  long steps = 2000;
  int threads = 2, mpi = 2, repeat = 3, paired = 4;
  bool pin = true;
  std::string workdir = "build/vs_liggghts";
};

struct Stats {
  double mean_vx = 0, ke = 0;
};

void pin_calling_thread(int core) {
  cpu_set_t only;
  CPU_ZERO(&only);
  CPU_SET(core, &only);
  pthread_setaffinity_np(pthread_self(), sizeof only, &only);
}

// One-way time, ns, for a cache line written by core a to reach core b and back (ping-pong of
// one atomic word, median of 5 bursts of 20000 round trips): what a line that one thread writes
// and the other reads costs. On this project's 2-core virtual machine it read 190-240 ns in the
// usual state (2-thread efficiency 74-87 %) and 81-89 ns in a fast one (93 %,
// docs/performance.md); printed so runs can be compared.
double handoff_ns(int core_a, int core_b) {
  alignas(128) static std::atomic<long> word{0};
  std::vector<double> bursts;
  constexpr long kTrips = 20000;
  for (int b = 0; b < 5; ++b) {
    word.store(0);
    std::thread echo([&] {
      pin_calling_thread(core_b);
      for (long k = 0; k < kTrips; ++k) {
        while (word.load(std::memory_order_acquire) != 2 * k + 1) {}
        word.store(2 * k + 2, std::memory_order_release);
      }
    });
    std::thread ping([&] {
      pin_calling_thread(core_a);
      const auto t0 = std::chrono::steady_clock::now();
      for (long k = 0; k < kTrips; ++k) {
        word.store(2 * k + 1, std::memory_order_release);
        while (word.load(std::memory_order_acquire) != 2 * k + 2) {}
      }
      bursts.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / kTrips / 2 * 1e9);
    });
    ping.join();
    echo.join();
  }
  std::sort(bursts.begin(), bursts.end());
  return bursts[bursts.size() / 2];
}
Stats stats_of(const std::vector<double>& vx, const std::vector<double>& ke) {
  Stats s;
  for (std::size_t k = 0; k < vx.size(); ++k) s.mean_vx += vx[k], s.ke += ke[k];
  s.mean_vx /= vx.size();
  s.ke /= vx.size();
  return s;
}

int sh(const std::string& cmd) { return std::system(cmd.c_str()); }

// Writes a LIGGGHTS data file (atom_style granular) and input script for the state of `sim`.
void write_liggghts(const Sim& sim, const setup::GrainParams& g, double dt, long steps, const fs::path& dir, double theta) {
  const auto& p = sim.particles();
  const auto box = sim.boundary().domain();
  double zmax = 0;
  for (std::size_t i = 0; i < p.size(); ++i) zmax = std::max(zmax, p.x[i][2]);
  std::ofstream d(dir / "data.flow");
  d.precision(17);
  d << "rheodem flow state\n\n" << p.size() << " atoms\n1 atom types\n\n";
  d << box.lo[0] << ' ' << box.hi[0] << " xlo xhi\n" << box.lo[1] << ' ' << box.hi[1] << " ylo yhi\n";
  d << -0.001 << ' ' << zmax + 0.02 << " zlo zhi\n\nAtoms\n\n";
  for (std::uint32_t id = 0; id < p.size(); ++id) {
    const auto i = sim.index_of(id);
    Vec3 x = p.x[i];
    for (int k = 0; k < 2; ++k) x[k] -= box.length()[k] * std::floor((x[k] - box.lo[k]) / box.length()[k]);
    d << id + 1 << " 1 " << 2 * p.radius[i] << ' ' << g.density << ' ' << x[0] << ' ' << x[1] << ' ' << x[2] << '\n';
  }
  d << "\nVelocities\n\n";
  for (std::uint32_t id = 0; id < p.size(); ++id) {
    const auto i = sim.index_of(id);
    d << id + 1 << ' ' << p.v[i][0] << ' ' << p.v[i][1] << ' ' << p.v[i][2] << ' ' << p.omega[i][0] << ' '
      << p.omega[i][1] << ' ' << p.omega[i][2] << '\n';
  }
  std::ofstream in(dir / "in.flow");
  in.precision(17);
  in << "atom_style granular\natom_modify map array\nboundary p p f\nnewton off\ncommunicate single vel yes\nunits si\n";
  // A layer is split across the plane, never along z: LIGGGHTS's default grid for this box (z is
  // its longest side, with room above the free surface) is 1 x 1 x 2, which leaves nearly every
  // grain to one rank (measured: 5.41 s on 2 ranks against 2.37 s with this line, 4.40 s on 1).
  in << "processors * * 1\n";
  in << "read_data data.flow\n";
  in << "neighbor " << 0.1 * g.diameter << " bin\nneigh_modify delay 0\nsoft_particles yes\n";
  in << "fix m1 all property/global youngsModulus peratomtype " << g.youngs_modulus << "\n";
  in << "fix m2 all property/global poissonsRatio peratomtype " << g.poisson_ratio << "\n";
  in << "fix m3 all property/global coefficientRestitution peratomtypepair 1 " << g.restitution << "\n";
  in << "fix m4 all property/global coefficientFriction peratomtypepair 1 " << g.mu_s << "\n";
  in << "fix m5 all property/global coefficientRollingFriction peratomtypepair 1 " << g.mu_r << "\n";
  in << "pair_style gran model hertz tangential history rolling_friction cdt\npair_coeff * *\n";
  in << "fix plate all wall/gran model hertz tangential history rolling_friction cdt primitive type 1 zplane 0.0\n";
  in << "group base id " << p.n_mobile() + 1 << ":" << p.size() << "\n";  // ids: mobile first, then base
  in << "group mobile subtract all base\n";
  in << "fix glue base freeze\nfix integr mobile nve/sphere\n";
  in << "fix grav all gravity 9.81 vector " << std::sin(theta) << " 0 " << -std::cos(theta) << "\n";
  in << "timestep " << dt << "\nthermo " << steps << "\n";
  in << "run " << steps << "\n";
  in << "write_dump mobile custom final.dump id vx vy vz omegax omegay omegaz modify sort id\n";
}

double liggghts_seconds(const fs::path& log) {
  std::ifstream f(log);
  std::string line;
  double t = -1;
  while (std::getline(f, line))
    if (line.rfind("Loop time of", 0) == 0) t = std::stod(line.substr(13));
  return t;
}

Stats liggghts_stats(const fs::path& dump, double mass, double inertia) {
  std::ifstream f(dump);
  std::string line;
  std::vector<double> vx, ke;
  bool atoms = false;
  while (std::getline(f, line)) {
    if (line.rfind("ITEM: ATOMS", 0) == 0) {
      atoms = true;
      continue;
    }
    if (!atoms || line.empty()) continue;
    std::istringstream is(line);
    double id, v[3], w[3];
    is >> id >> v[0] >> v[1] >> v[2] >> w[0] >> w[1] >> w[2];
    vx.push_back(v[0]);
    ke.push_back(0.5 * mass * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) + 0.5 * inertia * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]));
  }
  return vx.empty() ? Stats{} : stats_of(vx, ke);
}
}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int k = 1; k < argc; ++k) {
    const std::string s = argv[k];
    auto next = [&] { return std::string(k + 1 < argc ? argv[++k] : ""); };
    if (s == "--l") a.l = std::stod(next());
    else if (s == "--h") a.h = std::stod(next());
    else if (s == "--steps") a.steps = std::stol(next());
    else if (s == "--threads") a.threads = std::stoi(next());
    else if (s == "--mpi") a.mpi = std::stoi(next());
    else if (s == "--repeat") a.repeat = std::stoi(next());
    else if (s == "--paired") a.paired = std::stoi(next());
    else if (s == "--workdir") a.workdir = next();
    else if (s == "--no-pin") a.pin = false;
    else {
      std::fprintf(stderr, "usage: vs_liggghts [--l D] [--h D] [--steps N] [--threads N] [--mpi N] [--repeat R] [--paired C] [--workdir DIR] [--no-pin]\n");
      return 2;
    }
  }
  if (a.repeat < 1 || a.repeat > 100 || a.paired < 0 || a.paired > 100 || a.steps < 1 || a.threads < 1 || a.mpi < 1) {
    std::fprintf(stderr, "vs_liggghts: --repeat must be in [1, 100], --paired in [0, 100]; --steps, --threads, --mpi at least 1\n");
    return 2;
  }
  const fs::path dir = fs::absolute(a.workdir);
  fs::create_directories(dir);
  setup::GrainParams g;
  const double dt = setup::checked_time_step(g, 0, 3.0);
  const double theta = setup::deg2rad(24);
  std::fprintf(stderr, "preparing a %.0f d x %.0f d, H_i = %.0f d frictional layer (dt = %.3g s)...\n", a.l, a.l, a.h, dt);
  auto base = setup::make_rough_base(g, a.l * g.diameter, a.l * g.diameter, 1, dt);
  auto s = setup::make_layer(g, {a.l, a.l, a.h}, base, 2);
  boundary::PeriodicXY b(Vec3::Zero(), Vec3(a.l * g.diameter, a.l * g.diameter, 0));
  b.set_gravity(Vec3(0, 0, -setup::standard_gravity));
  b.add_wall({0.0, +1, 0});
  const MaterialTable mats(g.material(), g.pair());
  Sim prep(std::move(s), mats, b, SimulatorOptions{.dt = dt, .skin = 0.1 * g.diameter});
  setup::settle(prep, g, 1e-5, 1.0);
  prep.boundary().set_incline(setup::standard_gravity, setup::deg2rad(30));
  prep.run(static_cast<std::size_t>(0.1 / dt));
  prep.boundary().set_incline(setup::standard_gravity, theta);
  const std::size_t nm = prep.particles().n_mobile();
  write_liggghts(prep, g, dt, a.steps, dir, theta);

  // rheodem: a fresh simulator from the same positions, velocities and spins (zero history)
  PhaseTimes phases1, phasesn;  // where rheodem's time went in the last round (time_phases: ~10 clock reads a step)
  auto fresh_sim = [&](int threads) {
    ParticleStore st;
    const auto& p = prep.particles();
    for (std::uint32_t id = 0; id < p.size(); ++id) {
      const auto i = prep.index_of(id);
      st.add({.x = p.x[i], .v = p.v[i], .omega = p.omega[i], .radius = p.radius[i], .density = g.density,
              .frozen = p.is_frozen(i)});
    }
    return Sim(std::move(st), mats, prep.boundary(), SimulatorOptions{.dt = dt, .skin = 0.1 * g.diameter, .threads = threads, .time_phases = true});
  };
  auto rheodem_run = [&](int threads) {
    Sim sim = fresh_sim(threads);
    sim.setup();
    const auto t0 = std::chrono::steady_clock::now();
    sim.run(static_cast<std::size_t>(a.steps));
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::vector<double> vx, ke;
    for (std::size_t i = 0; i < sim.particles().n_mobile(); ++i) {
      const auto& q = sim.particles();
      vx.push_back(q.v[i][0]);
      ke.push_back(0.5 * q.mass[i] * q.v[i].squaredNorm() + 0.5 / q.inv_inertia[i] * q.omega[i].squaredNorm());
    }
    (threads == 1 ? phases1 : phasesn) = sim.phase_times();
    return std::pair{secs, stats_of(vx, ke)};
  };
  const std::string env = "cd '" + dir.string() + "' && OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 ";
  const bool have_mpirun = sh("command -v mpirun > /dev/null 2>&1") == 0;
  std::vector<double> t_r1, t_rn, t_l1, t_ln;
  std::vector<int> core_of_round;  // -1: not pinned
  Stats rs1, rsn, ls1;
  cpu_set_t all_cpus;
  const bool can_pin = a.pin && sched_getaffinity(0, sizeof all_cpus, &all_cpus) == 0 &&
                       sh("command -v taskset > /dev/null 2>&1") == 0;
  if (a.pin && !can_pin) std::fprintf(stderr, "vs_liggghts: cannot pin (no affinity or no taskset): single-thread runs unpinned\n");
  std::vector<int> cores;
  if (can_pin)
    for (int c = 0; c < CPU_SETSIZE; ++c)
      if (CPU_ISSET(c, &all_cpus)) cores.push_back(c);
  const double handoff_before = cores.size() > 1 ? handoff_ns(cores[0], cores[1]) : 0;
  for (int rep = 0; rep < a.repeat; ++rep) {
    const int core = cores.empty() ? -1 : cores[static_cast<std::size_t>(rep) % cores.size()];
    core_of_round.push_back(core);
    if (core >= 0) {  // rheodem's 1-thread run on this core only, then all cores again
      cpu_set_t one;
      CPU_ZERO(&one);
      CPU_SET(core, &one);
      sched_setaffinity(0, sizeof one, &one);
    }
    const auto [r1, s1] = rheodem_run(1);
    if (core >= 0) sched_setaffinity(0, sizeof all_cpus, &all_cpus);
    const auto [rn, sn] = rheodem_run(a.threads);
    t_r1.push_back(r1), t_rn.push_back(rn), rs1 = s1, rsn = sn;
    const std::string pin_cmd = core >= 0 ? "taskset -c " + std::to_string(core) + " " : "";
    if (sh(env + pin_cmd + "liggghts -in in.flow -log log.serial -screen none -nocite > /dev/null 2>&1") != 0) {
      std::fprintf(stderr, "LIGGGHTS failed: see %s/log.serial\n", dir.c_str());
      return 1;
    }
    t_l1.push_back(liggghts_seconds(dir / "log.serial"));
    ls1 = liggghts_stats(dir / "final.dump", g.mass(), 0.1 * g.mass() * g.diameter * g.diameter);
    if (have_mpirun && a.mpi > 1 &&
        sh(env + "mpirun --oversubscribe -np " + std::to_string(a.mpi) +
           " liggghts -in in.flow -log log.mpi -screen none -nocite > /dev/null 2>&1") == 0)
      t_ln.push_back(liggghts_seconds(dir / "log.mpi"));
    std::fprintf(stderr, "round %d/%d%s: rheodem %.2f s (%d threads %.2f s), LIGGGHTS %.2f s%s\n", rep + 1, a.repeat,
                 core >= 0 ? (", 1-thread runs on core " + std::to_string(core)).c_str() : "", r1,
                 a.threads, rn, t_l1.back(), t_ln.empty() ? "" : (" (" + std::to_string(a.mpi) + " ranks " +
                                                                 std::to_string(t_ln.back()).substr(0, 5) + " s)").c_str());
  }
  // paired: per cycle, for each core a 1-thread segment pinned there and an N-thread segment
  std::vector<double> pair_t1(cores.size(), 0), pair_eff;  // seconds per core; efficiency per cycle
  double pair_tn = 0;
  bool pair_same_bits = true;
  const long seg = std::max(1L, a.steps / 8);
  auto timed_run = [&](Sim& sim) {  // seconds of one segment
    const auto t0 = std::chrono::steady_clock::now();
    sim.run(static_cast<std::size_t>(seg));
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  if (a.paired > 0 && cores.size() > 1 && a.threads > 1) {
    Sim one = fresh_sim(1), many = fresh_sim(a.threads);
    one.setup();
    many.setup();
    for (int cyc = 0; cyc < a.paired; ++cyc) {
      double t1_sum_rate = 0, tn_cycle = 0;
      for (std::size_t c = 0; c < cores.size(); ++c) {
        cpu_set_t only;
        CPU_ZERO(&only);
        CPU_SET(cores[c], &only);
        sched_setaffinity(0, sizeof only, &only);
        const double t1 = timed_run(one);
        sched_setaffinity(0, sizeof all_cpus, &all_cpus);
        const double tn = timed_run(many);
        pair_t1[c] += t1, pair_tn += tn, tn_cycle += tn;
        t1_sum_rate += 1 / t1;
      }
      // N threads against N times the cores' mean 1-thread rate (the sum of the cores' rates when N = cores)
      pair_eff.push_back(100.0 * (static_cast<double>(cores.size()) / tn_cycle) / (a.threads * t1_sum_rate / static_cast<double>(cores.size())));
    }
    for (std::size_t i = 0; i < one.particles().size(); ++i)  // the same bits for any thread count
      pair_same_bits = pair_same_bits && one.particles().x[i] == many.particles().x[i] && one.particles().v[i] == many.particles().v[i];
    std::fprintf(stderr, "paired: %d cycles of %ld-step segments done\n", a.paired, seg);
  }
  // independent: per cycle, a 1-thread simulator per core runs a segment alone, core by core,
  // then all of them at once: how much the cores slow each other through shared caches and
  // memory when nothing is shared between the runs (the ceiling of a parallel efficiency here,
  // and what a sweep of one job per core gets)
  std::vector<double> ind_alone(cores.size(), 0), ind_together(cores.size(), 0);
  if (a.paired > 0 && cores.size() > 1) {
    std::vector<Sim> sims;
    sims.reserve(cores.size());  // no simulator moves once set up
    for (std::size_t c = 0; c < cores.size(); ++c) sims.push_back(fresh_sim(1)), sims.back().setup();
    std::barrier sync(static_cast<std::ptrdiff_t>(cores.size()));
    auto worker = [&](std::size_t c) {
      pin_calling_thread(cores[c]);
      for (int cyc = 0; cyc < a.paired; ++cyc) {
        for (std::size_t who = 0; who < cores.size(); ++who) {
          sync.arrive_and_wait();
          if (who == c) ind_alone[c] += timed_run(sims[c]);
          sync.arrive_and_wait();
        }
        ind_together[c] += timed_run(sims[c]);
        sync.arrive_and_wait();
      }
    };
    std::vector<std::thread> pool;
    for (std::size_t c = 0; c < cores.size(); ++c) pool.emplace_back(worker, c);
    for (auto& th : pool) th.join();
    std::fprintf(stderr, "independent: %d cycles of %ld-step segments done\n", a.paired, seg);
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? -1.0 : (v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]));
  };
  auto spread = [](const std::vector<double>& v) {
    return v.empty() ? 0.0 : 100.0 * (*std::max_element(v.begin(), v.end()) / *std::min_element(v.begin(), v.end()) - 1);
  };
  const double r1 = median(t_r1), rn = median(t_rn), l1 = median(t_l1), ln = median(t_ln);
  std::vector<double> round_ratio1, round_ration;  // same-round ratios: robust to slow drifts of the machine
  for (std::size_t k = 0; k < t_r1.size(); ++k) {
    round_ratio1.push_back(t_l1[k] / t_r1[k]);
    if (k < t_ln.size()) round_ration.push_back(t_ln[k] / t_rn[k]);
  }
  const double ps = static_cast<double>(nm) * static_cast<double>(a.steps);
  std::printf("configuration: %zu mobile + %zu glued grains, %ld steps of %.3g s, theta = 24 deg, skin 0.1 d\n", nm,
              prep.particles().size() - nm, a.steps, dt);
  std::printf("median of %d interleaved rounds (spread max/min - 1: rheodem %.0f %%, %.0f %%; LIGGGHTS %.0f %%, %.0f %%)\n",
              a.repeat, spread(t_r1), spread(t_rn), spread(t_l1), spread(t_ln));
  std::printf("%-28s %14s %14s %10s\n", "", "rheodem", "LIGGGHTS", "ratio");
  std::printf("%-28s %14.3e %14.3e %10.2f\n", "1 thread/rank: p-steps/s", ps / r1, ps / l1, l1 / r1);
  if (ln > 0)
    std::printf("%-28s %14.3e %14.3e %10.2f\n", ("all cores (" + std::to_string(a.threads) + "/" + std::to_string(a.mpi) + ")").c_str(),
                ps / rn, ps / ln, ln / rn);
  else
    std::printf("%-28s %14.3e %14s\n", ("rheodem " + std::to_string(a.threads) + " threads").c_str(), ps / rn, "(no mpirun)");
  double core_rate_sum = 0;  // sum over the cores of rheodem's median single-thread rate there
  std::size_t cores_seen = 0;
  {  // per core: where the two codes ran their single-thread rounds on the same core
    std::map<int, std::vector<double>> by_core;
    for (std::size_t k = 0; k < round_ratio1.size(); ++k)
      if (core_of_round[k] >= 0) by_core[core_of_round[k]].push_back(k);
    for (const auto& [core, rounds] : by_core) {
      std::vector<double> ratio, rate;
      for (double k : rounds) {
        const auto q = static_cast<std::size_t>(k);
        ratio.push_back(round_ratio1[q]);
        rate.push_back(ps / t_r1[q]);
      }
      core_rate_sum += median(rate);
      ++cores_seen;
      std::printf("1 thread on core %d (%zu rounds): rheodem %.3e p-steps/s, ratio median %.2f [%.2f, %.2f]\n", core,
                  rounds.size(), median(rate), median(ratio), *std::min_element(ratio.begin(), ratio.end()),
                  *std::max_element(ratio.begin(), ratio.end()));
    }
  }
  std::printf("same-round ratios, median [min, max]: 1 thread %.2f [%.2f, %.2f]", median(round_ratio1),
              *std::min_element(round_ratio1.begin(), round_ratio1.end()), *std::max_element(round_ratio1.begin(), round_ratio1.end()));
  if (!round_ration.empty())
    std::printf(", all cores %.2f [%.2f, %.2f]", median(round_ration), *std::min_element(round_ration.begin(), round_ration.end()),
                *std::max_element(round_ration.begin(), round_ration.end()));
  std::printf("\n");
  std::vector<double> eff;
  for (std::size_t k = 0; k < t_r1.size(); ++k) eff.push_back(100.0 * t_r1[k] / t_rn[k] / a.threads);
  std::printf("same-round parallel efficiency rheodem %d threads, median [min, max]: %.0f %% [%.0f, %.0f]\n", a.threads,
              median(eff), *std::min_element(eff.begin(), eff.end()), *std::max_element(eff.begin(), eff.end()));
  std::printf("parallel efficiency rheodem %d threads: %.0f %%\n", a.threads, 100.0 * r1 / rn / a.threads);
  if (!t_ln.empty()) {  // the peer's, measured the same way: what this machine allows
    std::vector<double> eff_l;
    for (std::size_t k = 0; k < t_ln.size(); ++k) eff_l.push_back(100.0 * t_l1[k] / t_ln[k] / a.mpi);
    std::printf("parallel efficiency LIGGGHTS %d ranks: %.0f %% (same-round median %.0f %% [%.0f, %.0f])\n", a.mpi,
                100.0 * l1 / ln / a.mpi, median(eff_l), *std::min_element(eff_l.begin(), eff_l.end()),
                *std::max_element(eff_l.begin(), eff_l.end()));
  }
  // the cores of a virtual machine need not be equally fast: against what the cores make alone
  if (cores_seen == static_cast<std::size_t>(a.threads) && cores_seen > 1)
    std::printf("rheodem %d threads against the sum of the cores' single-thread medians: %.0f %%\n", a.threads,
                100.0 * (ps / rn) / core_rate_sum);
  double paired_eff = 0;  // the paired efficiency, a fraction (0: not measured)
  if (!pair_eff.empty()) {
    const double steps_per_core = static_cast<double>(a.paired) * static_cast<double>(seg);
    const double nmd = static_cast<double>(nm);
    double sum1 = 0;
    std::printf("paired in one process (%d cycles; per cycle and core a %ld-step 1-thread segment pinned there, then a %ld-step %d-thread one):",
                a.paired, seg, seg, a.threads);
    for (std::size_t c = 0; c < cores.size(); ++c) {
      std::printf(" core %d %.3e,", cores[c], nmd * steps_per_core / pair_t1[c]);
      sum1 += nmd * steps_per_core / pair_t1[c];
    }
    const double raten = nmd * steps_per_core * static_cast<double>(cores.size()) / pair_tn;
    std::printf(" %d threads %.3e p-steps/s; same bits: %s\n", a.threads, raten, pair_same_bits ? "yes" : "NO");
    paired_eff = raten / (a.threads * sum1 / static_cast<double>(cores.size()));
    std::printf("paired parallel efficiency rheodem %d threads (against %d x the cores' mean 1-thread rate): %.0f %% "
                "(per cycle, median %.0f %% [%.0f, %.0f])\n",
                a.threads, a.threads, 100.0 * paired_eff, median(pair_eff),
                *std::min_element(pair_eff.begin(), pair_eff.end()), *std::max_element(pair_eff.begin(), pair_eff.end()));
  }
  if (!ind_alone.empty() && ind_alone[0] > 0) {
    const double nmd = static_cast<double>(nm), steps_per_core = static_cast<double>(a.paired) * static_cast<double>(seg);
    double alone = 0, together = 0;
    std::printf("independent 1-thread runs, one per core (as a sweep runs its jobs): alone");
    for (std::size_t c = 0; c < cores.size(); ++c) std::printf(" %.3e", nmd * steps_per_core / ind_alone[c]), alone += 1 / ind_alone[c];
    std::printf(", all at once");
    for (std::size_t c = 0; c < cores.size(); ++c) std::printf(" %.3e", nmd * steps_per_core / ind_together[c]), together += 1 / ind_together[c];
    const double ceiling = together / alone;
    std::printf(" p-steps/s: together %.0f %% of alone (the ceiling of a parallel efficiency on this machine)\n", 100 * ceiling);
    if (paired_eff > 0) std::printf("paired parallel efficiency against that ceiling: %.0f %%\n", 100 * paired_eff / ceiling);
    // the project's 2-core virtual machine has been handed two hyperthreads of one core at times
    // (41 ns handoff, independent runs at 59 % of alone; docs/performance.md)
    if (ceiling < 0.9)
      std::printf("note: runs on separate cores slow each other down here (shared physical core or memory?): a parallel "
                  "efficiency measured now says more about the host than about the code\n");
  }
  if (cores.size() > 1)
    std::printf("cache-line handoff between cores %d and %d (one way): %.0f ns before the rounds, %.0f ns after the paired runs\n",
                cores[0], cores[1], handoff_before, handoff_ns(cores[0], cores[1]));
  auto show_phases = [&](const PhaseTimes& p, int threads, double total) {
    std::printf("rheodem %d thread(s), last round, share of %.2f s: integrate %.0f %%, rebuild check %.0f %%, rebuild %.0f %%, "
                "forces %.0f %% (walls %.0f %%, body %.0f %%); pair passes per thread (gather / contacts, s):",
                threads, total, 100 * p.integrate / total, 100 * p.rebuild_check / total, 100 * p.rebuild / total,
                100 * p.forces / total, 100 * p.walls / total, 100 * p.body / total);
    for (int t = 0; t < threads && t < static_cast<int>(PhaseTimes::kMaxThreads); ++t)
      std::printf(" %.3f / %.3f", p.gather[static_cast<std::size_t>(t)], p.contacts[static_cast<std::size_t>(t)]);
    std::printf("\n");
    if (threads > 1) {  // where the threads wait for each other
      std::printf("  per thread (s): check region's per-grain phases / wait at its barrier; force region's wait for the "
                  "others' pair passes / per-grain phases / wait at its end:");
      for (int t = 0; t < threads && t < static_cast<int>(PhaseTimes::kMaxThreads); ++t) {
        const auto u = static_cast<std::size_t>(t);
        std::printf(" %.3f / %.3f; %.3f / %.3f / %.3f", p.check_grains[u], p.check_wait[u], p.pair_wait[u], p.grains[u],
                    p.grain_wait[u]);
      }
      std::printf("\n");
    }
  };
  show_phases(phases1, 1, t_r1.back());
  show_phases(phasesn, a.threads, t_rn.back());
  std::printf("same physics: mean v_x  rheodem %.5f (%d threads %.5f)  LIGGGHTS %.5f m/s  -> diff %.2f %%\n", rs1.mean_vx,
              a.threads, rsn.mean_vx, ls1.mean_vx, 100 * (rs1.mean_vx / ls1.mean_vx - 1));
  std::printf("              KE/grain rheodem %.4e  LIGGGHTS %.4e J  -> diff %.2f %%\n", rs1.ke, ls1.ke, 100 * (rs1.ke / ls1.ke - 1));
  const bool agree = std::abs(rs1.mean_vx / ls1.mean_vx - 1) < 0.02 && std::abs(rs1.ke / ls1.ke - 1) < 0.04;
  std::printf("flows agree (|dv| < 2 %%, |dKE| < 4 %%): %s\n", agree ? "yes" : "NO");
  return agree ? 0 : 1;
}
