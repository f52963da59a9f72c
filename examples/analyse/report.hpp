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
#include "rheodem/io/json.hpp"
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
      p.vx[k] = p.vy[k] = p.vz[k] = p.dvx2[k] = p.dvx2_local[k] = p.dvz2[k] = p.gammadot[k] = NAN;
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
  std::vector<double> block_samples;
  for (const auto& b : acc.blocks(static_cast<std::size_t>(o.blocks))) {
    const an::ProfileSnapshot s = honest(b.snapshot(), l);
    blocks.push_back(flow::bulk_values(s));
    block_samples.push_back(static_cast<double>(s.samples));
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

  AtomicTextFile js(out / "summary.json");
  rheodem::io::JsonWriter w(js);
  w.begin_object();
  w.value("program", "rheodem analyse").value("version", std::string(rheodem::version));
  w.begin_object("parameters");
  w.value("theta_deg", o.theta_deg).value("diameter_m", d).value("diameter_from", o.diameter ? "--diameter" : "the dump's radii");
  if (o.density) w.value("density_kg_per_m3", *o.density);
  else w.value("density_kg_per_m3", NAN).value("masses_from", "the dump's mass column");
  if (o.glued_type) w.value("glued_type", static_cast<long long>(*o.glued_type));
  w.value("bin_width_d", o.bin_width_d).value("blocks", o.blocks);
  if (o.dt) w.value("dt_s", *o.dt);
  w.end_object();
  w.begin_object("input");
  w.begin_array("files");
  for (const auto& f : in.files) w.value("", f);
  w.end_array();
  w.begin_array("columns");
  for (const auto& c : in.columns) w.value("", c);
  w.end_array();
  w.value("frames", in.frames).value("repeated_frames_skipped", in.repeats).value("atoms_first_frame", in.atoms);
  w.begin_array("cut_off_frames_skipped");
  for (const auto& c : in.cut_off) w.value("", c);
  w.end_array();
  w.value("first_timestep", static_cast<long long>(in.first_step)).value("last_timestep", static_cast<long long>(in.last_step));
  w.value("first_time_s", acc.times().empty() ? NAN : acc.times().front());
  w.value("last_time_s", acc.times().empty() ? NAN : acc.times().back());
  w.value("contacts", stress).value("contact_frames", prof.contact_samples);
  w.begin_array("contact_files");
  for (const auto& f : in.contact_files) w.value("", f);
  w.end_array();
  w.value("contact_frames_skipped", in.contact_frames_unused);
  w.end_object();
  w.begin_object("system");
  w.value("mobile_grains", acc.mobile()).value("base_grains", acc.glued());
  w.value("base_top_m", acc.z_base()).value("base_from", acc.base_source());
  w.value("lx_d", acc.lx() / d).value("ly_d", acc.ly() / d);
  w.end_object();
  w.begin_object("results");
  w.value("H_d", h / d).value("H_d_error", block_error(&flow::BulkValues::h) / d);
  w.value("phi_bulk", whole.phi).value("phi_bulk_error", block_error(&flow::BulkValues::phi));
  if (stress) {
    w.value("I_bulk", whole.i).value("I_bulk_error", block_error(&flow::BulkValues::i));
    w.value("I_bulk_hydrostatic", i_hyd_bulk);
    w.value("mu_bulk", whole.mu).value("mu_bulk_error", block_error(&flow::BulkValues::mu));
  } else {
    w.value("I_bulk", NAN).value("I_bulk_reason", no_stress);
    w.value("I_bulk_hydrostatic", i_hyd_bulk);
    w.value("mu_bulk", NAN).value("mu_bulk_reason", no_stress);
  }
  w.value("tan_theta", std::tan(theta));
  w.value("gammadot_bulk_per_s", whole.gammadot).value("gammadot_bulk_per_s_error", block_error(&flow::BulkValues::gammadot));
  w.value("dvx2_bulk_m2_per_s2", whole.dvx2).value("dvx2_bulk_m2_per_s2_error", block_error(&flow::BulkValues::dvx2));
  w.value("v_surface_m_per_s", whole.v_surface).value("v_surface_m_per_s_error", block_error(&flow::BulkValues::v_surface));
  w.value("profile_samples", prof.samples);
  w.begin_object("blocks");
  w.value("count", blocks.size()).array("profile_samples", block_samples);
  std::vector<double> h_d = block_column(&flow::BulkValues::h);
  for (auto& x : h_d) x /= d;
  w.array("H_d", h_d).array("phi_bulk", block_column(&flow::BulkValues::phi));
  if (stress) w.array("I_bulk", block_column(&flow::BulkValues::i)).array("mu_bulk", block_column(&flow::BulkValues::mu));
  w.array("gammadot_bulk_per_s", block_column(&flow::BulkValues::gammadot));
  w.array("dvx2_bulk_m2_per_s2", block_column(&flow::BulkValues::dvx2));
  w.array("v_surface_m_per_s", block_column(&flow::BulkValues::v_surface));
  w.array("dv_over_gammadot_d", block_column(&flow::BulkValues::dv_over_gammadot_d));
  w.end_object();
  if (l.velocity) flow::write_bagnold_json(w, bagnold, d);
  else w.begin_object("bagnold").value("ok", false).value("error", "no velocity columns").end_object();
  w.end_object();
  w.begin_object("microscopic");
  w.value("samples", msd.samples).value("sample_every_s", acc.interval());
  std::vector<double> block_dv;
  for (const auto& b : blocks) block_dv.push_back(std::sqrt(b.dvx2));
  const double lc_error = block_error(&flow::BulkValues::dv_over_gammadot_d);
  w.value("lc_over_d", lc.ratio_of_averages).value("lc_over_d_error", lc_error);
  w.value("lc_over_d_average_of_slabs", lc.average_of_ratios);
  w.value("dv_over_gammadot_d", lc.ratio_of_averages).value("dv_over_gammadot_d_error", lc_error);
  w.value("dv_bulk_m_per_s", std::sqrt(whole.dvx2)).value("dv_bulk_m_per_s_error", blocks.empty() ? NAN : an::block_estimate(block_dv).error);
  flow::write_microscopic_json(w, micro);
  const double tau_predicted = std::isfinite(lc.ratio_of_averages) && lc.ratio_of_averages > 0 && whole.gammadot > 0
                                   ? an::predicted_correlation_time(lc.ratio_of_averages, whole.gammadot)
                                   : NAN;
  w.value("tau_predicted_0.26_d_over_lc_gammadot_s", tau_predicted);
  w.end_object();
  w.begin_object("unavailable");
  for (const auto& [key, why] : missing) w.value(key, why);
  w.end_object();
  w.end_object();
  js.commit();  // last: a summary describes the outputs beside it
  return missing;
}

}  // namespace analyse
