#pragma once
// plane_shear's particle dump, DIR/dump.lammpstrj: LAMMPS text frames in the incline's columns
// (io/lammps_dump.hpp; OVITO and rheodem-analyse read them), the walls' glued grains with
// mobile = 0. A checkpoint records the dump's length; a restart keeps the frames written before
// its checkpoint and drops any written after it, so the dump of a restarted run is the
// uninterrupted run's. Every write is checked: a failed one is an io::OutputError.
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "rheodem/io/atomic_file.hpp"
#include "rheodem/io/checkpoint.hpp"
#include "rheodem/io/lammps_dump.hpp"

namespace plane_shear {

class DumpFile {
 public:
  // A fresh run (bytes = 0) starts an empty dump; a restart continues the dump of `bytes` bytes
  // its checkpoint recorded. A dump shorter than that (moved, truncated, another directory) is
  // refused: padding it would put zeros into the trajectory.
  DumpFile(std::filesystem::path path, std::uint64_t bytes) : path_(std::move(path)) {
    namespace fs = std::filesystem;
    if (bytes > 0) {
      std::error_code ec;
      const auto size = fs::file_size(path_, ec);
      if (ec || size < bytes)
        throw rheodem::io::CheckpointError(path_.string() + " holds " + (ec ? std::string("nothing") : std::to_string(size) + " bytes") +
                                           ", but the checkpoint continues a dump of " + std::to_string(bytes) +
                                           " bytes: restore the run's dump next to its checkpoint, or start the run afresh");
      fs::resize_file(path_, bytes, ec);
      if (ec) throw rheodem::io::OutputError("cannot truncate " + path_.string() + " to its checkpointed length: " + ec.message());
      f_.open(path_, std::ios::in | std::ios::out | std::ios::binary);
    } else {
      f_.open(path_, std::ios::out | std::ios::trunc | std::ios::binary);
    }
    if (!f_) throw rheodem::io::OutputError("cannot open " + path_.string() + " for writing");
    f_.seekp(static_cast<std::streamoff>(bytes));
    if (!f_) throw rheodem::io::OutputError("cannot seek in " + path_.string());
  }

  // Appends the simulator's grains now, in id order; the box's z range spans every grain.
  template <class Sim>
  void frame(const Sim& sim) {
    const auto& p = sim.particles();
    rheodem::real zlo = std::numeric_limits<rheodem::real>::max(), zhi = std::numeric_limits<rheodem::real>::lowest();
    for (std::size_t i = 0; i < p.size(); ++i) {
      zlo = std::min(zlo, p.x[i][2] - p.radius[i]);
      zhi = std::max(zhi, p.x[i][2] + p.radius[i]);
    }
    rheodem::io::write_lammps_dump_frame(f_, p, sim.boundary().domain(), zlo, zhi, static_cast<long>(sim.step_count()),
                                         sim.time(), [&](std::uint32_t id) { return sim.index_of(id); });
    if (!f_) throw rheodem::io::OutputError("cannot write " + path_.string() + " (disk full?)");
  }

  // Flushes the dump to disk and returns its length, for the checkpoint about to record it; a
  // length that cannot be known is an error now, never a wrong length stored for a restart.
  std::uint64_t sync() {
    f_.flush();
    const auto pos = f_.tellp();
    if (!f_ || pos < 0) throw rheodem::io::OutputError("cannot write " + path_.string() + ": the write or its length failed (disk full?)");
    rheodem::io::fsync_file(path_);
    return static_cast<std::uint64_t>(pos);
  }

  // Closes the dump, on disk.
  void close() {
    f_.close();
    if (f_.fail()) throw rheodem::io::OutputError("cannot write " + path_.string() + ": close failed");
    rheodem::io::fsync_file(path_);
  }

 private:
  std::filesystem::path path_;
  std::fstream f_;
};

}  // namespace plane_shear
