// Multiple-tau MSD, velocity autocorrelation and Kubo analysis on synthetic trajectories with
// known answers:
//  - Brownian walkers with known D: the MSD recovers D along x, y and z. Statistical bounds on
//    the relative error of D for N grains and n = T / dt samples: no estimator beats the one from
//    the N n single-step increments, sqrt(2 / (N n)); and the fit cannot be worse than the single
//    longest lag t_hi it uses, whose time-averaged MSD has relative error sqrt(4 t_hi / (3 T N))
//    (Qian, Sheetz & Elson, Biophys. J. 60, 910 (1991)). The stated (group) error must lie between
//    the two and the truth within 3 stated errors; over seeds the pulls must have rms ~ 1;
//  - ballistic motion (Delta = v^2 t^2): the regime rule refuses to call it diffusive;
//  - Ornstein-Uhlenbeck velocity w with known tau and <w^2>: C(t) = exp(-t / tau), the
//    exponential fit and the Kubo integral recover tau and D = <w^2> tau, and the MSD of the
//    integrated positions gives the same D (the Kubo-MSD check agrees);
//  - per-slab binning by the height at the time origin, and the memory bounds.
#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "rheodem/analysis/correlator.hpp"
#include "rheodem/analysis/kubo.hpp"
#include "rheodem/analysis/msd.hpp"
#include "support/approx.hpp"

using rheodem_test::rel;
using namespace rheodem;
using namespace rheodem::analysis;

namespace {

struct BrownianRun {
  MsdResult msd;
  std::size_t memory_early = 0, memory_late = 0, grains = 0;
};

BrownianRun brownian(std::size_t n, std::size_t samples, double dt, double diff, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double step = std::sqrt(2 * diff * dt);
  std::vector<Vec3> x(n);
  std::uniform_real_distribution<double> uni(0.0, 0.02);
  for (Vec3& xi : x) xi = Vec3(uni(rng), uni(rng), uni(rng));
  MsdAccumulator acc(n, dt);
  BrownianRun out;
  out.grains = n;
  for (std::size_t s = 0; s < samples; ++s) {
    acc.add(x);
    if (s == 10) out.memory_early = acc.memory_bytes();
    for (Vec3& xi : x) xi += step * Vec3(normal(rng), normal(rng), normal(rng));
  }
  out.memory_late = acc.memory_bytes();
  out.msd = acc.result();
  return out;
}

// Exact discrete OU: w' = w e^-h + sqrt(var (1 - e^-2h)) xi, h = dt / tau; C(k dt) = e^(-k h).
struct OuRun {
  CorrelationResult vacf;
  MsdResult msd;
  std::size_t memory_early = 0, memory_late = 0;
};

OuRun ornstein_uhlenbeck(std::size_t n, std::size_t samples, double dt, double tau, double var, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double decay = std::exp(-dt / tau), kick = std::sqrt(var * (1 - decay * decay));
  std::vector<double> w(n);
  for (double& wi : w) wi = std::sqrt(var) * normal(rng);  // stationary start
  std::vector<Vec3> x(n, Vec3::Zero());
  MultipleTauCorrelator corr(n, dt);
  MsdAccumulator msd(n, dt);
  OuRun out;
  for (std::size_t s = 0; s < samples; ++s) {
    corr.add(w);
    msd.add(x);
    if (s == 10) out.memory_early = corr.memory_bytes();
    for (std::size_t i = 0; i < n; ++i) {
      x[i].z() += w[i] * dt;  // positions of the grains whose normal velocity is w
      w[i] = w[i] * decay + kick * normal(rng);
    }
  }
  out.memory_late = corr.memory_bytes();
  out.vacf = corr.result();
  out.msd = msd.result();
  return out;
}

}  // namespace

TEST_CASE("multiple-tau schedule: lags and ring slots") {
  const MultipleTauSchedule s(MultipleTauParams{8, 2, 4});
  // Level 0: 0..7; level 1: 8, 10, 12, 14; level 2: 16, 20, 24, 28; level 3: 32 .. 56.
  const std::vector<std::size_t> want = {0, 1, 2, 3, 4, 5, 6, 7, 8, 10, 12, 14, 16, 20, 24, 28, 32, 40, 48, 56};
  CHECK(s.lags() == want);
  CHECK(s.lag_index(2, 5) == 13);  // lag 20
  CHECK(s.lags()[s.lag_index(3, 7)] == 56);
  CHECK(s.slot(10, 0) == 1);  // the 10th value sits in slot 9 % 8
  CHECK(s.slot(10, 3) == 6);
  CHECK_THROWS_AS(MultipleTauSchedule(MultipleTauParams{9, 2, 4}), ParameterError);  // p not a multiple of m
  CHECK_THROWS_AS(MultipleTauSchedule(MultipleTauParams{8, 1, 4}), ParameterError);
}

TEST_CASE("MSD of Brownian walkers recovers D within the statistical error") {
  const double dt = 0.01, diff = 2e-7;  // m^2/s
  const std::size_t n = 256, samples = 1 << 14;
  const BrownianRun run = brownian(n, samples, dt, diff, 7);
  const MsdResult& r = run.msd;
  // Exactness at short lags: Delta(dt) = 2 D dt within sampling noise (N T pairs: ~0.1 %).
  CHECK(r.t[0] == rel(dt, 1e-12));
  CHECK(r.total.z[0] == rel(2 * diff * dt, 0.01));
  CHECK(r.total.pairs[0] == rel(double(n) * (samples - 1), 1e-12));
  const double lower = std::sqrt(2.0 / (n * double(samples)));  // relative bounds, see the file header
  for (Axis a : {Axis::x, Axis::y, Axis::z}) {
    const DiffusionFit f = fit_diffusion(r, a);
    REQUIRE(f.diffusive);
    const double upper = std::sqrt(4 * f.t_hi / (3 * r.run_length() * n));
    MESSAGE("axis " << int(a) << ": D = " << f.diffusion.value << " +- " << f.diffusion.error << " (group), fit error "
                    << f.fit_error << ", t = " << f.t_lo << " .. " << f.t_hi << " s, " << f.points
                    << " lags; relative error " << f.diffusion.error / diff << " within bounds [" << lower << ", " << upper
                    << "]");
    CHECK(std::abs(f.diffusion.value - diff) < 3 * f.diffusion.error);
    CHECK(f.diffusion.error / diff > lower);
    CHECK(f.diffusion.error / diff < upper);
    CHECK(f.t_lo == rel(dt, 1e-9));  // diffusive from the first lag
    CHECK(f.t_hi <= 0.1 * r.run_length());
  }
  // Memory is fixed at construction: independent of the number of samples.
  CHECK(run.memory_early == run.memory_late);
  CHECK(run.memory_late >= n * MsdAccumulator::bytes_per_grain(msd_default_params));
  CHECK(run.memory_late < n * MsdAccumulator::bytes_per_grain(msd_default_params) + 100000);
  CHECK(MsdAccumulator::bytes_per_grain(msd_default_params) == 24 * 8 * 14 + 4);
}

TEST_CASE("group errors of D cover the truth over seeds") {
  const double dt = 0.01, diff = 1e-7;
  double sum2 = 0;
  const int seeds = 8;
  for (int seed = 1; seed <= seeds; ++seed) {
    const DiffusionFit f = fit_diffusion(brownian(64, 1 << 13, dt, diff, 100 + seed).msd, Axis::z);
    REQUIRE(f.diffusive);
    const double pull = (f.diffusion.value - diff) / f.diffusion.error;
    sum2 += pull * pull / seeds;
    CHECK(std::abs(pull) < 4);
  }
  MESSAGE("pull rms of D over " << seeds << " seeds: " << std::sqrt(sum2));
  CHECK(std::sqrt(sum2) < 1.8);
  CHECK(std::sqrt(sum2) > 0.4);
}

TEST_CASE("ballistic motion is refused by the diffusive-regime rule") {
  const std::size_t n = 64, samples = 4096;
  const double dt = 1e-3;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(0.0, 1e-2);
  std::vector<Vec3> v(n), x(n, Vec3::Zero());
  for (Vec3& vi : v) vi = Vec3(normal(rng), normal(rng), normal(rng));
  MsdAccumulator acc(n, dt);
  for (std::size_t s = 0; s < samples; ++s) {
    acc.add(x);
    for (std::size_t i = 0; i < n; ++i) x[i] += v[i] * dt;
  }
  const MsdResult r = acc.result();
  const DiffusionFit f = fit_diffusion(r, Axis::z);
  CHECK_FALSE(f.diffusive);
  CHECK(std::isnan(f.diffusion.value));
  CHECK_FALSE(f.reason.empty());
  MESSAGE("refused: " << f.reason);
  for (std::size_t k = 0; k < f.local_slope.size(); ++k)
    if (std::isfinite(f.local_slope[k])) CHECK(f.local_slope[k] == rel(2.0, 1e-6));
  // Delta_z(t) = <v_z^2> t^2 exactly.
  double vz2 = 0;
  for (const Vec3& vi : v) vz2 += vi.z() * vi.z() / n;
  CHECK(r.total.z[20] == rel(vz2 * r.t[20] * r.t[20], 1e-9));
}

TEST_CASE("diffusive-regime rule on constructed curves") {
  // Diffusive up to t = 1 s, then saturating (a layer of finite thickness): the rule takes the
  // diffusive run, not the final lags.
  // Delta = 2 D t / sqrt(1 + (t / 1 s)^2): slope 1 at short lags, 0 at long ones.
  std::vector<double> t, m;
  for (int k = 0; k < 61; ++k) {
    t.push_back(1e-3 * std::pow(10.0, k / 12.0));  // 1 ms .. 100 s
    m.push_back(2 * 3e-7 * t.back() / std::sqrt(1 + t.back() * t.back()));
  }
  const DiffusionFit f = fit_diffusion(t, m);
  REQUIRE(f.diffusive);
  CHECK(f.t_lo == rel(1e-3, 1e-9));
  CHECK(f.t_hi < 1.0);
  CHECK(f.diffusion.value == rel(3e-7, 0.05));
  // The same curve seen only after 0.2 s: the diffusive run is shorter than min_span and refused.
  std::vector<double> t2, m2;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] > 0.2) {
      t2.push_back(t[k]);
      m2.push_back(m[k]);
    }
  const DiffusionFit g = fit_diffusion(t2, m2);
  CHECK_FALSE(g.diffusive);
  MESSAGE("refused: " << g.reason);
  CHECK(g.reason.find("too short") != std::string::npos);
  // Lags beyond max_lag_fraction of the run are not used.
  const DiffusionFit h = fit_diffusion(t, m, DiffusionRule{}, 1.0);
  REQUIRE(h.diffusive);
  CHECK(h.t_hi <= 0.1);
}

TEST_CASE("MSD per starting slab") {
  // Grains at fixed heights: slab 0 (z < 1 mm) diffuses along x with D1, slab 1 with D2.
  const std::size_t n = 128, samples = 8192;
  const double dt = 0.01, d1 = 1e-7, d2 = 4e-7;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Vec3> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = Vec3(0, 0, i % 2 == 0 ? 0.5e-3 : 1.5e-3);
  MsdAccumulator acc(n, dt, msd_default_params, 8, SlabBins{0.0, 1e-3, 3});
  for (std::size_t s = 0; s < samples; ++s) {
    acc.add(x);
    for (std::size_t i = 0; i < n; ++i) x[i].x() += std::sqrt(2 * (i % 2 == 0 ? d1 : d2) * dt) * normal(rng);
  }
  const MsdResult r = acc.result();
  REQUIRE(r.slabs.size() == 3);
  CHECK(r.slab_z[1] == rel(1.5e-3, 1e-12));
  CHECK(r.slabs[0].pairs[0] + r.slabs[1].pairs[0] == rel(r.total.pairs[0], 1e-12));
  CHECK(r.slabs[2].pairs[0] == 0);
  CHECK(std::isnan(r.slabs[2].x[0]));
  const std::vector<DiffusionFit> f = fit_diffusion_per_slab(r, Axis::x);
  REQUIRE(f[0].diffusive);
  REQUIRE(f[1].diffusive);
  CHECK_FALSE(f[2].diffusive);
  MESSAGE("slab D_x: " << f[0].diffusion.value << ", " << f[1].diffusion.value << " (true 1e-7, 4e-7)");
  CHECK(f[0].diffusion.value == rel(d1, 0.1));
  CHECK(f[1].diffusion.value == rel(d2, 0.1));
  CHECK(fit_diffusion(r, Axis::x).diffusion.value == rel(0.5 * (d1 + d2), 0.1));
  CHECK(r.slabs[0].z[5] == 0.0);  // no motion along z
}

TEST_CASE("Ornstein-Uhlenbeck velocity: VACF fit, Kubo integral and MSD agree with tau and <w^2> tau") {
  const double dt = 1e-3, tau = 10e-3, var = 1e-4;  // s, s, (m/s)^2
  const std::size_t n = 128, samples = 1 << 15;
  const OuRun run = ornstein_uhlenbeck(n, samples, dt, tau, var, 5);
  const CorrelationResult& c = run.vacf;
  CHECK(c.total.c[0] == rel(1.0, 1e-12));
  CHECK(c.total.variance == rel(var, 0.02));
  // C(t) = exp(-t / tau) at a few level-0 lags (absolute noise ~ 1e-3).
  for (std::size_t k : {1u, 5u, 10u})
    CHECK(c.total.c[k] == doctest::Approx(std::exp(-c.t[k] / tau)).epsilon(5e-3).scale(1.0));

  const KuboResult k = kubo_analysis(c);
  REQUIRE(k.exponential.ok);
  const double d_true = var * tau;
  MESSAGE("tau_exp = " << k.exponential.tau.value << " +- " << k.exponential.tau.error << " s over " << k.exponential.points
                       << " lags up to " << k.exponential.t_hi << " s; tau_int = " << k.tau_integral.value << " +- "
                       << k.tau_integral.error << " s (cut " << k.t_cut << " s); D_kubo = " << k.diffusion.value << " +- "
                       << k.diffusion.error << " (true " << d_true << ")");
  CHECK(std::abs(k.exponential.tau.value - tau) < 3 * k.exponential.tau.error);
  CHECK(std::abs(k.tau_integral.value - tau) < 3 * k.tau_integral.error);
  CHECK(std::abs(k.diffusion.value - d_true) < 3 * k.diffusion.error);
  CHECK(k.exponential.tau.value == rel(tau, 0.02));  // and the errors are small
  CHECK(k.diffusion.value == rel(d_true, 0.03));
  CHECK_FALSE(k.truncated);
  CHECK(k.t_cut == rel(10 * k.exponential.tau.value, 1e-12));
  CHECK(k.exponential.amplitude.value == rel(1.0, 0.02));

  // MSD of the integrated positions: ballistic at short lags, then diffusive with the same D.
  const DiffusionFit f = fit_diffusion(run.msd, Axis::z);
  REQUIRE(f.diffusive);
  MESSAGE("D_msd = " << f.diffusion.value << " +- " << f.diffusion.error << " over t = " << f.t_lo << " .. " << f.t_hi << " s");
  CHECK(f.t_lo > 5 * tau);  // the ballistic start (slope ~ 2 at t << tau) is left out
  CHECK(f.local_slope[0] > 1.8);
  CHECK(std::abs(f.diffusion.value - d_true) < 3 * f.diffusion.error);
  const DiffusionComparison cmp = compare_kubo_msd(k.diffusion, f.diffusion);
  MESSAGE("Kubo / MSD = " << cmp.ratio << ", pull " << cmp.pull);
  CHECK(cmp.agree);
  CHECK_FALSE(compare_kubo_msd({2 * d_true, 0.01 * d_true}, f.diffusion).agree);

  // Memory: fixed at construction.
  CHECK(run.memory_early == run.memory_late);
  const std::size_t per_grain = MultipleTauCorrelator::bytes_per_grain(MultipleTauParams{}, false);
  CHECK(per_grain == 8 * 12 * 17);
  CHECK(run.memory_late >= n * per_grain);
  CHECK(run.memory_late < n * per_grain + 100000);
}

TEST_CASE("per-slab correlation times") {
  // Grains at fixed heights: slab 0 has tau = 5 ms, slab 1 tau = 20 ms.
  const std::size_t n = 64, samples = 1 << 14;
  const double dt = 1e-3, var = 1e-4;
  std::mt19937_64 rng(21);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> w(n), z(n), decay(n), kick(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double tau = i % 2 == 0 ? 5e-3 : 20e-3;
    z[i] = i % 2 == 0 ? 0.5e-3 : 1.5e-3;
    decay[i] = std::exp(-dt / tau);
    kick[i] = std::sqrt(var * (1 - decay[i] * decay[i]));
    w[i] = std::sqrt(var) * normal(rng);
  }
  MultipleTauCorrelator corr(n, dt, MultipleTauParams{}, 4, SlabBins{0.0, 1e-3, 2});
  CHECK_THROWS_AS(corr.add(w), ParameterError);  // heights are required with slabs
  for (std::size_t s = 0; s < samples; ++s) {
    corr.add(w, z);
    for (std::size_t i = 0; i < n; ++i) w[i] = w[i] * decay[i] + kick[i] * normal(rng);
  }
  const CorrelationResult r = corr.result();
  REQUIRE(r.slabs.size() == 2);
  const KuboResult k0 = kubo_analysis(r.t, r.slabs[0]), k1 = kubo_analysis(r.t, r.slabs[1]);
  REQUIRE(k0.exponential.ok);
  REQUIRE(k1.exponential.ok);
  MESSAGE("slab tau: " << k0.exponential.tau.value << ", " << k1.exponential.tau.value << " (true 5e-3, 20e-3)");
  CHECK(k0.exponential.tau.value == rel(5e-3, 0.05));
  CHECK(k1.exponential.tau.value == rel(20e-3, 0.05));
  CHECK(k0.diffusion.value == rel(var * 5e-3, 0.08));
  CHECK(k1.diffusion.value == rel(var * 20e-3, 0.08));
  CHECK(MultipleTauCorrelator::bytes_per_grain(MultipleTauParams{}, true) == 2 * 8 * 12 * 17);
}
