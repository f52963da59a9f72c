#pragma once
// The outputs of rheodem-analyse: profiles.csv, msd.csv, vacf.csv, slabs_microscopic.csv and
// summary.json, with the incline's keys where they apply. A quantity the input cannot give is
// NaN in the CSVs, null in the summary, and named with its reason under "unavailable".
#include <cmath>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "../common/flow_outputs.hpp"
#include "accumulate.hpp"
#include "rheodem/analysis/block_average.hpp"
#include "rheodem/analysis/scaling_model.hpp"
#include "rheodem/core/config.hpp"
#include "rheodem/setup/protocol.hpp"

namespace analyse {

namespace fs = std::filesystem;

// What was read, for the summary.
struct InputInfo {
  std::vector<std::string> files;
  std::vector<std::string> columns;  // of the first frame
  std::vector<std::string> contact_files;
  std::vector<std::string> cut_off;  // frames skipped as cut off by the end of their file (file, frame, line)
  std::size_t frames = 0, repeats = 0, atoms = 0, contact_frames_unused = 0;
  std::uint64_t first_step = 0, last_step = 0;
};

// Quantities not computed, with the reason: (summary key, why).
using Unavailable = std::vector<std::pair<std::string, std::string>>;

inline const char* kNoContacts =
    "no contact forces in the input: the stress is the kinetic part alone (a few percent of the total in a dense flow), so "
    "P, mu and the stress-based I are not computed; I_bulk_hydrostatic uses P from the weight of the grains above";

// The profile with what the input cannot give set to NaN: the total stress (and so P, mu, I)
// of samples without contacts, every velocity column without velocities.
inline rheodem::analysis::ProfileSnapshot honest(rheodem::analysis::ProfileSnapshot p, const Layout& l) {
  const rheodem::Mat3 nan = rheodem::Mat3::Constant(NAN);
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p.contact_samples == 0) {  // the binned stress would be the kinetic part alone
      p.sigma[k] = nan;
      p.pressure[k] = p.mu[k] = p.inertial[k] = NAN;
    }
    if (!l.velocity) {
      p.vx[k] = p.vy[k] = p.vz[k] = p.dvx2[k] = p.dvx2_local[k] = p.dvy2[k] = p.dvz2[k] = p.gammadot[k] = NAN;
      p.sigma_kinetic[k] = nan;
      p.sigma[k] = nan;
      p.pressure[k] = p.mu[k] = p.inertial[k] = NAN;
    }
  }
  return p;
}

inline Unavailable write_outputs(const fs::path& out, const Options& o, const Accumulator& acc, const Layout& l,
                                 const InputInfo& in) {
  namespace an = rheodem::analysis;
  using rheodem::io::AtomicTextFile;
  Unavailable missing;
  const double d = acc.d(), theta = rheodem::setup::deg2rad(o.theta_deg), g = rheodem::setup::standard_gravity;
  const an::ProfileSnapshot prof = honest(acc.binner().snapshot(), l);
  const bool stress = prof.contact_samples > 0 && l.velocity;
  const double z_surface = prof.free_surface();
  const double h = z_surface - acc.z_base();
  // grain density for the hydrostatic pressure: --density, else the masses' own
  const double rho = o.density ? *o.density : prof.bulk_average(prof.rho_p, z_surface);
  const std::vector<double> p_hyd = flow::hydrostatic_pressure(prof, rho, g, theta);
  std::vector<double> i_hyd(prof.size(), NAN), z_over_d(prof.size());
  for (std::size_t k = 0; k < prof.size(); ++k) {
    z_over_d[k] = (prof.z[k] - acc.z_base()) / d;
    if (p_hyd[k] > 0 && std::isfinite(prof.gammadot[k]) && std::isfinite(prof.rho_p[k]))
      i_hyd[k] = std::abs(prof.gammadot[k]) * d * std::sqrt(prof.rho_p[k] / p_hyd[k]);
  }
  {
    AtomicTextFile csv(out / "profiles.csv");
    csv << "# rheodem " << rheodem::version << " analyse profiles of " << in.frames << " dump frames; z as in the dump, base at z_base = "
        << acc.z_base() << " m; slab width " << prof.width << " m; "
        << (stress ? std::to_string(prof.contact_samples) + " frames with contacts\n"
                   : std::string("no contact data: total stress, P, mu, I are NaN\n"));
    prof.write_csv(csv, {{"z_over_d_from_base", z_over_d}, {"P_hydrostatic_Pa", p_hyd}, {"I_hydrostatic", i_hyd}});
    csv.commit();
  }
  const flow::BulkValues whole = flow::bulk_values(prof);
  const double i_hyd_bulk = prof.bulk_average(i_hyd, z_surface);
  const flow::BagnoldResult bagnold = l.velocity ? flow::bagnold_of(prof, acc.z_base(), h) : flow::BagnoldResult{};
  // block values: the same numbers per run of frames
  std::vector<flow::BulkValues> blocks;
  std::vector<std::size_t> block_samples;  // profile samples per block
  for (const auto& b : acc.blocks(static_cast<std::size_t>(o.blocks))) {
    const an::ProfileSnapshot s = honest(b.snapshot(), l);
    blocks.push_back(flow::bulk_values(s));
    block_samples.push_back(s.samples);
  }
  auto block_column = [&](double flow::BulkValues::*m) {
    std::vector<double> v;
    for (const auto& b : blocks) v.push_back(b.*m);
    return v;
  };
  auto block_error = [&](double flow::BulkValues::*m) { return blocks.empty() ? NAN : an::block_estimate(block_column(m)).error; };
  if (blocks.empty())
    missing.push_back({"results.*_error", std::to_string(in.frames) + " frame(s), fewer than the " + std::to_string(o.blocks) +
                                              " blocks (--blocks) the error bars need"});
  // microscopic
  const an::ClusterLengthProfile lc = an::cluster_length(prof, z_surface, 2 * d);
  flow::Microscopic micro;
  an::MsdResult msd;
  an::CorrelationResult vacf;
  if (acc.have_micro()) {
    msd = acc.msd();
    vacf = acc.vacf();
    micro = flow::microscopic_of(msd, vacf);
    if (!micro.have)
      missing.push_back({"microscopic.D_z_msd_m2_per_s", std::to_string(msd.samples) + " evenly spaced frames, at least " +
                                                             std::to_string(flow::kMinMicroSamples) + " needed for a lag to fit"});
    else if (!micro.dz.diffusive)
      missing.push_back({"microscopic.D_z_msd_m2_per_s", "the MSD is not diffusive over the frames' span: " + micro.dz.reason});
    if (!l.velocity)
      missing.push_back({"microscopic.tau_exp_s", "no velocities (vx vy vz): no w autocorrelation, tau or Kubo D_z"});
    else if (micro.have && !std::isfinite(micro.kubo.exponential.tau.value))
      missing.push_back({"microscopic.tau_exp_s", "the w autocorrelation of " + std::to_string(vacf.samples) +
                                                      " frames gives no exponential fit (too few lags or too short a span)"});
  } else {
    missing.push_back({"microscopic.D_z_msd_m2_per_s", acc.micro_reason()});
  }
  flow::write_microscopic_csvs(out, msd, vacf, micro.dz_slabs, prof, lc, acc.z_base(), d, acc.interval());
  if (!l.velocity) {
    missing.push_back({"results.v_surface_m_per_s", "no velocity columns (vx vy vz): no velocity profile, shear rate, "
                                                    "Bagnold fit or I"});
  }
  if (prof.samples > 0 && std::isfinite(h) && !std::isfinite(whole.phi))
    missing.push_back({"results.phi_bulk", "the layer (H = " + rheodem::detail::format_short(h / d) +
                                               " d) is too thin for bulk averages 2 d from the base and 2 d below the surface"});
  const std::string no_stress = !l.velocity ? std::string("no velocities: no kinetic stress or shear rate")
                                : o.contacts.empty() ? std::string(kNoContacts)
                                                     : "the pair dumps have no frame at the atom frames' timesteps: no contact stress";
  if (!stress) {
    missing.push_back({"results.mu_bulk", no_stress});
    missing.push_back({"results.I_bulk", no_stress});
  }

  using json_output::Json, json_output::number, json_output::number_if, json_output::numbers;
  Json j;
  j["schema_version"] = json_output::kSummarySchemaVersion;
  j["program"] = "rheodem analyse";
  j["version"] = std::string(rheodem::version);
  Json par;
  par["theta_deg"] = o.theta_deg;
  par["diameter_m"] = d;
  par["diameter_from"] = o.diameter ? "--diameter" : "the dump's radii";
  par["density_kg_per_m3"] = o.density ? Json(*o.density) : Json(nullptr);  // null: the masses' own
  par["masses_from"] = o.density ? "--density" : "the dump's mass column";
  par["glued_type"] = o.glued_type ? Json(static_cast<long long>(*o.glued_type)) : Json(nullptr);
  par["bin_width_d"] = o.bin_width_d;
  par["blocks"] = o.blocks;
  par["dt_s"] = o.dt ? Json(*o.dt) : Json(nullptr);
  j["parameters"] = std::move(par);
  Json inp;
  inp["files"] = json_output::strings(in.files);
  inp["columns"] = json_output::strings(in.columns);
  inp["frames"] = in.frames;
  inp["repeated_frames_skipped"] = in.repeats;
  inp["cut_off_frames_skipped"] = json_output::strings(in.cut_off);
  inp["atoms_first_frame"] = in.atoms;
  inp["first_timestep"] = in.first_step;
  inp["last_timestep"] = in.last_step;
  inp["first_time_s"] = number_if(!acc.times().empty(), acc.times().empty() ? NAN : acc.times().front());
  inp["last_time_s"] = number_if(!acc.times().empty(), acc.times().empty() ? NAN : acc.times().back());
  inp["contacts"] = stress;
  inp["contact_frames"] = prof.contact_samples;
  inp["contact_files"] = json_output::strings(in.contact_files);
  inp["contact_frames_skipped"] = in.contact_frames_unused;
  j["input"] = std::move(inp);
  Json sys;
  sys["mobile_grains"] = acc.mobile();
  sys["base_grains"] = acc.glued();
  sys["base_top_m"] = number(acc.z_base());
  sys["base_from"] = acc.base_source();
  sys["lx_d"] = number(acc.lx() / d);
  sys["ly_d"] = number(acc.ly() / d);
  j["system"] = std::move(sys);
  Json res;
  res["H_d"] = number(h / d);
  res["H_d_error"] = number(block_error(&flow::BulkValues::h) / d);
  res["phi_bulk"] = number(whole.phi);
  res["phi_bulk_error"] = number(block_error(&flow::BulkValues::phi));
  // without the contact stress, mu and the stress-based I are null with their reason
  res["I_bulk"] = number_if(stress, whole.i);
  res["I_bulk_error"] = number_if(stress, block_error(&flow::BulkValues::i));
  if (!stress) res["I_bulk_reason"] = no_stress;
  res["I_bulk_hydrostatic"] = number(i_hyd_bulk);
  res["mu_bulk"] = number_if(stress, whole.mu);
  res["mu_bulk_error"] = number_if(stress, block_error(&flow::BulkValues::mu));
  if (!stress) res["mu_bulk_reason"] = no_stress;
  res["tan_theta"] = std::tan(theta);
  res["gammadot_bulk_per_s"] = number(whole.gammadot);
  res["gammadot_bulk_per_s_error"] = number(block_error(&flow::BulkValues::gammadot));
  res["dvx2_bulk_m2_per_s2"] = number(whole.dvx2);
  res["dvx2_bulk_m2_per_s2_error"] = number(block_error(&flow::BulkValues::dvx2));
  res["v_surface_m_per_s"] = number(whole.v_surface);
  res["v_surface_m_per_s_error"] = number(block_error(&flow::BulkValues::v_surface));
  res["profile_samples"] = prof.samples;
  Json bl;
  bl["count"] = blocks.size();
  bl["profile_samples"] = block_samples;
  std::vector<double> h_d = block_column(&flow::BulkValues::h);
  for (auto& x : h_d) x /= d;
  bl["H_d"] = numbers(h_d);
  bl["phi_bulk"] = numbers(block_column(&flow::BulkValues::phi));
  bl["I_bulk"] = numbers(block_column(&flow::BulkValues::i));  // (all null without the contact stress)
  bl["mu_bulk"] = numbers(block_column(&flow::BulkValues::mu));
  bl["gammadot_bulk_per_s"] = numbers(block_column(&flow::BulkValues::gammadot));
  bl["dvx2_bulk_m2_per_s2"] = numbers(block_column(&flow::BulkValues::dvx2));
  bl["v_surface_m_per_s"] = numbers(block_column(&flow::BulkValues::v_surface));
  bl["dv_over_gammadot_d"] = numbers(block_column(&flow::BulkValues::dv_over_gammadot_d));
  res["blocks"] = std::move(bl);
  flow::BagnoldResult no_velocity;
  no_velocity.error = "no velocity columns";
  res["bagnold"] = flow::bagnold_json(l.velocity ? bagnold : no_velocity, d);
  j["results"] = std::move(res);
  Json mic;
  mic["samples"] = msd.samples;
  mic["sample_every_s"] = number_if(acc.have_micro(), acc.interval());  // null: no correlations
  std::vector<double> block_dv;
  for (const auto& b : blocks) block_dv.push_back(std::sqrt(b.dvx2));
  const double lc_error = block_error(&flow::BulkValues::dv_over_gammadot_d);
  mic["lc_over_d"] = number(lc.ratio_of_averages);
  mic["lc_over_d_error"] = number(lc_error);
  mic["lc_over_d_average_of_slabs"] = number(lc.average_of_ratios);
  mic["dv_over_gammadot_d"] = number(lc.ratio_of_averages);
  mic["dv_over_gammadot_d_error"] = number(lc_error);
  mic["dv_bulk_m_per_s"] = number(std::sqrt(whole.dvx2));
  mic["dv_bulk_m_per_s_error"] = number(blocks.empty() ? NAN : an::block_estimate(block_dv).error);
  flow::add_microscopic_json(mic, micro);
  const double tau_predicted = std::isfinite(lc.ratio_of_averages) && lc.ratio_of_averages > 0 && whole.gammadot > 0
                                   ? an::predicted_correlation_time(lc.ratio_of_averages, whole.gammadot)
                                   : NAN;
  mic["tau_predicted_0.26_d_over_lc_gammadot_s"] = number(tau_predicted);
  j["microscopic"] = std::move(mic);
  Json un = Json::object();
  for (const auto& [key, why] : missing) un[key] = why;
  j["unavailable"] = std::move(un);
  AtomicTextFile js(out / "summary.json");
  js << json_output::text(j);
  js.commit();  // last: a summary describes the outputs beside it
  return missing;
}

}  // namespace analyse
