#!/usr/bin/env bash
# CFD-DEM sensitivity (issue 5): the vibrated U = 0.030 m/s seed scene
# (scenes/seed-dem-u030-vibrated.toml) with one numerical parameter changed at a time,
# three values each (the default in the middle or at the cheap end):
#   fluid.cell_size        1.5, 2.0, 2.5 (default), 4.0 mm
#   fluid.smoothing_width  1.5, 2.0 (default), 3.0 mm
#   dem.steps_per_collision (DEM dt = t_c/N)  30, 50 (default), 80
#   dem.normal_stiffness   200 (default), 500, 1000 N/m
#   dem.seed               a second realisation (another lattice jitter) of the default and
#                          of the 2 mm cell: the run-to-run scatter the changes compare with
#   fluid.time_step        5e-4 (default), 2.5e-4, 1e-4 s (the coupling step, which the
#                          non-incremental projection was sensitive to: results/cfd-dem-homogeneity/)
# Each run: dry settle, 3 s fluidization, 5 s (10 cycles) of the vibrated bed; then
# `voidwave analyze --discard 1`: mean bed height (bed expansion), the 2 Hz harmonic of the
# solid fraction versus height (spatial growth rate, phase speed), and the 5 cm probe's peak
# frequency; wall time per run. summarize.py makes table.md, sensitivity.csv and sensitivity.png.
# usage: results/cfd-dem-sensitivity/run.sh [--smoke] [-P jobs]   (needs build/apps/voidwave)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
scene="$here/../../scenes/seed-dem-u030-vibrated.toml"
usage="[--smoke] [-P jobs]"
. "$here/../lib/options.sh" "$@"
duration=5
[ $smoke = 1 ] && duration=0.5
mkdir -p "$out"
cat > "$out/cases.txt" <<CASES
default
cell-1.5mm fluid.cell_size=1.5e-3
cell-2.0mm fluid.cell_size=2.0e-3
cell-4.0mm fluid.cell_size=4.0e-3
sigma-1.5mm fluid.smoothing_width=1.5e-3
sigma-3.0mm fluid.smoothing_width=3.0e-3
N-30 dem.steps_per_collision=30
N-80 dem.steps_per_collision=80
kn-500 dem.normal_stiffness=500
kn-1000 dem.normal_stiffness=1000
dtf-2.5e-4 fluid.time_step=2.5e-4
dtf-1e-4 fluid.time_step=1e-4
seed2 dem.seed=2
cell-2.0mm-seed2 fluid.cell_size=2.0e-3 dem.seed=2
CASES
. "$here/../lib/dem_case.sh"
run_cases
python3 "$here/summarize.py" "$out" "$here"
