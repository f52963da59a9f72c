// incline: the main job. A layer of grains on a rough base of glued grains, periodic in x and y,
// tilted briefly to 30 deg to start the flow, then held at theta until the flow is steady, then
// measured: depth profiles (phi, velocity, fluctuations, stress, mu, I), the layer thickness,
// the Bagnold fit, a dump for OVITO/ParaView and plots. See docs/incline.md.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <variant>

#include "options.hpp"
#include "rheodem/analysis/bagnold.hpp"
#include "rheodem/analysis/profile_binning.hpp"
#include "rheodem/io/json.hpp"
#include "rheodem/io/lammps_dump.hpp"
#include "rheodem/io/progress.hpp"
#include "rheodem/setup/protocol.hpp"

#ifdef RHEODEM_HAVE_OPENMP
#include <omp.h>
#endif

namespace fs = std::filesystem;
using namespace rheodem;

namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void on_signal(int) { g_interrupted = true; }

using FrictionalSim = Simulator<contact::Hertz, presets::FrictionalFriction, boundary::PeriodicXY>;
using FrictionlessSim = Simulator<contact::Hertz, contact::friction::None, boundary::PeriodicXY>;

struct RunRecord {
  setup::RoughBase base;
  double settled_top = 0, settle_time = 0;
  double t_tilt_end = 0, t_steady = -1, t_measure_start = -1, t_end = 0;
  setup::FlowState state = setup::FlowState::undetermined;
  std::uint64_t steps = 0;
  double wall_time = 0, mobile_steps = 0;
  bool interrupted = false;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
};

template <class Sim>
void write_dump_frame(std::ofstream& dump, const Sim& sim, double z_hi) {
  io::write_lammps_dump_frame(dump, sim.particles(), sim.boundary().domain(), 0.0, z_hi,
                              static_cast<long>(sim.step_count()), [&](std::uint32_t id) { return sim.index_of(id); });
}

double layer_top(const ParticleStore& p) {
  double z = 0;
  for (std::size_t i = 0; i < p.n_mobile(); ++i) z = std::max(z, p.x[i][2] + p.radius[i]);
  return z;
}

template <class Sim>
int run(const incline::Options& o, Sim& sim, RunRecord& rec, io::ProgressBar& bar, const fs::path& out) {
  const auto& g = o.grains;
  const double dt = o.dt;
  const std::size_t nm = sim.particles().n_mobile();
  std::ofstream ts(out / "timeseries.csv");
  ts << "t_s,phase,theta_deg,mean_vx_m_per_s,ke_per_grain_J,state\n";
  auto log_ts = [&](const char* phase, double theta, const setup::FlowState st) {
    const auto [vx, ke] = setup::flow_observables(sim);
    ts << sim.time() << ',' << phase << ',' << theta << ',' << vx << ',' << ke << ',' << setup::to_string(st) << '\n';
  };
  const std::size_t ts_every = std::max<std::size_t>(1, static_cast<std::size_t>(0.01 / dt));

  // 1. settle at theta = 0
  bar.begin("settle", 0, nm);
  const double settle_max = 2.0 + 0.05 * o.geometry.h_i_d;  // s: a free fall through H_i takes < 0.2 s
  const double t0 = sim.time();
  const double threshold = 1e-5 * g.mass() * setup::standard_gravity * g.diameter;
  while (sim.time() - t0 < settle_max && !g_interrupted) {
    sim.run(200);
    bar.update(sim.step_count(), sim.time());
    if (sim.kinetic_energy() / static_cast<double>(nm) < threshold) break;
  }
  rec.settle_time = sim.time() - t0;
  rec.settled_top = layer_top(sim.particles());
  bar.finish(sim.time(), "H_i = " + std::to_string((rec.settled_top - rec.base.top_z) / g.diameter).substr(0, 5) + " d");

  // 2. tilt to the start-up angle
  sim.boundary().set_incline(setup::standard_gravity, setup::deg2rad(o.protocol.tilt_deg));
  const auto tilt_steps = static_cast<std::uint64_t>(o.protocol.tilt_duration / dt + 0.5);
  bar.begin("tilt", tilt_steps, nm);
  for (std::uint64_t k = 0; k < tilt_steps && !g_interrupted; ++k) {
    sim.step();
    if (k % ts_every == 0) log_ts("tilt", o.protocol.tilt_deg, setup::FlowState::transient);
    bar.update(k + 1, sim.time());
  }
  bar.finish(sim.time());
  rec.t_tilt_end = sim.time();

  // 3. hold theta until steady (or arrested / accelerating)
  sim.boundary().set_incline(setup::standard_gravity, setup::deg2rad(o.protocol.theta_deg));
  setup::SteadyStateDetector detector(o.protocol);
  const std::size_t obs_every = std::max<std::size_t>(1, static_cast<std::size_t>(0.002 / dt));
  const auto max_steps = static_cast<std::uint64_t>(o.protocol.max_transient / dt);
  bar.begin("transient", max_steps, nm);
  setup::FlowState st = setup::FlowState::transient;
  for (std::uint64_t k = 0; k < max_steps && !g_interrupted; ++k) {
    sim.step();
    if (k % obs_every == 0) {
      const auto [vx, ke] = setup::flow_observables(sim);
      st = detector.add(sim.time(), vx, ke);
      if (k % ts_every == 0) log_ts("transient", o.protocol.theta_deg, st);
      char note[96];
      std::snprintf(note, sizeof note, "<vx> = %.4f m/s (%s)", vx, setup::to_string(st).c_str());
      bar.update(k + 1, sim.time(), note);
      if (st == setup::FlowState::steady || st == setup::FlowState::arrested) break;
    }
  }
  if (st != setup::FlowState::steady && st != setup::FlowState::arrested) st = detector.verdict_after_timeout();
  rec.state = st;
  rec.t_steady = st == setup::FlowState::steady ? detector.steady_since() : -1;
  bar.finish(sim.time(), setup::to_string(st));

  // 4. measure (also for arrested or unsteady flows, so the user sees what happened; the summary
  //    says which)
  const double z_hi = rec.settled_top * 1.3 + 3 * g.diameter;
  const auto& box = sim.boundary().domain();
  analysis::ProfileBinner<> binner({.z_lo = 0.0, .z_hi = z_hi, .lx = box.length()[0], .ly = box.length()[1],
                                    .d = g.diameter, .width = o.bin_width_d * g.diameter, .z_base = rec.base.top_z});
  rec.t_measure_start = sim.time();
  const auto measure_steps = static_cast<std::uint64_t>(o.measure / dt + 0.5);
  const auto sample_steps = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(o.sample_every / dt + 0.5));
  const auto dump_steps = o.dump_every > 0 ? std::max<std::uint64_t>(1, static_cast<std::uint64_t>(o.dump_every / dt + 0.5)) : 0;
  std::ofstream dump(out / "dump.lammpstrj");
  bar.begin("measure", measure_steps, nm);
  for (std::uint64_t k = 1; k <= measure_steps && !g_interrupted; ++k) {
    const bool sample = k % sample_steps == 0;
    sim.record_contacts(sample);  // contacts are recorded only on sampled steps
    sim.step();
    if (sample) {
      const auto& p = sim.particles();
      binner.add_sample(p.x, p.v, p.radius, p.mass, sim.contacts());
      if (k % ts_every == 0) log_ts("measure", o.protocol.theta_deg, st);
    }
    if (dump_steps && k % dump_steps == 0) write_dump_frame(dump, sim, z_hi);
    bar.update(k, sim.time());
  }
  sim.record_contacts(false);
  bar.finish(sim.time());
  write_dump_frame(dump, sim, z_hi);
  rec.t_end = sim.time();
  rec.steps = sim.step_count();
  rec.interrupted = g_interrupted;

  // 5. outputs
  const analysis::ProfileSnapshot prof = binner.snapshot();
  const double z_surface = prof.free_surface();
  const double h = z_surface - rec.base.top_z;
  const double theta = setup::deg2rad(o.protocol.theta_deg);
  // Hydrostatic pressure from the measured phi profile: weight per area of the grains above z.
  std::vector<double> p_hyd(prof.size(), 0.0), z_over_d(prof.size());
  double above = 0;
  for (std::size_t k = prof.size(); k-- > 0;) {
    const double ph = std::isfinite(prof.phi[k]) ? prof.phi[k] : 0.0;
    p_hyd[k] = (above + 0.5 * ph * prof.width) * g.density * setup::standard_gravity * std::cos(theta);
    above += ph * prof.width;
    z_over_d[k] = (prof.z[k] - rec.base.top_z) / g.diameter;
  }
  {
    std::ofstream csv(out / "profiles.csv");
    csv << "# rheodem " << version << " incline profiles; z from the plate, base top at z_base = " << rec.base.top_z
        << " m; slab width " << prof.width << " m; " << prof.samples << " samples over " << o.measure << " s\n";
    prof.write_csv(csv, {{"z_over_d_from_base", z_over_d}, {"P_hydrostatic_Pa", p_hyd}});
  }
  {
    std::ofstream b(out / "base.csv");
    b << "x_m,y_m,z_m,radius_m\n";
    for (const auto& [x, r] : rec.base.grains) b << x[0] << ',' << x[1] << ',' << x[2] << ',' << r << '\n';
  }
  // Bagnold fit over the flowing layer, z from the base top
  analysis::BagnoldFit bag;
  bool bag_ok = false;
  std::vector<double> zb, vb;
  for (std::size_t k = 0; k < prof.size(); ++k) {
    zb.push_back(prof.z[k] - rec.base.top_z);
    vb.push_back(prof.vx[k]);
  }
  std::string bag_error;
  if (std::isfinite(h) && h > 0) {
    try {
      bag = analysis::fit_bagnold(zb, vb, h);
      bag_ok = true;
    } catch (const std::exception& e) {
      bag_error = e.what();
    }
  }
  const double phi_bulk = prof.bulk_average(prof.phi, z_surface);
  const double mu_bulk = prof.bulk_average(prof.mu, z_surface);
  const double i_bulk = prof.bulk_average(prof.inertial, z_surface);
  const double gd_bulk = prof.bulk_average(prof.gammadot, z_surface);
  const double dv2_bulk = prof.bulk_average(prof.dvx2, z_surface);
  double v_surface = NAN;
  for (std::size_t k = 0; k < prof.size(); ++k)
    if (prof.z[k] <= z_surface && std::isfinite(prof.vx[k])) v_surface = prof.vx[k];
  rec.mobile_steps = static_cast<double>(nm) * static_cast<double>(rec.steps);
  rec.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - rec.start).count();
  {
    std::ofstream js(out / "summary.json");
    io::JsonWriter w(js);
    w.begin_object();
    w.value("program", "rheodem incline").value("version", std::string(version));
    w.begin_object("parameters");
    w.value("theta_deg", o.protocol.theta_deg).value("H_i_requested_d", o.geometry.h_i_d);
    w.value("lx_d", o.geometry.lx_d).value("ly_d", o.geometry.ly_d).value("friction", o.friction);
    w.value("diameter_m", g.diameter).value("density_kg_per_m3", g.density).value("youngs_modulus_Pa", g.youngs_modulus);
    w.value("poisson_ratio", g.poisson_ratio).value("restitution", g.restitution).value("mu_s", g.mu_s).value("mu_r", g.mu_r);
    w.value("polydispersity", g.polydispersity);
    w.value("tilt_deg", o.protocol.tilt_deg).value("tilt_duration_s", o.protocol.tilt_duration);
    w.value("measure_s", o.measure).value("dt_s", dt).value("seed", static_cast<long long>(o.seed));
    w.value("sample_every_s", o.sample_every).value("bin_width_d", o.bin_width_d).value("threads", o.threads);
    w.end_object();
    w.begin_object("system");
    w.value("mobile_grains", nm).value("base_grains", rec.base.grains.size());
    w.value("base_coverage", rec.base.coverage).value("base_top_m", rec.base.top_z);
    w.value("base_mean_gap_d", rec.base.mean_gap / g.diameter);
    w.value("H_i_settled_d", (rec.settled_top - rec.base.top_z) / g.diameter).value("settle_time_s", rec.settle_time);
    w.end_object();
    w.begin_object("protocol");
    w.value("state", setup::to_string(rec.state)).value("interrupted", rec.interrupted);
    w.value("tilt_end_s", rec.t_tilt_end).value("steady_since_s", rec.t_steady);
    w.value("measure_start_s", rec.t_measure_start).value("end_s", rec.t_end);
    w.end_object();
    w.begin_object("results");
    w.value("H_d", h / g.diameter).value("phi_bulk", phi_bulk).value("I_bulk", i_bulk);
    w.value("mu_bulk", mu_bulk).value("tan_theta", std::tan(theta));
    w.value("gammadot_bulk_per_s", gd_bulk).value("dvx2_bulk_m2_per_s2", dv2_bulk);
    w.value("v_surface_m_per_s", v_surface).value("profile_samples", prof.samples);
    w.begin_object("bagnold");
    w.value("ok", bag_ok);
    if (bag_ok) {
      w.value("A_per_sqrt_m_s", bag.a).value("A_error", bag.a_error);
      w.value("A_dimensionless", bag.a * g.diameter / std::sqrt(setup::standard_gravity));
      w.value("v0_m_per_s", bag.v0).value("relative_residual", bag.relative_residual).value("points", bag.points);
    } else {
      w.value("error", bag_error);
    }
    w.end_object();
    w.end_object();
    w.begin_object("performance");
    w.value("steps", static_cast<long long>(rec.steps)).value("wall_time_s", rec.wall_time);
    w.value("mobile_particle_steps_per_s", rec.mobile_steps / std::max(1e-9, rec.wall_time));
    w.value("neighbor_rebuilds", static_cast<long long>(sim.rebuild_count()));
    w.end_object();
    w.end_object();
  }
  std::fprintf(stderr, "%s: H = %.2f d, phi = %.4f, I = %.4f, mu = %.4f (tan theta = %.4f), Bagnold A = %.4g +- %.2g (rel. residual %.3f)\n",
               setup::to_string(rec.state).c_str(), h / g.diameter, phi_bulk, i_bulk, mu_bulk, std::tan(theta),
               bag.a, bag.a_error, bag.relative_residual);
  return rec.interrupted ? 130 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  incline::Options o;
  try {
    o = incline::parse(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "incline: error: %s\n(see incline --help)\n", e.what());
    return 2;
  }
  if (o.help) {
    std::fputs(incline::usage(), stdout);
    return 0;
  }
  const fs::path out(o.out);
  if (fs::exists(out / "summary.json") && !o.overwrite) {
    std::fprintf(stderr, "incline: error: %s already holds results (summary.json); choose another --out or pass --overwrite\n",
                 out.c_str());
    return 2;
  }
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    std::fprintf(stderr, "incline: error: cannot create --out %s: %s\n", out.c_str(), ec.message().c_str());
    return 2;
  }
#ifdef RHEODEM_HAVE_OPENMP
  omp_set_num_threads(o.threads);
#endif
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  io::ProgressBar bar(o.quiet);
  RunRecord rec;
  const double lx = o.geometry.lx_d * o.grains.diameter, ly = o.geometry.ly_d * o.grains.diameter;
  bar.begin("base", 0, 0);
  rec.base = setup::make_rough_base(o.grains, lx, ly, o.seed, o.dt);
  bar.finish(0, std::to_string(rec.base.grains.size()) + " glued grains, coverage " +
                    std::to_string(rec.base.coverage).substr(0, 5));
  ParticleStore s = setup::make_layer(o.grains, o.geometry, rec.base, o.seed);
  boundary::PeriodicXY b(Vec3::Zero(), Vec3(lx, ly, 0));
  b.set_gravity(Vec3(0, 0, -setup::standard_gravity));
  b.add_wall({0.0, +1, 0});  // the plate under the glued grains
  const MaterialTable mats(o.grains.material(), o.grains.pair());
  const SimulatorOptions so{.dt = o.dt, .skin = 0.1 * o.grains.diameter};
  int rc = 0;
  try {
    if (o.friction == "frictional") {
      FrictionalSim sim(std::move(s), mats, b, so);
      rc = run(o, sim, rec, bar, out);
    } else {
      FrictionlessSim sim(std::move(s), mats, b, so);
      rc = run(o, sim, rec, bar, out);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\nincline: error: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "outputs in %s: profiles.csv summary.json dump.lammpstrj timeseries.csv base.csv\n", out.c_str());
  if (o.plots && !g_interrupted) {
    const fs::path script = fs::path(RHEODEM_SOURCE_DIR) / "scripts" / "plot_incline.py";
    const std::string cmd = "/usr/bin/python3 -c 'import matplotlib' 2>/dev/null && /usr/bin/python3 '" + script.string() +
                            "' '" + out.string() + "'";
    if (std::system(cmd.c_str()) != 0)
      std::fprintf(stderr, "plots skipped: /usr/bin/python3 with matplotlib not found (apt-get install python3-matplotlib)\n");
  }
  return rc;
}
