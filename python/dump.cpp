// The LAMMPS/LIGGGHTS text-dump reader (io/lammps_dump_reader.hpp): frames one at a time, their
// columns as numpy arrays viewing the frame in place.
#include "common.hpp"

#include <memory>
#include <sstream>

#include "rheodem/io/lammps_dump_reader.hpp"

namespace rheodem::python {

namespace {

// A reader over a file, or over text kept alive here (for dumps already in memory).
class Reader {
 public:
  explicit Reader(const std::string& path) : r_(std::make_unique<io::DumpReader>(path)) {}
  Reader(std::string text, const std::string& name)
      : text_(std::make_unique<std::istringstream>(std::move(text))), r_(std::make_unique<io::DumpReader>(*text_, name)) {}
  io::DumpFrame next() {
    io::DumpFrame f;
    if (!r_->next(f)) throw py::stop_iteration();
    return f;
  }
  const io::DumpReader& reader() const { return *r_; }

 private:
  std::unique_ptr<std::istringstream> text_;
  std::unique_ptr<io::DumpReader> r_;
};

const std::vector<double>& column(const io::DumpFrame& f, const std::string& name) {
  const auto* c = f.column(name);
  if (!c) throw py::key_error("dump frame has no column '" + name + "' (it has: " + py::str(py::cast(f.columns)).cast<std::string>() + ")");
  return *c;
}

}  // namespace

void bind_dump(py::module_& m) {
  py::class_<io::DumpFrame> f(m, "DumpFrame", "One frame of a text dump; f['vx'] is a column as a numpy array");
  f.def_readonly("timestep", &io::DumpFrame::timestep)
      .def_readonly("time", &io::DumpFrame::time, "ITEM: TIME, NaN when the dump has none")
      .def_readonly("atoms", &io::DumpFrame::atoms)
      .def_readonly("columns", &io::DumpFrame::columns)
      .def_property_readonly("lo", [](py::object self) { const auto& fr = self.cast<const io::DumpFrame&>(); return view(fr.lo.data(), {3}, {sizeof(double)}, self); })
      .def_property_readonly("hi", [](py::object self) { const auto& fr = self.cast<const io::DumpFrame&>(); return view(fr.hi.data(), {3}, {sizeof(double)}, self); })
      .def_property_readonly("periodic", [](const io::DumpFrame& fr) { return py::make_tuple(fr.periodic[0], fr.periodic[1], fr.periodic[2]); })
      .def("__getitem__", [](py::object self, const std::string& name) { return view(column(self.cast<const io::DumpFrame&>(), name), self); },
           py::arg("column"))
      .def("__contains__", &io::DumpFrame::has, py::arg("column"))
      .def("has", &io::DumpFrame::has, py::arg("column"))
      .def("arrays", [](py::object self) {
        const auto& fr = self.cast<const io::DumpFrame&>();
        py::dict d;
        for (std::size_t c = 0; c < fr.columns.size(); ++c) d[py::str(fr.columns[c])] = view(fr.values[c], self);
        return d;
      }, "every column: a dict of numpy arrays")
      .def("positions", [](const io::DumpFrame& fr, bool unwrapped) {
        auto x = fr.positions(unwrapped);
        if (x.empty() && fr.atoms > 0)
          throw py::key_error("dump frame has no positions (x/xu/xs/xsu for all three axes)");
        return own(std::move(x));
      }, py::arg("unwrapped") = true, "(n, 3): unwrapped where the dump has them (xu, xsu), else wrapped (x, xs)")
      .def("vectors", [](const io::DumpFrame& fr, const std::string& a, const std::string& b, const std::string& c) {
        for (const auto* n : {&a, &b, &c}) column(fr, *n);  // a KeyError naming the missing one
        return own(fr.vectors(a, b, c));
      }, py::arg("a"), py::arg("b"), py::arg("c"), "three columns as (n, 3), e.g. ('vx', 'vy', 'vz')")
      .def("radii", [](const io::DumpFrame& fr) {
        if (!fr.has("radius") && !fr.has("diameter")) throw py::key_error("dump frame has neither radius nor diameter");
        return own(fr.radii());
      });

  py::class_<Reader>(m, "DumpReader", "Iterates over the frames of a LAMMPS text dump (dump custom / atom)")
      .def(py::init<const std::string&>(), py::arg("path"))
      .def_static("from_text", [](std::string text, const std::string& name) { return std::make_unique<Reader>(std::move(text), name); },
                  py::arg("text"), py::arg("name") = "<text>", "A reader over dump text held in memory")
      .def("__iter__", [](py::object self) { return self; })
      .def("__next__", &Reader::next)
      .def_property_readonly("frames_read", [](const Reader& r) { return r.reader().frames_read(); })
      .def_property_readonly("path", [](const Reader& r) { return r.reader().path(); });
  m.def(
      "read_dump",
      [](const std::string& path) {
        Reader r(path);
        py::list frames;
        while (true) {
          try {
            frames.append(r.next());
          } catch (const py::stop_iteration&) {
            break;
          }
        }
        return frames;
      },
      py::arg("path"), "Every frame of a dump file, as a list of DumpFrame");
}

}  // namespace rheodem::python
