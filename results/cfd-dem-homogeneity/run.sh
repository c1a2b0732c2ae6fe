#!/usr/bin/env bash
# CFD-DEM homogeneity of the still U = 0.030 m/s bed (issue 5): why the 2500-bead seed bed
# is denser than Di Felice's phi0 = 0.428 and not homogeneous. The still seed scene
# (scenes/seed-dem-u030-still.toml) with one physical or geometric change at a time:
#   default            no-slip side walls, friction 0.3, 2500 beads (the seed scene)
#   free-slip          fluid.side_walls = free_slip (no wall shear in the fluid)
#   free-frictionless  free-slip walls and dem.friction_coefficient = 0 (no wall or bead friction)
#   beads-500/-1000    a shallower bed (3 and 6 cm instead of 14 cm)
#   added-mass-lift    closures.added_mass = 0.5 and fluid.saffman_lift = true
#   width-4cm          a channel twice as wide with twice the beads (the same bed height):
#                      the walls' share of the bed halves
#   dt-fluid-2.5e-4/-1e-4  fluid.time_step 2.5e-4 and 1e-4 s instead of 5e-4 s
#   cell-4mm           fluid.cell_size = 4 mm instead of 2.5 mm (5 columns across instead of 8)
#   sigma-3mm          fluid.smoothing_width = 3 mm instead of 2 mm: a smoother voidage that
#                      would damp a lateral structure made by the grid
#   wall-accessible    fluid.wall_kernel = accessible: the voidage leaves out the walls'
#                      excluded layer (coupling.hpp), the test of the wall-channelling cause
# Each run: dry settle, 3 s fluidization, 6 s of the still bed, one thread (a finished
# case is not rerun);
# profiles.py then measures the interior solid fraction, the vertical and lateral profiles
# and the probe fluctuations over t > 2 s, and writes table.md, summary.csv, lateral.csv,
# vertical.csv; homogeneity.gp draws homogeneity.png.
# usage: results/cfd-dem-homogeneity/run.sh [-P jobs]   (needs build/apps/voidwave; ~4 min a run, 8 for width-4cm)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
scene="$here/../../scenes/seed-dem-u030-still.toml"
usage="[-P jobs]"
. "$here/../lib/options.sh" "$@"
[ $smoke = 0 ] || results_usage
mkdir -p "$out"
cat > "$out/cases.txt" <<CASES
default
free-slip fluid.side_walls=free_slip
free-frictionless fluid.side_walls=free_slip dem.friction_coefficient=0
beads-500 particles.count=500
beads-1000 particles.count=1000
added-mass-lift closures.added_mass=0.5 fluid.saffman_lift=true
width-4cm channel.width=0.04 particles.count=5000
dt-fluid-2.5e-4 fluid.time_step=2.5e-4
dt-fluid-1e-4 fluid.time_step=1e-4
cell-4mm fluid.cell_size=4.0e-3
sigma-3mm fluid.smoothing_width=3.0e-3
wall-accessible fluid.wall_kernel=accessible
CASES
run_case() {
  name="$1"; shift
  if [ -f "$out/$name/summary.json" ] && ! grep -q '"interrupted"' "$out/$name/summary.json"; then
    return 0  # done (delete out/NAME to rerun it)
  fi
  sets=(--set dem.duration=6 --set dem.snapshot_interval=0.1 --set dem.png_interval=0 --set dem.threads=1)
  for kv in "$@"; do sets+=(--set "$kv"); done
  "$bin" dem "$scene" "${sets[@]}" --out "$out/$name" --json > "$out/$name.json" 2> "$out/$name.log"
}
export -f run_case
export bin scene out
xargs -P "$jobs" -L 1 bash -c 'run_case "$@"' _ < "$out/cases.txt"
python3 "$here/profiles.py" "$out" "$here"
gnuplot -e "dir='$here'" "$here/homogeneity.gp"
gnuplot -e "dir='$here'" "$here/heterogeneity.gp"
