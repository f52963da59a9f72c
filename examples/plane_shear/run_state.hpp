#pragma once
// What a plane_shear checkpoint keeps besides the simulator, the top wall's state and the profile
// sums: the phase, the steps done in it, the step counts fixed at the phase changes, the
// measurement's sums and the length of the dump written so far (docs/plane-shear.md).
#include <cstdint>
#include <vector>

#include "rheodem/core/vec.hpp"
#include "rheodem/io/checkpoint.hpp"

namespace plane_shear {

enum class Phase : std::int32_t { compress, shear, measure, done };

struct RunState {
  Phase phase = Phase::compress;
  std::uint64_t phase_steps = 0;  // steps done in the shear phase
  double last_gap = 0;            // compression: the gap at the last check, m
  bool compressed = false;
  double gap_compressed = 0;                         // m
  std::uint64_t transient = 0, ramp = 0;             // shear steps, of which the ramp's
  std::uint64_t measure = 0, every = 0, n_samples = 0;
  double top0 = 0;  // the top of the profile range's reference: the top wall's surface when the measurement began, m
  rheodem::Vec3 force = rheodem::Vec3::Zero();
  std::vector<rheodem::Vec3> block_force;
  double gap_sum = 0, w_sum = 0;
  std::uint64_t done = 0, sample = 0;  // measured steps and profile samples
  double wall_before = 0;              // wall time of the run before its last restart, s
  std::int32_t restarts = 0;
  std::uint64_t dump_bytes = 0;        // length of DIR/dump.lammpstrj at the checkpoint

  void write(rheodem::io::ByteWriter& w) const {
    w.put(static_cast<std::int32_t>(phase)), w.put(phase_steps), w.put(last_gap), w.put<std::uint8_t>(compressed);
    w.put(gap_compressed), w.put(transient), w.put(ramp), w.put(measure), w.put(every), w.put(n_samples), w.put(top0);
    w.put(force), w.put_vector(block_force), w.put(gap_sum), w.put(w_sum), w.put(done), w.put(sample);
    w.put(wall_before), w.put(restarts), w.put(dump_bytes);
  }
  void read(rheodem::io::ByteReader& r) {
    const auto ph = r.get<std::int32_t>();
    if (ph < 0 || ph > static_cast<std::int32_t>(Phase::done)) throw rheodem::io::CheckpointError("checkpoint: unknown phase");
    phase = static_cast<Phase>(ph);
    phase_steps = r.get<std::uint64_t>(), last_gap = r.get<double>(), compressed = r.get<std::uint8_t>() != 0;
    gap_compressed = r.get<double>(), transient = r.get<std::uint64_t>(), ramp = r.get<std::uint64_t>();
    measure = r.get<std::uint64_t>(), every = r.get<std::uint64_t>(), n_samples = r.get<std::uint64_t>();
    top0 = r.get<double>(), force = r.get<rheodem::Vec3>(), block_force = r.get_vector<rheodem::Vec3>();
    gap_sum = r.get<double>(), w_sum = r.get<double>(), done = r.get<std::uint64_t>(), sample = r.get<std::uint64_t>();
    wall_before = r.get<double>(), restarts = r.get<std::int32_t>(), dump_bytes = r.get<std::uint64_t>();
    if (phase_steps > transient || done > measure || ramp > transient || (measure > 0 && every == 0))
      throw rheodem::io::CheckpointError("checkpoint: step counts out of range");
  }
};

}  // namespace plane_shear
