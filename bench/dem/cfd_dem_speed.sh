#!/usr/bin/env bash
# CFD-DEM speed (issue 5 benchmark): the vibrated U = 0.030 m/s seed scene
# (scenes/seed-dem-u030-vibrated.toml, 2500 beads) for `duration` simulated seconds after the
# settle and fluidize phases, without snapshots or PNGs (fields and probes on), on 1 and 2
# threads, `repeats` times each; prints simulated s per wall s of the production phase and
# the wall-time split DEM / fluid / coupling (summary.json), median of the repeats.
# usage: bench/dem/cfd_dem_speed.sh [duration=2] [repeats=3] [extra --set arguments...]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="${VOIDWAVE_BIN:-$here/../../build/apps/voidwave}"
scene="$here/../../scenes/seed-dem-u030-vibrated.toml"
duration="${1:-2}" repeats="${2:-3}"
shift $(( $# > 2 ? 2 : $# )) || true
out="${OUT:-$(mktemp -d)}"
# One settled and fluidized bed for all runs: settle and fluidize once, restart from it.
"$bin" dem "$scene" --set dem.duration=0.01 --set dem.snapshot_interval=0 --set dem.png_interval=0 \
  --set dem.checkpoint_interval=0 "$@" --out "$out/start" --json > "$out/start.json" 2> "$out/start.log"
for threads in 1 2; do
  for r in $(seq 1 "$repeats"); do
    d="$out/t$threads-$r"
    mkdir -p "$d"
    cp "$out/start/dem.ckpt" "$out/start/dem.ckpt.json" "$d/"
    "$bin" dem "$scene" --set dem.duration="$(awk -v a="$duration" 'BEGIN { print a + 0.01 }')" \
      --set dem.snapshot_interval=0 --set dem.png_interval=0 --set dem.checkpoint_interval=0 \
      --set dem.threads="$threads" "$@" --restart "$d/dem.ckpt" --out "$d" --json > "$d.json" 2> "$d.log"
    python3 -c "
import json, sys
j = json.load(open('$d.json')); f = j['fluid']
print('$threads', j['simulated_seconds_per_wall_second'], f['wall_seconds_dem'], f['wall_seconds_fluid'], f['wall_seconds_coupling'], j['wall_seconds'])" >> "$out/speed.txt"
  done
done
python3 - "$out/speed.txt" "$duration" <<'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
print(f"CFD-DEM speed, seed scene U = 0.030 vibrated, 2500 beads, {sys.argv[2]} s simulated per run")
print("threads  sim_s/wall_s  DEM[s]  fluid[s]  coupling[s]  wall[s]   (medians)")
for t in sorted({r[0] for r in rows}):
    m = [statistics.median(float(r[i]) for r in rows if r[0] == t) for i in range(1, 6)]
    print(f"{t:>7}  {m[0]:12.4f}  {m[1]:6.1f}  {m[2]:8.2f}  {m[3]:11.2f}  {m[4]:7.1f}")
PY
