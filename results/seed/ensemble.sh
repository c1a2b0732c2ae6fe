#!/usr/bin/env bash
# The seed's four cases as ensembles on two fluid grids (issue 16, PHYSICS.md §4 "Grid",
# §6 "Statistics"): each case (scenes/seed-dem-u0{30,18}-{vibrated,still}.toml) runs
# MEMBERS times with dem.seed = 1..MEMBERS (independent lattice jitter, so independent
# settled beds) on
#   seed: the seed paper's Eulerian grid, 10 mm x 10 mm cells (two across the 2 cm
#         channel: a nearly 1D fluid), kernel sigma = 4 mm (full width at half maximum
#         2.7 sigma = 11 mm, one cell: PHYSICS.md §4 asks a kernel at least a cell wide);
#   fine: today's default, 2.5 mm square cells (8 across), sigma = 2 mm;
#   seed15: the seed's taller cells, 10 mm x 15 mm (the grid-locking test of results/seed/README).
# Members run side by side, one thread each (-P jobs at a time). Outputs per member:
# fields.csv, probes.csv, particle snapshots every 0.25 s (the lateral spread from bead
# centres, grid-independent), no PNGs. Vibrated runs last 12 s (22 cycles after the 1 s
# discard), still runs 10 s. A finished member is not rerun.
# Then each (grid, case) as an ensemble (`voidwave analyze m1 m2 ... --ensemble-out`, its
# profile copied here as grid-<grid>-<case>.csv), then `voidwave analyze` on each member
# (still beds at the 2 Hz reference frequency, the vibrated ones with the still bed of the
# same U and grid and member as noise reference: its analysis/ holds the noise column);
# regime_table.py writes regimes-table.md / regimes-table.csv here and grids.gp grids.png.
# --analyze-only: skip the runs (analyse the members that are there).
# A vibrated case may carry an amplitude and a frequency, "u030-vibrated-a0.50mm-f3hz": the
# scene of u030-vibrated with base.amplitude = 0.50 mm and base.frequency = 3 Hz (the
# amplitude ladder and the held-out loop of issue 17, results/loop/ladder.sh, held_out.sh);
# its noise reference is the u030-still member of the same seed (analysed at its frequency).
# --members N runs members 1..N; finished members are kept, so raising N adds members.
# usage: results/seed/ensemble.sh [--smoke] [-P jobs] [--members N] [--grids "seed fine"]
#                                 [--cases "u030-vibrated u030-still ..."]
#   full (default): 2500 beads, 4 members, both grids, the four cases (~5 min a member on
#   one thread; 32 members: ~80 min with -P 2 on 2 cores). OUT=DIR (default out/ensemble).
#   smoke: 300 beads, 1.5 s, 2 members, into out/ensemble-smoke (a minute or two).
#   DEM_BIN=PATH: the binary that runs the members (default VOIDWAVE_BIN, which analyses).
#   EXTRA_SETS="KEY=VALUE ...": keys set on every member (use with its own OUT).
#   DEST=DIR: where the ensemble profiles and the regime table go (default: here).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="${VOIDWAVE_BIN:-$here/../../build/apps/voidwave}"
dem_bin="${DEM_BIN:-$bin}"  # the binary that runs the members (default: the one that analyses)
scenes="$here/../../scenes"
smoke=0 jobs=2 members=4 grids="seed fine" analyze_only=0
cases="u030-vibrated u030-still u018-vibrated u018-still"
while [ $# -gt 0 ]; do
  case "$1" in
    --smoke) smoke=1; shift ;;
    -P) jobs="$2"; shift 2 ;;
    --members) members="$2"; shift 2 ;;
    --grids) grids="$2"; shift 2 ;;
    --cases) cases="$2"; shift 2 ;;
    --analyze-only) analyze_only=1; shift ;;
    *) echo "usage: $0 [--smoke] [-P jobs] [--members N] [--grids \"seed fine\"] [--cases \"...\"]" >&2; exit 2 ;;
  esac
done
if [ $smoke = 1 ]; then
  out="${OUT:-$here/out/ensemble-smoke}" discard=0.25
  [ "$members" = 4 ] && members=2
  common=(--set particles.count=300 --set dem.container_height=0.06 --set dem.settle_max_time=0.5
          --set dem.fluidize_time=0.5 --set "dem.probe_heights=[0.005, 0.01]")
  vibrated_duration=1.5 still_duration=1.5
else
  out="${OUT:-$here/out/ensemble}" discard=1
  common=()
  vibrated_duration=12 still_duration=10
fi
common+=(--set dem.png_interval=0 --set dem.snapshot_interval=0.25)
for kv in ${EXTRA_SETS:-}; do common+=(--set "$kv"); done  # e.g. the physics tests of results/loop
mkdir -p "$out"
grid_sets() {  # the fluid-grid keys of grid $1
  case "$1" in
    seed) echo "fluid.cell_size=0.01 fluid.cell_height=0.01 fluid.smoothing_width=0.004" ;;
    fine) echo "fluid.cell_size=0.0025 fluid.smoothing_width=0.002" ;;
    seed15) echo "fluid.cell_size=0.01 fluid.cell_height=0.015 fluid.smoothing_width=0.004" ;;
    *) echo "unknown grid $1 (seed, fine, seed15)" >&2; return 2 ;;
  esac
}
run_member() {  # grid case member
  local grid="$1" c="$2" m="$3" dir="$out/$1/$2/m$3"
  if [ -f "$dir/summary.json" ] && ! grep -q '"interrupted"' "$dir/summary.json"; then return 0; fi
  local sets=("${common[@]}") duration="$still_duration" scene
  if [[ $c =~ ^(u[0-9]+-(vibrated|still))(-a([0-9.]+)mm)?(-f([0-9.]+)hz)?$ ]]; then
    scene="${BASH_REMATCH[1]}"
    [ -n "${BASH_REMATCH[4]}" ] && sets+=(--set "base.amplitude=${BASH_REMATCH[4]}e-3")
    [ -n "${BASH_REMATCH[6]}" ] && sets+=(--set "base.frequency=${BASH_REMATCH[6]}")
  else
    echo "ensemble: case $c: allowed u<U>-vibrated|still[-a<A>mm][-f<F>hz]" >&2; return 2
  fi
  case $c in *vibrated*) duration="$vibrated_duration" ;; esac
  for kv in $(grid_sets "$grid") dem.seed="$m" dem.duration="$duration"; do sets+=(--set "$kv"); done
  [ "$jobs" -gt 1 ] && sets+=(--set dem.threads=1)
  mkdir -p "$dir"
  local start=$SECONDS
  if "$dem_bin" dem "$scenes/seed-dem-$scene.toml" "${sets[@]}" --out "$dir" --json > "$dir.json" 2> "$dir.log"; then
    echo "ensemble: $grid $c member $m done in $((SECONDS - start)) s" >&2
  else
    echo "ensemble: $grid $c member $m FAILED (exit $?; $dir.log)" >&2
  fi
}
export -f run_member grid_sets
export bin dem_bin scenes out jobs still_duration vibrated_duration
export common_str="$(printf '%s\n' "${common[@]}")"
for c in $cases; do for g in $grids; do for m in $(seq 1 "$members"); do
  [ $analyze_only = 1 ] || echo "$g $c $m"; done; done; done |
  xargs -r -P "$jobs" -L 1 bash -c 'mapfile -t common <<< "$common_str"; run_member "$0" "$1" "$2"'
dest="${DEST:-$( [ $smoke = 1 ] && echo "$out" || echo "$here")}"
mkdir -p "$dest"
# The ensembles: complex mean of the 2 Hz harmonic with the members' scatter (grids.png).
for g in $grids; do
  for c in $cases; do
    members_dirs=()
    for m in $(seq 1 "$members"); do
      [ -f "$out/$g/$c/m$m/summary.json" ] && members_dirs+=("$out/$g/$c/m$m")
    done
    [ ${#members_dirs[@]} -gt 0 ] || continue
    args=(--discard "$discard")
    case $c in *still) args+=(--frequency 2) ;; esac
    "$bin" analyze "${members_dirs[@]}" "${args[@]}" --ensemble-out "$out/$g/$c/ensemble" --json \
      > "$out/$g/$c/ensemble.json" 2> "$out/$g/$c/ensemble.log" &&
      cp "$out/$g/$c/ensemble/ensemble_harmonic_vs_height.csv" "$dest/grid-$g-$c.csv" ||
      echo "ensemble: analyze of $g $c failed ($out/$g/$c/ensemble.log)" >&2
  done
done
# Then every member on its own (after the ensemble step, which rewrites each member's
# analysis/ without a noise reference): still beds first, the forced ones' noise reference.
for g in $grids; do
  for c in $cases; do
    for m in $(seq 1 "$members"); do
      dir="$out/$g/$c/m$m"
      [ -f "$dir/summary.json" ] || continue
      args=(--discard "$discard")
      case $c in
        *still) args+=(--frequency 2) ;;
        *vibrated*) still="$out/$g/${c%%-vibrated*}-still/m$m"
                   # (smoke runs hold too few cycles for a noise reference)
                   [ $smoke = 0 ] && [ -f "$still/fields.csv" ] && args+=(--noise "$still") ;;
      esac
      "$bin" analyze "$dir" "${args[@]}" --json > "$dir/analysis.json" 2> "$dir/analysis.log" ||
        echo "ensemble: analyze $dir failed ($dir/analysis.log)" >&2
    done
  done
done
python3 "$here/regime_table.py" "$out" "$dest"
if command -v gnuplot > /dev/null && [ -f "$dest/grid-seed-u030-vibrated.csv" ] && [ -f "$dest/grid-fine-u030-vibrated.csv" ] &&
   [ -f "$dest/grid-seed-u030-still.csv" ] && [ -f "$dest/grid-fine-u030-still.csv" ]; then
  gnuplot -e "dir='$dest'" "$here/grids.gp"
fi
