#!/usr/bin/env bash
# ThreadSanitizer run of the threaded tests (the simulator on several threads, its faults on two
# threads, where kicks done early are undone; the spin barrier and flags):
# clang with LLVM's libomp and its Archer tool (which tells TSan about OpenMP's synchronisation;
# GCC's libgomp is not instrumented and reports false races). Fails on any report.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang++ >/dev/null || { echo "tsan: clang++ missing (apt-get install clang libomp-14-dev)"; exit 1; }
archer=$(ls /usr/lib/llvm-*/lib/libarcher.so 2>/dev/null | head -1)
[[ -n "$archer" ]] || { echo "tsan: libarcher.so missing (apt-get install libomp-14-dev)"; exit 1; }
# our own CMake build (the library's OpenMP target, libomp with clang), only the threaded tests
cmake -S . -B build-tsan -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRHEODEM_USE_OPENMP=ON \
  -DRHEODEM_BUILD_EXAMPLES=OFF -DRHEODEM_BUILD_BENCH=OFF -DRHEODEM_NATIVE=OFF -DCMAKE_CXX_FLAGS="-fsanitize=thread" >/dev/null
# without OpenMP the threaded tests would run on one thread, and a clean report would mean nothing
grep -q '^OpenMP_CXX_FLAGS:STRING=.' build-tsan/CMakeCache.txt ||
  { echo "tsan: CMake found no OpenMP for clang++ (apt-get install libomp-14-dev)"; exit 1; }
cmake --build build-tsan -j"$(nproc)" --target sim_test_threads sim_test_faults threads_test_spin_barrier
OMP_TOOL_LIBRARIES="$archer" TSAN_OPTIONS="halt_on_error=1 ignore_noninstrumented_modules=1" build-tsan/tests/sim_test_threads
OMP_TOOL_LIBRARIES="$archer" TSAN_OPTIONS="halt_on_error=1 ignore_noninstrumented_modules=1" build-tsan/tests/sim_test_faults
TSAN_OPTIONS="halt_on_error=1" build-tsan/tests/threads_test_spin_barrier
echo "tsan: clean"
