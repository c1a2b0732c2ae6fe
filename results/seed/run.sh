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
# usage: results/seed/run.sh [--smoke]
#   full:  runs the scenes into out/ (hours on one core; SEED_RUNS=DIR reuses finished runs
#          DIR/seed-<case>), writes the PNGs here and out/summary-<case>.json
#   smoke: 300 beads, 1.5 s per case (CI, about a minute): the same pipeline into out/smoke,
#          PNGs there too (the committed PNGs are the full study's)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="${VOIDWAVE_BIN:-$here/../../build/apps/voidwave}"
scenes="$here/../../scenes"
smoke=0
[ "${1:-}" = "--smoke" ] && smoke=1
if [ $smoke = 1 ]; then
  out="$here/out/smoke" figs="$here/out/smoke" probe=0.010 discard=0.25 window_z=0.008
  sets=(--set particles.count=300 --set dem.container_height=0.06 --set dem.settle_max_time=0.5
        --set dem.fluidize_time=0.5 --set dem.duration=1.5 --set "dem.probe_heights=[0.005, 0.01]"
        --set dem.png_interval=0 --set dem.checkpoint_interval=0)
else
  out="$here/out" figs="$here" probe=0.050 discard=1 window_z=0.05
  sets=()
fi
mkdir -p "$out"
for c in u030-vibrated u018-vibrated u030-still u018-still; do
  run="$out/seed-$c"
  if [ $smoke = 0 ] && [ -n "${SEED_RUNS:-}" ] && [ -f "$SEED_RUNS/seed-$c/summary.json" ]; then
    run="$SEED_RUNS/seed-$c"
  else
    "$bin" dem "$scenes/seed-dem-$c.toml" "${sets[@]}" --out "$run" --json > "$out/run-$c.json" 2> "$out/run-$c.log"
  fi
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
