#!/usr/bin/env bash
# Stability maps of the seed bed (PHYSICS.md §1, §6), Di Felice drag, mu_p = 1 Pa s, C = 0,
# fluid inertia on:
#   1. U x forcing frequency f, the seed scene's closure P_p = c phi/(phi_max - phi),
#      c = 0.2107 Pa (P' = 3 Pa at U = 0.030, rising with phi0 as U falls) -> map-U-f.png
#   2. U x P' with a linear P_p (P' the same at every U), f = 2 Hz         -> map-U-P.png
# usage: results/stability-map/run.sh [--smoke]   (needs build/apps/voidwave; gnuplot optional)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="${VOIDWAVE_BIN:-$here/../../build/apps/voidwave}"
out="$here/out"
n1=300 n2=200
[ "${1:-}" = "--smoke" ] && n1=12 n2=8
mkdir -p "$out"

"$bin" stability map --x fluid.superficial_velocity=0.011:0.05:$n1 --y base.frequency=0.2:6:$n2 \
  --out "$out/U-f" --json > "$out/U-f.json" 2> "$out/U-f.log"
"$bin" stability map --set closures.particle_pressure.model=linear --x fluid.superficial_velocity=0.011:0.12:$n1 \
  --y closures.particle_pressure.slope=0:20:$n2 --out "$out/U-P" --json > "$out/U-P.json" 2> "$out/U-P.log"

if command -v gnuplot > /dev/null; then
  gnuplot -e "datafile='$out/U-f/map.csv'; outfile='$here/map-U-f.png'; xlab='superficial velocity U [m/s]'; ylab='forcing frequency f [Hz]'; title='seed bed: d = 1 mm glass in water, Di Felice, P_p = 0.2107 Pa {/Symbol f}/(0.64 - {/Symbol f}), {/Symbol m}_p = 1 Pa s'" "$here/map.gp"
  gnuplot -e "datafile='$out/U-P/map.csv'; outfile='$here/map-U-P.png'; xlab='superficial velocity U [m/s]'; ylab='particle pressure slope P'' [Pa]'; title='seed bed: d = 1 mm glass in water, Di Felice, linear P_p, {/Symbol m}_p = 1 Pa s, f = 2 Hz'" "$here/map.gp"
else
  echo "warning: gnuplot not found: maps computed ($out), no PNG drawn" >&2
fi
