#!/usr/bin/env bash
# Builds everything with AddressSanitizer + UndefinedBehaviorSanitizer (with float-to-integer
# overflow checks) and runs the whole test suite under them (any report fails the run).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh --tests
# No Python module: a sanitized extension cannot be loaded into the unsanitized interpreter.
# -g1 (line tables only): the reports keep their file:line stacks, and the build takes about 30 %
# less time than with full debug information (45 s against 32 s for tests/sim/test_rigid_group.cpp).
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRHEODEM_BUILD_BENCH=OFF -DRHEODEM_BUILD_PYTHON=OFF \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" \
  -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=undefined,float-cast-overflow -fno-omit-frame-pointer" >/dev/null
# Only what this pass runs is built: the test executables of the selected tests (test NAME DIR/X
# is target DIR_X; ctest lists the names after configuring), the example programs and the
# example tests run below. A selected test without such a target stops the script.
asan_tests='^(examples|package)/'
targets=$(ctest --test-dir build-asan --show-only=json-v1 -E "$asan_tests" | /usr/bin/python3 -c '
import json, subprocess, sys
known = {ln.split(": ")[0] for ln in subprocess.run(["ninja", "-C", "build-asan", "-t", "targets", "all"],
                                                     capture_output=True, text=True, check=True).stdout.splitlines()}
names = [t["name"] for t in json.load(sys.stdin)["tests"]]
missing = [n for n in names if n.replace("/", "_") not in known]
if missing or not names:
    sys.exit("sanitize.sh: no build target for the tests " + ", ".join(missing or ["(none selected)"]))
print(" ".join(sorted(n.replace("/", "_") for n in names)))')
cmake --build build-asan -j"$(nproc)" --target $targets incline rheodem-analyse \
  examples_test_incline examples_test_incline_reliability examples_test_analyse examples_test_analyse_liggghts
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# Every test, except the packaging ones (they configure, build and install consumers: no memory of
# ours to check) and the example-driving ones (test_sweep drives the same example through Python;
# the incline test's two long flows take minutes, 5-10x slower under ASan): its shorter
# end-to-end cases (restart, bad input, checkpoint errors, help) run instead.
ctest --test-dir build-asan --output-on-failure -j"$(nproc)" -E "$asan_tests"
RHEODEM_TEST_WORKDIR=build-asan/tests/work build-asan/tests/examples_test_incline \
  -tce='*short frictional flow*,*Kubo integral*'
# the hostile-input cases, except the restart from every phase (ten runs; the restart above covers it)
RHEODEM_TEST_WORKDIR=build-asan/tests/work build-asan/tests/examples_test_incline_reliability -tce='*in any phase*'
# rheodem-analyse end to end (its incline run is short), and on LIGGGHTS's own dumps (77: no LIGGGHTS)
RHEODEM_TEST_WORKDIR=build-asan/tests/work build-asan/tests/examples_test_analyse
RHEODEM_TEST_WORKDIR=build-asan/tests/work build-asan/tests/examples_test_analyse_liggghts || [[ $? == 77 ]]
echo "sanitizers: clean"
