#!/usr/bin/env bash
# The 1D two-fluid model on the built-in seed scene (10 s, ~6 s wall), then its space-time
# diagram. usage: results/twofluid-seed/run.sh [--smoke]   (needs build/apps/voidwave)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="${VOIDWAVE_BIN:-$here/../../build/apps/voidwave}"
extra=()
[ "${1:-}" = "--smoke" ] && extra=(--set twofluid.end_time=1 --set twofluid.cells=64)
mkdir -p "$here/out"
"$bin" twofluid "${extra[@]}" --out "$here/out" --json > /dev/null 2> "$here/out/run.log"
if command -v gnuplot > /dev/null; then
  gnuplot -e "dir='$here/out'; outfile='$here/spacetime.png'" "$here/spacetime.gp"
else
  echo "warning: gnuplot not found: no figure" >&2
fi
