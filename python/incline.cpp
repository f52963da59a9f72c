// rheodem.incline: the incline program (examples/incline/program.hpp) run in-process, its options
// as keywords (theta=24, H=10, mu_s=0.5, out="runs/a"), the summary returned as a dict with the
// profiles as numpy arrays.
#include "common.hpp"

#include <mutex>
#include <regex>

#include "program.hpp"

namespace rheodem::python {

namespace {

// A run that did not finish: the program's exit status and its error lines.
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The keywords, from the program's option table: each is the flag without "--", '-' written '_'.
std::string keyword_of(const std::string& flag) {
  std::string k = flag.substr(2);
  std::replace(k.begin(), k.end(), '-', '_');
  return k;
}
// The keywords taking a value.
const std::vector<std::string>& value_keywords() {
  static const std::vector<std::string> k = [] {
    std::vector<std::string> v;
    for (const auto& f : incline::flags())
      if (!f.is_switch()) v.push_back(keyword_of(f.name));
    return v;
  }();
  return k;
}
// Switches: True gives the flag (plots=False gives --no-plots).
const std::vector<std::string>& switch_keywords() {
  static const std::vector<std::string> k = [] {
    std::vector<std::string> v;
    for (const auto& f : incline::flags())
      if (f.is_switch()) v.push_back(f.name == "--no-plots" ? "plots" : keyword_of(f.name));
    return v;
  }();
  return k;
}

std::string flag_of(std::string keyword) {
  std::replace(keyword.begin(), keyword.end(), '_', '-');
  return "--" + keyword;
}
// Every "--some-flag" in a message written as the keyword some_flag.
std::string as_keywords(const std::string& text) {
  static const std::regex flag("--([A-Za-z][A-Za-z-]*)");
  std::string out;
  auto it = std::sregex_iterator(text.begin(), text.end(), flag);
  std::size_t last = 0;
  for (; it != std::sregex_iterator(); ++it) {
    out += text.substr(last, static_cast<std::size_t>(it->position()) - last);
    std::string k = (*it)[1].str();
    std::replace(k.begin(), k.end(), '-', '_');
    out += k;
    last = static_cast<std::size_t>(it->position() + it->length());
  }
  return out + text.substr(last);
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// The command line of the keywords (an argument vector: nothing passes through a shell).
std::vector<std::string> arguments(const py::kwargs& kw) {
  std::vector<std::string> args;
  const auto& values = value_keywords();
  const auto& switches = switch_keywords();
  for (auto [key, value] : kw) {
    const auto name = py::str(key).cast<std::string>();
    const bool is_switch = std::find(switches.begin(), switches.end(), name) != switches.end();
    if (!is_switch && std::find(values.begin(), values.end(), name) == values.end())
      throw py::type_error("incline.run: unknown keyword '" + name + "' (options: " + join(values) + ", " + join(switches) + ")");
    if (is_switch) {
      if (!py::isinstance<py::bool_>(value)) throw ParameterError(name, py::repr(value).cast<std::string>(), "True or False");
      const bool on = value.cast<bool>();
      if (name == "plots") {
        if (!on) args.push_back("--no-plots");
      } else if (on) {
        args.push_back(flag_of(name));
      }
      continue;
    }
    if (value.is_none() || py::isinstance<py::bool_>(value))
      throw ParameterError(name, py::repr(value).cast<std::string>(), "a number or a string");
    // str() of a Python float is its shortest exact form; paths may be os.PathLike
    const py::object text = py::hasattr(value, "__fspath__") ? py::module_::import("os").attr("fspath")(value) : py::str(value);
    args.push_back(flag_of(name));
    args.push_back(py::str(text).cast<std::string>());
  }
  return args;
}

// The program's own checks of the keywords, so a bad value is a ParameterError naming the keyword.
incline::Options parsed(const std::vector<std::string>& args) {
  try {
    return incline::parse(args);
  } catch (const ParameterError& e) {
    const ParameterParts p = parts_of(e);
    if (p.value.empty()) throw ParameterError(as_keywords(p.parameter), "", as_keywords(e.what()));
    throw ParameterError(as_keywords(p.parameter), as_keywords(p.value), as_keywords(p.allowed));
  }
}

// The profiles.csv columns as 1-d float64 arrays, in the file's column order.
py::dict profile_arrays(analysis::ProfileSnapshot::Columns&& columns) {
  py::dict d;
  for (auto& [name, values] : columns) d[py::str(name)] = own(std::move(values));
  return d;
}

py::object run(const py::kwargs& kw) {
  const std::vector<std::string> args = arguments(kw);
  const incline::Options o = parsed(args);
  int status = 0;
  std::string errors;
  analysis::ProfileSnapshot::Columns profiles;
  {
    // One run at a time in a process: the interrupt flag and the signal handlers are the process's.
    static std::mutex one_run;
    py::gil_scoped_release released;
    const std::lock_guard<std::mutex> lock(one_run);
    status = incline::run(args);
    errors = incline::g_last_error;
    profiles = std::move(incline::g_last_profiles);
    incline::g_last_profiles.clear();
  }
  if (status == 130) {  // Ctrl-C or SIGTERM: a checkpoint was written, the run can be continued
    PyErr_SetString(PyExc_KeyboardInterrupt, errors.c_str());
    throw py::error_already_set();
  }
  if (status != 0) throw RunError("incline exited with status " + std::to_string(status) + ": " + errors);
  if (!o.export_liggghts.empty() || !o.export_lammps.empty()) return py::none();  // the run stopped at the export: no summary
  // a restart writes next to its checkpoint, a fresh run into out
  namespace fs = std::filesystem;
  const fs::path out = o.restart.empty() ? fs::path(o.out) : fs::weakly_canonical(fs::absolute(o.restart)).parent_path();
  const py::object file = py::module_::import("builtins").attr("open")((out / "summary.json").string());
  py::dict summary = py::module_::import("json").attr("load")(file);
  file.attr("close")();
  summary["profiles"] = profile_arrays(std::move(profiles));
  return summary;
}

}  // namespace

void bind_incline(py::module_& m) {
  py::module_ sub = m.def_submodule("incline", "The inclined-plane program (examples/incline) in-process");
  py::register_exception<RunError>(sub, "RunError", PyExc_RuntimeError);
  sub.def("run", &run,
          "Runs the incline program with its options as keywords (theta=24, H=10, lx=20, mu_s=0.5, out='DIR', "
          "quiet=True, plots=False, ...; see usage()) and returns DIR/summary.json as a dict, with one key more: "
          "'profiles', the columns of DIR/profiles.csv (name -> 1-d float64 array, one value per slab, at full "
          "precision where the file has 10 digits). None with export_liggghts or export_lammps, which stop once the deck is written. "
          "A bad value raises rheodem.ParameterError naming the keyword and its range; a run that fails raises "
          "incline.RunError.");
  sub.def(
      "check", [](const py::kwargs& kw) { parsed(arguments(kw)); },
      "The checks run() makes of its keywords, without running: raises as run() would for an unknown keyword "
      "(TypeError) or a bad value (rheodem.ParameterError); returns None.");
  sub.def("usage", [] { return incline::usage(); }, "The program's --help text (flag --x-y is keyword x_y)");
  sub.attr("keywords") = py::make_tuple(py::cast(value_keywords()), py::cast(switch_keywords()));
}

}  // namespace rheodem::python
