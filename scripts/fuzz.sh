#!/usr/bin/env bash
# Builds the libFuzzer harnesses (clang, with ASan + UBSan) and runs each for a bounded time.
#   scripts/fuzz.sh [seconds per harness, default 60]
# FUZZ_SEED=N fixes libFuzzer's seed (CI uses 1, so a CI run repeats the same search and a new
# find shows up in a developer's longer random-seed runs, not as a surprise on an unrelated change).
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-60}
seed=${FUZZ_SEED:-0}  # 0: libFuzzer picks one
command -v clang++ >/dev/null || { echo "fuzz: clang++ missing (apt-get install clang)"; exit 1; }
out=build-fuzz
# our own CMake build of the harnesses (tests/CMakeLists.txt, RHEODEM_FUZZ), with ASan + UBSan
cmake -S . -B "$out" -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRHEODEM_FUZZ=ON \
  -DRHEODEM_BUILD_EXAMPLES=OFF -DRHEODEM_BUILD_BENCH=OFF -DRHEODEM_USE_OPENMP=OFF -DRHEODEM_NATIVE=OFF \
  -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=undefined,float-cast-overflow" >/dev/null
cmake --build "$out" -j"$(nproc)" --target fuzz_checkpoint fuzz_options fuzz_dump
mkdir -p tests/fuzz/corpus/checkpoint "$out/corpus-checkpoint" "$out/corpus-options" "$out/corpus-dump"
cp tests/fuzz/corpus/checkpoint/* "$out/corpus-checkpoint/" 2>/dev/null || true
cp tests/fuzz/corpus/options/* "$out/corpus-options/"
cp tests/fuzz/corpus/dump/* "$out/corpus-dump/"
for h in checkpoint options dump; do
  echo "fuzz_$h: ${secs} s"
  # the whole log is kept: on a crash the sanitizer report and the artifact name are printed
  if ! "$out/tests/fuzz_$h" -max_total_time="$secs" -seed="$seed" -max_len=4096 -print_final_stats=1 -artifact_prefix="$out/" \
      "$out/corpus-$h" >"$out/fuzz_$h.log" 2>&1; then
    grep -v '^#[0-9]' "$out/fuzz_$h.log" | tail -40
    echo "fuzz_$h: crash (reproduce with: $out/tests/fuzz_$h $out/crash-*; add the input to tests/fuzz/corpus/$h/)"
    exit 1
  fi
  tail -4 "$out/fuzz_$h.log"
done
echo "fuzz: no crash found"
