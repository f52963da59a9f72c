// plane_shear: grains sheared between two rough walls of glued grains at imposed pressure, periodic
// in x and y, without gravity (docs/plane-shear.md). The top wall, pushed down by P, first
// compresses the loose layer; it then moves at V along x, to a shear strain --transient-strain,
// and the run measures over --measure-strain: profiles between the walls, the bulk mu = tau/P,
// phi and I = gammadot d sqrt(rho/P) 2 d clear of both walls, the force on the top wall and the
// slip at both walls; the grains' frames in dump.lammpstrj and the profiles' plots.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "../common/json_output.hpp"
#include "../common/plots.hpp"
#include "dump_file.hpp"
#include "options.hpp"
#include "run_state.hpp"
#include "rheodem/analysis/block_average.hpp"
#include "rheodem/analysis/profile_binning.hpp"
#include "rheodem/io/atomic_file.hpp"
#include "rheodem/io/checkpoint.hpp"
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

// Exit status of a run stopped by --stop-at-step, its checkpoint written (as incline's).
constexpr int kStopped = 130;

int run(const plane_shear::Options& o, const fs::path& out) {
  using plane_shear::Phase;
  const auto t0 = std::chrono::steady_clock::now();
  const setup::GrainParams& g = o.grains;
  const real d = g.diameter, lx = o.lx_d * d, ly = o.ly_d * d, area = lx * ly;
  const real v_grain = std::numbers::pi / 6.0 * d * d * d;
  const auto n = static_cast<std::size_t>(0.6 * area * o.layers * d / v_grain);
  // the cell is made again on a restart (the same seed makes the same cell); the checkpoint then
  // replaces the simulator's state
  const setup::RoughBase base = setup::make_rough_base(g, lx, ly, o.seed, o.dt_used);
  const setup::ShearCell cell = setup::make_shear_cell(g, lx, ly, base, n, 0.3, o.seed);
  using Sim = presets::FrictionalHertz;
  Sim sim(cell.grains, MaterialTable(g.material(), g.pair()), boundary::PeriodicXY(Vec3::Zero(), Vec3(lx, ly, 0)),
          SimulatorOptions{.dt = o.dt_used, .skin = 0.1 * d, .threads = o.threads});
  sim.set_rigid_group(setup::top_wall(cell, g, 0.0, o.pressure, o.layers));
  const PressureControl control = *sim.rigid_group().control();
  auto gap = [&] { return cell.top_surface(sim) - cell.bottom_z; };
  io::ProgressBar bar(o.quiet);

  plane_shear::RunState st;
  // the profile sums, over the whole measurement and per block of it (samples in order, equal
  // shares: the scatter of the block values gives the error bars); made when the measurement begins
  std::optional<analysis::ProfileBinner<>> binner;
  std::vector<analysis::ProfileBinner<>> blocks;
  const auto make_binners = [&] {
    binner.emplace(analysis::ProfileParams{
        .z_lo = cell.bottom_z, .z_hi = st.top0 + d, .lx = lx, .ly = ly, .d = d, .width = 0, .z_base = cell.bottom_z});
    blocks.assign(static_cast<std::size_t>(o.blocks), *binner);
  };
  // the version counts layouts of the checkpoint: an older one is refused, not misread
  const std::string kind = "rheodem-plane_shear/2/" + Sim::kind();
  const std::string key = plane_shear::run_key(o);  // the options a checkpoint must have been written with
  const fs::path ckpt = out / "checkpoint.ckpt";
  if (!o.restart.empty()) {
    const std::vector<std::uint8_t> payload = io::unframe_checkpoint(io::read_file_bytes(o.restart), kind, o.restart);
    io::ByteReader r(payload.data(), payload.size(), o.restart);
    if (r.get_string() != key)
      throw io::CheckpointError(o.restart + ": written by a run of other options than " + (out / "config.toml").string());
    st.read(r);
    sim.rigid_group().read_state(r);
    if (st.phase == Phase::measure) {
      make_binners();
      binner->read_state(r);
      for (auto& b : blocks) b.read_state(r);
      if (st.block_force.size() != blocks.size()) throw io::CheckpointError(o.restart + ": block count differs");
    }
    sim.read_state(r);
    r.expect_end();
    ++st.restarts;
  } else {
    st.last_gap = gap();
  }
  plane_shear::DumpFile dump(out / "dump.lammpstrj", st.dump_bytes);
  // steps of the measurement between frames of the dump (0: the final frame only)
  const std::uint64_t dump_steps =
      o.dump_every > 0 ? std::max<std::uint64_t>(1, static_cast<std::uint64_t>(o.dump_every / o.dt_used + 0.5)) : 0;
  // at --stop-at-step: the checkpoint, then the exit (checked between chunks of steps)
  const auto stop_here = [&] {
    if (sim.step_count() < o.stop_at_step) return false;
    if (!sim.is_set_up()) sim.setup();  // what the first step would do: a checkpoint before it is complete
    io::ByteWriter w;
    w.put_string(key);
    plane_shear::RunState copy = st;
    copy.wall_before += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    copy.dump_bytes = dump.sync();
    copy.write(w);
    sim.rigid_group().write_state(w);
    if (st.phase == Phase::measure) {
      binner->write_state(w);
      for (const auto& b : blocks) b.write_state(w);
    }
    sim.write_state(w);
    io::write_file_atomic(ckpt, io::frame_checkpoint(kind, w.bytes()));
    bar.finish(sim.time(), "stopped");
    std::fprintf(stderr, "plane_shear: stopped at step %llu: checkpoint %s (continue with --restart %s)\n",
                 static_cast<unsigned long long>(sim.step_count()), ckpt.c_str(), ckpt.c_str());
    return true;
  };
  const auto steps_for = [&](double strain) { return static_cast<std::uint64_t>(std::ceil(strain * gap() / (o.velocity * o.dt_used))); };

  if (st.phase == Phase::compress) {
    // compression: until the gap moves by less than 1e-3 d over 2000 steps (at most 2 s)
    bar.begin("compress", 0, n);
    while (sim.time() < 2.0) {
      if (stop_here()) return kStopped;
      sim.run(2000);
      bar.update(sim.step_count(), sim.time(), "gap " + detail::format_short(gap() / d) + " d");
      const real now = gap();
      if ((st.compressed = std::abs(now - st.last_gap) < 1e-3 * d)) break;
      st.last_gap = now;
    }
    bar.finish(sim.time());
    st.gap_compressed = gap();
    st.transient = steps_for(o.transient_strain);
    // the wall's velocity rises to V in 100 equal stages over the first --ramp-strain of the
    // transient (the steps of V t / gap at V): a wall started at V at once drives its grains into
    // the layer's grains faster than their contacts resolve
    st.ramp = std::min(st.transient, steps_for(o.ramp_strain));
    st.phase = Phase::shear;
  }
  if (st.phase == Phase::shear) {
    constexpr int kRampStages = 100;
    bar.begin("shear", st.transient, n);
    while (st.phase_steps < st.transient) {
      if (stop_here()) return kStopped;
      const std::uint64_t k = st.phase_steps;
      std::uint64_t m = std::min<std::uint64_t>(1000, st.transient - k);
      double v = o.velocity;
      if (k < st.ramp) {
        const auto stage = static_cast<int>(k * kRampStages / st.ramp);  // 0 .. kRampStages - 1
        v = o.velocity * (stage + 1) / kRampStages;
        const std::uint64_t stage_end = (static_cast<std::uint64_t>(stage) + 1) * st.ramp / kRampStages;
        m = std::max<std::uint64_t>(1, std::min(m, stage_end - k));
      }
      sim.rigid_group().set_velocity(Vec3(v, 0, 0));
      sim.run(m);
      st.phase_steps += m;
      bar.update(st.phase_steps, sim.time());
    }
    sim.rigid_group().set_velocity(Vec3(o.velocity, 0, 0));
    bar.finish(sim.time());
    st.measure = steps_for(o.measure_strain);
    st.every = std::max<std::uint64_t>(1, st.measure / static_cast<std::uint64_t>(o.samples));
    st.n_samples = (st.measure + st.every - 1) / st.every;
    st.top0 = cell.bottom_z + gap();
    st.block_force.assign(static_cast<std::size_t>(o.blocks), Vec3::Zero());
    make_binners();
    st.phase = Phase::measure;
  }
  bar.begin("measure", st.measure, n);
  while (st.done < st.measure) {
    if (stop_here()) return kStopped;
    const std::uint64_t m = std::min(st.every, st.measure - st.done);
    const std::size_t b = analysis::block_index(st.sample++, st.n_samples, blocks.size());
    std::uint64_t measured = st.done;  // steps of the measurement done, this one included
    const auto add = [&](const auto& s) {
      st.force += s.rigid_group().force(), st.block_force[b] += s.rigid_group().force();
      st.w_sum += s.rigid_group().velocity()[2], st.gap_sum += gap();
      if (dump_steps && ++measured % dump_steps == 0) dump.frame(s);
    };
    sim.run(m - 1, add);
    sim.record_contacts(true);
    sim.step();
    add(sim);
    const auto& p = sim.particles();
    const std::size_t nm = p.n_mobile();
    const auto x = std::span(p.x).first(nm), v = std::span(p.v).first(nm);
    const auto r = std::span(p.radius).first(nm), mass = std::span(p.mass).first(nm);
    binner->add_sample(x, v, r, mass, sim.contacts());
    blocks[b].add_sample(x, v, r, mass, sim.contacts());
    sim.record_contacts(false);
    st.done += m;
    bar.update(st.done, sim.time());
  }
  bar.finish(sim.time());
  st.phase = Phase::done;
  // the final frame, unless the --dump-every schedule has written this step already
  if (!(dump_steps && st.measure % dump_steps == 0)) dump.frame(sim);
  dump.close();
  const Vec3 force = st.force / static_cast<double>(st.measure);
  const std::vector<Vec3>& block_force = st.block_force;
  const bool compressed = st.compressed;
  const real gap_compressed = st.gap_compressed;
  const double gap_mean = st.gap_sum / static_cast<double>(st.measure), w_mean = st.w_sum / static_cast<double>(st.measure);

  const analysis::ProfileSnapshot prof = binner->snapshot();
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
  const double wall_s = st.wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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
  std::error_code ec;
  fs::remove(ckpt, ec);  // the run is finished: its checkpoint is not needed
  if (!o.quiet)
    std::fprintf(stderr, "plane_shear: mu = %.4f, phi = %.4f, I = %.4g in the bulk; results in %s\n",
                 prof.bulk_average(prof.mu, top, margin), prof.bulk_average(prof.phi, top, margin),
                 prof.bulk_average(prof.inertial, top, margin), out.c_str());
  // the plots come last: a failure there is reported and leaves the run's outputs as they are
  if (o.plots) plots::draw("plane_shear", out, "plot_plane_shear.py");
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
    if (o.restart.empty())  // a restart keeps the run file of the run it continues
      io::write_file_atomic(out / "config.toml",
                          cli::run_file(o, plane_shear::flags(),
                                        "# plane_shear (rheodem " + std::string(rheodem::version) +
                                            "): the options of the run in this directory, every one with its value.\n"
                                            "# plane_shear --config config.toml --out OTHER runs it again.\n"));
    return run(o, out);
  } catch (const SimulationFault& e) {
    std::fprintf(stderr, "\nplane_shear: run stopped: %s\n", e.what());
    return 3;
  } catch (const io::CheckpointError& e) {
    std::fprintf(stderr, "\nplane_shear: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\nplane_shear: error: %s\n", e.what());
    return 1;
  }
}
