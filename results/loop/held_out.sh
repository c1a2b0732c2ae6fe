#!/usr/bin/env bash
# The loop at a held-out frequency (issue 17 part 3, PHYSICS.md §6), U = 0.030 m/s, seed grid:
#   training: 4 members each forced at 1 Hz (A = 1.0 mm) and 3 Hz (A = 0.333 mm): the
#     piston-frame flux swing 2 pi f A = 6.3 mm/s of the ladder's largest linear case
#     (A = 0.5 mm at 2 Hz, ladder/), so that every case is inside the linear regime as the
#     ladder measured it (the nonlinearity is the upstroke flux falling toward U_mf);
#   held out: the ladder's 4 members at 2 Hz, A = 0.5 mm;
#   fits on the 8 training members, one family (contact P_p with phi_max = 0.64, constant
#     mu_p; the DEM's own packing makes this family ill-posed, closures-table.md): stress,
#     response (with its linearisation correction) and waveform;
#   predictions at 2 Hz with each fit: twofluid at the same forcing (12 s, absolute tolerance
#     1e-12, analysed as the DEM is), the local k+ of the uniform bed and the global forced
#     response of the finite bed;
#   held_out.py: held-out.csv; summary.py: summary.json's held_out.
# usage: results/loop/held_out.sh [-P jobs]   (12 members of 4.5-7.5 min on one core, then the fits
#   and predictions: 41 min on 2 cores, the waveform fit 2.5 min of it; results/loop/README.md)
# env: VOIDWAVE_BIN, OUT (the members: default results/seed/out/ensemble), PRED (default out/held-out).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
jobs=2
[ "${1:-}" = -P ] && jobs="$2"
bin="${VOIDWAVE_BIN:-$here/../../build/apps/voidwave}"
export OUT="${OUT:-$here/../seed/out/ensemble}"
pred="${PRED:-$here/out/held-out}"
scene="$here/../../scenes/seed-dem-u030-vibrated.toml"
train_cases="u030-vibrated-a1.00mm-f1hz u030-vibrated-a0.333mm-f3hz" held="u030-vibrated-a0.50mm"
DEST="$pred/regimes" "$here/../seed/ensemble.sh" -P "$jobs" --grids seed --members 4 --cases "$train_cases $held"
train=()
for c in $train_cases; do for m in 1 2 3 4; do train+=("$OUT/seed/$c/m$m"); done; done
mkdir -p "$pred"
family=(--pressure contact --viscosity constant --packing scene)
fit() {  # closures method [options]
  local name="$1"; shift
  [ -f "$pred/$name.toml" ] && return 0
  "$bin" fit "${train[@]}" "$@" "${family[@]}" --out "$pred/$name.toml" > "$pred/fit-$name.log" 2>&1 ||
    { echo "held_out: fit $name failed ($pred/fit-$name.log)" >&2; return 0; }
}
fit stress --method stress --discard 1
fit response --method response --discard 1
fit waveform --method waveform --discard 2 --max-iterations 30
for c in stress response waveform; do
  closures="$pred/$c.toml"
  [ -f "$closures" ] || continue
  sets=(--closures "$closures" --set base.amplitude=0.5e-3 --set base.frequency=2)
  if [ ! -f "$pred/tf-$c.json" ]; then
    # Absolute tolerance 1e-12 (default 1e-9): at the default CVODE's error test fails in the
    # nearly empty freeboard (phi ~ -1e-68) at 0.16 s with the response closures.
    "$bin" twofluid "$scene" "${sets[@]}" --set twofluid.end_time=12 --set twofluid.absolute_tolerance=1e-12 --out "$pred/tf-$c" > "$pred/tf-$c.log" 2>&1 &&
      "$bin" analyze "$pred/tf-$c" --discard 1 --json > "$pred/tf-$c.json" 2>> "$pred/tf-$c.log" ||
      { rm -f "$pred/tf-$c.json"; echo "held_out: twofluid with $c failed ($pred/tf-$c.log)" >&2; }
  fi
  "$bin" stability "$scene" "${sets[@]}" --frequencies 2 --json > "$pred/local-$c.json" 2> "$pred/local-$c.log" ||
    { rm -f "$pred/local-$c.json"; echo "held_out: stability with $c failed ($pred/local-$c.log)" >&2; }
  "$bin" stability global "$scene" "${sets[@]}" --frequencies 2 --out "$pred/global-$c" > "$pred/global-$c.log" 2>&1 ||
    echo "held_out: stability global with $c failed ($pred/global-$c.log)" >&2
done
python3 "$here/held_out.py" "$here/held-out.csv" "$OUT/seed/$held" "$pred" 2
python3 "$here/summary.py" "$here"
command -v gnuplot > /dev/null && gnuplot -e "dir='$here'" "$here/held_out.gp"
