// paper_sweep_fit: the library's fits (include/rheodem/analysis/fit.hpp, cluster_length.hpp,
// scaling_model.hpp) as a command-line tool, so that examples/paper_sweep/sweep.py draws its
// figure fits with the tested C++ code rather than a re-implementation.
//
//   paper_sweep_fit MODEL FILE.csv     FILE: rows "x,y" or "x,y,sigma"; lines starting with '#'
//                                      and lines that do not parse as numbers (a header) are skipped
//   MODEL: above      y - y_c = A x^gamma          fit_power_law_above_threshold  (mu - mu_c, Fig. 1c)
//          below      y_c - y = B x^alpha          fit_power_law_below_threshold  (phi_c - phi, Fig. 1d)
//          power      y = c x^-beta                fit_power_law (log-log)        (Fig. 2a, I < 0.05)
//          linear     y = a + b x                  fit_linear                     (Fig. 2c, S1)
//          proportional y = b x                    fit_proportional
//          crossover  y = a (1 + b / x^beta)       fit_crossover                  (Fig. 2a)
//   paper_sweep_fit scaling ALPHA ALPHA_ERR BETA BETA_ERR GAMMA GAMMA_ERR
//                                      check_scaling_exponents (nu in [0.5, 0.6], 1 sigma); "nan" skips one
//
// Prints one JSON object on stdout: {"model", "ok", "points", "params": {name: {"value", "error"}},
// "chi2_reduced", "converged"} or {"ok": false, "error": "..."}; exit status 0 when ok, 1 on a
// failed fit, 2 on a usage error.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "rheodem/analysis/cluster_length.hpp"
#include "rheodem/analysis/fit.hpp"
#include "rheodem/analysis/scaling_model.hpp"
#include "rheodem/io/json.hpp"

namespace {

using rheodem::real;
namespace an = rheodem::analysis;

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Data {
  std::vector<real> x, y, sigma;
};

Data read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UsageError("cannot open " + path);
  Data d;
  std::string line;
  bool any_sigma = false, all_sigma = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    for (char& c : line)
      if (c == ',' || c == ';' || c == '\t') c = ' ';
    std::istringstream ss(line);
    std::vector<real> v;
    std::string tok;
    bool numeric = true;
    while (ss >> tok) {
      char* end = nullptr;
      const double value = std::strtod(tok.c_str(), &end);
      if (end == tok.c_str() || *end != '\0') {
        numeric = false;
        break;
      }
      v.push_back(value);
    }
    if (!numeric || v.size() < 2) continue;  // header or blank
    if (!std::isfinite(v[0]) || !std::isfinite(v[1])) continue;
    d.x.push_back(v[0]);
    d.y.push_back(v[1]);
    if (v.size() >= 3 && std::isfinite(v[2]) && v[2] > 0) {
      d.sigma.push_back(v[2]);
      any_sigma = true;
    } else {
      d.sigma.push_back(0);
      all_sigma = false;
    }
  }
  if (!(any_sigma && all_sigma)) d.sigma.clear();  // errors only when every row has one
  return d;
}

void param(rheodem::io::JsonWriter& w, const char* name, const an::Estimate& e) {
  w.begin_object(name).value("value", e.value).value("error", e.error).end_object();
}

int fit(const std::string& model, const std::string& path) {
  static const char* const models[] = {"above", "below", "power", "linear", "proportional", "crossover"};
  bool known = false;
  for (const char* m : models) known = known || model == m;
  if (!known) throw UsageError("unknown model " + model);
  const Data d = read_csv(path);
  rheodem::io::JsonWriter w(std::cout);
  w.begin_object().value("model", model).value("file", path);
  try {
    real chi2 = NAN;
    std::size_t points = 0;
    bool converged = true;
    w.begin_object("params");
    if (model == "above" || model == "below") {
      const an::ThresholdPowerLawFit f = model == "above" ? an::fit_power_law_above_threshold(d.x, d.y, d.sigma)
                                                          : an::fit_power_law_below_threshold(d.x, d.y, d.sigma);
      param(w, "threshold", f.threshold);
      param(w, "amplitude", f.amplitude);
      param(w, "exponent", f.exponent);
      chi2 = f.chi2_reduced;
      points = f.points;
      converged = f.converged;
    } else if (model == "power") {
      const an::PowerLawFit f = an::fit_power_law(d.x, d.y, d.sigma);
      param(w, "prefactor", f.prefactor);
      param(w, "exponent", f.exponent);  // beta of y = c x^-beta
      chi2 = f.chi2_reduced;
      points = f.points;
    } else if (model == "linear" || model == "proportional") {
      const an::LinearFit f = model == "linear" ? an::fit_linear(d.x, d.y, d.sigma) : an::fit_proportional(d.x, d.y, d.sigma);
      param(w, "intercept", f.intercept);
      param(w, "slope", f.slope);
      chi2 = f.chi2_reduced;
      points = f.points;
    } else if (model == "crossover") {
      const an::CrossoverFit f = an::fit_crossover(d.x, d.y, d.sigma);
      param(w, "a", f.a);
      param(w, "b", f.b);
      param(w, "beta", f.beta);
      chi2 = f.chi2_reduced;
      points = f.points;
      converged = f.converged;
    } else {
      throw UsageError("unknown model " + model);
    }
    w.end_object();
    w.value("points", points).value("chi2_reduced", chi2).value("converged", converged).value("ok", true);
    w.end_object();
    return 0;
  } catch (const UsageError&) {
    throw;
  } catch (const std::exception& e) {
    w.end_object();
    w.value("points", d.x.size()).value("ok", false).value("error", std::string(e.what()));
    w.end_object();
    return 1;
  }
}

real number(const char* s) { return std::strtod(s, nullptr); }  // "nan" gives NaN

int scaling(char** a) {
  const an::Estimate alpha{number(a[0]), number(a[1])}, beta{number(a[2]), number(a[3])}, gamma{number(a[4]), number(a[5])};
  const an::ScalingCheck c = an::check_scaling_exponents(alpha, beta, gamma);
  rheodem::io::JsonWriter w(std::cout);
  w.begin_object().value("model", "scaling").value("ok", true);
  w.begin_array("exponents");
  for (const an::ExponentCheck& e : c.exponents) {
    w.begin_object().value("name", std::string(e.name)).value("measured", e.measured.value).value("error", e.measured.error);
    w.value("measured_given", e.measured_given).value("predicted_lo", e.predicted_lo).value("predicted_hi", e.predicted_hi);
    w.value("agrees", e.agrees).value("nu_lo", e.nu_lo).value("nu_hi", e.nu_hi).end_object();
  }
  w.end_array();
  w.value("nu_lo", c.nu_lo).value("nu_hi", c.nu_hi).value("consistent", c.consistent);
  w.end_object();
  return 0;
}

const char* usage =
    "usage: paper_sweep_fit above|below|power|linear|proportional|crossover FILE.csv\n"
    "       paper_sweep_fit scaling ALPHA ALPHA_ERR BETA BETA_ERR GAMMA GAMMA_ERR\n";

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc == 8 && std::string(argv[1]) == "scaling") return scaling(argv + 2);
    if (argc != 3) {
      std::fputs(usage, stderr);
      return 2;
    }
    return fit(argv[1], argv[2]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "paper_sweep_fit: %s\n%s", e.what(), usage);
    return 2;
  }
}
