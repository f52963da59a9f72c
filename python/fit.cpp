// Fits with their errors (analysis/fit.hpp), the dynamic-cluster length and its crossover fit
// (analysis/cluster_length.hpp) and the scaling model (analysis/scaling_model.hpp).
#include "common.hpp"

#include <cmath>

#include "rheodem/analysis/cluster_length.hpp"
#include "rheodem/analysis/fit.hpp"
#include "rheodem/analysis/scaling_model.hpp"

namespace rheodem::python {

using namespace rheodem::analysis;

namespace {

// An optional sigma argument: None means unweighted (an empty span).
std::span<const double> sigma_of(const std::optional<Array>& s, std::size_t n) {
  return s ? reals(*s, "sigma", static_cast<py::ssize_t>(n)) : std::span<const double>{};
}

template <int N>
void bind_fit_result(py::module_& m, const char* name) {
  py::class_<FitResult<N>> c(m, name, "Raw least-squares result: parameters, errors, full covariance");
  c.def_property_readonly("params", [](const FitResult<N>& f) { return Array(N, f.params.data()); })
      .def_property_readonly("errors", [](const FitResult<N>& f) { return Array(N, f.errors.data()); })
      .def_property_readonly("covariance",
                             [](const FitResult<N>& f) {
                               Array a({N, N});
                               for (int i = 0; i < N; ++i)
                                 for (int j = 0; j < N; ++j) a.mutable_at(i, j) = f.covariance(i, j);
                               return a;
                             })
      .def_readonly("chi2", &FitResult<N>::chi2)
      .def_readonly("chi2_reduced", &FitResult<N>::chi2_reduced)
      .def_readonly("points", &FitResult<N>::points)
      .def_readonly("dof", &FitResult<N>::dof)
      .def_readonly("iterations", &FitResult<N>::iterations)
      .def_readonly("converged", &FitResult<N>::converged);
}

// The fits share one signature: f(x, y, sigma=None, options=FitOptions()).
template <class F>
void def_fit(py::module_& m, const char* name, F fit, const char* doc) {
  m.def(
      name,
      [fit](const Array& x, const Array& y, const std::optional<Array>& sigma, const FitOptions& opt) {
        const auto xs = reals(x, "x"), ys = reals(y, "y");
        return fit(xs, ys, sigma_of(sigma, ys.size()), opt);
      },
      py::arg("x"), py::arg("y"), py::arg("sigma") = py::none(), py::arg("options") = FitOptions{}, doc);
}

}  // namespace

void bind_fit(py::module_& m) {
  py::class_<Estimate>(m, "Estimate", "A value with its standard error (NaN when unknown)")
      .def(py::init<real, real>(), py::arg("value") = NAN, py::arg("error") = NAN)
      .def(py::init([](const py::tuple& t) {
             if (t.size() != 2) throw ParameterError("Estimate tuple length", std::to_string(t.size()), "2 (value, error)");
             return Estimate{t[0].cast<real>(), t[1].cast<real>()};
           }),
           py::arg("value_error"))
      .def_readwrite("value", &Estimate::value)
      .def_readwrite("error", &Estimate::error)
      .def("__iter__", [](const Estimate& e) { return py::iter(py::make_tuple(e.value, e.error)); })
      .def("__repr__", [](const Estimate& e) {
        return "Estimate(" + std::string(py::repr(py::float_(e.value))) + ", " + std::string(py::repr(py::float_(e.error))) + ")";
      });
  py::implicitly_convertible<py::tuple, Estimate>();

  py::class_<FitOptions> opt(m, "FitOptions", "absolute_sigma, max_iterations, tolerance");
  def_kwargs_init<FitOptions>(opt);
  opt.def_readwrite("absolute_sigma", &FitOptions::absolute_sigma)
      .def_readwrite("max_iterations", &FitOptions::max_iterations)
      .def_readwrite("tolerance", &FitOptions::tolerance);

  bind_fit_result<2>(m, "FitResult2");
  bind_fit_result<3>(m, "FitResult3");

  py::class_<LinearFit>(m, "LinearFit")
      .def_readonly("intercept", &LinearFit::intercept)
      .def_readonly("slope", &LinearFit::slope)
      .def_readonly("covariance", &LinearFit::covariance)
      .def_readonly("chi2_reduced", &LinearFit::chi2_reduced)
      .def_readonly("points", &LinearFit::points);
  py::class_<PowerLawFit>(m, "PowerLawFit", "y = prefactor x^-exponent")
      .def_readonly("prefactor", &PowerLawFit::prefactor)
      .def_readonly("exponent", &PowerLawFit::exponent)
      .def_readonly("chi2_reduced", &PowerLawFit::chi2_reduced)
      .def_readonly("points", &PowerLawFit::points);
  py::class_<ThresholdPowerLawFit>(m, "ThresholdPowerLawFit", "y - threshold = +-amplitude x^exponent")
      .def_readonly("threshold", &ThresholdPowerLawFit::threshold)
      .def_readonly("amplitude", &ThresholdPowerLawFit::amplitude)
      .def_readonly("exponent", &ThresholdPowerLawFit::exponent)
      .def_readonly("chi2_reduced", &ThresholdPowerLawFit::chi2_reduced)
      .def_readonly("points", &ThresholdPowerLawFit::points)
      .def_readonly("converged", &ThresholdPowerLawFit::converged)
      .def_readonly("raw", &ThresholdPowerLawFit::raw);
  py::class_<ExponentialFit>(m, "ExponentialFit", "y = amplitude exp(-x / decay_time)")
      .def_readonly("amplitude", &ExponentialFit::amplitude)
      .def_readonly("decay_time", &ExponentialFit::decay_time)
      .def_readonly("chi2_reduced", &ExponentialFit::chi2_reduced)
      .def_readonly("points", &ExponentialFit::points)
      .def_readonly("converged", &ExponentialFit::converged);

  def_fit(m, "fit_linear", fit_linear, "y = intercept + slope x");
  def_fit(m, "fit_proportional", fit_proportional, "y = slope x");
  def_fit(m, "fit_power_law", fit_power_law, "y = c x^-beta, fitted in log-log");
  def_fit(m, "fit_power_law_above_threshold", fit_power_law_above_threshold, "y - y_c = A x^gamma (mu - mu_c = A I^gamma)");
  def_fit(m, "fit_power_law_below_threshold", fit_power_law_below_threshold, "y_c - y = B x^alpha (phi_c - phi = B I^alpha)");
  def_fit(m, "fit_exponential", fit_exponential, "y = A exp(-x / tau), least squares on y");

  // Dynamic-cluster length.
  py::class_<ClusterLengthProfile> clp(m, "ClusterLengthProfile");
  def_array(clp, "lc_over_d", &ClusterLengthProfile::lc_over_d, "l_c / d per slab (NaN where undefined)");
  clp.def_readonly("ratio_of_averages", &ClusterLengthProfile::ratio_of_averages)
      .def_readonly("average_of_ratios", &ClusterLengthProfile::average_of_ratios)
      .def_readonly("slabs_used", &ClusterLengthProfile::slabs_used);
  m.def(
      "cluster_length",
      [](const Array& dvx2, const Array& gammadot, real d, std::size_t first, std::optional<std::size_t> last) {
        return cluster_length(reals(dvx2, "dvx2"), reals(gammadot, "gammadot"), d, first,
                              last.value_or(static_cast<std::size_t>(-1)));
      },
      py::arg("dvx2"), py::arg("gammadot"), py::arg("d"), py::arg("first") = 0, py::arg("last") = py::none(),
      "l_c / d = sqrt(dvx2) / (|gammadot| d) per slab; averages over slabs [first, last)");
  py::class_<CrossoverFit>(m, "CrossoverFit", "l_c / d = a (1 + b / I^beta)")
      .def_readonly("a", &CrossoverFit::a)
      .def_readonly("b", &CrossoverFit::b)
      .def_readonly("beta", &CrossoverFit::beta)
      .def_readonly("chi2_reduced", &CrossoverFit::chi2_reduced)
      .def_readonly("points", &CrossoverFit::points)
      .def_readonly("converged", &CrossoverFit::converged)
      .def_readonly("raw", &CrossoverFit::raw)
      .def("__call__", &CrossoverFit::operator(), py::arg("inertial"));
  m.def(
      "fit_crossover",
      [](const Array& inertial, const Array& lc, const std::optional<Array>& sigma, const FitOptions& opt) {
        const auto y = reals(lc, "lc_over_d");
        return fit_crossover(reals(inertial, "inertial"), y, sigma_of(sigma, y.size()), opt);
      },
      py::arg("inertial"), py::arg("lc_over_d"), py::arg("sigma") = py::none(), py::arg("options") = FitOptions{},
      "l_c / d = a (1 + b / I^beta) over a set of runs");

  // Scaling model.
  m.def("alpha_of_nu", &alpha_of_nu, py::arg("nu"), "alpha = 2 / (2 nu + 1)");
  m.def("beta_of_nu", &beta_of_nu, py::arg("nu"), "beta = 2 nu / (2 nu + 1)");
  m.def("gamma_of_nu", &gamma_of_nu, py::arg("nu"), "gamma = 2 - 3 beta");
  m.def("nu_of_alpha", &nu_of_alpha, py::arg("alpha"));
  m.def("nu_of_beta", &nu_of_beta, py::arg("beta"));
  m.def("nu_of_gamma", &nu_of_gamma, py::arg("gamma"));
  m.def("hard_sphere_reduced_pressure", &hard_sphere_reduced_pressure, py::arg("phi"), py::arg("phi_j"));
  m.def("hard_sphere_pressure", &hard_sphere_pressure, py::arg("phi"), py::arg("phi_j"), py::arg("kT"), py::arg("d"));
  m.def("predicted_correlation_time", &predicted_correlation_time, py::arg("lc_over_d"), py::arg("gammadot"),
        py::arg("prefactor") = 0.26);
  m.def("driving_power", &driving_power, py::arg("rho_p"), py::arg("phi"), py::arg("g"), py::arg("depth"), py::arg("d"),
        py::arg("theta"), py::arg("theta_c"), py::arg("gammadot"));
  m.def("collisional_power", &collisional_power, py::arg("m"), py::arg("dv2"), py::arg("tau"));
  m.def("power_balance_ratio", &power_balance_ratio, py::arg("driving"), py::arg("collisional"));
  m.def("predicted_shear_rate", &predicted_shear_rate, py::arg("g"), py::arg("phi"), py::arg("depth"), py::arg("d"),
        py::arg("theta"), py::arg("theta_c"), py::arg("beta"));
  py::class_<ExponentCheck>(m, "ExponentCheck")
      .def_property_readonly("name", [](const ExponentCheck& c) { return std::string(c.name); })
      .def_readonly("measured", &ExponentCheck::measured)
      .def_readonly("predicted_lo", &ExponentCheck::predicted_lo)
      .def_readonly("predicted_hi", &ExponentCheck::predicted_hi)
      .def_readonly("measured_given", &ExponentCheck::measured_given)
      .def_readonly("agrees", &ExponentCheck::agrees)
      .def_readonly("nu_lo", &ExponentCheck::nu_lo)
      .def_readonly("nu_hi", &ExponentCheck::nu_hi);
  py::class_<ScalingCheck>(m, "ScalingCheck")
      .def_property_readonly("exponents",
                             [](const ScalingCheck& s) { return py::make_tuple(s.exponents[0], s.exponents[1], s.exponents[2]); })
      .def_readonly("nu_lo", &ScalingCheck::nu_lo)
      .def_readonly("nu_hi", &ScalingCheck::nu_hi)
      .def_readonly("consistent", &ScalingCheck::consistent);
  m.def("check_scaling_exponents", &check_scaling_exponents, py::arg("alpha"), py::arg("beta"), py::arg("gamma"),
        py::arg("model_nu_lo") = 0.5, py::arg("model_nu_hi") = 0.6, py::arg("n_sigma") = 1.0,
        "Measured alpha, beta, gamma (Estimate or (value, error); NaN value: not measured) against the model");
}

}  // namespace rheodem::python
