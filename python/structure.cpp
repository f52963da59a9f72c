// Structure metrics on numpy positions: the layering order parameter and the ordered-flow rule
// (analysis/layering.hpp), bond-orientational order and crystal-like grains
// (analysis/local_structure.hpp).
#include "common.hpp"

#include <complex>

#include "rheodem/analysis/layering.hpp"
#include "rheodem/analysis/local_structure.hpp"

namespace rheodem::python {

using namespace rheodem::analysis;

namespace {

// Optional radii: None means d / 2 for every grain (an empty span).
std::span<const double> radii_of(const std::optional<Array>& r, std::size_t n) {
  return r ? reals(*r, "radius", static_cast<py::ssize_t>(n)) : std::span<const double>{};
}

}  // namespace

void bind_structure(py::module_& m) {
  // --- layering
  py::class_<LayeringParams> lp(m, "LayeringParams", "d, lx, ly, z_lo, z_hi (m); slab_width, window, window_step (m, 0 = default)");
  def_kwargs_init<LayeringParams>(lp);
  lp.def_readwrite("d", &LayeringParams::d)
      .def_readwrite("lx", &LayeringParams::lx)
      .def_readwrite("ly", &LayeringParams::ly)
      .def_readwrite("z_lo", &LayeringParams::z_lo)
      .def_readwrite("z_hi", &LayeringParams::z_hi)
      .def_readwrite("slab_width", &LayeringParams::slab_width)
      .def_readwrite("window", &LayeringParams::window)
      .def_readwrite("window_step", &LayeringParams::window_step)
      .def_readwrite("lambda_min", &LayeringParams::lambda_min)
      .def_readwrite("lambda_max", &LayeringParams::lambda_max)
      .def_readwrite("lambda_samples", &LayeringParams::lambda_samples);
  py::class_<LayeringProfile> prof(m, "LayeringProfile");
  prof.def_readonly("d", &LayeringProfile::d).def_readonly("slab_width", &LayeringProfile::slab_width);
  def_array(prof, "z", &LayeringProfile::z, "fine slab centres, m");
  def_array(prof, "phi", &LayeringProfile::phi, "fine volume fraction");
  def_array(prof, "window_lo", &LayeringProfile::window_lo, "m");
  def_array(prof, "window_hi", &LayeringProfile::window_hi, "m");
  def_array(prof, "window_phi", &LayeringProfile::window_phi, "Hann-weighted mean phi of each window");
  def_array(prof, "amplitude", &LayeringProfile::amplitude, "layering L of each window");
  def_array(prof, "wavelength", &LayeringProfile::wavelength, "wavelength of the maximum, m");
  prof.def("windows", &LayeringProfile::windows)
      .def(
          "average",
          [](const LayeringProfile& p, real from, real to) {
            std::size_t used = 0;
            const real v = p.average(from, to, &used);
            return py::make_tuple(v, used);
          },
          py::arg("from_z"), py::arg("to_z"), "(mean L of the windows inside [from_z, to_z], windows used)");
  m.def(
      "fine_phi_profile",
      [](const Array& x, const std::optional<Array>& radius, const LayeringParams& p) {
        const auto xs = vec3s(x, "x");
        return own(fine_phi_profile(xs, radii_of(radius, xs.size()), p));
      },
      py::arg("x"), py::arg("radius") = py::none(), py::arg("params"), "phi in slabs of width slab_width over [z_lo, z_hi)");
  m.def(
      "layering_from_phi", [](const Array& phi, const LayeringParams& p) { return layering_from_phi(reals(phi, "phi"), p); },
      py::arg("phi"), py::arg("params"));
  m.def(
      "layering_profile",
      [](const Array& x, const std::optional<Array>& radius, const LayeringParams& p) {
        const auto xs = vec3s(x, "x");
        return layering_profile(xs, radii_of(radius, xs.size()), p);
      },
      py::arg("x"), py::arg("radius") = py::none(), py::arg("params"));

  // --- local structure
  py::class_<StructureParams> sp(m, "StructureParams", "d, lx, ly (m; 0 = open), bond rule, slab summary range");
  def_kwargs_init<StructureParams>(sp);
  sp.def_readwrite("d", &StructureParams::d)
      .def_property(
          "cutoff_factor", [](const StructureParams& p) { return p.neighbors.cutoff_factor; },
          [](StructureParams& p, real v) { p.neighbors.cutoff_factor = v; })
      .def_property(
          "n_nearest", [](const StructureParams& p) { return p.neighbors.n_nearest; },
          [](StructureParams& p, std::size_t v) { p.neighbors.n_nearest = v; })
      .def_readwrite("lx", &StructureParams::lx)
      .def_readwrite("ly", &StructureParams::ly)
      .def_readwrite("bond_threshold", &StructureParams::bond_threshold)
      .def_readwrite("min_solid_bonds", &StructureParams::min_solid_bonds)
      .def_readwrite("slab_width", &StructureParams::slab_width)
      .def_readwrite("z_lo", &StructureParams::z_lo)
      .def_readwrite("z_hi", &StructureParams::z_hi);
  py::class_<Neighbors> nb(m, "Neighbors", "CSR lists: neighbours of i are index[offset[i]:offset[i + 1]]");
  def_array(nb, "offset", &Neighbors::offset, "");
  def_array(nb, "index", &Neighbors::index, "");
  nb.def("__len__", &Neighbors::size);
  py::class_<BondOrder> bo(m, "BondOrder");
  bo.def_readonly("l", &BondOrder::l);
  def_array(bo, "q", &BondOrder::q, "q_l per grain (NaN without neighbours)");
  def_array(bo, "qbar", &BondOrder::qbar, "averaged qbar_l per grain");
  for (auto [name, member] : {std::pair{"qlm", &BondOrder::qlm}, std::pair{"qbar_lm", &BondOrder::qbar_lm}})
    bo.def_property_readonly(name, [member](py::object self) {
      const BondOrder& b = self.cast<const BondOrder&>();
      const auto& v = b.*member;
      const auto stride = static_cast<py::ssize_t>(b.l + 1);
      return view(v.data(), {static_cast<py::ssize_t>(v.size()) / stride, stride},
                  {stride * static_cast<py::ssize_t>(sizeof(std::complex<real>)), sizeof(std::complex<real>)}, self);
    }, "(n, l + 1) complex: m = 0..l");
  py::class_<LocalStructure> ls(m, "LocalStructure");
  ls.def_readonly("neighbors", &LocalStructure::neighbors, py::return_value_policy::reference_internal)
      .def_readonly("q4", &LocalStructure::q4, py::return_value_policy::reference_internal)
      .def_readonly("q6", &LocalStructure::q6, py::return_value_policy::reference_internal)
      .def("__len__", &LocalStructure::size);
  def_array(ls, "solid_bonds", &LocalStructure::solid_bonds, "solid bonds per grain");
  ls.def_property_readonly("crystal", [](py::object self) {
    return view(self.cast<const LocalStructure&>().crystal, self).attr("view")("bool");
  }, "crystal-like grains (bool)");
  m.def(
      "local_structure",
      [](const Array& x, const std::optional<Array>& radius, const StructureParams& p) {
        const auto xs = vec3s(x, "x");
        return local_structure(xs, radii_of(radius, xs.size()), p);
      },
      py::arg("x"), py::arg("radius") = py::none(), py::arg("params"), "neighbours, q4, q6, solid bonds, crystal flags");
  py::class_<StructureSlab>(m, "StructureSlab")
      .def_readonly("z", &StructureSlab::z)
      .def_readonly("grains", &StructureSlab::grains)
      .def_readonly("q6", &StructureSlab::q6)
      .def_readonly("qbar6", &StructureSlab::qbar6)
      .def_readonly("crystal_fraction", &StructureSlab::crystal_fraction);
  py::class_<StructureSummary>(m, "StructureSummary")
      .def_readonly("grains", &StructureSummary::grains)
      .def_readonly("q4", &StructureSummary::q4)
      .def_readonly("q6", &StructureSummary::q6)
      .def_readonly("qbar4", &StructureSummary::qbar4)
      .def_readonly("qbar6", &StructureSummary::qbar6)
      .def_readonly("crystal_fraction", &StructureSummary::crystal_fraction)
      .def_readonly("slabs", &StructureSummary::slabs);
  m.def(
      "structure_summary",
      [](const Array& x, const std::optional<Array>& radius, const StructureParams& p) {
        const auto xs = vec3s(x, "x");
        return structure_summary(xs, radii_of(radius, xs.size()), p);
      },
      py::arg("x"), py::arg("radius") = py::none(), py::arg("params"), "means over grains, overall and per slab");

  // --- ordered flow
  py::class_<OrderedFlowRule> ofr(m, "OrderedFlowRule", "z_base, min_height (d), z_top (m), min_layering, min_crystal_fraction");
  def_kwargs_init<OrderedFlowRule>(ofr);
  ofr.def_readwrite("z_base", &OrderedFlowRule::z_base)
      .def_readwrite("min_height", &OrderedFlowRule::min_height)
      .def_readwrite("z_top", &OrderedFlowRule::z_top)
      .def_readwrite("min_layering", &OrderedFlowRule::min_layering)
      .def_readwrite("min_crystal_fraction", &OrderedFlowRule::min_crystal_fraction);
  py::class_<OrderVerdict>(m, "OrderVerdict")
      .def_readonly("ordered", &OrderVerdict::ordered)
      .def_readonly("layering", &OrderVerdict::layering)
      .def_readonly("crystal_fraction", &OrderVerdict::crystal_fraction)
      .def_readonly("windows", &OrderVerdict::windows)
      .def_readonly("grains", &OrderVerdict::grains)
      .def_readonly("from_z", &OrderVerdict::from)
      .def_readonly("to_z", &OrderVerdict::to)
      .def_readonly("thin_layer", &OrderVerdict::thin_layer);
  m.def(
      "classify_order",
      [](const Array& x, const std::optional<Array>& radius, const StructureParams& sp, const LayeringParams& lp,
         const OrderedFlowRule& rule) {
        const auto xs = vec3s(x, "x");
        return classify_order(xs, radii_of(radius, xs.size()), sp, lp, rule);
      },
      py::arg("x"), py::arg("radius") = py::none(), py::arg("structure_params"), py::arg("layering_params"),
      py::arg("rule"), "ordered if mean layering >= min_layering and crystal fraction >= min_crystal_fraction");
}

}  // namespace rheodem::python
