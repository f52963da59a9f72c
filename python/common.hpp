#pragma once
// Shared helpers of the Python bindings: numpy arrays in as spans (no copy when the array is
// already C-contiguous float64), C++ vectors out as numpy arrays (moved or viewed, never copied
// element by element), and keyword construction of the parameter structs.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "rheodem/core/error.hpp"
#include "rheodem/core/vec.hpp"

namespace rheodem::python {

namespace py = pybind11;

// The parts of a ParameterError, read back from its message
// "<parameter> = <value> is out of range; allowed: <allowed>" (empty when it has another form).
struct ParameterParts {
  std::string parameter, value, allowed;
};
inline ParameterParts parts_of(const ParameterError& e) {
  const std::string what = e.what(), head = e.parameter() + " = ", sep = " is out of range; allowed: ";
  const auto at = what.find(sep);
  if (at == std::string::npos || !what.starts_with(head)) return {e.parameter(), "", ""};
  return {e.parameter(), what.substr(head.size(), at - head.size()), what.substr(at + sep.size())};
}

// float64, C order; anything else (lists, float32, strided views) is converted once.
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

static_assert(sizeof(Vec3) == 3 * sizeof(double) && alignof(Vec3) <= alignof(double),
              "an (n, 3) float64 array is viewed as Vec3 in place");

inline std::string shape_of(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) s += (k ? ", " : "") + std::to_string(a.shape(k));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// Buffers not aligned for double (views into packed bytes, rare) are refused: reading them as
// double or Vec3 would be undefined behaviour.
inline void check_aligned(const Array& a, const std::string& name) {
  if (reinterpret_cast<std::uintptr_t>(a.data()) % alignof(double) != 0)
    throw ParameterError(name + " buffer", "not aligned for float64", "an aligned array (pass a.copy())");
}

// An (n, 3) array as n vectors. The span is valid while `a` lives.
inline std::span<const Vec3> vec3s(const Array& a, const std::string& name) {
  if (a.ndim() != 2 || a.shape(1) != 3) throw ParameterError(name + " shape", shape_of(a), "(n, 3)");
  check_aligned(a, name);
  return {reinterpret_cast<const Vec3*>(a.data()), static_cast<std::size_t>(a.shape(0))};
}
// A 1-d array (n,), optionally of a required length.
inline std::span<const double> reals(const Array& a, const std::string& name, py::ssize_t n = -1) {
  if (a.ndim() != 1) throw ParameterError(name + " shape", shape_of(a), "(n,)");
  if (n >= 0 && a.shape(0) != n) throw ParameterError(name + " length", std::to_string(a.shape(0)), std::to_string(n));
  check_aligned(a, name);
  return {a.data(), static_cast<std::size_t>(a.shape(0))};
}

// Read-only numpy view of memory owned by `base` (the Python object holding the C++ result).
template <class T>
py::array view(const T* data, std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides, py::handle base) {
  py::array a(py::dtype::of<T>(), std::move(shape), std::move(strides), data, base);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}
template <class T>
py::array view(const std::vector<T>& v, py::handle base) {
  return view(v.data(), {static_cast<py::ssize_t>(v.size())}, {sizeof(T)}, base);
}
inline py::array view(const std::vector<Vec3>& v, py::handle base) {
  return view(v.empty() ? nullptr : v[0].data(), {static_cast<py::ssize_t>(v.size()), 3},
              {sizeof(Vec3), sizeof(double)}, base);
}
// Eigen's 3x3 matrices are column-major: element (a, b) lies at a + 3 b.
inline py::array view(const std::vector<Mat3>& v, py::handle base) {
  return view(v.empty() ? nullptr : v[0].data(), {static_cast<py::ssize_t>(v.size()), 3, 3},
              {sizeof(Mat3), sizeof(double), 3 * sizeof(double)}, base);
}

// A vector moved into a numpy array that owns it.
template <class T>
py::array own(std::vector<T>&& v) {
  auto* p = new std::vector<T>(std::move(v));
  py::capsule owner(p, [](void* q) { delete static_cast<std::vector<T>*>(q); });
  if constexpr (std::is_same_v<T, Vec3>)
    return py::array(py::dtype::of<double>(), {static_cast<py::ssize_t>(p->size()), py::ssize_t{3}},
                     {static_cast<py::ssize_t>(sizeof(Vec3)), static_cast<py::ssize_t>(sizeof(double))},
                     p->empty() ? nullptr : p->data()->data(), owner);
  else
    return py::array(py::dtype::of<T>(), {static_cast<py::ssize_t>(p->size())}, {static_cast<py::ssize_t>(sizeof(T))},
                     p->data(), owner);
}

// A read-only array property of a bound result class, viewing the member in place.
template <class C, class V>
void def_array(py::class_<C>& cls, const char* name, V C::*member, const char* doc) {
  cls.def_property_readonly(
      name, [member](py::object self) { return view(self.cast<const C&>().*member, self); }, doc);
}

// T(**kwargs): the defaults of the C++ struct, then each keyword set as an attribute; an unknown
// keyword is a TypeError naming it (a typo must not be silently ignored).
template <class T>
T from_kwargs(const py::kwargs& kw) {
  py::object o = py::cast(T{});
  for (auto [key, value] : kw) {
    const auto name = py::str(key).cast<std::string>();
    if (name.starts_with("_") || !py::hasattr(o, key))
      throw py::type_error(std::string(py::str(o.get_type().attr("__name__"))) + ": unknown keyword '" + name + "'");
    o.attr(key) = value;
  }
  return o.cast<T>();
}
template <class T, class Cls>
void def_kwargs_init(Cls& cls) {
  cls.def(py::init([](const py::kwargs& kw) { return from_kwargs<T>(kw); }));
}

// Every binding area registers itself into the one module.
void bind_errors(py::module_& m);
void bind_profile(py::module_& m);
void bind_correlation(py::module_& m);
void bind_fit(py::module_& m);
void bind_structure(py::module_& m);
void bind_dump(py::module_& m);
void bind_incline(py::module_& m);

}  // namespace rheodem::python
