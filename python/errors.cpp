// C++ exceptions as Python exceptions with the C++ message:
//   rheodem::ParameterError -> rheodem.ParameterError, a ValueError with .parameter, .value, .allowed
//   io::DumpError           -> rheodem.DumpError, a RuntimeError
//   io::CheckpointError     -> rheodem.CheckpointError, a RuntimeError
// Other std exceptions keep pybind11's mapping (invalid_argument -> ValueError, the rest ->
// RuntimeError), so nothing thrown in C++ ends the interpreter.
#include "common.hpp"

#include "rheodem/io/checkpoint.hpp"
#include "rheodem/io/lammps_dump_reader.hpp"

namespace rheodem::python {

void bind_errors(py::module_& m) {
  py::register_exception<io::DumpError>(m, "DumpError", PyExc_RuntimeError);
  py::register_exception<io::CheckpointError>(m, "CheckpointError", PyExc_RuntimeError);
  // Kept for the module's lifetime, as pybind11's register_exception keeps its own types.
  static py::handle parameter_error = py::exception<ParameterError>(m, "ParameterError", PyExc_ValueError).release();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ParameterError& e) {
      py::object err = py::reinterpret_borrow<py::object>(parameter_error)(e.what());
      const ParameterParts parts = parts_of(e);
      err.attr("parameter") = parts.parameter;
      err.attr("value") = parts.value;
      err.attr("allowed") = parts.allowed;
      PyErr_SetObject(parameter_error.ptr(), err.ptr());
    }
  });
}

}  // namespace rheodem::python
