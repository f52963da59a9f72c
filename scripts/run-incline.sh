#!/usr/bin/env bash
# The main job: builds rheodem (installing missing packages) and runs a small inclined-plane flow
# (theta = 24 deg, H_i = 10 d, 10 d x 10 d base; about 20 s on 2 cores after the build). Extra arguments
# go to the incline example (see: build/examples/incline --help).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh --plots
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target incline
exec build/examples/incline --theta 24 --H 10 --lx 10 --ly 10 --measure 1 --out out/incline --overwrite "$@"
