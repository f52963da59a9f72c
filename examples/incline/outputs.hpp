#pragma once
// InclineRun::write_outputs: profiles.csv, summary.json, the time series, MSD, VACF, the frames.
#include "incline_run.hpp"

namespace incline {

template <class Sim>
int InclineRun<Sim>::write_outputs() const {
  const auto& g = o_.grains;
  const analysis::ProfileSnapshot prof = binner_.snapshot();
  const double z_surface = prof.free_surface();
  const double h = z_surface - st_.base.top_z;
  const double theta = setup::deg2rad(o_.protocol.theta_deg);
  const std::vector<double> p_hyd = flow::hydrostatic_pressure(prof, g.density, setup::standard_gravity, theta);
  std::vector<double> z_over_d(prof.size());
  for (std::size_t k = 0; k < prof.size(); ++k) z_over_d[k] = (prof.z[k] - st_.base.top_z) / g.diameter;
  {
    io::AtomicTextFile csv(out_ / "profiles.csv");
    csv << "# rheodem " << version << " incline profiles; z from the plate, base top at z_base = " << st_.base.top_z
        << " m; slab width " << prof.width << " m; " << prof.samples << " samples over " << o_.measure << " s\n";
    prof.write_csv(csv, {{"z_over_d_from_base", z_over_d}, {"P_hydrostatic_Pa", p_hyd}});
    csv.commit();
  }
  {
    io::AtomicTextFile b(out_ / "base.csv");
    b << "x_m,y_m,z_m,radius_m\n";
    for (const auto& [x, r] : st_.base.grains) b << x[0] << ',' << x[1] << ',' << x[2] << ',' << r << '\n';
    b.commit();
  }
  {
    io::AtomicTextFile ts(out_ / "timeseries.csv");
    ts << "t_s,phase,theta_deg,mean_vx_m_per_s,ke_per_grain_J,state\n";
    ts.precision(10);
    for (const auto& r : st_.timeseries)
      ts << r.t << ',' << phase_name(static_cast<Phase>(r.phase)) << ',' << r.theta << ',' << r.vx << ',' << r.ke << ','
         << setup::to_string(static_cast<setup::FlowState>(r.state)) << '\n';
    ts.commit();
  }
  const flow::BagnoldResult bagnold = flow::bagnold_of(prof, st_.base.top_z, h);
  const analysis::BagnoldFit& bag = bagnold.fit;
  const BulkValues whole = bulk_values(prof);
  const double phi_bulk = whole.phi, mu_bulk = whole.mu, i_bulk = whole.i, gd_bulk = whole.gammadot;
  const double dv2_bulk = whole.dvx2, v_surface = whole.v_surface;
  // the same numbers per block of the measurement; their scatter gives the error bars
  std::vector<BulkValues> blocks;
  std::vector<double> block_samples;
  for (const auto& b : block_binners_) {
    const analysis::ProfileSnapshot s = b.snapshot();
    blocks.push_back(bulk_values(s));
    block_samples.push_back(static_cast<double>(s.samples));
  }
  auto block_column = [&](double BulkValues::*m) {
    std::vector<double> v;
    for (const auto& b : blocks) v.push_back(b.*m);
    return v;
  };
  auto block_error = [&](double BulkValues::*m) { return analysis::block_estimate(block_column(m)).error; };
  std::vector<double> block_dv;  // sqrt(dvx2) per block
  for (const auto& b : blocks) block_dv.push_back(std::sqrt(b.dvx2));
  const double dv_error = analysis::block_estimate(block_dv).error;
  // Microscopic analysis: MSD along z and D_z, velocity autocorrelation of w, tau, Kubo, l_c
  const analysis::MsdResult msd = msd_.result();
  const analysis::CorrelationResult vacf = vacf_.result();
  const flow::Microscopic micro = flow::microscopic_of(msd, vacf);
  const analysis::ClusterLengthProfile lc = analysis::cluster_length(prof, z_surface, 2 * g.diameter);
  // the model's tau needs a measured l_c and shear rate (not available for an unfinished run)
  const double tau_predicted = std::isfinite(lc.ratio_of_averages) && lc.ratio_of_averages > 0 && gd_bulk > 0
                                   ? analysis::predicted_correlation_time(lc.ratio_of_averages, gd_bulk)
                                   : NAN;
  flow::write_microscopic_csvs(out_, msd, vacf, micro.dz_slabs, prof, lc, st_.base.top_z, g.diameter, corr_interval());
  const std::size_t nm = sim_.particles().n_mobile();
  const double wall = st_.wall_before + wall_now();
  const std::uint64_t steps = sim_.step_count() - st_.steps_before;  // this run's (not a parent's)
  const double mobile_steps = static_cast<double>(nm) * static_cast<double>(steps);
  io::AtomicTextFile js(out_ / "summary.json");
  io::JsonWriter w(js);
  w.begin_object();
  w.value("program", "rheodem incline").value("version", std::string(version));
  w.begin_object("parameters");
  w.value("theta_deg", o_.protocol.theta_deg).value("H_i_requested_d", o_.geometry.h_i_d);
  w.value("lx_d", o_.geometry.lx_d).value("ly_d", o_.geometry.ly_d).value("friction", o_.friction).value("contact", o_.contact);
  w.value("diameter_m", g.diameter).value("density_kg_per_m3", g.density).value("youngs_modulus_Pa", g.youngs_modulus);
  w.value("poisson_ratio", g.poisson_ratio).value("restitution", g.restitution).value("mu_s", g.mu_s).value("mu_r", g.mu_r);
  w.value("polydispersity", g.polydispersity).value("polydispersity_shape", g.gaussian ? "gaussian" : "uniform");
  w.value("base_size", o_.base_size);
  w.value("tilt_deg", o_.protocol.tilt_deg).value("tilt_duration_s", o_.protocol.tilt_duration);
  w.value("max_transient_s", o_.protocol.max_transient);
  w.value("measure_s", o_.measure).value("dt_s", o_.dt).value("seed", static_cast<long long>(o_.seed));
  w.value("sample_every_s", o_.sample_every).value("corr_every_s", o_.corr_every).value("bin_width_d", o_.bin_width_d).value("blocks", o_.blocks);
  w.value("threads", o_.threads);
  w.end_object();
  w.begin_object("system");
  w.value("mobile_grains", nm).value("base_grains", st_.base.grains.size());
  w.value("base_coverage", st_.base.coverage).value("base_top_m", st_.base.top_z);
  w.value("base_mean_gap_d", st_.base.mean_gap / g.diameter);
  w.value("H_i_settled_d", (st_.settled_top - st_.base.top_z) / g.diameter).value("settle_time_s", st_.settle_time);
  w.end_object();
  w.begin_object("protocol");
  w.value("state", setup::to_string(st_.state)).value("interrupted", st_.phase != Phase::done);
  w.value("tilt_end_s", st_.t_tilt_end).value("steady_since_s", st_.t_steady);
  w.value("measure_start_s", st_.t_measure_start).value("end_s", sim_.time()).value("restarts", st_.restarts);
  if (st_.parent.empty()) w.null("continued_from");
  else w.value("continued_from", st_.parent);
  w.end_object();
  w.begin_object("results");
  // each <key>_error is the standard error of the mean of the block values (results.blocks)
  w.value("H_d", h / g.diameter).value("H_d_error", block_error(&BulkValues::h) / g.diameter);
  w.value("phi_bulk", phi_bulk).value("phi_bulk_error", block_error(&BulkValues::phi));
  w.value("I_bulk", i_bulk).value("I_bulk_error", block_error(&BulkValues::i));
  w.value("mu_bulk", mu_bulk).value("mu_bulk_error", block_error(&BulkValues::mu)).value("tan_theta", std::tan(theta));
  w.value("gammadot_bulk_per_s", gd_bulk).value("gammadot_bulk_per_s_error", block_error(&BulkValues::gammadot));
  w.value("dvx2_bulk_m2_per_s2", dv2_bulk).value("dvx2_bulk_m2_per_s2_error", block_error(&BulkValues::dvx2));
  w.value("v_surface_m_per_s", v_surface).value("v_surface_m_per_s_error", block_error(&BulkValues::v_surface));
  w.value("profile_samples", prof.samples);
  {
    w.begin_object("blocks");
    w.value("count", blocks.size()).array("profile_samples", block_samples);
    std::vector<double> h_d = block_column(&BulkValues::h);
    for (auto& x : h_d) x /= g.diameter;
    w.array("H_d", h_d).array("phi_bulk", block_column(&BulkValues::phi)).array("I_bulk", block_column(&BulkValues::i));
    w.array("mu_bulk", block_column(&BulkValues::mu)).array("gammadot_bulk_per_s", block_column(&BulkValues::gammadot));
    w.array("dvx2_bulk_m2_per_s2", block_column(&BulkValues::dvx2));
    w.array("v_surface_m_per_s", block_column(&BulkValues::v_surface));
    w.array("dv_over_gammadot_d", block_column(&BulkValues::dv_over_gammadot_d));
    w.end_object();
  }
  flow::write_bagnold_json(w, bagnold, g.diameter);
  w.end_object();
  {
    const auto& a = st_.structure;
    const double n = std::max(1, a.frames);
    const double lay = a.layering_upper / n, cf = a.crystal_upper / n;
    const analysis::OrderedFlowRule rule;
    w.begin_object("structure");
    w.value("frames", static_cast<int>(a.frames));
    w.value("q6_mean", a.q6 / n).value("qbar6_mean", a.qbar6 / n).value("crystal_fraction", a.crystal / n);
    w.value("layering_above_5d", lay).value("crystal_fraction_above_5d", cf);
    w.value("ordered", a.frames > 0 && lay >= rule.min_layering && cf >= rule.min_crystal_fraction);
    // the keys keep their names; a layer thinner than about 11.5 d is judged on its thin-layer range
    analysis::OrderedFlowRule judged = rule;
    judged.z_top = h - 2.0 * g.diameter;  // heights from the base here
    const analysis::LayeringParams lp = analysis::detail::resolved(layering_params());
    const double from = analysis::judged_from(judged, g.diameter, lp.window + lp.window_step);
    w.value("thin_layer", from != rule.min_height * g.diameter).value("range_from_base_d", from / g.diameter);
    w.value("rule", "ordered if, from 5 d above the base to 2 d below the surface (a thinner layer: the 4.5 d below "
                    "that top), layering L >= 0.1 and crystal fraction >= 0.2");
    w.end_object();
  }
  w.begin_object("microscopic");
  w.value("samples", msd.samples).value("sample_every_s", corr_interval());
  const double lc_error = block_error(&BulkValues::dv_over_gammadot_d);
  w.value("lc_over_d", lc.ratio_of_averages).value("lc_over_d_error", lc_error);
  w.value("lc_over_d_average_of_slabs", lc.average_of_ratios);
  w.value("dv_over_gammadot_d", lc.ratio_of_averages).value("dv_over_gammadot_d_error", lc_error);
  w.value("dv_bulk_m_per_s", std::sqrt(dv2_bulk)).value("dv_bulk_m_per_s_error", dv_error);
  flow::write_microscopic_json(w, micro);
  w.value("tau_predicted_0.26_d_over_lc_gammadot_s", tau_predicted);
  w.end_object();
  w.begin_object("performance");
  w.value("steps", static_cast<long long>(steps)).value("wall_time_s", wall);
  w.value("mobile_particle_steps_per_s", mobile_steps / std::max(1e-9, wall));
  w.value("neighbor_rebuilds", static_cast<long long>(sim_.rebuild_count()));
  w.end_object();
  w.end_object();
  js.commit();  // last: a summary describes the outputs beside it
  std::fprintf(stderr,
               "%s: H = %.2f d, phi = %.4f, I = %.4f, mu = %.4f (tan theta = %.4f), Bagnold A = %.4g +- %.2g (rel. residual %.3f)\n",
               setup::to_string(st_.state).c_str(), h / g.diameter, phi_bulk, i_bulk, mu_bulk, std::tan(theta), bag.a,
               bag.a_error, bag.relative_residual);
  return 0;
}

}  // namespace incline
