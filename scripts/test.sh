#!/usr/bin/env bash
# Builds rheodem and runs the whole test suite (ctest), installing missing packages first.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh --tests
# RHEODEM_WERROR=ON (CI): warnings are errors
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DRHEODEM_WERROR="${RHEODEM_WERROR:-OFF}" >/dev/null
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure -j"$(nproc)"
