#!/usr/bin/env bash
# Which use of two cores finishes more sweep runs per hour: two runs at once with one thread
# each (sweep.py run -j 2), or one run at a time with two threads (--threads 2)? For each layer
# thickness given, a flowing state is prepared once (settling and tilt, then into the
# transient), and both modes then continue two copies of it for the same number of steps.
#   bench/sweep_throughput/sweep_throughput.sh [--steps N] [--H "10 40"] INCLINE
# Prints, per H_i: the wall time of each mode and the runs per hour it gives. Time only on an
# otherwise idle machine (pause background runs: SIGTERM makes them checkpoint).
set -euo pipefail
steps=4000 hs="10 40"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --steps) steps=$2; shift 2 ;;
    --H) hs=$2; shift 2 ;;
    *) break ;;
  esac
done
[[ $# -eq 1 ]] || { echo "usage: $0 [--steps N] [--H \"10 40\"] INCLINE" >&2; exit 2; }
inc=$1
work=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$work"' EXIT
now() { date +%s.%N; }
# continue copy $2 of the prepared state of H_i = $1 for $steps steps with $3 threads
cont() {
  local d="$work/H$1/copy$2"
  rm -rf "$d" && cp -r "$work/H$1/prep" "$d"
  "$inc" --restart "$d/checkpoint.ckpt" --threads "$3" --stop-at-step $(( start + steps )) --quiet --no-plots \
    >/dev/null 2>&1 || [[ $? -eq 130 ]]
}
printf "%-6s %8s %14s %14s %14s %14s %8s\n" H_i grains "-j2 wall (s)" "-j2 runs/h" "threads2 wall" "threads2 runs/h" "ratio"
for h in $hs; do
  mkdir -p "$work/H$h"
  # the frictional paper grains on the paper's base, into the flow: 0.15 s settle + 0.3 s tilt
  # at 30 deg + 0.2 s at 24 deg (about 47000 steps at the default dt)
  start=47000
  "$inc" --theta 24 --H "$h" --lx 20 --ly 20 --threads 2 --stop-at-step "$start" --quiet --no-plots \
    --out "$work/H$h/prep" >/dev/null 2>&1 || [[ $? -eq 130 ]]
  grains=$(grep -o '"mobile_grains": [0-9]*' "$work/H$h/prep/summary.json" | grep -o '[0-9]*$' || echo "?")
  [[ -f "$work/H$h/prep/checkpoint.ckpt" ]] || { echo "H_i = $h: the preparation left no checkpoint" >&2; exit 1; }
  t0=$(now); cont "$h" 1 1 & p1=$!; cont "$h" 2 1 & p2=$!; wait $p1; wait $p2; t1=$(now)
  t2=$(now); cont "$h" 3 2; cont "$h" 4 2; t3=$(now)
  awk -v h="$h" -v n="$grains" -v a="$t0" -v b="$t1" -v c="$t2" -v d="$t3" 'BEGIN {
    ja = b - a; tb = d - c;
    printf "%-6s %8s %14.1f %14.1f %14.1f %14.1f %8.3f\n", h, n, ja, 2 * 3600 / ja, tb, 2 * 3600 / tb, tb / ja }'
done
echo "ratio > 1: two runs at once (-j 2) give more runs per hour"
