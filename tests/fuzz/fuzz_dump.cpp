// libFuzzer harness for the LAMMPS dump reader: any input must read as frames or end in a
// DumpError, never crash or read out of bounds, whatever the counts and columns claim.
#include <cstdint>
#include <sstream>
#include <string>

#include "rheodem/io/lammps_dump_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  rheodem::io::DumpReader r(in, "fuzz input");
  rheodem::io::DumpFrame f;
  try {
    while (r.next(f)) {
      (void)f.positions();
      (void)f.vectors("vx", "vy", "vz");
      (void)f.radii();
    }
  } catch (const rheodem::io::DumpError&) {
  }
  return 0;
}
