#pragma once
// Outputs shared by the programs that measure a flow down an incline (incline, rheodem-analyse):
// the bulk numbers of a profile, the hydrostatic pressure of its phi profile, and the
// microscopic CSVs (msd.csv, vacf.csv, slabs_microscopic.csv). One code, so the two programs
// write the same files from the same data.
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "rheodem/analysis/bagnold.hpp"
#include "rheodem/analysis/cluster_length.hpp"
#include "rheodem/analysis/correlator.hpp"
#include "rheodem/analysis/kubo.hpp"
#include "rheodem/analysis/msd.hpp"
#include "rheodem/analysis/profile_binning.hpp"
#include "rheodem/io/atomic_file.hpp"
#include "rheodem/setup/protocol.hpp"
#include "json_output.hpp"

namespace flow {

// The bulk numbers of one profile accumulation (the whole measurement or one block): the thickness
// averages between 2 d above the base and 2 d below the profile's own free surface.
struct BulkValues {
  double h = NAN, phi = NAN, i = NAN, mu = NAN, gammadot = NAN, dvx2 = NAN, v_surface = NAN, dv_over_gammadot_d = NAN;
};
inline BulkValues bulk_values(const rheodem::analysis::ProfileSnapshot& prof) {
  BulkValues b;
  if (prof.samples == 0) return b;
  const double z_surface = prof.free_surface();
  b.h = z_surface - prof.z_base;
  b.phi = prof.bulk_average(prof.phi, z_surface);
  b.mu = prof.bulk_average(prof.mu, z_surface);
  b.i = prof.bulk_average(prof.inertial, z_surface);
  b.gammadot = prof.bulk_average(prof.gammadot, z_surface);
  b.dvx2 = prof.bulk_average(prof.dvx2, z_surface);
  for (std::size_t k = 0; k < prof.size(); ++k)
    if (prof.z[k] <= z_surface && std::isfinite(prof.vx[k])) b.v_surface = prof.vx[k];
  b.dv_over_gammadot_d = rheodem::analysis::cluster_length(prof, z_surface, 2 * prof.d).ratio_of_averages;
  return b;
}

// Hydrostatic pressure from the measured phi profile: the weight per area of the grains above
// each slab centre, P = rho_p g cos(theta) integral_z^top phi dz' (Pa).
inline std::vector<double> hydrostatic_pressure(const rheodem::analysis::ProfileSnapshot& prof, double density,
                                                double gravity, double theta_rad) {
  std::vector<double> p_hyd(prof.size(), 0.0);
  double above = 0;
  for (std::size_t k = prof.size(); k-- > 0;) {
    const double ph = std::isfinite(prof.phi[k]) ? prof.phi[k] : 0.0;
    p_hyd[k] = (above + 0.5 * ph * prof.width) * density * gravity * std::cos(theta_rad);
    above += ph * prof.width;
  }
  return p_hyd;
}

// The Bagnold fit over the flowing layer of thickness h, heights from the base z_base.
struct BagnoldResult {
  rheodem::analysis::BagnoldFit fit;
  bool ok = false;
  std::string error;
};
inline BagnoldResult bagnold_of(const rheodem::analysis::ProfileSnapshot& prof, double z_base, double h) {
  BagnoldResult r;
  std::vector<double> zb, vb;
  for (std::size_t k = 0; k < prof.size(); ++k) {
    zb.push_back(prof.z[k] - z_base);
    vb.push_back(prof.vx[k]);
  }
  if (std::isfinite(h) && h > 0) {
    try {
      r.fit = rheodem::analysis::fit_bagnold(zb, vb, h);
      r.ok = true;
    } catch (const std::exception& e) {
      r.error = e.what();
    }
  }
  return r;
}
// The summary's "bagnold" object: the fit's keys null where it failed, with its error.
inline json_output::Json bagnold_json(const BagnoldResult& b, double d) {
  using json_output::number_if;
  json_output::Json j;
  j["ok"] = b.ok;
  j["A_per_sqrt_m_s"] = number_if(b.ok, b.fit.a);
  j["A_error"] = number_if(b.ok, b.fit.a_error);
  j["A_dimensionless"] = number_if(b.ok, b.fit.a * d / std::sqrt(rheodem::setup::standard_gravity));
  j["v0_m_per_s"] = number_if(b.ok, b.fit.v0);
  j["relative_residual"] = number_if(b.ok, b.fit.relative_residual);
  j["points"] = b.ok ? json_output::Json(b.fit.points) : json_output::Json(nullptr);
  j["error"] = b.ok ? json_output::Json(nullptr) : json_output::Json(b.error);
  return j;
}

// D_z from the MSD (whole layer and per slab) and the Kubo analysis of the w autocorrelation;
// `have` is false with fewer than 17 samples (no lag to fit).
struct Microscopic {
  bool have = false;
  rheodem::analysis::DiffusionFit dz;
  std::vector<rheodem::analysis::DiffusionFit> dz_slabs;
  rheodem::analysis::KuboResult kubo;
};
inline constexpr std::size_t kMinMicroSamples = 17;
inline Microscopic microscopic_of(const rheodem::analysis::MsdResult& msd, const rheodem::analysis::CorrelationResult& vacf) {
  Microscopic m;
  m.have = msd.samples >= kMinMicroSamples;
  if (m.have) {
    m.dz = rheodem::analysis::fit_diffusion(msd, rheodem::analysis::Axis::z);
    m.dz_slabs = rheodem::analysis::fit_diffusion_per_slab(msd, rheodem::analysis::Axis::z, {});
    m.kubo = rheodem::analysis::kubo_analysis(vacf);
  }
  return m;
}
// The D_z, tau and Kubo keys of the summary's "microscopic" object. Each is null where it was
// not computed: all of them without `have` (too few samples), D_z and its fit range where the MSD
// never became diffusive, tau and the Kubo integral where the exponential fit failed; the
// *_reason keys say why (null where the value exists).
inline void add_microscopic_json(json_output::Json& j, const Microscopic& m) {
  using json_output::number_if;
  using json_output::Json;
  const auto& dz = m.dz;
  const auto& kubo = m.kubo;
  const std::string few = std::to_string(kMinMicroSamples) + " correlation samples at least are needed for a lag to fit";
  const bool diffusive = m.have && dz.diffusive, tau = m.have && kubo.exponential.ok;
  j["D_z_msd_m2_per_s"] = number_if(diffusive, dz.diffusion.value);
  j["D_z_msd_error"] = number_if(diffusive, dz.diffusion.error);
  j["D_z_msd_diffusive"] = m.have ? Json(dz.diffusive) : Json(nullptr);
  j["D_z_fit_t_lo_s"] = number_if(diffusive, dz.t_lo);
  j["D_z_fit_t_hi_s"] = number_if(diffusive, dz.t_hi);
  j["D_z_msd_reason"] = diffusive ? Json(nullptr) : Json(m.have ? dz.reason : few);
  j["tau_exp_s"] = number_if(tau, kubo.exponential.tau.value);
  j["tau_exp_error"] = number_if(tau, kubo.exponential.tau.error);
  j["tau_exp_reason"] = tau ? Json(nullptr) : Json(m.have ? kubo.exponential.reason : few);
  j["tau_integral_s"] = number_if(tau, kubo.tau_integral.value);
  j["tau_integral_error"] = number_if(tau, kubo.tau_integral.error);
  j["w_variance_m2_per_s2"] = number_if(m.have, kubo.variance.value);
  j["D_z_kubo_m2_per_s"] = number_if(tau, kubo.diffusion.value);
  j["D_z_kubo_error"] = number_if(tau, kubo.diffusion.error);
  j["kubo_truncated"] = tau ? Json(kubo.truncated) : Json(nullptr);
  rheodem::analysis::DiffusionComparison cmp;
  if (diffusive && tau) cmp = rheodem::analysis::compare_kubo_msd(kubo.diffusion, dz.diffusion);
  j["kubo_over_msd"] = number_if(diffusive && tau, cmp.ratio);
  j["kubo_msd_pull"] = number_if(diffusive && tau, cmp.pull);
}

// msd.csv, vacf.csv and slabs_microscopic.csv; heights from the base z_base, in diameters d.
inline void write_microscopic_csvs(const std::filesystem::path& out, const rheodem::analysis::MsdResult& msd,
                                   const rheodem::analysis::CorrelationResult& vacf,
                                   const std::vector<rheodem::analysis::DiffusionFit>& dz_slabs,
                                   const rheodem::analysis::ProfileSnapshot& prof,
                                   const rheodem::analysis::ClusterLengthProfile& lc, double z_base, double d,
                                   double interval) {
  using rheodem::io::AtomicTextFile;
  AtomicTextFile m(out / "msd.csv");
  m << "# mean-square displacement of the mobile grains, " << msd.samples << " samples every " << interval
    << " s (multiple-tau)\nt_s,msd_x_m2,msd_y_m2,msd_z_m2,pairs\n";
  m.precision(10);
  for (std::size_t k = 0; k < msd.t.size(); ++k)
    m << msd.t[k] << ',' << msd.total.x[k] << ',' << msd.total.y[k] << ',' << msd.total.z[k] << ',' << msd.total.pairs[k] << '\n';
  m.commit();
  AtomicTextFile c(out / "vacf.csv");
  c << "# normalised autocorrelation of the normal velocity w, C(t) = <w(0) w(t)> / <w^2>\nt_s,C,pairs\n";
  c.precision(10);
  for (std::size_t k = 0; k < vacf.t.size(); ++k) c << vacf.t[k] << ',' << vacf.total.c[k] << ',' << vacf.total.pairs[k] << '\n';
  c.commit();
  AtomicTextFile sl(out / "slabs_microscopic.csv");
  sl << "z_over_d_from_base,D_z_m2_per_s,D_z_error,diffusive,lc_over_d\n";
  for (std::size_t k = 0; k < dz_slabs.size() && k < msd.slab_z.size(); ++k) {
    double lck = NAN;
    for (std::size_t q = 0; q < prof.size(); ++q)
      if (std::abs(prof.z[q] - msd.slab_z[k]) < 0.5 * prof.width && q < lc.lc_over_d.size()) lck = lc.lc_over_d[q];
    sl << (msd.slab_z[k] - z_base) / d << ',' << dz_slabs[k].diffusion.value << ',' << dz_slabs[k].diffusion.error << ','
       << (dz_slabs[k].diffusive ? 1 : 0) << ',' << lck << '\n';
  }
  sl.commit();
}

}  // namespace flow
