// Time correlations on numpy samples: the multiple-tau MSD and its diffusion fit
// (analysis/msd.hpp), the multiple-tau autocorrelator and the Kubo analysis (analysis/
// correlator.hpp, analysis/kubo.hpp).
#include "common.hpp"

#include <cmath>

#include "rheodem/analysis/correlator.hpp"
#include "rheodem/analysis/kubo.hpp"
#include "rheodem/analysis/msd.hpp"

namespace rheodem::python {

using namespace rheodem::analysis;

namespace {

Axis axis_of(const std::string& a) {
  if (a == "x") return Axis::x;
  if (a == "y") return Axis::y;
  if (a == "z") return Axis::z;
  throw ParameterError("axis", "'" + a + "'", "'x', 'y' or 'z'");
}

// Slab binning by the height at the time origin; width 0 and count 0: none.
SlabBins slabs_of(real z_lo, real width, std::size_t count) { return SlabBins{z_lo, width, count}; }

}  // namespace

void bind_correlation(py::module_& m) {
  py::class_<MultipleTauParams> mtp(m, "MultipleTauParams", "buffer p, block m, levels L of the multiple-tau scheme");
  def_kwargs_init<MultipleTauParams>(mtp);
  mtp.def_readwrite("buffer", &MultipleTauParams::buffer)
      .def_readwrite("block", &MultipleTauParams::block)
      .def_readwrite("levels", &MultipleTauParams::levels);
  m.attr("msd_default_params") = msd_default_params;
  m.def(
      "multiple_tau_lags", [](const MultipleTauParams& p) { return own(std::vector<std::size_t>(MultipleTauSchedule(p).lags())); },
      py::arg("params"), "The lags of the schedule, in samples (increasing, from 0)");

  // --- mean-square displacement
  py::class_<MsdCurve> mc(m, "MsdCurve");
  def_array(mc, "x", &MsdCurve::x, "<dx^2>, m^2 (NaN where no pair was seen)");
  def_array(mc, "y", &MsdCurve::y, "m^2");
  def_array(mc, "z", &MsdCurve::z, "m^2");
  def_array(mc, "pairs", &MsdCurve::pairs, "(grain, origin) pairs per lag");
  mc.def("along", [](py::object self, const std::string& a) {
    return view(self.cast<const MsdCurve&>().along(axis_of(a)), self);
  }, py::arg("axis"));
  py::class_<MsdResult> mr(m, "MsdResult");
  def_array(mr, "t", &MsdResult::t, "lag times, s (lag 0 left out)");
  def_array(mr, "slab_z", &MsdResult::slab_z, "slab centres, m");
  mr.def_readonly("total", &MsdResult::total, py::return_value_policy::reference_internal)
      .def_readonly("groups", &MsdResult::groups)
      .def_readonly("slabs", &MsdResult::slabs)
      .def_readonly("sample_dt", &MsdResult::sample_dt)
      .def_readonly("samples", &MsdResult::samples)
      .def_readonly("grains", &MsdResult::grains)
      .def("run_length", &MsdResult::run_length);
  py::class_<MsdAccumulator>(m, "MsdAccumulator", "Multiple-tau MSD of unwrapped positions with bounded memory")
      .def(py::init([](std::size_t grains, real dt, const MultipleTauParams& p, std::size_t groups, real z_lo, real width,
                       std::size_t count) { return MsdAccumulator(grains, dt, p, groups, slabs_of(z_lo, width, count)); }),
           py::arg("grains"), py::arg("sample_dt"), py::arg("params") = msd_default_params, py::arg("groups") = 8,
           py::arg("slab_z_lo") = 0.0, py::arg("slab_width") = 0.0, py::arg("slab_count") = 0)
      .def(
          "add", [](MsdAccumulator& a, const Array& x) { a.add(vec3s(x, "unwrapped positions")); },
          py::arg("unwrapped"), "One sample of unwrapped positions (n, 3), m, same grain order every time")
      .def("result", &MsdAccumulator::result)
      .def_property_readonly("samples", &MsdAccumulator::samples)
      .def("memory_bytes", &MsdAccumulator::memory_bytes);

  py::class_<DiffusionRule> dr(m, "DiffusionRule", "How fit_diffusion picks the diffusive range");
  def_kwargs_init<DiffusionRule>(dr);
  dr.def_readwrite("slope_tolerance", &DiffusionRule::slope_tolerance)
      .def_readwrite("slope_window", &DiffusionRule::slope_window)
      .def_readwrite("max_lag_fraction", &DiffusionRule::max_lag_fraction)
      .def_readwrite("min_span", &DiffusionRule::min_span)
      .def_readwrite("min_points", &DiffusionRule::min_points);
  py::class_<DiffusionFit> df(m, "DiffusionFit");
  df.def_readonly("diffusive", &DiffusionFit::diffusive)
      .def_readonly("diffusion", &DiffusionFit::diffusion)
      .def_readonly("fit_error", &DiffusionFit::fit_error)
      .def_readonly("group_error", &DiffusionFit::group_error)
      .def_readonly("intercept", &DiffusionFit::intercept)
      .def_readonly("t_lo", &DiffusionFit::t_lo)
      .def_readonly("t_hi", &DiffusionFit::t_hi)
      .def_readonly("points", &DiffusionFit::points)
      .def_readonly("reason", &DiffusionFit::reason);
  def_array(df, "local_slope", &DiffusionFit::local_slope, "d ln MSD / d ln t per lag (NaN where unusable)");
  m.def(
      "fit_diffusion",
      [](const MsdResult& r, const std::string& axis, const DiffusionRule& rule) { return fit_diffusion(r, axis_of(axis), rule); },
      py::arg("result"), py::arg("axis") = "z", py::arg("rule") = DiffusionRule{},
      "D along an axis from the thickness-averaged MSD; error from the grain groups");
  m.def(
      "fit_diffusion",
      [](const Array& t, const Array& msd, const DiffusionRule& rule, real run_length) {
        const auto ts = reals(t, "t");
        return fit_diffusion(ts, reals(msd, "msd", static_cast<py::ssize_t>(ts.size())), rule, run_length);
      },
      py::arg("t"), py::arg("msd"), py::arg("rule") = DiffusionRule{}, py::arg("run_length") = INFINITY,
      "D from one MSD curve: Delta = 2 D t + c over the diffusive range");
  m.def(
      "fit_diffusion_per_slab",
      [](const MsdResult& r, const std::string& axis, const DiffusionRule& rule) {
        return fit_diffusion_per_slab(r, axis_of(axis), rule);
      },
      py::arg("result"), py::arg("axis") = "z", py::arg("rule") = DiffusionRule{});

  // --- autocorrelation
  py::class_<CorrelationCurve> cc(m, "CorrelationCurve");
  def_array(cc, "c", &CorrelationCurve::c, "normalised C(t) (NaN where no pair was seen)");
  def_array(cc, "covariance", &CorrelationCurve::covariance, "<dw(0) dw(t)>");
  def_array(cc, "pairs", &CorrelationCurve::pairs, "(grain, origin) pairs per lag");
  cc.def_readonly("variance", &CorrelationCurve::variance).def_readonly("mean", &CorrelationCurve::mean);
  py::class_<CorrelationResult> cr(m, "CorrelationResult");
  def_array(cr, "t", &CorrelationResult::t, "lag times, s (t[0] = 0)");
  def_array(cr, "slab_z", &CorrelationResult::slab_z, "slab centres, m");
  cr.def_readonly("total", &CorrelationResult::total, py::return_value_policy::reference_internal)
      .def_readonly("groups", &CorrelationResult::groups)
      .def_readonly("slabs", &CorrelationResult::slabs)
      .def_readonly("sample_dt", &CorrelationResult::sample_dt)
      .def_readonly("samples", &CorrelationResult::samples)
      .def_readonly("grains", &CorrelationResult::grains);
  py::class_<MultipleTauCorrelator>(m, "MultipleTauCorrelator", "Autocorrelation of a per-grain scalar, bounded memory")
      .def(py::init([](std::size_t grains, real dt, const MultipleTauParams& p, std::size_t groups, real z_lo, real width,
                       std::size_t count) { return MultipleTauCorrelator(grains, dt, p, groups, slabs_of(z_lo, width, count)); }),
           py::arg("grains"), py::arg("sample_dt"), py::arg("params") = MultipleTauParams{}, py::arg("groups") = 8,
           py::arg("slab_z_lo") = 0.0, py::arg("slab_width") = 0.0, py::arg("slab_count") = 0)
      .def(
          "add",
          [](MultipleTauCorrelator& c, const Array& w, const std::optional<Array>& z) {
            if (!z) return c.add(reals(w, "w"));
            c.add(reals(w, "w"), reals(*z, "z"));
          },
          py::arg("w"), py::arg("z") = py::none(), "One sample: w per grain (n,), heights z (n,) when slabs are on")
      .def("result", &MultipleTauCorrelator::result)
      .def_property_readonly("samples", &MultipleTauCorrelator::samples)
      .def("memory_bytes", &MultipleTauCorrelator::memory_bytes);

  // --- Kubo
  py::class_<KuboParams> kp(m, "KuboParams", "fit_threshold, min_fit_points, cutoff_times_tau");
  def_kwargs_init<KuboParams>(kp);
  kp.def_readwrite("fit_threshold", &KuboParams::fit_threshold)
      .def_readwrite("min_fit_points", &KuboParams::min_fit_points)
      .def_readwrite("cutoff_times_tau", &KuboParams::cutoff_times_tau);
  py::class_<CorrelationTimeFit>(m, "CorrelationTimeFit", "C = amplitude exp(-t / tau) over the initial decay")
      .def_readonly("ok", &CorrelationTimeFit::ok)
      .def_readonly("tau", &CorrelationTimeFit::tau)
      .def_readonly("amplitude", &CorrelationTimeFit::amplitude)
      .def_readonly("t_hi", &CorrelationTimeFit::t_hi)
      .def_readonly("points", &CorrelationTimeFit::points)
      .def_readonly("reason", &CorrelationTimeFit::reason);
  py::class_<CorrelationIntegral> ci(m, "CorrelationIntegral");
  ci.def_readonly("value", &CorrelationIntegral::value)
      .def_readonly("t_end", &CorrelationIntegral::t_end)
      .def_readonly("truncated", &CorrelationIntegral::truncated);
  def_array(ci, "running", &CorrelationIntegral::running, "integral up to each lag, s (NaN beyond the cut)");
  py::class_<KuboResult> kr(m, "KuboResult");
  kr.def_readonly("variance", &KuboResult::variance)
      .def_readonly("exponential", &KuboResult::exponential)
      .def_readonly("tau_integral", &KuboResult::tau_integral)
      .def_readonly("diffusion", &KuboResult::diffusion)
      .def_readonly("t_cut", &KuboResult::t_cut)
      .def_readonly("truncated", &KuboResult::truncated);
  def_array(kr, "running_diffusion", &KuboResult::running_diffusion, "<w^2> integral_0^t C per lag, m^2/s");
  m.def(
      "fit_correlation_time",
      [](const Array& t, const Array& c, const KuboParams& p, real t_hi_max) {
        const auto ts = reals(t, "t");
        return fit_correlation_time(ts, reals(c, "c", static_cast<py::ssize_t>(ts.size())), p, t_hi_max);
      },
      py::arg("t"), py::arg("c"), py::arg("params") = KuboParams{}, py::arg("t_hi_max") = INFINITY);
  m.def(
      "integrate_correlation",
      [](const Array& t, const Array& c, real t_cut) {
        const auto ts = reals(t, "t");
        return integrate_correlation(ts, reals(c, "c", static_cast<py::ssize_t>(ts.size())), t_cut);
      },
      py::arg("t"), py::arg("c"), py::arg("t_cut"), "Trapezoid integral of C from t[0] to t_cut");
  m.def(
      "kubo_analysis", [](const CorrelationResult& r, const KuboParams& p) { return kubo_analysis(r, p); },
      py::arg("result"), py::arg("params") = KuboParams{}, "tau_exp, tau_int and D = <w^2> tau_int, group errors");
  m.def(
      "kubo_analysis",
      [](const Array& t, const CorrelationCurve& curve, const KuboParams& p) {
        const auto ts = reals(t, "t");
        if (curve.c.size() != ts.size()) throw ParameterError("kubo curve length", std::to_string(curve.c.size()), std::to_string(ts.size()));
        return kubo_analysis(ts, curve, p);
      },
      py::arg("t"), py::arg("curve"), py::arg("params") = KuboParams{}, "One curve, no group errors");
  py::class_<DiffusionComparison>(m, "DiffusionComparison")
      .def_readonly("ratio", &DiffusionComparison::ratio)
      .def_readonly("difference", &DiffusionComparison::difference)
      .def_readonly("combined_error", &DiffusionComparison::combined_error)
      .def_readonly("pull", &DiffusionComparison::pull)
      .def_readonly("agree", &DiffusionComparison::agree);
  m.def("compare_kubo_msd", &compare_kubo_msd, py::arg("kubo"), py::arg("msd"), py::arg("n_sigma") = 3.0);
}

}  // namespace rheodem::python
