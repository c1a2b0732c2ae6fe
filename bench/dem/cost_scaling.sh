#!/usr/bin/env bash
# How CFD-DEM cost grows (issue 18): wall seconds per simulated second of the vibrated seed
# scene (scenes/seed-dem-u030-vibrated.toml, one thread, fields and probes on, no snapshots,
# PNGs or checkpoints) against the bead count at the seed's 2 cm width (500 ... 10 000 beads:
# taller beds, the container height in proportion, 0.25 m for 2500), and against the channel
# width (2, 4, 8 cm at the seed's bed height: 2500, 5000, 10 000 beads); each run settles,
# fluidizes FLUIDIZE s and runs DURATION s forced, and its production phase is timed. Also
# the peak resident memory of each run (GNU time). Runs go JOBS at a time, one thread each.
# usage: VOIDWAVE_BIN=build/apps/voidwave OUT=dir bench/dem/cost_scaling.sh [duration=0.5] [fluidize=1] [jobs=2]
# writes OUT/scaling.csv (series,beads,width_m,height_m,wall_s_per_sim_s,dem_s,fluid_s,coupling_s,max_rss_kib)
# and prints the fitted exponents of wall time per simulated second and memory against beads.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="${VOIDWAVE_BIN:-$here/../../build/apps/voidwave}"
scene="$here/../../scenes/seed-dem-u030-vibrated.toml"
duration="${1:-0.5}" fluidize="${2:-1}" jobs="${3:-2}"
out="${OUT:-$(mktemp -d)}"
mkdir -p "$out"

# one NAME SERIES BEADS WIDTH HEIGHT
one() {
  local d="$out/$1"
  rm -rf "$d"
  /usr/bin/time -f "%M" -o "$d.rss" "$bin" dem "$scene" --set particles.count="$3" --set channel.width="$4" \
    --set dem.container_height="$5" --set dem.fluidize_time="$fluidize" --set dem.duration="$duration" \
    --set dem.snapshot_interval=0 --set dem.png_interval=0 --set dem.checkpoint_interval=0 --set dem.threads=1 \
    --out "$d" --json > "$d.json" 2> "$d.log"
  python3 - "$d.json" "$d.rss" "$2" "$3" "$4" "$5" >> "$out/rows.csv" <<'PY'
import json, sys
j = json.load(open(sys.argv[1])); f = j["fluid"]
rss = open(sys.argv[2]).read().split()[-1]
print(",".join([sys.argv[3], sys.argv[4], sys.argv[5], sys.argv[6], f"{1 / j['simulated_seconds_per_wall_second']:.4f}",
                f"{f['wall_seconds_dem']:.2f}", f"{f['wall_seconds_fluid']:.2f}", f"{f['wall_seconds_coupling']:.2f}", rss]))
PY
  echo "done: $1" >&2
}

: > "$out/rows.csv"
runs=()
for n in 500 1000 2500 5000 10000; do
  runs+=("beads-$n beads $n 0.02 $(awk -v n=$n 'BEGIN { print 0.25 * n / 2500 }')")
done
for w in 0.04 0.08; do
  runs+=("width-$w width $(awk -v w=$w 'BEGIN { print 2500 * w / 0.02 }') $w 0.25")
done
running=0
for r in "${runs[@]}"; do
  # shellcheck disable=SC2086
  one $r &
  running=$((running + 1))
  if [ $running -ge "$jobs" ]; then wait -n; running=$((running - 1)); fi
done
wait
{
  echo "series,beads,width_m,height_m,wall_s_per_sim_s,dem_s,fluid_s,coupling_s,max_rss_kib"
  sort -t, -k1,1 -k2,2n "$out/rows.csv"
} > "$out/scaling.csv"
python3 - "$out/scaling.csv" <<'PY'
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
def fit(xs, ys):  # least squares of log y = a + b log x
    lx, ly = [math.log(x) for x in xs], [math.log(y) for y in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    b = sum((x - mx) * (y - my) for x, y in zip(lx, ly)) / sum((x - mx) ** 2 for x in lx)
    return b, math.exp(my - b * mx)
for series in ("beads", "width"):
    s = [r for r in rows if r["series"] == series or (series == "width" and r["series"] == "beads" and r["beads"] == "2500")]
    n = [float(r["beads"]) for r in s]
    b, a = fit(n, [float(r["wall_s_per_sim_s"]) for r in s])
    print(f"{series}: wall s per simulated s = {a:.3g} N^{b:.3f} over N = {int(min(n))}..{int(max(n))}")
s = [r for r in rows if r["series"] == "beads"]
n = [float(r["beads"]) for r in s]
m = [float(r["max_rss_kib"]) * 1024 for r in s]
mb = (m[-1] - m[0]) / (n[-1] - n[0])
print(f"memory: {mb:.0f} B per bead (peak RSS from {int(n[0])} to {int(n[-1])} beads), {m[0] / 2**20:.0f} MiB at {int(n[0])}")
PY
