#pragma once
// The incline program's state besides the simulator: phases, the time series, the bulk numbers of
// a profile, what a checkpoint keeps (RunState), the interrupt flag, the four compositions.
#include <sched.h>

#include <atomic>
#include <cstdarg>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <thread>

#include "../common/flow_outputs.hpp"
#include "../common/plots.hpp"
#include "options.hpp"
#include "rheodem/analysis/bagnold.hpp"
#include "rheodem/analysis/block_average.hpp"
#include "rheodem/analysis/cluster_length.hpp"
#include "rheodem/analysis/correlator.hpp"
#include "rheodem/analysis/kubo.hpp"
#include "rheodem/analysis/layering.hpp"
#include "rheodem/analysis/local_structure.hpp"
#include "rheodem/analysis/msd.hpp"
#include "rheodem/analysis/scaling_model.hpp"
#include "rheodem/analysis/profile_binning.hpp"
#include "rheodem/io/atomic_file.hpp"
#include "rheodem/io/checkpoint.hpp"
#include "rheodem/io/directory_lock.hpp"
#include "rheodem/io/lammps_dump.hpp"
#include "rheodem/io/process.hpp"
#include "rheodem/io/progress.hpp"
#include "rheodem/io/vtu.hpp"
#include "rheodem/setup/protocol.hpp"

namespace incline {

namespace fs = std::filesystem;
using namespace rheodem;

inline std::atomic<bool> g_interrupted{false};
// The first Ctrl-C or SIGTERM asks for a checkpoint and a clean stop; a second one ends the
// process at once (the last checkpoint on disk is intact).
extern "C" inline void on_signal(int sig) {
  g_interrupted = true;
  std::signal(sig, SIG_DFL);
}

using FrictionalSim = Simulator<contact::Hertz, presets::FrictionalFriction, boundary::PeriodicXY>;
using FrictionlessSim = Simulator<contact::Hertz, contact::friction::None, boundary::PeriodicXY>;
using ConsistentFrictionalSim = presets::ConsistentHertz;
using ConsistentFrictionlessSim = Simulator<contact::HertzClamped, contact::friction::None, boundary::PeriodicXY>;

enum class Phase : std::int32_t { settle, tilt, transient, measure, done };
inline const char* phase_name(Phase p) {
  switch (p) {
    case Phase::settle: return "settle";
    case Phase::tilt: return "tilt";
    case Phase::transient: return "transient";
    case Phase::measure: return "measure";
    default: return "done";
  }
}

struct TsRow {
  double t;
  std::int32_t phase;
  double theta, vx, ke;
  std::int32_t state;
};

using flow::BulkValues;
using flow::bulk_values;

// Everything besides the simulator that a restart needs.
struct RunState {
  setup::RoughBase base;
  Phase phase = Phase::settle;
  std::uint64_t phase_steps = 0;
  double settled_top = 0, settle_time = 0, t_tilt_end = 0, t_steady = -1, t_measure_start = -1;
  setup::FlowState state = setup::FlowState::transient;
  double wall_before = 0;  // wall time of this run before its last restart, s
  int restarts = 0;        // times it was continued from a checkpoint
  std::vector<TsRow> timeseries;
  std::uint64_t dump_bytes = 0;
  // structure, summed over the frames analysed during the measurement (docs/structure.md)
  struct StructureSums {
    double q6 = 0, qbar6 = 0, crystal = 0, layering_upper = 0, crystal_upper = 0;
    std::int32_t frames = 0;
  } structure;
  std::string parent;            // the state.ckpt a continued run started from (empty: a fresh run)
  std::uint64_t steps_before = 0;  // the simulator's steps when this run began (its parent's)

  void write(io::ByteWriter& w) const {
    w.put<std::uint64_t>(base.grains.size());
    for (const auto& [x, r] : base.grains) w.put(x), w.put(r);
    w.put(base.coverage), w.put(base.top_z), w.put(base.roughness_rms), w.put(base.mean_gap);
    w.put(static_cast<std::int32_t>(phase)), w.put(phase_steps);
    w.put(settled_top), w.put(settle_time), w.put(t_tilt_end), w.put(t_steady), w.put(t_measure_start);
    w.put(static_cast<std::int32_t>(state)), w.put(wall_before), w.put<std::int32_t>(restarts + 1);  // (stored: the processes so far)
    w.put_vector(timeseries);
    w.put(dump_bytes);
    w.put(structure);
    w.put_string(parent);
    w.put(steps_before);
  }
  void read(io::ByteReader& r) {
    const auto nb = r.get<std::uint64_t>();
    if (nb > r.remaining() / 32) throw io::CheckpointError("checkpoint: base grain count corrupted");
    base.grains.clear();
    for (std::uint64_t k = 0; k < nb; ++k) {
      const Vec3 x = r.get<Vec3>();
      base.grains.push_back({x, r.get<double>()});
    }
    base.coverage = r.get<double>(), base.top_z = r.get<double>(), base.roughness_rms = r.get<double>();
    base.mean_gap = r.get<double>();
    const auto ph = r.get<std::int32_t>();
    if (ph < 0 || ph > static_cast<std::int32_t>(Phase::done)) throw io::CheckpointError("checkpoint: unknown phase");
    phase = static_cast<Phase>(ph);
    phase_steps = r.get<std::uint64_t>();
    settled_top = r.get<double>(), settle_time = r.get<double>(), t_tilt_end = r.get<double>();
    t_steady = r.get<double>(), t_measure_start = r.get<double>();
    const auto st = r.get<std::int32_t>();
    if (st < 0 || st > static_cast<std::int32_t>(setup::FlowState::undetermined))
      throw io::CheckpointError("checkpoint: unknown flow state");
    state = static_cast<setup::FlowState>(st);
    wall_before = r.get<double>();
    restarts = r.get<std::int32_t>();  // the processes before this one
    timeseries = r.get_vector<TsRow>();
    dump_bytes = r.get<std::uint64_t>();
    structure = r.get<StructureSums>();
    parent = r.get_string();
    steps_before = r.get<std::uint64_t>();
  }
};

inline double layer_top(const ParticleStore& p) {
  double z = 0;
  for (std::size_t i = 0; i < p.n_mobile(); ++i) z = std::max(z, p.x[i][2] + p.radius[i]);
  return z;
}

}  // namespace incline
