#!/usr/bin/env bash
# The pipeline's quick study (issue 8) on the built-in CFD-DEM seed scene, as the README's
# main command runs it, and the copy kept here: report.md, summary.json and the PNGs.
# usage: results/pipeline/run.sh [--size quick|full] [--study linear]
#        (out/ holds the runs; rerun continues; the linear study's copy goes to SIZE-linear/)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="${VOIDWAVE_BIN:-$here/../../build/apps/voidwave}"
size=quick study=standard
while [ $# -gt 0 ]; do
  case "$1" in
    --size) size="$2"; shift 2 ;;
    --study) study="$2"; shift 2 ;;
    *) echo "usage: $0 [--size quick|full] [--study linear]" >&2; exit 2 ;;
  esac
done
name=$size
[ "$study" = standard ] || name="$size-$study"
mkdir -p "$here/out"
start=$(date +%s.%N)
"$bin" pipeline --size "$size" --study "$study" --out "$here/out/$name" > "$here/out-$name.txt" 2> "$here/out/$name.log" || {
  echo "pipeline failed: see $here/out/$name.log" >&2; exit 1; }
echo "$(date +%s.%N) $start" | awk '{printf "pipeline --size '"$size"' --study '"$study"': %.1f s wall on %d cores\n", $1 - $2, '"$(nproc)"'}' > "$here/time-$name.txt"
mkdir -p "$here/$name/figures"
cp "$here/out/$name/report.md" "$here/out/$name/summary.json" "$here/$name/"
cp "$here/out/$name/figures/"*.png "$here/$name/figures/" 2>/dev/null || true
cat "$here/time-$name.txt"
