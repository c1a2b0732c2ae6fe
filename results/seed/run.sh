#!/usr/bin/env bash
# The seed paper's results from CFD-DEM (issue 6): the four seed scenes
# (scenes/seed-dem-u0{30,18}-{vibrated,still}.toml), `voidwave analyze` on each, and the
# figures (gnuplot, PNG) from the CSV the analysis wrote:
#   fig2-snapshots.png     four snapshots 0.05 s apart, U = 0.030 vibrated (seed Fig. 2)
#   fig3-velocity.png      particle velocities in a 1.5 cm x 1.0 cm window at 5 cm, frames
#                          0.2 s apart (seed Fig. 3)
#   fig45-probe.png        phase-locked solid fraction and vertical particle velocity at 5 cm
#                          over a cycle (mean and spread) and their spectra (seed Fig. 4, 5)
#   regimes.png            amplitude of the 2 Hz harmonic of the solid fraction versus height,
#                          all four cases
#   spacetime.png          phi(z, t), U = 0.030 vibrated
#   dispersion.png         mean-square displacement versus lag, U = 0.030 vibrated
# usage: results/seed/run.sh [--smoke] [-P jobs]
#   full:  runs the scenes into out/ (4-8 min each on one core; -P 2 runs two at a time, each
#          on one thread; the vibrated ones run 12 s, 24 cycles, so that 22 remain after the
#          1 s discard; SEED_RUNS=DIR reuses finished runs DIR/seed-<case>), writes the PNGs
#          and out/summary-<case>.json into out/ (single runs: the committed figures are the
#          ensembles', reference_grid.sh)
#   smoke: 300 beads, 1.5 s per case (CI, about a minute): the same pipeline into out/smoke,
#          PNGs there too (the committed PNGs are the full study's)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
scenes="$here/../../scenes"
usage="[--smoke] [-P jobs]"
. "$here/../lib/options.sh" "$@"
if [ $smoke = 1 ]; then
  out="$here/out/smoke" figs="$here/out/smoke" probe=0.010 discard=0.25 window_z=0.008
  sets=(--set particles.count=300 --set dem.container_height=0.06 --set dem.settle_max_time=0.5
        --set dem.fluidize_time=0.5 --set dem.duration=1.5 --set "dem.probe_heights=[0.005, 0.01]"
        --set dem.png_interval=0 --set dem.checkpoint_interval=0)
else
  out="$here/out" figs="$here/out" probe=0.050 discard=1 window_z=0.05
  sets=()
fi
mkdir -p "$out"
cases=(u030-vibrated u018-vibrated u030-still u018-still)
run_dir() {  # where case $1's DEM run is (or goes)
  if [ $smoke = 0 ] && [ -n "${SEED_RUNS:-}" ] && [ -f "$SEED_RUNS/seed-$1/summary.json" ]; then
    echo "$SEED_RUNS/seed-$1"
  else
    echo "$out/seed-$1"
  fi
}
run_case() {  # the DEM run of case $1, unless it is there already
  local c="$1" run
  run="$(run_dir "$c")"
  # A finished full run is kept; the smoke runs always run (they are the CI's check).
  if [ $smoke = 0 ] && [ -f "$run/summary.json" ] && ! grep -q '"interrupted"' "$run/summary.json"; then
    return 0
  fi
  local extra=()
  [ $jobs -gt 1 ] && extra+=(--set dem.threads=1)
  case $c in *vibrated) [ $smoke = 0 ] && extra+=(--set dem.duration=12) ;; esac
  "$bin" dem "$scenes/seed-dem-$c.toml" "${sets[@]}" "${extra[@]}" --out "$run" --json \
    > "$out/run-$c.json" 2> "$out/run-$c.log"
}
export -f run_case run_dir
export bin scenes out smoke jobs SEED_RUNS
export sets_str="$(printf '%s\n' "${sets[@]}")"  # one option word a line
printf '%s\n' "${cases[@]}" |
  xargs -P "$jobs" -I{} bash -c 'sets=(); [ -n "$sets_str" ] && mapfile -t sets <<< "$sets_str"; run_case {}'
for c in "${cases[@]}"; do
  run="$(run_dir "$c")"
  freq=()
  case $c in *still) freq=(--frequency 2) ;; esac
  "$bin" analyze "$run" --discard "$discard" "${freq[@]}" --json > "$out/summary-$c.json"
  mkdir -p "$out/$c"
  cp "$run/analysis/"*.csv "$out/$c/"
  if [ $c = u030-vibrated ]; then
    "$bin" analyze "$run" --discard "$discard" --frames 5:0.05:4 > /dev/null
    mkdir -p "$out/fig2" && cp "$run/analysis/"frame_*.csv "$out/fig2/"
    "$bin" analyze "$run" --discard "$discard" --frames 5:0.2:4 > /dev/null
    mkdir -p "$out/fig3" && cp "$run/analysis/"frame_*.csv "$out/fig3/"
  fi
done
if ! command -v gnuplot > /dev/null; then
  echo "warning: gnuplot not found: analysis written to $out, no PNG drawn" >&2
  exit 0
fi
tag=$(printf "%.3f" "$probe")
gnuplot -e "dir='$out/fig2'; outfile='$figs/fig2-snapshots.png'" "$here/fig2.gp"
gnuplot -e "dir='$out/fig3'; outfile='$figs/fig3-velocity.png'; zc=$window_z" "$here/fig3.gp"
gnuplot -e "dir='$out/u030-vibrated'; tag='$tag'; outfile='$figs/fig45-probe.png'" "$here/fig45.gp"
gnuplot -e "dir='$out'; outfile='$figs/regimes.png'" "$here/regimes.gp"
gnuplot -e "file='$out/u030-vibrated/spacetime.csv'; outfile='$figs/spacetime.png'" "$here/spacetime.gp"
gnuplot -e "file='$out/u030-vibrated/dispersion.csv'; outfile='$figs/dispersion.png'" "$here/dispersion.gp"
echo "seed study: figures in $figs, summaries $out/summary-*.json"
