// The `rheodem` Python module: the analysis of rheodem on numpy arrays, the LAMMPS dump reader
// and the incline program in-process (rheodem.incline.run). Each area is bound in its own source file (see common.hpp for the list).
#include "common.hpp"

#include "rheodem/core/config.hpp"

PYBIND11_MODULE(rheodem, m) {
  namespace rp = rheodem::python;
  m.doc() = "rheodem: dense-granular rheology analysis (profiles, MSD, correlations, fits, structure, dumps)";
  m.attr("__version__") = std::string(rheodem::version);
  rp::bind_errors(m);
  rp::bind_fit(m);  // first: Estimate and FitOptions appear in the other areas' signatures
  rp::bind_profile(m);
  rp::bind_correlation(m);
  rp::bind_structure(m);
  rp::bind_dump(m);
  rp::bind_incline(m);
}
