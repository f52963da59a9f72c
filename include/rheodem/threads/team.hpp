#pragma once
// The team of threads of the simulator's parallel regions: how many, and which one is calling.
#include <algorithm>
#include <cstddef>
#include <string>

#include "rheodem/core/error.hpp"

#ifdef RHEODEM_HAVE_OPENMP
#include <omp.h>
#endif

namespace rheodem::threads {

// The threads of each parallel region (1 without OpenMP): `requested` (0: OpenMP's default), at
// most OpenMP's thread limit, and 1 inside a caller's parallel region that may not nest another
// (OpenMP would run ours on one thread). The regions split the grains by thread number, so each
// must get exactly this many threads, which OMP_DYNAMIC does not promise.
inline int team_size([[maybe_unused]] int requested) {
#ifdef RHEODEM_HAVE_OPENMP
  int T = requested > 0 ? requested : omp_get_max_threads();
  if (omp_get_active_level() >= omp_get_max_active_levels()) T = 1;
  T = std::max(1, std::min(T, omp_get_thread_limit()));
  if (T > 1 && omp_get_dynamic())
    throw ParameterError("OMP_DYNAMIC (omp_get_dynamic())", "true",
                         "false with threads = " + std::to_string(T) +
                             ": OpenMP could then run a region on fewer threads than the simulator splits the grains "
                             "into; unset OMP_DYNAMIC, call omp_set_dynamic(0), or use threads = 1");
  return T;
#else
  return 1;
#endif
}

// The calling thread's number in the innermost parallel region (0 outside one).
inline std::size_t thread_index() {
#ifdef RHEODEM_HAVE_OPENMP
  return static_cast<std::size_t>(omp_get_thread_num());
#else
  return 0;
#endif
}

}  // namespace rheodem::threads
