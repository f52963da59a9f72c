// The batched (SIMD) contact kernels against the scalar ones they must reproduce: lane by lane on
// random contacts that stick and slide, with and without history updates; then whole
// simulations on both paths (one and two grain types, frictional and frictionless, glued grains).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "rheodem/rheodem.hpp"

using namespace rheodem;
using Friction = presets::FrictionalFriction;
using Batch = contact::ContactBatch<Friction::history_size>;

namespace {
double rel(double a, double b, double scale) { return std::abs(a - b) / scale; }

struct Lane {
  contact::ContactGeometry g;
  std::array<real, 3> hist;
};

Lane random_lane(std::mt19937_64& rng, bool update) {
  std::uniform_real_distribution<double> u(-1, 1), p(0, 1);
  Lane l{};
  Vec3 n(u(rng), u(rng), u(rng));
  l.g.n = n.normalized();
  l.g.overlap = 1e-6 + 2e-5 * p(rng);
  l.g.r_eff = 0.25e-3 * (0.8 + 0.4 * p(rng));
  l.g.m_eff = 1.3e-6 * (0.8 + 0.4 * p(rng));
  l.g.c_i = 0.5e-3 - 0.5 * l.g.overlap;
  l.g.c_j = 0.5e-3 - 0.5 * l.g.overlap;
  l.g.v_n = 0.1 * u(rng);
  l.g.v_tr = Vec3(u(rng), u(rng), u(rng)) * 0.1;
  l.g.omega_rel = p(rng) < 0.1 ? Vec3(Vec3::Zero()) : Vec3(Vec3(u(rng), u(rng), u(rng)) * 200);  // some without spin
  l.g.dt = 1e-6;
  l.g.update_history = update;
  // tangential displacement from tiny (stick) to large (slide)
  const double scale = std::pow(10.0, -9 + 4 * p(rng));
  for (auto& h : l.hist) h = scale * u(rng);
  return l;
}
}  // namespace

namespace {
// Largest relative difference between the batched and the scalar kernels of a composition over
// random lanes that stick and slide, with and without history updates; cap: the Coulomb limit
// of a normal force.
template <class Law, class Fr, class Cap>
double lane_difference(Cap cap) {
  Law law;
  Fr fr;
  const Material m{};
  const PairProps pp{0.5, 0.5, 0.01, 0};
  const auto lp = law.mix(m, m, pp);
  const auto fp = fr.mix(m, m, pp);
  std::mt19937_64 rng(11);
  int sliding = 0, sticking = 0;
  double worst = 0;
  for (bool update : {true, false})
    for (int rep = 0; rep < 20; ++rep) {
      Batch b;
      std::vector<Lane> lanes;
      for (std::size_t c = 0; c < Batch::capacity; ++c) {
        lanes.push_back(random_lane(rng, update));
        const auto& g = lanes.back().g;
        b.tp[c] = 0;
        b.nx[c] = g.n[0], b.ny[c] = g.n[1], b.nz[c] = g.n[2];
        b.overlap[c] = g.overlap, b.r_eff[c] = g.r_eff, b.m_eff[c] = g.m_eff;
        b.c_i[c] = g.c_i, b.c_j[c] = g.c_j, b.v_n[c] = g.v_n;
        b.vtx[c] = g.v_tr[0], b.vty[c] = g.v_tr[1], b.vtz[c] = g.v_tr[2];
        b.wx[c] = g.omega_rel[0], b.wy[c] = g.omega_rel[1], b.wz[c] = g.omega_rel[2];
        b.fx[c] = b.fy[c] = b.fz[c] = b.tix[c] = b.tiy[c] = b.tiz[c] = b.tjx[c] = b.tjy[c] = b.tjz[c] = 0;
        for (int q = 0; q < 3; ++q) b.hist[q][c] = lanes.back().hist[q];
      }
      b.size = Batch::capacity;
      b.dt = 1e-6;
      b.update_history = update;
      law.normal_batch(contact::UniformParams<typename Law::Params>{&lp}, b);
      fr.apply_batch(contact::UniformParams<typename Fr::Params>{&fp}, b, 0);
      for (std::size_t c = 0; c < Batch::capacity; ++c) {
        auto& l = lanes[c];
        const auto nf = law.normal(lp, l.g);
        contact::PairForce pf;
        const double ft_trial = nf.kt * std::sqrt(l.hist[0] * l.hist[0] + l.hist[1] * l.hist[1] + l.hist[2] * l.hist[2]);
        fr.apply(fp, l.g, nf, std::span<real>(l.hist.data(), 3), pf);
        (pf.force.norm() >= 0.999999 * cap(nf.fn) && ft_trial > cap(nf.fn) ? sliding : sticking)++;
        const double fs = std::abs(nf.fn) + pf.force.norm() + 1e-30;
        const double ts = pf.torque_i.norm() + pf.torque_j.norm() + 1e-30;
        const double hs = std::abs(l.hist[0]) + std::abs(l.hist[1]) + std::abs(l.hist[2]) + 1e-30;
        worst = std::max({worst, rel(b.fn[c], nf.fn, fs), rel(b.fn_el[c], nf.fn_elastic, fs), rel(b.kt[c], nf.kt, nf.kt),
                          rel(b.gamma_t[c], nf.gamma_t, std::abs(nf.gamma_t)), rel(b.fx[c], pf.force[0], fs),
                          rel(b.fy[c], pf.force[1], fs), rel(b.fz[c], pf.force[2], fs),
                          rel(b.tix[c], pf.torque_i[0], ts), rel(b.tiy[c], pf.torque_i[1], ts),
                          rel(b.tiz[c], pf.torque_i[2], ts), rel(b.tjx[c], pf.torque_j[0], ts),
                          rel(b.tjy[c], pf.torque_j[1], ts), rel(b.tjz[c], pf.torque_j[2], ts),
                          rel(b.hist[0][c], l.hist[0], hs), rel(b.hist[1][c], l.hist[1], hs),
                          rel(b.hist[2][c], l.hist[2], hs)});
      }
    }
  MESSAGE(Law::keyword << " + " << Fr::keyword << ": worst relative difference " << worst << ", lanes sliding " << sliding
                        << ", sticking " << sticking);
  CHECK(sliding > 100);
  CHECK(sticking > 100);
  return worst;
}
}  // namespace

TEST_CASE("batched kernels reproduce the scalar kernels lane by lane") {
  // LIGGGHTS-exact: Hertz + history + cdt (the two paths take gamma_t by two formulas)
  CHECK(lane_difference<contact::Hertz, Friction>([](real fn) { return 0.5 * std::abs(fn); }) < 1e-13);
  // consistent: the paths share each contact's arithmetic (HertzClamped::terms, SlidingCapped::step)
  CHECK(lane_difference<contact::HertzClamped, presets::ConsistentFriction>([](real fn) { return 0.5 * std::max(fn, 0.0); }) < 1e-13);
  // its other options: the lever arm R - d/2 and LIGGGHTS's total spring
  using Total = contact::friction::Stack<contact::friction::SlidingCapped<contact::LeverArm::reduced, contact::friction::TangentialSpring::total>,
                                         contact::friction::RollingCdt>;
  CHECK(lane_difference<contact::HertzClamped, Total>([](real fn) { return 0.5 * std::max(fn, 0.0); }) < 1e-13);
}

namespace {
// A sheared periodic block of grains of two sizes and two materials over a glued floor; with
// mono, every grain has the floor's radius and mass (the simulator's uniform-grain path).
template <class Sim>
Sim make_block(bool batch, int types, bool mono = false) {
  ParticleStore s;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b) {
      s.add({.x = Vec3(a + 0.5, b + 0.5, 0.5) * 1e-3, .radius = 0.5e-3, .frozen = true});
      for (int c = 1; c < 6; ++c) {
        const std::uint32_t t = types > 1 ? static_cast<std::uint32_t>((a + b + c) % 2) : 0;
        s.add({.x = Vec3(a + 0.5, b + 0.5, c + 0.5) * 0.99e-3, .v = Vec3(0.3 * c + u(rng) * 0.1, u(rng) * 0.1, u(rng) * 0.1),
               .omega = Vec3(u(rng), u(rng), u(rng)) * 100, .radius = mono ? 0.5e-3 : 0.5e-3 * (1 + 0.04 * u(rng)), .type = t});
      }
    }
  MaterialTable mats(Material{}, PairProps{0.5, 0.5, 0.01, 0});
  if (types > 1) mats.add_type(Material{.youngs_modulus = 2e6, .poisson_ratio = 0.25}, PairProps{0.7, 0.3, 0.02, 0});
  boundary::PeriodicXY box(Vec3::Zero(), Vec3(6e-3, 6e-3, 0));
  box.set_gravity(Vec3(3, 0, -9.81));
  return Sim(std::move(s), mats, box, SimulatorOptions{.dt = 2e-6, .skin = 0.05e-3, .batch_kernels = batch});
}

// Largest differences between the batched and the scalar path: forces after setup (relative to
// the largest force), positions and velocities after 300 steps (velocities relative to the
// largest speed), and whether both rebuilt the same number of times.
struct PathDifference {
  double force = 0, x = 0, v = 0;
  bool same_rebuilds = false;
};

template <class Sim>
PathDifference compare_paths(int types, bool mono = false) {
  static_assert(Sim::batched);
  auto a = make_block<Sim>(true, types, mono);
  auto b = make_block<Sim>(false, types, mono);
  a.setup();
  b.setup();
  double fscale = 0, df = 0;
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    fscale = std::max(fscale, a.particles().force[i].norm());
    df = std::max(df, (a.particles().force[i] - b.particles().force[i]).norm());
  }
  a.run(300);
  b.run(300);
  PathDifference d;
  double vmax = 0;
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    d.x = std::max(d.x, (a.particles().x[i] - b.particles().x[i]).norm());
    d.v = std::max(d.v, (a.particles().v[i] - b.particles().v[i]).norm());
    vmax = std::max(vmax, b.particles().v[i].norm());
  }
  d.force = fscale > 0 ? df / fscale : INFINITY;  // no force at all fails the check below
  d.v = vmax > 0 ? d.v / vmax : INFINITY;
  d.same_rebuilds = a.rebuild_count() == b.rebuild_count();
  MESSAGE(types << " type(s)" << std::string(mono ? ", one size" : "") << ": force " << d.force << " (relative), after 300 steps |dx| " << d.x << " m, |dv| " << d.v
                << " (relative)");
  return d;
}
}  // namespace

TEST_CASE("whole runs on the batched and the scalar path agree to rounding") {
  const PathDifference runs[] = {compare_paths<presets::FrictionalHertz>(1),    // frictional, one type
                                 compare_paths<presets::FrictionalHertz>(2),    // two types: per-lane parameters
                                 compare_paths<presets::FrictionlessHertz>(1),  // frictionless
                                 compare_paths<presets::FrictionalHertz>(1, true),     // one size: uniform constants
                                 compare_paths<presets::FrictionlessHertz>(1, true),
                                 compare_paths<presets::ConsistentHertz>(1),   // the consistent composition
                                 compare_paths<presets::ConsistentHertz>(2)};
  for (const auto& d : runs) {
    CHECK(d.force < 1e-13);
    CHECK(d.x < 1e-14);
    CHECK(d.v < 1e-9);
    CHECK(d.same_rebuilds);
  }
}

TEST_CASE("compositions without batch kernels keep the scalar path") {
  using Epsd = contact::friction::Stack<contact::friction::SlidingHistory, contact::friction::RollingEpsd>;
  CHECK_FALSE(Simulator<contact::Hertz, Epsd, boundary::PeriodicXY>::batched);
  CHECK_FALSE(Simulator<contact::Hooke, presets::FrictionalFriction, boundary::PeriodicXY>::batched);
}
