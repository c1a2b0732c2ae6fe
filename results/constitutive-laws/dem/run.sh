#!/usr/bin/env bash
# Issue 7 on CFD-DEM data: the three fits of `voidwave fit` on the seed bed forced at 1 and
# 3 Hz (run-forced.sh), each fit's closures predicting the held-out 2 Hz seed run
# (scenes/seed-dem-u0{30,18}-vibrated.toml) through a twofluid run and `voidwave analyze`,
# and the response fit on the small-amplitude run (A = 0.5 mm, 2 Hz) alone.
# usage: results/constitutive-laws/dem/run.sh FORCED_DIR SEED_RUNS_DIR OUT_DIR
#   FORCED_DIR     run-forced.sh's output (dem-u030-f1, dem-u030-f3, dem-u030-a05, ...)
#   SEED_RUNS_DIR  the 2 Hz seed runs seed-u030-vibrated, seed-u018-vibrated (results/seed/run.sh)
# P_p = c phi/(phi_max - phi) (diverges at packing, as the nonlinear held-out runs need), mu_p constant.
# Writes OUT_DIR/<U>/{stress,response,waveform}.toml, the held-out twofluid runs and
# OUT_DIR/table.md (python3 table-dem.py). Hours of DEM are not rerun here: ~30 min on a core.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="${VOIDWAVE_BIN:-$here/../../../build/apps/voidwave}"
forced="${1:?usage: run.sh FORCED_DIR SEED_RUNS_DIR OUT_DIR}" seed="${2:?}" out="${3:?}"
discard=1
mkdir -p "$out"
for u in u030 u018; do
  mkdir -p "$out/$u"
  held="$seed/seed-$u-vibrated"
  fitruns=("$forced/dem-$u-f1" "$forced/dem-$u-f3")
  for r in "${fitruns[@]}" "$held"; do
    "$bin" analyze "$r" --discard $discard --json > "$out/$u/analysis-$(basename "$r").json"
  done
  probes=$(grep '^probe_heights' "$held/scene.toml" | head -1 | sed 's/^probe_heights *= *//')
  for m in stress response waveform; do
    if "$bin" fit "${fitruns[@]}" --method $m --pressure contact --viscosity constant --discard $discard --out "$out/$u/$m.toml" > "$out/$u/$m.log" 2>&1; then
      # The held-out prediction: the 2 Hz seed scene with these closures in the twofluid model.
      "$bin" twofluid "$held/scene.toml" --closures "$out/$u/$m.toml" --set twofluid.end_time=10 \
        --set "twofluid.probe_heights=$probes" --out "$out/$u/heldout-$m" --json > /dev/null 2> "$out/$u/heldout-$m.log" &&
        "$bin" analyze "$out/$u/heldout-$m" --discard $discard --json > "$out/$u/heldout-$m.json" ||
        echo "$u $m: held-out twofluid run failed (see $out/$u/heldout-$m.log)"
    else
      echo "$u $m: fit failed (see $out/$u/$m.log)"
    fi
  done
done
# Small amplitude, U = 0.030: the response fit on the A = 0.5 mm run alone.
"$bin" analyze "$forced/dem-u030-a05" --discard $discard --json > "$out/u030/analysis-dem-u030-a05.json"
"$bin" fit "$forced/dem-u030-a05" --method response --pressure contact --viscosity constant --discard $discard --out "$out/u030/response-a05.toml" \
  > "$out/u030/response-a05.log" 2>&1 || echo "u030 response on A = 0.5 mm: fit failed"
python3 "$here/table-dem.py" "$out" > "$out/table.md" && cat "$out/table.md"
# The figure: the U = 0.030 fits with their bands beside the DEM stress (closures-dem.png).
python3 "$here/curves-dem.py" "$out" "$forced" u030 "$here/data"
if command -v gnuplot > /dev/null; then (cd "$here" && gnuplot closures-dem.gp); else echo "warning: no gnuplot: no figure" >&2; fi
