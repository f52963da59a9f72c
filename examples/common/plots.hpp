#pragma once
// Finding the plot script and a Python that can run it, for the programs that draw plots.
// RHEODEM_BIN_TO_DATA (the data directory relative to the installed program) and
// RHEODEM_SOURCE_DIR are set by examples/CMakeLists.txt.
#include <filesystem>
#include <string>

#include "rheodem/io/process.hpp"

namespace plots {

// The interpreter for the plots: python3 from PATH when it has numpy and matplotlib, else
// Debian's /usr/bin/python3 (often the one that has them); empty when neither has.
inline std::string plotting_python() {
  for (const char* py : {"python3", "/usr/bin/python3"})
    if (rheodem::io::run_program({py, "-c", "import numpy, matplotlib"}, true).exit_code == 0) return py;
  return "";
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

}  // namespace plots
