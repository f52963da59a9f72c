// plane_shear: grains sheared between two rough walls of glued grains at imposed pressure, periodic
// in x and y, without gravity (docs/plane-shear.md). The top wall, pushed down by P, first
// compresses the loose layer; it then moves at V along x, to a shear strain --transient-strain,
// and the run measures over --measure-strain: profiles between the walls, the bulk mu = tau/P,
// phi and I = gammadot d sqrt(rho/P) 2 d clear of both walls, the force on the top wall and the
// slip at both walls.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "../common/json_output.hpp"
#include "options.hpp"
#include "rheodem/analysis/block_average.hpp"
#include "rheodem/analysis/profile_binning.hpp"
#include "rheodem/io/atomic_file.hpp"
#include "rheodem/io/directory_lock.hpp"
#include "rheodem/io/progress.hpp"
#include "rheodem/rheodem.hpp"
#include "rheodem/setup/plane_shear.hpp"

namespace fs = std::filesystem;
using namespace rheodem;

namespace {

// The line v = a + b z through the bulk slabs of the profile (least squares), evaluated at z.
struct Line {
  double a = NAN, b = NAN;
  double at(double z) const { return a + b * z; }
};
Line bulk_fit(const analysis::ProfileSnapshot& p, double lo, double hi) {
  double n = 0, sz = 0, sv = 0, szz = 0, szv = 0;
  for (std::size_t k = 0; k < p.size(); ++k)
    if (p.slab_lo(k) >= lo && p.slab_hi(k) <= hi && std::isfinite(p.vx[k]))
      n += 1, sz += p.z[k], sv += p.vx[k], szz += p.z[k] * p.z[k], szv += p.z[k] * p.vx[k];
  Line l;
  if (n < 2) return l;
  l.b = (n * szv - sz * sv) / (n * szz - sz * sz);
  l.a = (sv - l.b * sz) / n;
  return l;
}

int run(const plane_shear::Options& o, const fs::path& out) {
  const auto t0 = std::chrono::steady_clock::now();
  const setup::GrainParams& g = o.grains;
  const real d = g.diameter, lx = o.lx_d * d, ly = o.ly_d * d, area = lx * ly;
  const real v_grain = std::numbers::pi / 6.0 * d * d * d;
  const auto n = static_cast<std::size_t>(0.6 * area * o.layers * d / v_grain);
  const setup::RoughBase base = setup::make_rough_base(g, lx, ly, o.seed, o.dt_used);
  const setup::ShearCell cell = setup::make_shear_cell(g, lx, ly, base, n, 0.3, o.seed);
  presets::FrictionalHertz sim(cell.grains, MaterialTable(g.material(), g.pair()),
                               boundary::PeriodicXY(Vec3::Zero(), Vec3(lx, ly, 0)),
                               SimulatorOptions{.dt = o.dt_used, .skin = 0.1 * d, .threads = o.threads});
  sim.set_rigid_group(setup::top_wall(cell, g, 0.0, o.pressure, o.layers));
  const PressureControl control = *sim.rigid_group().control();
  auto gap = [&] { return cell.top_surface(sim) - cell.bottom_z; };
  io::ProgressBar bar(o.quiet);

  // compression: until the gap moves by less than 1e-3 d over 2000 steps (at most 2 s)
  bar.begin("compress", 0, n);
  bool compressed = false;
  for (real last = gap(); sim.time() < 2.0;) {
    sim.run(2000);
    bar.update(sim.step_count(), sim.time(), "gap " + detail::format_short(gap() / d) + " d");
    const real now = gap();
    if ((compressed = std::abs(now - last) < 1e-3 * d)) break;
    last = now;
  }
  bar.finish(sim.time());
  const real gap_compressed = gap();

  const auto steps_for = [&](double strain) { return static_cast<std::uint64_t>(std::ceil(strain * gap() / (o.velocity * o.dt_used))); };
  const std::uint64_t transient = steps_for(o.transient_strain);
  // the wall's velocity rises to V in 100 equal stages over the first --ramp-strain of the
  // transient (the steps of V t / gap at V): a wall started at V at once drives its grains into
  // the layer's grains faster than their contacts resolve
  const std::uint64_t ramp = std::min(transient, steps_for(o.ramp_strain));
  constexpr int kRampStages = 100;
  bar.begin("shear", transient, n);
  for (std::uint64_t k = 0; k < transient;) {
    std::uint64_t m = std::min<std::uint64_t>(1000, transient - k);
    double v = o.velocity;
    if (k < ramp) {
      const auto stage = static_cast<int>(k * kRampStages / ramp);  // 0 .. kRampStages - 1
      v = o.velocity * (stage + 1) / kRampStages;
      const std::uint64_t stage_end = (static_cast<std::uint64_t>(stage) + 1) * ramp / kRampStages;
      m = std::max<std::uint64_t>(1, std::min(m, stage_end - k));
    }
    sim.rigid_group().set_velocity(Vec3(v, 0, 0));
    sim.run(m);
    k += m;
    bar.update(k, sim.time());
  }
  sim.rigid_group().set_velocity(Vec3(o.velocity, 0, 0));
  bar.finish(sim.time());

  const std::uint64_t measure = steps_for(o.measure_strain);
  const std::uint64_t every = std::max<std::uint64_t>(1, measure / static_cast<std::uint64_t>(o.samples));
  const real top0 = cell.bottom_z + gap();
  analysis::ProfileBinner<> binner(analysis::ProfileParams{
      .z_lo = cell.bottom_z, .z_hi = top0 + d, .lx = lx, .ly = ly, .d = d, .width = 0, .z_base = cell.bottom_z});
  // the same sums per block of the measurement (samples in order, equal shares); the scatter of
  // the block values gives the error bars
  const std::uint64_t n_samples = (measure + every - 1) / every;
  std::vector<analysis::ProfileBinner<>> blocks(static_cast<std::size_t>(o.blocks), binner);
  std::vector<Vec3> block_force(blocks.size(), Vec3::Zero());
  Vec3 force = Vec3::Zero();
  double gap_sum = 0, w_sum = 0;
  std::uint64_t done = 0, sample = 0;
  bar.begin("measure", measure, n);
  while (done < measure) {
    const std::uint64_t m = std::min(every, measure - done);
    const std::size_t b = analysis::block_index(sample++, n_samples, blocks.size());
    const auto add = [&](const auto& s) {
      force += s.rigid_group().force(), block_force[b] += s.rigid_group().force();
      w_sum += s.rigid_group().velocity()[2], gap_sum += gap();
    };
    sim.run(m - 1, add);
    sim.record_contacts(true);
    sim.step();
    add(sim);
    const auto& p = sim.particles();
    const std::size_t nm = p.n_mobile();
    const auto x = std::span(p.x).first(nm), v = std::span(p.v).first(nm);
    const auto r = std::span(p.radius).first(nm), mass = std::span(p.mass).first(nm);
    binner.add_sample(x, v, r, mass, sim.contacts());
    blocks[b].add_sample(x, v, r, mass, sim.contacts());
    sim.record_contacts(false);
    done += m;
    bar.update(done, sim.time());
  }
  bar.finish(sim.time());
  force /= static_cast<double>(measure);
  const double gap_mean = gap_sum / static_cast<double>(measure), w_mean = w_sum / static_cast<double>(measure);

  const analysis::ProfileSnapshot prof = binner.snapshot();
  const double top = cell.bottom_z + gap_mean, margin = 2 * d;
  const Line fit = bulk_fit(prof, cell.bottom_z + margin, top - margin);
  std::vector<double> z_over_d(prof.size());
  for (std::size_t k = 0; k < prof.size(); ++k) z_over_d[k] = (prof.z[k] - cell.bottom_z) / d;
  {
    io::AtomicTextFile csv(out / "profiles.csv");
    csv << "# rheodem " << version << " plane_shear profiles; bottom wall surface at z = " << cell.bottom_z
        << " m, top wall surface at " << top << " m (mean); slab width " << prof.width << " m; " << prof.samples
        << " samples\n";
    prof.write_csv(csv, {{"z_over_d_from_bottom_wall", z_over_d}});
    csv.commit();
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  using json_output::Json, json_output::number;
  Json j;
  j["schema_version"] = json_output::kPlaneShearSchemaVersion;  // docs/plane_shear.schema.json
  j["program"] = "rheodem plane_shear";
  j["version"] = std::string(version);
  j["parameters"] = {{"pressure_Pa", o.pressure}, {"velocity_m_per_s", o.velocity}, {"lx_d", o.lx_d}, {"ly_d", o.ly_d},
                     {"H_d", o.layers}, {"transient_strain", o.transient_strain}, {"ramp_strain", o.ramp_strain}, {"measure_strain", o.measure_strain},
                     {"samples", o.samples}, {"blocks", o.blocks}, {"diameter_m", d}, {"density_kg_per_m3", g.density},
                     {"youngs_modulus_Pa", g.youngs_modulus}, {"poisson_ratio", g.poisson_ratio}, {"restitution", g.restitution},
                     {"mu_s", g.mu_s}, {"mu_r", g.mu_r}, {"polydispersity", g.polydispersity}, {"dt_s", o.dt_used}, {"seed", o.seed}, {"threads", o.threads}};
  j["system"] = {{"mobile_grains", n}, {"wall_grains", sim.particles().size() - n}, {"top_wall_grains", cell.top.size()},
                 {"top_wall_mass_kg", control.mass}, {"top_wall_damping_kg_per_s", control.damping},
                 {"compressed", compressed}, {"gap_compressed_d", number(gap_compressed / d)}};
  // each <key>_error is the standard error of the mean of the block values (results.blocks)
  std::vector<analysis::ProfileSnapshot> block_prof;
  for (const auto& b : blocks) block_prof.push_back(b.snapshot());
  const auto column = [&](std::vector<double> analysis::ProfileSnapshot::*c) {
    std::vector<double> v;
    for (const auto& s : block_prof) v.push_back(s.bulk_average(s.*c, top, margin));
    return v;
  };
  std::vector<double> block_wall_mu;
  for (const Vec3& f : block_force) block_wall_mu.push_back(-f[0] / f[2]);
  const auto error = [](const std::vector<double>& v) { return number(analysis::block_estimate(v).error); };
  using analysis::ProfileSnapshot;
  j["results"] = {{"mu", number(prof.bulk_average(prof.mu, top, margin))},
                  {"mu_error", error(column(&ProfileSnapshot::mu))},
                  {"phi", number(prof.bulk_average(prof.phi, top, margin))},
                  {"phi_error", error(column(&ProfileSnapshot::phi))},
                  {"I", number(prof.bulk_average(prof.inertial, top, margin))},
                  {"I_error", error(column(&ProfileSnapshot::inertial))},
                  {"gammadot_per_s", number(prof.bulk_average(prof.gammadot, top, margin))},
                  {"gammadot_per_s_error", error(column(&ProfileSnapshot::gammadot))},
                  {"P_bulk_Pa", number(prof.bulk_average(prof.pressure, top, margin))},
                  {"P_bulk_Pa_error", error(column(&ProfileSnapshot::pressure))},
                  {"gap_d", number(gap_mean / d)},
                  {"wall_mu", number(-force[0] / force[2])},
                  {"wall_mu_error", error(block_wall_mu)},
                  {"wall_force_over_PA", number(force[2] / (o.pressure * area))},
                  {"wall_velocity_z_m_per_s", number(w_mean)},
                  {"slip_bottom_m_per_s", number(fit.at(cell.bottom_z))},
                  {"slip_top_m_per_s", number(o.velocity - fit.at(top))},
                  {"slip_bottom_over_V", number(fit.at(cell.bottom_z) / o.velocity)},
                  {"slip_top_over_V", number(1.0 - fit.at(top) / o.velocity)}};
  j["results"]["blocks"] = {{"count", blocks.size()}, {"mu", json_output::numbers(column(&ProfileSnapshot::mu))},
                            {"phi", json_output::numbers(column(&ProfileSnapshot::phi))},
                            {"I", json_output::numbers(column(&ProfileSnapshot::inertial))},
                            {"wall_mu", json_output::numbers(block_wall_mu)}};
  j["run"] = {{"steps", sim.step_count()}, {"rebuilds", sim.rebuild_count()}, {"simulated_s", sim.time()}, {"wall_s", wall_s}};
  io::write_file_atomic(out / "summary.json", json_output::text(j));
  if (!o.quiet)
    std::fprintf(stderr, "plane_shear: mu = %.4f, phi = %.4f, I = %.4g in the bulk; results in %s\n",
                 prof.bulk_average(prof.mu, top, margin), prof.bulk_average(prof.phi, top, margin),
                 prof.bulk_average(prof.inertial, top, margin), out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  plane_shear::Options o;
  try {
    o = plane_shear::parse(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plane_shear: error: %s\n(see plane_shear --help)\n", e.what());
    return 2;
  }
  if (o.help) {
    std::fputs(plane_shear::usage().c_str(), stdout);
    return 0;
  }
  if (o.version) {
    std::printf("plane_shear (rheodem) %s\n", std::string(rheodem::version).c_str());
    return 0;
  }
  const fs::path out = o.out;
  try {
    fs::create_directories(out);
    io::DirectoryLock lock(out);
    if (!o.overwrite && fs::exists(out / "summary.json")) {
      std::fprintf(stderr, "plane_shear: error: %s already holds results (summary.json); choose another --out or pass --overwrite\n",
                   out.c_str());
      return 2;
    }
    io::write_file_atomic(out / "config.toml",
                          cli::run_file(o, plane_shear::flags(),
                                        "# plane_shear (rheodem " + std::string(rheodem::version) +
                                            "): the options of the run in this directory, every one with its value.\n"
                                            "# plane_shear --config config.toml --out OTHER runs it again.\n"));
    return run(o, out);
  } catch (const SimulationFault& e) {
    std::fprintf(stderr, "\nplane_shear: run stopped: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\nplane_shear: error: %s\n", e.what());
    return 1;
  }
}
