#!/usr/bin/env bash
# The paper-scale table and figures from the committed run outputs, in one command: builds the fit
# tool and the Python module (installing missing packages), then collects the runs, draws every
# figure with its fits, recomputes the readings of delta v^2 and writes the paper's claims with a
# verdict each. No simulation runs.
#   scripts/paper-scale-tables.sh [DIR]   (default docs/reproduction/paper_scale, whose claims
#                                          table also goes into docs/reproduction.md)
# Writes DIR/results.csv, DIR/steady_ranges.csv, DIR/figures/, DIR/dv_readings.md, DIR/table.md.
# Seconds once the two tools are built; building them takes a few minutes.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
default="$repo/docs/reproduction/paper_scale"
dir=$(realpath -m -- "${1:-$default}")  # (a relative DIR is the caller's)
if [[ ! -d "$dir/runs" ]]; then
  echo "paper-scale-tables: $dir/runs not found: DIR must hold a sweep's runs (sweep.py run --keep DIR)" >&2
  exit 2
fi
cd "$repo"
scripts/install-deps.sh --plots --python
if [[ -f build/CMakeCache.txt ]]; then
  cmake -S . -B build >/dev/null  # an existing build keeps its generator and options
else
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build build -j"$(nproc)" --target paper_sweep_fit rheodem_python
S=examples/paper_sweep
/usr/bin/python3 $S/sweep.py collect --dir "$dir"
# figures exits 1 when a figure could not be drawn (it names it); the table is still written
rc=0
/usr/bin/python3 $S/sweep.py figures --dir "$dir" || rc=$?
PYTHONPATH=build/python/rheodem_module /usr/bin/python3 $S/dv_readings.py --dir "$dir" --out "$dir/dv_readings.md"
doc=()
if [[ "$dir" == "$(realpath -m -- "$default")" ]]; then doc=(--doc docs/reproduction.md); fi
/usr/bin/python3 $S/paper_table.py --dir "$dir" "${doc[@]}"
exit "$rc"
