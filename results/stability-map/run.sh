#!/usr/bin/env bash
# Stability maps of the seed bed (PHYSICS.md §1, §6) with the seed scene's closures:
# Di Felice drag, P_p linear with P' = 3 Pa, mu_p = 1 Pa s, C = 0, fluid inertia on.
#   1. U x forcing frequency f  -> map-U-f.png
#   2. U x P'                  -> map-U-P.png (f = 2 Hz)
# usage: results/stability-map/run.sh [--smoke]   (needs build/apps/voidwave; gnuplot optional)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="${VOIDWAVE_BIN:-$here/../../build/apps/voidwave}"
out="$here/out"
n1=300 n2=200
[ "${1:-}" = "--smoke" ] && n1=12 n2=8
mkdir -p "$out"

"$bin" stability map --x fluid.superficial_velocity=0.011:0.12:$n1 --y base.frequency=0.2:6:$n2 \
  --out "$out/U-f" --json > "$out/U-f.json" 2> "$out/U-f.log"
"$bin" stability map --x fluid.superficial_velocity=0.011:0.12:$n1 \
  --y closures.particle_pressure.slope=0:20:$n2 --out "$out/U-P" --json > "$out/U-P.json" 2> "$out/U-P.log"

if command -v gnuplot > /dev/null; then
  gnuplot -e "datafile='$out/U-f/map.csv'; outfile='$here/map-U-f.png'; xlab='superficial velocity U [m/s]'; ylab='forcing frequency f [Hz]'; title='seed bed: d = 1 mm glass in water, Di Felice, P'' = 3 Pa, {/Symbol m}_p = 1 Pa s'" "$here/map.gp"
  gnuplot -e "datafile='$out/U-P/map.csv'; outfile='$here/map-U-P.png'; xlab='superficial velocity U [m/s]'; ylab='particle pressure slope P'' [Pa]'; title='seed bed: d = 1 mm glass in water, Di Felice, {/Symbol m}_p = 1 Pa s, f = 2 Hz'" "$here/map.gp"
else
  echo "warning: gnuplot not found: maps computed ($out), no PNG drawn" >&2
fi
