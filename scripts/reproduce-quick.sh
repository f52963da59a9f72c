#!/usr/bin/env bash
# The paper's study at the quick scale in one command: builds the incline example and the fit
# tool (installing missing packages), runs the 35-run quick grid on all cores (resumable: run it
# again after an interruption and it continues), collects the table and draws every figure.
#   scripts/reproduce-quick.sh [DIR]     (default out/sweep_quick; about 35-50 min on 2 cores)
# The results it produced here, and how they compare with the paper: docs/reproduction.md.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-out/sweep_quick}
scripts/install-deps.sh --plots
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target incline paper_sweep_fit
S=examples/paper_sweep/sweep.py
# run: 0 all finished; 3 all ended, some with a simulation fault (a result, reported by collect);
# anything else (130: interrupted) stops here, and running this script again continues.
rc=0
nice /usr/bin/python3 $S run --quick --dir "$dir" || rc=$?
if [[ $rc -ne 0 && $rc -ne 3 ]]; then
  echo "reproduce-quick: the sweep stopped (exit $rc); run $0 again to continue" >&2
  exit "$rc"
fi
/usr/bin/python3 $S collect --quick --dir "$dir"
/usr/bin/python3 $S figures --quick --dir "$dir"
echo "reproduce-quick: table $dir/results.csv, figures and fits in $dir/figures/"
