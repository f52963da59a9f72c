#pragma once
// Drawing a run's plots with the plot script, for the programs that draw plots.
// RHEODEM_BIN_TO_DATA (the data directory relative to the installed program) and
// RHEODEM_SOURCE_DIR are set by examples/CMakeLists.txt.
#include <cstdio>
#include <filesystem>
#include <string>

#include "rheodem/io/process.hpp"

namespace plots {

// The last non-empty line of a program's stderr: its own account of why it failed.
inline std::string last_line(const std::string& text) {
  const auto end = text.find_last_not_of(" \n\r\t");
  if (end == std::string::npos) return "";
  const auto start = text.find_last_of('\n', end);
  return text.substr(start == std::string::npos ? 0 : start + 1, end - (start == std::string::npos ? 0 : start + 1) + 1);
}

struct Interpreter {
  std::string path;     // empty: none can run the plots
  std::string why_not;  // then what each candidate said when it imported numpy and matplotlib
};

// The interpreter for the plots: python3 from PATH when it imports numpy and matplotlib, else
// Debian's /usr/bin/python3 (often the one that has them).
inline Interpreter plotting_python() {
  Interpreter found;
  for (const char* py : {"python3", "/usr/bin/python3"}) {
    const auto probe = rheodem::io::run_program_capturing_stderr({py, "-c", "import numpy, matplotlib"});
    if (probe.result.exit_code == 0) return {py, ""};
    found.why_not += (found.why_not.empty() ? "" : "; ") + std::string(py) + ": " +
                     (probe.result.started ? last_line(probe.err) : "not found");
  }
  return found;
}

// The plot script: installed beside the program (PREFIX/share/rheodem/, found from the program's
// own path, so any prefix works), else the source tree the program was built from.
inline std::filesystem::path plot_script(const std::string& name = "plot_incline.py") {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = self.parent_path() / RHEODEM_BIN_TO_DATA / name;
    if (fs::is_regular_file(installed, ec)) return installed.lexically_normal();
  }
  const fs::path source = fs::path(RHEODEM_SOURCE_DIR) / "scripts" / name;
  return fs::is_regular_file(source, ec) ? source : fs::path();
}

// Draws the plots of the outputs in `out` with the plot script `script_name` (scripts/). On
// stderr: why they were skipped, or the script's own messages (figures it skipped, its errors)
// and, when it failed, that the plots failed and why.
inline void draw(const char* program, const std::filesystem::path& out, const std::string& script_name = "plot_incline.py") {
  const std::filesystem::path script = plot_script(script_name);
  if (script.empty()) {
    std::fprintf(stderr, "plots skipped: %s is neither installed beside this program nor in its source tree\n",
                 script_name.c_str());
    return;
  }
  const Interpreter py = plotting_python();
  if (py.path.empty()) {
    std::fprintf(stderr, "plots skipped: no python3 imports numpy and matplotlib (%s); apt-get install python3-matplotlib\n",
                 py.why_not.c_str());
    return;
  }
  const auto run = rheodem::io::run_program_capturing_stderr({py.path, script.string(), out.string()});
  std::fputs(run.err.c_str(), stderr);
  if (run.result.exit_code == 0) return;
  const std::string why = last_line(run.err);
  std::fprintf(stderr, "%s: warning: the plots failed (%s exit status %d)%s%s; the other outputs are complete\n", program,
               script.filename().c_str(), run.result.exit_code, why.empty() ? "" : ": ", why.c_str());
}

}  // namespace plots
