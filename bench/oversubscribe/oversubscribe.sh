#!/usr/bin/env bash
# Wall time of one incline run with 1, 2 and 3 threads, alone and beside a busy process that
# never sleeps (one per core given with --busy N), for each incline binary given: the run must
# slow in proportion to the cores it loses, never collapse.
#   bench/oversubscribe/oversubscribe.sh [--steps N] [--busy N] [--repeat R] INCLINE...
# Prints one line per binary, competitor count and thread count: median wall seconds of R runs.
# Time only on an otherwise idle machine.
set -euo pipefail
steps=6000 busy=1 repeat=3
while [[ $# -gt 0 ]]; do
  case "$1" in
    --steps) steps=$2; shift 2 ;;
    --busy) busy=$2; shift 2 ;;
    --repeat) repeat=$2; shift 2 ;;
    *) break ;;
  esac
done
[[ $# -ge 1 ]] || { echo "usage: $0 [--steps N] [--busy N] [--repeat R] INCLINE..." >&2; exit 2; }
work=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$work"' EXIT
run_once() {  # binary threads -> wall seconds
  rm -rf "$work/out"
  local t0 t1
  t0=$(date +%s.%N)
  "$1" --lx 10 --ly 10 --H 10 --threads "$2" --stop-at-step "$steps" --quiet --no-plots --out "$work/out" \
    >/dev/null 2>&1 || [[ $? -eq 130 ]]
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }'
}
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
printf '%-40s %-6s %-7s %s\n' binary busy threads wall_s
for competitors in 0 "$busy"; do
  pids=()
  for ((c = 0; c < competitors; ++c)); do
    (while :; do :; done) &
    pids+=($!)
  done
  for exe in "$@"; do
    for threads in 1 2 3; do
      w=$(for ((r = 0; r < repeat; ++r)); do run_once "$exe" "$threads"; done | median)
      printf '%-40s %-6s %-7s %.2f\n' "$exe" "$competitors" "$threads" "$w"
    done
  done
  ((${#pids[@]})) && kill "${pids[@]}" 2>/dev/null && wait "${pids[@]}" 2>/dev/null || true
done
