#!/usr/bin/env bash
# The pipeline's quick study (issue 8) on the built-in CFD-DEM seed scene, as the README's
# main command runs it, and the copy kept here: report.md, summary.json and the PNGs.
# usage: results/pipeline/run.sh [--size quick|full]   (out/ holds the runs; rerun continues)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="${VOIDWAVE_BIN:-$here/../../build/apps/voidwave}"
size=quick
[ "${1:-}" = "--size" ] && size="$2"
mkdir -p "$here/out"
start=$(date +%s.%N)
"$bin" pipeline --size "$size" --out "$here/out/$size" > "$here/out-$size.txt" 2> "$here/out/$size.log" || {
  echo "pipeline failed: see $here/out/$size.log" >&2; exit 1; }
echo "$(date +%s.%N) $start" | awk '{printf "pipeline --size '"$size"': %.1f s wall on %d cores\n", $1 - $2, '"$(nproc)"'}' > "$here/time-$size.txt"
mkdir -p "$here/$size/figures"
cp "$here/out/$size/report.md" "$here/out/$size/summary.json" "$here/$size/"
cp "$here/out/$size/figures/"*.png "$here/$size/figures/" 2>/dev/null || true
cat "$here/time-$size.txt"
