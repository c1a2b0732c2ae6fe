#!/usr/bin/env bash
# The forced CFD-DEM variants of the seed bed that issue 7's fits need (PHYSICS.md §6-§8):
# the seed scenes (scenes/seed-dem-u0{30,18}-vibrated.toml, A = 1.5 mm, f = 2 Hz) forced
# at 1 and 3 Hz too, and the U = 0.030 bed at a small amplitude (A = 0.5 mm, 2 Hz).
# Each run is one `voidwave dem` (~10 min on one core); particle snapshots and PNGs off
# (the fits read fields.csv and probes.csv). Finished runs (summary.json present) are kept.
# usage: results/constitutive-laws/dem/run-forced.sh OUT_DIR [CASE...]
#   CASE: u030-f3 u030-f1 u030-a05 u018-f3 u018-f1 (default: all, in this order)
# VOIDWAVE_BIN overrides the binary (default build/apps/voidwave).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="${VOIDWAVE_BIN:-$here/../../../build/apps/voidwave}"
scenes="$here/../../../scenes"
out="${1:?usage: run-forced.sh OUT_DIR [CASE...]}"
shift
cases=("$@")
[ ${#cases[@]} = 0 ] && cases=(u030-f3 u030-f1 u030-a05 u018-f3 u018-f1)
mkdir -p "$out"
for c in "${cases[@]}"; do
  case $c in
    u030-f3)  scene=u030; sets=(--set base.frequency=3.0) ;;
    u030-f1)  scene=u030; sets=(--set base.frequency=1.0) ;;
    u030-a05) scene=u030; sets=(--set base.amplitude=0.5e-3) ;;
    u018-f3)  scene=u018; sets=(--set base.frequency=3.0) ;;
    u018-f1)  scene=u018; sets=(--set base.frequency=1.0) ;;
    *) echo "run-forced.sh: unknown case '$c'" >&2; exit 2 ;;
  esac
  run="$out/dem-$c"
  [ -f "$run/summary.json" ] && { echo "$c: done already ($run)"; continue; }
  restart=()
  [ -f "$run/dem.ckpt" ] && restart=(--restart "$run/dem.ckpt")
  echo "$c: running into $run"
  "$bin" dem "$scenes/seed-dem-$scene-vibrated.toml" "${sets[@]}" --set dem.threads=1 \
    --set dem.snapshot_interval=0 --set dem.png_interval=0 --set dem.statistics_interval=0.01 \
    "${restart[@]}" --out "$run" --json > "$out/dem-$c.json" 2> "$out/dem-$c.log"
done
