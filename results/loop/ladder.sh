#!/usr/bin/env bash
# The linear regime and the still bed as a noise amplifier (issue 17, PHYSICS.md §6):
#   1. the amplitude ladder A = 0.25, 0.5, 1.0, 1.5 mm at f = 2 Hz, U = 0.030 m/s, 4 members
#      each (dem.seed = 1..4) on the reference grid (the seed's 10 mm cells, issue 16;
#      results/seed/README.md); A = 1.5 mm is the seed case u030-vibrated itself;
#   2. the still bed to 8 members of 10 s (72 s after the 1 s discards, >= 60 s asked);
# all through results/seed/ensemble.sh (same scenes, same grid keys, same raw directory
# OUT, default results/seed/out/ensemble, so members already run are kept), then
# ladder.py and ladder.gp (response against A: ladder/ladder.{csv,json,png}); the noise
# amplifier of the eight still members is closures.sh's (noise_amplifier.py).
# Order: A = 0.5 and 1.0 mm, then the still members, then A = 0.25 mm (the least signal).
# usage: results/loop/ladder.sh [-P jobs]   (~16 members of 10-15 min on one core each)
# env: VOIDWAVE_BIN (analyses), DEM_BIN (runs the members; default VOIDWAVE_BIN), OUT.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
jobs=2
[ "${1:-}" = -P ] && jobs="$2"
export OUT="${OUT:-$here/../seed/out/ensemble}" DEST="${DEST:-$here/ladder}"
ensemble="$here/../seed/ensemble.sh"
"$ensemble" -P "$jobs" --grids seed --members 4 --cases "u030-vibrated-a0.50mm u030-vibrated-a1.00mm"
"$ensemble" -P "$jobs" --grids seed --members 8 --cases "u030-still"
"$ensemble" -P "$jobs" --grids seed --members 4 \
  --cases "u030-vibrated-a0.25mm u030-vibrated-a0.50mm u030-vibrated-a1.00mm u030-vibrated"
python3 "$here/ladder.py" "$OUT/seed" "$DEST"
command -v gnuplot > /dev/null && gnuplot -e "dir='$DEST'" "$here/ladder.gp"
