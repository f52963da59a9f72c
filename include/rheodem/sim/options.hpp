#pragma once
// The options of a Simulator (sim/simulator.hpp), checked by its constructor.
#include "rheodem/core/vec.hpp"

namespace rheodem {

// How a frozen grain counts in the effective mass m* of a contact with a mobile grain.
enum class FrozenMass {
  mobile_mass,  // m* = m of the mobile grain: LIGGGHTS with the base in a `fix freeze` group
  two_body,     // m* = m_i m_j / (m_i + m_j): LIGGGHTS when the base is merely not integrated
};

struct SimulatorOptions {
  real dt = 1e-6;                              // time step, s
  real skin = 0.1e-3;                          // neighbour skin, m
  FrozenMass frozen_mass = FrozenMass::mobile_mass;
  bool sort_on_rebuild = true;                 // re-sort grains in cell order at each rebuild
  bool relative_rebuild = true;                // rebuild on displacements relative to the mean flow
                                               // (false: lab-frame "moved > skin/2", as LIGGGHTS)
  int threads = 1;                             // pair-loop threads (OpenMP); 0 = OpenMP's default
  bool batch_kernels = true;                   // SIMD contact kernels over blocks of contacts where the
                                               // law and friction provide them (contact/batch.hpp);
                                               // false: the scalar kernels (the reference path)
  bool balance_threads = true;                 // split the grains between threads by their measured speed
                                               // (false: equal listed pairs); the results are the
                                               // same either way, bit for bit
  bool time_phases = false;                    // accumulate wall-clock seconds per phase (phase_times())
  real max_overlap_fraction = 0.3;             // fault when an overlap exceeds this fraction of the smaller radius
                                               // (E = 1 MPa grains meeting at 1 m/s reach 0.17)
};

}  // namespace rheodem
