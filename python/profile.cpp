// Depth profiles (analysis/profile_binning.hpp): ProfileBinner fed with numpy arrays, its
// ProfileSnapshot with every column as a numpy array viewing the C++ result in place.
#include "common.hpp"

#include <optional>
#include <ranges>
#include <variant>

#include "rheodem/analysis/profile_binning.hpp"

namespace rheodem::python {

using namespace rheodem::analysis;

namespace {

// One contact, built on the fly from the three contact arrays (no contact list is allocated).
struct ContactView {
  std::size_t i;
  Vec3 branch, force;
};
static_assert(ContactLike<ContactView>);

// The binner with either weight: "exact" (sphere-slab volume) or "centre" (whole grain at its centre).
class Binner {
 public:
  using Variant = std::variant<ProfileBinner<ExactVolume>, ProfileBinner<CentreCount>>;
  Binner(const ProfileParams& p, const std::string& weight) : b_(make(p, weight)) {}
  void add(const Array& x, const Array& v, const Array& radius, const Array& mass, const std::optional<Array>& ci,
           const std::optional<Array>& cb, const std::optional<Array>& cf) {
    const auto xs = vec3s(x, "x"), vs = vec3s(v, "v");
    const auto rs = reals(radius, "radius"), ms = reals(mass, "mass");
    if (!ci && !cb && !cf) return std::visit([&](auto& b) { b.add_sample(xs, vs, rs, ms); }, b_);
    if (!ci || !cb || !cf)
      throw ParameterError("contacts", "some of contact_i, contact_branch, contact_force", "all three or none");
    const py::array_t<std::int64_t, py::array::c_style | py::array::forcecast> idx(*ci);
    if (idx.ndim() != 1) throw ParameterError("contact_i shape", shape_of(idx), "(n,)");
    if (reinterpret_cast<std::uintptr_t>(idx.data()) % alignof(std::int64_t) != 0)
      throw ParameterError("contact_i buffer", "not aligned for int64", "an aligned array (pass a.copy())");
    const auto n = idx.shape(0);
    const auto br = vec3s(*cb, "contact_branch"), fo = vec3s(*cf, "contact_force");
    if (static_cast<py::ssize_t>(br.size()) != n || static_cast<py::ssize_t>(fo.size()) != n)
      throw ParameterError("contact array lengths (i, branch, force)",
                           std::to_string(n) + ", " + std::to_string(br.size()) + ", " + std::to_string(fo.size()), "all equal");
    const std::int64_t* ip = idx.data();
    for (py::ssize_t k = 0; k < n; ++k)
      if (ip[k] < 0) throw ParameterError("contact index i", std::to_string(ip[k]), ">= 0");
    auto contacts = std::views::iota(py::ssize_t{0}, n) | std::views::transform([&](py::ssize_t k) {
                      return ContactView{static_cast<std::size_t>(ip[k]), br[k], fo[k]};
                    });
    std::visit([&](auto& b) { b.add_sample(xs, vs, rs, ms, contacts); }, b_);
  }
  void merge(const Binner& o) {
    if (b_.index() != o.b_.index()) throw ParameterError("merge", "binner with the other weight", "the same weight");
    std::visit([&](auto& b) { b.merge(std::get<std::decay_t<decltype(b)>>(o.b_)); }, b_);
  }
  ProfileSnapshot snapshot() const { return std::visit([](const auto& b) { return b.snapshot(); }, b_); }
  std::size_t slab_count() const { return std::visit([](const auto& b) { return b.slab_count(); }, b_); }
  std::size_t samples() const { return std::visit([](const auto& b) { return b.samples(); }, b_); }
  std::size_t contact_samples() const { return std::visit([](const auto& b) { return b.contact_samples(); }, b_); }
  const ProfileParams& params() const { return std::visit([](const auto& b) -> const ProfileParams& { return b.params(); }, b_); }

 private:
  static Variant make(const ProfileParams& p, const std::string& weight) {
    if (weight == "exact") return Variant(std::in_place_index<0>, p);
    if (weight == "centre") return Variant(std::in_place_index<1>, p);
    throw ParameterError("weight", "'" + weight + "'", "'exact' or 'centre'");
  }
  Variant b_;
};

std::span<const double> column_of(const ProfileSnapshot& s, const Array& col) {
  return reals(col, "column", static_cast<py::ssize_t>(s.size()));
}

}  // namespace

void bind_profile(py::module_& m) {
  py::class_<ProfileParams> pp(m, "ProfileParams", "z_lo, z_hi, lx, ly (m), d (m), width (m, 0 = d), z_base (m or None)");
  def_kwargs_init<ProfileParams>(pp);
  pp.def_readwrite("z_lo", &ProfileParams::z_lo)
      .def_readwrite("z_hi", &ProfileParams::z_hi)
      .def_readwrite("lx", &ProfileParams::lx)
      .def_readwrite("ly", &ProfileParams::ly)
      .def_readwrite("d", &ProfileParams::d)
      .def_readwrite("width", &ProfileParams::width)
      .def_readwrite("z_base", &ProfileParams::z_base);

  py::class_<ProfileSnapshot> s(m, "ProfileSnapshot", "Time-averaged depth profile; columns are read-only numpy views");
  s.def_readonly("d", &ProfileSnapshot::d)
      .def_readonly("width", &ProfileSnapshot::width)
      .def_readonly("z_base", &ProfileSnapshot::z_base)
      .def_readonly("samples", &ProfileSnapshot::samples)
      .def_readonly("contact_samples", &ProfileSnapshot::contact_samples)
      .def("__len__", &ProfileSnapshot::size);
  def_array(s, "z", &ProfileSnapshot::z, "slab centres, m");
  def_array(s, "phi", &ProfileSnapshot::phi, "volume fraction");
  def_array(s, "vx", &ProfileSnapshot::vx, "mass-weighted mean velocity, m/s");
  def_array(s, "vy", &ProfileSnapshot::vy, "m/s");
  def_array(s, "vz", &ProfileSnapshot::vz, "m/s");
  def_array(s, "dvx2", &ProfileSnapshot::dvx2, "<(v_x - v_x(slab))^2>, m^2/s^2");
  def_array(s, "dvx2_local", &ProfileSnapshot::dvx2_local, "the same about the local mean profile, m^2/s^2");
  def_array(s, "dvy2", &ProfileSnapshot::dvy2, "m^2/s^2");
  def_array(s, "dvz2", &ProfileSnapshot::dvz2, "m^2/s^2");
  def_array(s, "gammadot", &ProfileSnapshot::gammadot, "d v_x / dz, 1/s");
  def_array(s, "rho_p", &ProfileSnapshot::rho_p, "grain material density, kg/m^3");
  def_array(s, "sigma_kinetic", &ProfileSnapshot::sigma_kinetic, "(n, 3, 3), compression positive, Pa");
  def_array(s, "sigma", &ProfileSnapshot::sigma, "(n, 3, 3) kinetic + contact, compression positive, Pa");
  def_array(s, "pressure", &ProfileSnapshot::pressure, "P = sigma_zz, Pa");
  def_array(s, "mu", &ProfileSnapshot::mu, "-sigma_xz / P");
  def_array(s, "inertial", &ProfileSnapshot::inertial, "inertial number I");
  s.def("free_surface", &ProfileSnapshot::free_surface, "z where phi falls below half its bulk value, m")
      .def("thickness", &ProfileSnapshot::thickness, "free surface minus z_base, m")
      .def(
          "bulk_average",
          [](const ProfileSnapshot& p, const Array& col, real z_surface, std::optional<real> margin) {
            const auto c = column_of(p, col);
            return margin ? p.bulk_average(c, z_surface, *margin) : p.bulk_average(c, z_surface);
          },
          py::arg("column"), py::arg("z_surface"), py::arg("margin") = py::none(),
          "mean over the slabs inside [z_base + margin, z_surface - margin]; margin defaults to 2 d");

  py::class_<Binner>(m, "ProfileBinner", "Slab-averaged profiles of a layer flowing along +x on a bed normal to z")
      .def(py::init<const ProfileParams&, const std::string&>(), py::arg("params"), py::arg("weight") = "exact")
      .def(py::init([](const py::kwargs& kw) {
             py::dict rest(kw);
             const std::string weight = rest.contains("weight") ? rest.attr("pop")("weight").cast<std::string>() : "exact";
             return Binner(from_kwargs<ProfileParams>(rest), weight);
           }),
           "ProfileBinner(z_lo=..., z_hi=..., lx=..., ly=..., d=..., width=0, z_base=None, weight='exact')")
      .def("add_sample", &Binner::add, py::arg("x"), py::arg("v"), py::arg("radius"), py::arg("mass"),
           py::arg("contact_i") = py::none(), py::arg("contact_branch") = py::none(),
           py::arg("contact_force") = py::none(),
           "One time sample: x, v (n, 3), radius, mass (n,); contacts optional: index of the grain the force acts "
           "on (k,), branch x_i - x_j (k, 3), force on i (k, 3)")
      .def("merge", &Binner::merge, py::arg("other"))
      .def("snapshot", &Binner::snapshot)
      .def_property_readonly("slab_count", &Binner::slab_count)
      .def_property_readonly("samples", &Binner::samples)
      .def_property_readonly("contact_samples", &Binner::contact_samples)
      .def_property_readonly("params", &Binner::params);
}

}  // namespace rheodem::python
