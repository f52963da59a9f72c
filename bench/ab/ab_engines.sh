#!/usr/bin/env bash
# Compares the working tree's engine with an earlier commit's in one process (ab_engines.cpp):
#   bench/ab/ab_engines.sh COMMIT [--rounds R] [--seg S] [--phases]
# runs 2 threads, then 1 thread on each core, and prints the rate ratios new/old (with --phases
# also both engines' per-thread phase times). The old
# headers are taken with `git archive` and renamed to namespace rheodem_old under build/ab/.
set -euo pipefail
cd "$(dirname "$0")/../.."
if [[ $# -lt 1 || "$1" == -* ]]; then
  echo "usage: bench/ab/ab_engines.sh COMMIT [--rounds R] [--seg S] [--phases]" >&2
  exit 2
fi
old=$(git rev-parse --verify --quiet "$1^{commit}") || { echo "ab_engines: '$1' is not a commit" >&2; exit 2; }
shift
scripts/install-deps.sh
dir=build/ab
rm -rf "$dir/old" && mkdir -p "$dir/old"
git archive "$old" include | tar -x -C "$dir/old"
mv "$dir/old/include/rheodem" "$dir/old/include/rheodem_old"
# namespace, include paths and names: rheodem -> rheodem_old; the checkpoint kind stays, so both
# load the same state (macros are upper case and untouched: their definitions are identical)
find "$dir/old/include" -name '*.hpp' -exec sed -i 's/rheodem/rheodem_old/g; s/rheodem_old-simulator/rheodem-simulator/g; s/rheodem_old internal error/rheodem internal error/g' {} +
flags=(-std=c++20 -O3 -DNDEBUG -march=native -fno-math-errno -fopenmp -DRHEODEM_HAVE_OPENMP=1)
g++ "${flags[@]}" -Iinclude -I"$dir/old/include" -I/usr/include/eigen3 bench/ab/ab_engines.cpp -o "$dir/ab_engines"
state="$dir/state.ckpt"
[[ -f "$state" ]] || "$dir/ab_engines" "$state" --prepare
echo "old: $(git log -1 --format='%h %s' "$old")"
echo "new: working tree at $(git log -1 --format='%h' HEAD)$(git diff --quiet HEAD -- include || echo ' (with uncommitted changes)')"
"$dir/ab_engines" "$state" --threads "$(nproc)" "$@"
for c in $(seq 0 $(($(nproc) - 1))); do "$dir/ab_engines" "$state" --threads 1 --core "$c" "$@"; done
