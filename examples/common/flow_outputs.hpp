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
#include "rheodem/io/json.hpp"
#include "rheodem/setup/protocol.hpp"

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
// The summary's "bagnold" object.
inline void write_bagnold_json(rheodem::io::JsonWriter& w, const BagnoldResult& b, double d) {
  w.begin_object("bagnold");
  w.value("ok", b.ok);
  if (b.ok) {
    w.value("A_per_sqrt_m_s", b.fit.a).value("A_error", b.fit.a_error);
    w.value("A_dimensionless", b.fit.a * d / std::sqrt(rheodem::setup::standard_gravity));
    w.value("v0_m_per_s", b.fit.v0).value("relative_residual", b.fit.relative_residual).value("points", b.fit.points);
  } else {
    w.value("error", b.error);
  }
  w.end_object();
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
// The D_z, tau and Kubo keys of the summary's "microscopic" object (only where `have`).
inline void write_microscopic_json(rheodem::io::JsonWriter& w, const Microscopic& m) {
  if (!m.have) return;
  const auto& dz = m.dz;
  const auto& kubo = m.kubo;
  w.value("D_z_msd_m2_per_s", dz.diffusion.value).value("D_z_msd_error", dz.diffusion.error);
  w.value("D_z_msd_diffusive", dz.diffusive).value("D_z_fit_t_lo_s", dz.t_lo).value("D_z_fit_t_hi_s", dz.t_hi);
  if (!dz.diffusive) w.value("D_z_msd_reason", dz.reason);
  w.value("tau_exp_s", kubo.exponential.tau.value).value("tau_exp_error", kubo.exponential.tau.error);
  w.value("tau_integral_s", kubo.tau_integral.value).value("tau_integral_error", kubo.tau_integral.error);
  w.value("w_variance_m2_per_s2", kubo.variance.value);
  w.value("D_z_kubo_m2_per_s", kubo.diffusion.value).value("D_z_kubo_error", kubo.diffusion.error);
  w.value("kubo_truncated", kubo.truncated);
  if (dz.diffusive) {
    const auto cmp = rheodem::analysis::compare_kubo_msd(kubo.diffusion, dz.diffusion);
    w.value("kubo_over_msd", cmp.ratio).value("kubo_msd_pull", cmp.pull);
  }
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
