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
mkdir -p build-tsan
clang++ -std=c++20 -O1 -g -fsanitize=thread -fopenmp -DRHEODEM_HAVE_OPENMP=1 -Iinclude -Itests -I/usr/include/eigen3 \
  tests/test_main.cpp tests/sim/test_threads.cpp -o build-tsan/test_threads
clang++ -std=c++20 -O1 -g -fsanitize=thread -fopenmp -DRHEODEM_HAVE_OPENMP=1 -Iinclude -Itests -I/usr/include/eigen3 \
  tests/test_main.cpp tests/sim/test_faults.cpp -o build-tsan/test_faults
clang++ -std=c++20 -O1 -g -fsanitize=thread -Iinclude -Itests tests/test_main.cpp tests/core/test_spin_barrier.cpp \
  -o build-tsan/test_spin_barrier
OMP_TOOL_LIBRARIES="$archer" TSAN_OPTIONS="halt_on_error=1 ignore_noninstrumented_modules=1" build-tsan/test_threads
OMP_TOOL_LIBRARIES="$archer" TSAN_OPTIONS="halt_on_error=1 ignore_noninstrumented_modules=1" build-tsan/test_faults
TSAN_OPTIONS="halt_on_error=1" build-tsan/test_spin_barrier
echo "tsan: clean"
