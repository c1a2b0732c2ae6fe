#!/usr/bin/env bash
# The DEM step N = t_c/dt against the member scatter (issue 18): an ensemble of independent
# members (dem.seed = 1..M: another lattice jitter each) of the vibrated U = 0.030 m/s seed
# scene (scenes/seed-dem-u030-vibrated.toml) at each N given, every run as
# results/cfd-dem-sensitivity/run.sh's (dry settle, 3 s fluidization, 5 s = 10 cycles of the
# vibrated bed, one thread; `voidwave analyze --discard 1`). summarize.py compares each N's
# member mean of the bed height, the near-piston 2 Hz harmonic and the band speed with the
# first N's, against the standard error of the difference from the member scatter.
# usage: results/ensemble-throughput/dem-step/run.sh [--smoke] [-P jobs]
#        (MEMBERS, default 6; STEPS, default "50 20"; needs build/apps/voidwave or VOIDWAVE_BIN)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
scene="$here/../../../scenes/seed-dem-u030-vibrated.toml"
usage="[--smoke] [-P jobs]"
. "$here/../../lib/options.sh" "$@"
bin="${VOIDWAVE_BIN:-$here/../../../build/apps/voidwave}"
out="$here/../out/dem-step-ensemble"
duration=5
[ $smoke = 1 ] && duration=0.5
members="${MEMBERS:-6}"
steps="${STEPS:-50 20}"
mkdir -p "$out"
: > "$out/cases.txt"
for m in $(seq 1 "$members"); do
  for n in $steps; do
    echo "N$n-m$m dem.steps_per_collision=$n dem.seed=$m" >> "$out/cases.txt"
  done
done
. "$here/../../lib/dem_case.sh"
run_cases
python3 "$here/summarize.py" "$out" "$here"
