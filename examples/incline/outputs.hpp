#pragma once
// InclineRun::write_outputs: profiles.csv, summary.json, the time series, MSD, VACF, the frames.
#include "incline_run.hpp"

namespace incline {

// The columns of the profiles.csv last written in this process, at full precision (the file has
// 10 digits): for in-process callers, as g_last_error (the Python module returns them as arrays).
inline analysis::ProfileSnapshot::Columns g_last_profiles;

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
    analysis::ProfileSnapshot::Columns columns = prof.columns({{"z_over_d_from_base", z_over_d}, {"P_hydrostatic_Pa", p_hyd}});
    analysis::ProfileSnapshot::write_columns_csv(csv, columns);
    csv.commit();
    g_last_profiles = std::move(columns);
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
  std::vector<std::size_t> block_samples;  // profile samples per block
  for (const auto& b : block_binners_) {
    const analysis::ProfileSnapshot s = b.snapshot();
    blocks.push_back(bulk_values(s));
    block_samples.push_back(s.samples);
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
  using json_output::Json, json_output::number, json_output::number_if, json_output::numbers;
  // how far the protocol got: a quantity of a phase not reached is null
  const auto passed = [&](Phase p) { return static_cast<int>(st_.phase) > static_cast<int>(p); };
  Json j;
  j["schema_version"] = json_output::kSummarySchemaVersion;
  j["program"] = "rheodem incline";
  j["version"] = std::string(version);
  Json par;
  par["theta_deg"] = o_.protocol.theta_deg;
  par["H_i_requested_d"] = o_.geometry.h_i_d;
  par["lx_d"] = o_.geometry.lx_d;
  par["ly_d"] = o_.geometry.ly_d;
  par["friction"] = o_.friction;
  par["contact"] = o_.contact;
  par["diameter_m"] = g.diameter;
  par["density_kg_per_m3"] = g.density;
  par["youngs_modulus_Pa"] = g.youngs_modulus;
  par["poisson_ratio"] = g.poisson_ratio;
  par["restitution"] = g.restitution;
  par["mu_s"] = g.mu_s;
  par["mu_r"] = g.mu_r;
  par["polydispersity"] = g.polydispersity;
  par["polydispersity_shape"] = g.gaussian ? "gaussian" : "uniform";
  par["base_size"] = o_.base_size;
  par["tilt_deg"] = o_.protocol.tilt_deg;
  par["tilt_duration_s"] = o_.protocol.tilt_duration;
  par["max_transient_s"] = o_.protocol.max_transient;
  par["measure_s"] = o_.measure;
  par["dt_s"] = o_.dt;
  par["max_overlap_fraction"] = o_.max_overlap;
  par["seed"] = static_cast<long long>(o_.seed);
  par["sample_every_s"] = o_.sample_every;
  par["corr_every_s"] = o_.corr_every;
  par["bin_width_d"] = o_.bin_width_d;
  par["blocks"] = o_.blocks;
  par["threads"] = o_.threads;
  j["parameters"] = std::move(par);
  Json sys;
  sys["mobile_grains"] = nm;
  sys["base_grains"] = st_.base.grains.size();
  sys["base_coverage"] = number(st_.base.coverage);
  sys["base_top_m"] = number(st_.base.top_z);
  sys["base_mean_gap_d"] = number(st_.base.mean_gap / g.diameter);
  sys["H_i_settled_d"] = number_if(passed(Phase::settle), (st_.settled_top - st_.base.top_z) / g.diameter);
  sys["settle_time_s"] = number_if(passed(Phase::settle), st_.settle_time);
  j["system"] = std::move(sys);
  Json pro;
  pro["state"] = setup::to_string(st_.state);
  pro["interrupted"] = st_.phase != Phase::done;
  pro["fault"] = fault_.empty() ? Json(nullptr) : Json(fault_);
  pro["tilt_end_s"] = number_if(passed(Phase::tilt), st_.t_tilt_end);
  pro["steady_since_s"] = number_if(passed(Phase::transient) && st_.t_steady >= 0, st_.t_steady);  // null: never steady
  pro["measure_start_s"] = number_if(passed(Phase::transient), st_.t_measure_start);
  pro["end_s"] = sim_.time();
  pro["restarts"] = st_.restarts;
  pro["continued_from"] = st_.parent.empty() ? Json(nullptr) : Json(st_.parent);
  j["protocol"] = std::move(pro);
  Json res;
  // each <key>_error is the standard error of the mean of the block values (results.blocks)
  res["H_d"] = number(h / g.diameter);
  res["H_d_error"] = number(block_error(&BulkValues::h) / g.diameter);
  res["phi_bulk"] = number(phi_bulk);
  res["phi_bulk_error"] = number(block_error(&BulkValues::phi));
  res["I_bulk"] = number(i_bulk);
  res["I_bulk_error"] = number(block_error(&BulkValues::i));
  res["mu_bulk"] = number(mu_bulk);
  res["mu_bulk_error"] = number(block_error(&BulkValues::mu));
  res["tan_theta"] = std::tan(theta);
  res["gammadot_bulk_per_s"] = number(gd_bulk);
  res["gammadot_bulk_per_s_error"] = number(block_error(&BulkValues::gammadot));
  res["dvx2_bulk_m2_per_s2"] = number(dv2_bulk);
  res["dvx2_bulk_m2_per_s2_error"] = number(block_error(&BulkValues::dvx2));
  res["v_surface_m_per_s"] = number(v_surface);
  res["v_surface_m_per_s_error"] = number(block_error(&BulkValues::v_surface));
  res["profile_samples"] = prof.samples;
  {
    Json bl;
    bl["count"] = blocks.size();
    bl["profile_samples"] = block_samples;
    std::vector<double> h_d = block_column(&BulkValues::h);
    for (auto& x : h_d) x /= g.diameter;
    bl["H_d"] = numbers(h_d);
    bl["phi_bulk"] = numbers(block_column(&BulkValues::phi));
    bl["I_bulk"] = numbers(block_column(&BulkValues::i));
    bl["mu_bulk"] = numbers(block_column(&BulkValues::mu));
    bl["gammadot_bulk_per_s"] = numbers(block_column(&BulkValues::gammadot));
    bl["dvx2_bulk_m2_per_s2"] = numbers(block_column(&BulkValues::dvx2));
    bl["v_surface_m_per_s"] = numbers(block_column(&BulkValues::v_surface));
    bl["dv_over_gammadot_d"] = numbers(block_column(&BulkValues::dv_over_gammadot_d));
    res["blocks"] = std::move(bl);
  }
  res["bagnold"] = flow::bagnold_json(bagnold, g.diameter);
  j["results"] = std::move(res);
  {
    const auto& a = st_.structure;
    const bool any = a.frames > 0;  // without a frame analysed the structure is unknown: null
    const double n = std::max(1, a.frames);
    const double lay = a.layering_upper / n, cf = a.crystal_upper / n;
    const analysis::OrderedFlowRule rule;
    Json s;
    s["frames"] = static_cast<int>(a.frames);
    s["q6_mean"] = number_if(any, a.q6 / n);
    s["qbar6_mean"] = number_if(any, a.qbar6 / n);
    s["crystal_fraction"] = number_if(any, a.crystal / n);
    s["layering_above_5d"] = number_if(any, lay);
    s["crystal_fraction_above_5d"] = number_if(any, cf);
    s["ordered"] = any ? Json(lay >= rule.min_layering && cf >= rule.min_crystal_fraction) : Json(nullptr);
    // the keys keep their names; a layer thinner than about 11.5 d is judged on its thin-layer range
    analysis::OrderedFlowRule judged = rule;
    judged.z_top = h - 2.0 * g.diameter;  // heights from the base here
    const analysis::LayeringParams lp = analysis::detail::resolved(layering_params());
    const double from = analysis::judged_from(judged, g.diameter, lp.window + lp.window_step);
    s["thin_layer"] = std::isfinite(from) ? Json(from != rule.min_height * g.diameter) : Json(nullptr);
    s["range_from_base_d"] = number(from / g.diameter);
    s["rule"] = "ordered if, from 5 d above the base to 2 d below the surface (a thinner layer: the 4.5 d below "
                "that top), layering L >= 0.1 and crystal fraction >= 0.2";
    j["structure"] = std::move(s);
  }
  Json mic;
  mic["samples"] = msd.samples;
  mic["sample_every_s"] = corr_interval();
  const double lc_error = block_error(&BulkValues::dv_over_gammadot_d);
  mic["lc_over_d"] = number(lc.ratio_of_averages);
  mic["lc_over_d_error"] = number(lc_error);
  mic["lc_over_d_average_of_slabs"] = number(lc.average_of_ratios);
  mic["dv_over_gammadot_d"] = number(lc.ratio_of_averages);
  mic["dv_over_gammadot_d_error"] = number(lc_error);
  mic["dv_bulk_m_per_s"] = number(std::sqrt(dv2_bulk));
  mic["dv_bulk_m_per_s_error"] = number(dv_error);
  flow::add_microscopic_json(mic, micro);
  mic["tau_predicted_0.26_d_over_lc_gammadot_s"] = number(tau_predicted);
  j["microscopic"] = std::move(mic);
  Json perf;
  perf["steps"] = steps;
  perf["wall_time_s"] = wall;
  perf["mobile_particle_steps_per_s"] = mobile_steps / std::max(1e-9, wall);
  perf["neighbor_rebuilds"] = sim_.rebuild_count();
  j["performance"] = std::move(perf);
  io::AtomicTextFile js(out_ / "summary.json");
  js << json_output::text(j);
  js.commit();  // last: a summary describes the outputs beside it
  if (!fault_.empty()) return 0;  // after a fault the fault's message stays the last word on stderr
  std::fprintf(stderr,
               "%s: H = %.2f d, phi = %.4f, I = %.4f, mu = %.4f (tan theta = %.4f), Bagnold A = %.4g +- %.2g (rel. residual %.3f)\n",
               setup::to_string(st_.state).c_str(), h / g.diameter, phi_bulk, i_bulk, mu_bulk, std::tan(theta), bag.a,
               bag.a_error, bag.relative_residual);
  return 0;
}

}  // namespace incline
