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
#include "../common/json_output.hpp"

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

using json_output::Json, json_output::number;

void param(Json& params, const char* name, const an::Estimate& e) {
  params[name] = {{"value", number(e.value)}, {"error", number(e.error)}};
}

int fit(const std::string& model, const std::string& path) {
  static const char* const models[] = {"above", "below", "power", "linear", "proportional", "crossover"};
  bool known = false;
  for (const char* m : models) known = known || model == m;
  if (!known) throw UsageError("unknown model " + model);
  const Data d = read_csv(path);
  Json w;
  w["model"] = model;
  w["file"] = path;
  Json params = Json::object();
  try {
    real chi2 = NAN;
    std::size_t points = 0;
    bool converged = true;
    if (model == "above" || model == "below") {
      const an::ThresholdPowerLawFit f = model == "above" ? an::fit_power_law_above_threshold(d.x, d.y, d.sigma)
                                                          : an::fit_power_law_below_threshold(d.x, d.y, d.sigma);
      param(params, "threshold", f.threshold);
      param(params, "amplitude", f.amplitude);
      param(params, "exponent", f.exponent);
      chi2 = f.chi2_reduced;
      points = f.points;
      converged = f.converged;
    } else if (model == "power") {
      const an::PowerLawFit f = an::fit_power_law(d.x, d.y, d.sigma);
      param(params, "prefactor", f.prefactor);
      param(params, "exponent", f.exponent);  // beta of y = c x^-beta
      chi2 = f.chi2_reduced;
      points = f.points;
    } else if (model == "linear" || model == "proportional") {
      const an::LinearFit f = model == "linear" ? an::fit_linear(d.x, d.y, d.sigma) : an::fit_proportional(d.x, d.y, d.sigma);
      param(params, "intercept", f.intercept);
      param(params, "slope", f.slope);
      chi2 = f.chi2_reduced;
      points = f.points;
    } else if (model == "crossover") {
      const an::CrossoverFit f = an::fit_crossover(d.x, d.y, d.sigma);
      param(params, "a", f.a);
      param(params, "b", f.b);
      param(params, "beta", f.beta);
      chi2 = f.chi2_reduced;
      points = f.points;
      converged = f.converged;
    } else {
      throw UsageError("unknown model " + model);
    }
    w["params"] = std::move(params);
    w["points"] = points;
    w["chi2_reduced"] = number(chi2);
    w["converged"] = converged;
    w["ok"] = true;
    std::cout << json_output::text(w);
    return 0;
  } catch (const UsageError&) {
    throw;
  } catch (const std::exception& e) {
    w["params"] = std::move(params);
    w["points"] = d.x.size();
    w["ok"] = false;
    w["error"] = std::string(e.what());
    std::cout << json_output::text(w);
    return 1;
  }
}

real parse_number(const char* s) { return std::strtod(s, nullptr); }  // "nan" gives NaN

int scaling(char** a) {
  const an::Estimate alpha{parse_number(a[0]), parse_number(a[1])}, beta{parse_number(a[2]), parse_number(a[3])},
      gamma{parse_number(a[4]), parse_number(a[5])};
  const an::ScalingCheck c = an::check_scaling_exponents(alpha, beta, gamma);
  Json w;
  w["model"] = "scaling";
  w["ok"] = true;
  Json exps = Json::array();
  for (const an::ExponentCheck& e : c.exponents) {
    Json x;
    x["name"] = std::string(e.name);
    x["measured"] = number(e.measured.value);
    x["error"] = number(e.measured.error);
    x["measured_given"] = e.measured_given;
    x["predicted_lo"] = number(e.predicted_lo);
    x["predicted_hi"] = number(e.predicted_hi);
    x["agrees"] = e.agrees;
    x["nu_lo"] = number(e.nu_lo);
    x["nu_hi"] = number(e.nu_hi);
    exps.push_back(std::move(x));
  }
  w["exponents"] = std::move(exps);
  w["nu_lo"] = number(c.nu_lo);
  w["nu_hi"] = number(c.nu_hi);
  w["consistent"] = c.consistent;
  std::cout << json_output::text(w);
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
