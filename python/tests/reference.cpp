// Writes deterministic inputs and the C++ library's results on them, for the Python tests to
// compare with the module's results bit for bit. Output: one line per entry,
//   <name> <count> <v1> ... <vn>     numbers in hexadecimal floating point (exact)
//   <name> s <text>                  a string (to the end of the line)
// Usage: python_reference <output file> <scratch dir for dump files>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "rheodem/analysis/cluster_length.hpp"
#include "rheodem/analysis/correlator.hpp"
#include "rheodem/analysis/fit.hpp"
#include "rheodem/analysis/kubo.hpp"
#include "rheodem/analysis/layering.hpp"
#include "rheodem/analysis/local_structure.hpp"
#include "rheodem/analysis/msd.hpp"
#include "rheodem/analysis/profile_binning.hpp"
#include "rheodem/analysis/scaling_model.hpp"
#include "rheodem/io/lammps_dump_reader.hpp"

using namespace rheodem;
using namespace rheodem::analysis;

namespace {

std::FILE* out = nullptr;

void put(const std::string& name, const std::vector<double>& v) {
  std::fprintf(out, "%s %zu", name.c_str(), v.size());
  for (double x : v) std::fprintf(out, " %a", x);
  std::fputc('\n', out);
}
void put(const std::string& name, double v) { put(name, std::vector<double>{v}); }
void put(const std::string& name, const std::vector<Vec3>& v) {
  std::vector<double> flat;
  for (const Vec3& x : v) flat.insert(flat.end(), {x.x(), x.y(), x.z()});
  put(name, flat);
}
void put(const std::string& name, const std::vector<Mat3>& v) {  // row-major (k, a, b)
  std::vector<double> flat;
  for (const Mat3& s : v)
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) flat.push_back(s(a, b));
  put(name, flat);
}
void put_estimate(const std::string& name, const Estimate& e) { put(name, std::vector<double>{e.value, e.error}); }
void put_text(const std::string& name, const std::string& s) { std::fprintf(out, "%s s %s\n", name.c_str(), s.c_str()); }

// splitmix64: the same stream on every platform.
struct Rng {
  std::uint64_t s;
  double uniform() {
    std::uint64_t z = (s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1p-53;
  }
  double symmetric() { return 2.0 * uniform() - 1.0; }
};

// A contact as the profile binner takes it (analysis::ContactLike).
struct ContactRecordLike {
  std::size_t i;
  Vec3 branch, force;
};

void profile_case() {
  Rng rng{1};
  const double d = 1e-3, lx = 10 * d, ly = 10 * d;
  const std::size_t n = 300, nc = 400, samples = 3;
  std::vector<double> radius(n), mass(n);
  for (std::size_t i = 0; i < n; ++i) {
    radius[i] = 0.5 * d * (0.9 + 0.2 * rng.uniform());
    mass[i] = 2500.0 * sphere_volume(radius[i]);
  }
  put("profile.radius", radius);
  put("profile.mass", mass);
  ProfileParams p{0.0, 12 * d, lx, ly, d, 0.0, 0.5 * d};
  ProfileBinner<> exact(p);
  ProfileBinner<CentreCount> centre(p);
  for (std::size_t s = 0; s < samples; ++s) {
    std::vector<Vec3> x(n), v(n), branch(nc), force(nc);
    std::vector<double> ci(nc);
    for (std::size_t i = 0; i < n; ++i) {
      x[i] = Vec3(lx * rng.uniform(), ly * rng.uniform(), 10 * d * rng.uniform());
      v[i] = Vec3(0.05 * x[i].z() / d + 0.01 * rng.symmetric(), 0.01 * rng.symmetric(), 0.01 * rng.symmetric());
    }
    std::vector<ContactRecordLike> contacts;
    for (std::size_t c = 0; c < nc; ++c) {
      const std::size_t i = static_cast<std::size_t>(rng.uniform() * n);
      ci[c] = static_cast<double>(i);
      branch[c] = Vec3(d * rng.symmetric(), d * rng.symmetric(), d * rng.symmetric());
      force[c] = Vec3(1e-3 * rng.symmetric(), 1e-3 * rng.symmetric(), 1e-2 * rng.uniform());
      contacts.push_back({i, branch[c], force[c]});
    }
    const std::string k = "profile.sample" + std::to_string(s);
    put(k + ".x", x), put(k + ".v", v), put(k + ".contact_i", ci), put(k + ".branch", branch), put(k + ".force", force);
    exact.add_sample(x, v, radius, mass, contacts);
    centre.add_sample(x, v, radius, mass);  // no contacts: the kinetic stress only
  }
  for (const auto& [tag, snap] : {std::pair{"exact", exact.snapshot()}, std::pair{"centre", centre.snapshot()}}) {
    const std::string k = std::string("profile.") + tag;
    put(k + ".z", snap.z), put(k + ".phi", snap.phi), put(k + ".vx", snap.vx), put(k + ".vy", snap.vy);
    put(k + ".vz", snap.vz), put(k + ".dvx2", snap.dvx2), put(k + ".dvx2_local", snap.dvx2_local);
    put(k + ".dvy2", snap.dvy2), put(k + ".dvz2", snap.dvz2), put(k + ".gammadot", snap.gammadot), put(k + ".rho_p", snap.rho_p);
    put(k + ".sigma", snap.sigma), put(k + ".sigma_kinetic", snap.sigma_kinetic), put(k + ".pressure", snap.pressure);
    put(k + ".mu", snap.mu), put(k + ".inertial", snap.inertial);
    const double zh = snap.free_surface();
    put(k + ".free_surface", zh), put(k + ".bulk_phi", snap.bulk_average(snap.phi, zh, 1e-3));
  }
  const ProfileSnapshot s = exact.snapshot();
  const ClusterLengthProfile cl = cluster_length(s.dvx2, s.gammadot, d, 2, 15);
  put("cluster.lc_over_d", cl.lc_over_d);
  put("cluster.scalars", {cl.ratio_of_averages, cl.average_of_ratios, static_cast<double>(cl.slabs_used)});
}

void msd_case() {
  Rng rng{2};
  const std::size_t n = 40, samples = 400;
  const double dt = 0.01, step = 1e-4;
  MsdAccumulator acc(n, dt, MultipleTauParams{8, 2, 7}, 4, SlabBins{0.0, 2e-3, 3});
  std::vector<Vec3> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = Vec3(0, 0, 6e-3 * rng.uniform());
  std::vector<Vec3> all;
  for (std::size_t s = 0; s < samples; ++s) {
    for (Vec3& xi : x) xi += step * Vec3(rng.symmetric(), rng.symmetric(), rng.symmetric());
    all.insert(all.end(), x.begin(), x.end());
    acc.add(x);
  }
  put("msd.positions", all);
  const MsdResult r = acc.result();
  put("msd.t", r.t), put("msd.total.x", r.total.x), put("msd.total.y", r.total.y), put("msd.total.z", r.total.z);
  put("msd.total.pairs", r.total.pairs), put("msd.group1.z", r.groups[1].z), put("msd.slab2.z", r.slabs[2].z);
  const DiffusionFit f = fit_diffusion(r, Axis::z);
  put_estimate("msd.fit.diffusion", f.diffusion);
  put("msd.fit.scalars", {f.diffusive ? 1.0 : 0.0, f.fit_error, f.group_error, f.intercept, f.t_lo, f.t_hi,
                          static_cast<double>(f.points)});
  put("msd.fit.local_slope", f.local_slope);
  const DiffusionFit fx = fit_diffusion(r.t, r.total.x, DiffusionRule{0.2, 2.0, 0.5, 3.0, 3});
  put_estimate("msd.fit_x.diffusion", fx.diffusion);
}

void correlator_case() {
  Rng rng{3};
  const std::size_t n = 30, samples = 3000;
  const double dt = 0.01, a = std::exp(-dt / 0.1);  // AR(1): C(t) = exp(-t / 0.1)
  MultipleTauCorrelator corr(n, dt, MultipleTauParams{16, 2, 8}, 4, SlabBins{0.0, 0.5, 2});
  std::vector<double> w(n, 0.0), z(n), all_w, all_z;
  for (std::size_t s = 0; s < samples; ++s) {
    for (std::size_t i = 0; i < n; ++i) {
      w[i] = a * w[i] + std::sqrt(1 - a * a) * rng.symmetric();
      z[i] = rng.uniform();
    }
    all_w.insert(all_w.end(), w.begin(), w.end());
    all_z.insert(all_z.end(), z.begin(), z.end());
    corr.add(w, z);
  }
  put("corr.w", all_w), put("corr.z", all_z);
  const CorrelationResult r = corr.result();
  put("corr.t", r.t), put("corr.total.c", r.total.c), put("corr.total.covariance", r.total.covariance);
  put("corr.total.pairs", r.total.pairs), put("corr.total.stats", {r.total.variance, r.total.mean});
  put("corr.group0.c", r.groups[0].c), put("corr.slab1.c", r.slabs[1].c);
  const KuboResult k = kubo_analysis(r);
  put_estimate("kubo.tau", k.exponential.tau), put_estimate("kubo.amplitude", k.exponential.amplitude);
  put_estimate("kubo.tau_integral", k.tau_integral), put_estimate("kubo.diffusion", k.diffusion), put_estimate("kubo.variance", k.variance);
  put("kubo.scalars", {k.t_cut, k.truncated ? 1.0 : 0.0, k.exponential.t_hi});
  put("kubo.running_diffusion", k.running_diffusion);
  const CorrelationIntegral in = integrate_correlation(r.t, r.total.c, 0.37);
  put("kubo.integral", {in.value, in.t_end, in.truncated ? 1.0 : 0.0}), put("kubo.integral.running", in.running);
  const DiffusionComparison cmp = compare_kubo_msd(k.diffusion, Estimate{1.1 * k.diffusion.value, 0.05 * k.diffusion.value});
  put("kubo.compare", {cmp.ratio, cmp.difference, cmp.combined_error, cmp.pull, cmp.agree ? 1.0 : 0.0});
}

void fit_case() {
  Rng rng{4};
  std::vector<double> x, y_lin, y_pow, y_above, y_below, y_exp, y_cross, sigma;
  for (int k = 0; k < 25; ++k) {
    const double xi = 1e-3 * std::pow(300.0, k / 24.0);
    x.push_back(xi);
    y_lin.push_back(0.3 + 2.0 * xi + 1e-3 * rng.symmetric());
    y_pow.push_back(0.7 * std::pow(xi, -0.5) * (1 + 0.02 * rng.symmetric()));
    y_above.push_back(0.38 + 0.6 * std::pow(xi, 0.45) + 2e-3 * rng.symmetric());
    y_below.push_back(0.6 - 0.3 * std::pow(xi, 0.9) + 1e-3 * rng.symmetric());
    y_exp.push_back(1.2 * std::exp(-xi / 0.05) + 1e-3 * rng.symmetric());
    y_cross.push_back(0.25 * (1 + 1.5 * std::pow(xi, -0.52)) * (1 + 0.01 * rng.symmetric()));
    sigma.push_back(1e-3 * (1 + rng.uniform()));
  }
  put("fit.x", x), put("fit.y_lin", y_lin), put("fit.y_pow", y_pow), put("fit.y_above", y_above);
  put("fit.y_below", y_below), put("fit.y_exp", y_exp), put("fit.y_cross", y_cross), put("fit.sigma", sigma);
  const LinearFit l = fit_linear(x, y_lin), lw = fit_linear(x, y_lin, sigma, FitOptions{true}), pr = fit_proportional(x, y_lin);
  put("fit.linear", {l.intercept.value, l.intercept.error, l.slope.value, l.slope.error, l.covariance, l.chi2_reduced});
  put("fit.linear_w", {lw.intercept.value, lw.intercept.error, lw.slope.value, lw.slope.error, lw.covariance, lw.chi2_reduced});
  put("fit.proportional", {pr.slope.value, pr.slope.error, pr.chi2_reduced});
  const PowerLawFit pw = fit_power_law(x, y_pow);
  put("fit.power", {pw.prefactor.value, pw.prefactor.error, pw.exponent.value, pw.exponent.error, pw.chi2_reduced});
  for (const auto& [tag, f] : {std::pair{"above", fit_power_law_above_threshold(x, y_above)},
                               std::pair{"below", fit_power_law_below_threshold(x, y_below)}})
    put(std::string("fit.") + tag, {f.threshold.value, f.threshold.error, f.amplitude.value, f.amplitude.error,
                                    f.exponent.value, f.exponent.error, f.chi2_reduced, f.converged ? 1.0 : 0.0});
  const ExponentialFit e = fit_exponential(x, y_exp);
  put("fit.exponential", {e.amplitude.value, e.amplitude.error, e.decay_time.value, e.decay_time.error, e.chi2_reduced});
  const CrossoverFit c = fit_crossover(x, y_cross);
  put("fit.crossover", {c.a.value, c.a.error, c.b.value, c.b.error, c.beta.value, c.beta.error, c.chi2_reduced});
  const ScalingCheck sc = check_scaling_exponents({0.95, 0.03}, {0.52, 0.01}, {0.45, 0.05});
  std::vector<double> v;
  for (const ExponentCheck& ec : sc.exponents)
    v.insert(v.end(), {ec.predicted_lo, ec.predicted_hi, ec.agrees ? 1.0 : 0.0, ec.nu_lo, ec.nu_hi});
  v.insert(v.end(), {sc.nu_lo, sc.nu_hi, sc.consistent ? 1.0 : 0.0});
  put("scaling.check", v);
  put("scaling.values", {hard_sphere_pressure(0.55, 0.64, 1e-9, 1e-3), predicted_correlation_time(3.0, 20.0),
                         predicted_shear_rate(9.81, 0.58, 5e-3, 1e-3, 0.42, 0.36, 0.52),
                         driving_power(2500, 0.58, 9.81, 5e-3, 1e-3, 0.42, 0.36, 20.0), collisional_power(1e-6, 1e-4, 0.01)});
}

void structure_case() {
  Rng rng{5};
  // FCC stacked along z ([111] planes would be harder to set up: a cubic cell is enough here).
  const double d = 1e-3, a = std::sqrt(2.0) * d;
  const int cells = 4;
  std::vector<Vec3> x;
  const Vec3 basis[4] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j)
      for (int k = 0; k < 6; ++k)
        for (const Vec3& b : basis)
          x.push_back(a * (Vec3(i, j, k) + b) + 0.04 * d * Vec3(rng.symmetric(), rng.symmetric(), rng.symmetric()));
  put("structure.x", x);
  StructureParams sp;
  sp.d = d, sp.lx = cells * a, sp.ly = cells * a;
  const LocalStructure s = local_structure(x, sp);
  std::vector<double> nb(s.neighbors.index.begin(), s.neighbors.index.end()), bonds(s.solid_bonds.begin(), s.solid_bonds.end()),
      crystal(s.crystal.begin(), s.crystal.end());
  put("structure.neighbors", nb), put("structure.q4", s.q4.q), put("structure.q6", s.q6.q);
  put("structure.qbar6", s.q6.qbar), put("structure.solid_bonds", bonds), put("structure.crystal", crystal);
  const StructureSummary sum = summarize(s, x, sp);
  put("structure.summary", {sum.q4, sum.q6, sum.qbar4, sum.qbar6, sum.crystal_fraction, static_cast<double>(sum.slabs.size())});
  LayeringParams lp;
  lp.d = d, lp.lx = sp.lx, lp.ly = sp.ly, lp.z_lo = -0.5 * d, lp.z_hi = 6 * a;
  const LayeringProfile lay = layering_profile(x, {}, lp);
  put("layering.phi", lay.phi), put("layering.amplitude", lay.amplitude), put("layering.wavelength", lay.wavelength);
  put("layering.window_phi", lay.window_phi);
  const OrderVerdict ov = classify_order(x, {}, sp, lp, OrderedFlowRule{-0.5 * d, 0.0, 6 * a});
  put("layering.verdict", {ov.ordered ? 1.0 : 0.0, ov.layering, ov.crystal_fraction, static_cast<double>(ov.windows),
                           static_cast<double>(ov.grains), ov.from, ov.to, ov.thin_layer ? 1.0 : 0.0});
}

void dump_case(const std::filesystem::path& dir) {
  Rng rng{6};
  const std::filesystem::path good = dir / "frames.lammpstrj", bad = dir / "truncated.lammpstrj";
  std::string text;
  char line[256];
  for (int frame = 0; frame < 3; ++frame) {
    std::snprintf(line, sizeof line, "ITEM: TIME\n%.17g\nITEM: TIMESTEP\n%d\nITEM: NUMBER OF ATOMS\n5\n"
                  "ITEM: BOX BOUNDS pp pp fm\n0 0.01\n0 0.01\n-0.001 0.02\nITEM: ATOMS id type xs ys zu vx vy vz diameter\n",
                  0.5 * frame, 1000 * frame);
    text += line;
    for (int i = 0; i < 5; ++i) {
      std::snprintf(line, sizeof line, "%d 1 %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", i + 1, rng.uniform(), rng.uniform(),
                    0.02 * rng.uniform(), rng.symmetric(), rng.symmetric(), rng.symmetric(), 1e-3 * (0.9 + 0.2 * rng.uniform()));
      text += line;
    }
  }
  std::ofstream(good) << text;
  std::ofstream(bad) << text.substr(0, text.size() - 40);
  put_text("dump.path", good.string());
  put_text("dump.truncated_path", bad.string());
  io::DumpReader r(good);
  io::DumpFrame f;
  for (int k = 0; r.next(f); ++k) {
    const std::string key = "dump.frame" + std::to_string(k);
    put(key + ".header", {static_cast<double>(f.timestep), f.time, f.lo.x(), f.lo.y(), f.lo.z(), f.hi.x(), f.hi.y(), f.hi.z()});
    put(key + ".positions", f.positions()), put(key + ".wrapped", f.positions(false));
    put(key + ".v", f.vectors("vx", "vy", "vz")), put(key + ".radii", f.radii()), put(key + ".zu", *f.column("zu"));
  }
  try {
    io::DumpReader t(bad);
    while (t.next(f)) {
    }
  } catch (const io::DumpError& e) {
    put_text("dump.truncated_error", e.what());
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s <output file> <scratch dir>\n", argv[0]);
    return 2;
  }
  std::filesystem::create_directories(argv[2]);
  out = std::fopen(argv[1], "w");
  if (!out) return 1;
  profile_case();
  msd_case();
  correlator_case();
  fit_case();
  structure_case();
  dump_case(argv[2]);
  return std::fclose(out) == 0 ? 0 : 1;
}
