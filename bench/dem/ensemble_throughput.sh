#!/usr/bin/env bash
# Ensemble throughput (issue 18): member-simulated seconds per wall second on this machine's
# cores for the vibrated 2500-bead seed scene (scenes/seed-dem-u030-vibrated.toml), an ensemble
# of MEMBERS members of DURATION simulated seconds each after the settle and fluidize phases
# (as bench/dem/cfd_dem_speed.sh: fields and probes on, no snapshots, PNGs or checkpoints;
# every member restarts from one settled and fluidized bed, so the members are the same
# computation: this measures cost, not statistics). The configurations, alternated REPS
# times in one script run, each named by its DEM step N = dem.steps_per_collision:
#   sequential-N50    members one after another, each on all cores (dem.threads = cores), at
#                     N = 50: how ensembles ran before issue 18
#   side-by-side-N50, side-by-side-N30, side-by-side-N20  members side by side, one per
#                     core, one thread each (what `voidwave pipeline` does, --jobs), at
#                     N = 50 (the default before 2026-12-25), 30 and 20 (PHYSICS.md §2's
#                     lower bound), each from its own settled bed
#   side-by-side-N20-B  with BIN_B set: side-by-side-N20 run by the binary BIN_B (the A/B of
#                     a code change: its speed against this build's in the same script run)
# The headline is side-by-side at the default N of the binary (read from a 16-bead run's
# summary.json),
# and LAMMPS's serial rate on the anchor bed (../shared/anchors/lammps/), measured in the
# same run, by which the figure is scaled to the reference machine (8.76e6 particle-steps/s).
#
# usage: VOIDWAVE_BIN=build/apps/voidwave OUT=dir bench/dem/ensemble_throughput.sh [members=4] [duration=2] [reps=3]
# Prints the table and the lines
#   member-simulated s per wall s: X       (side-by-side at the default N: the pipeline's default)
#   LAMMPS anchor serial particle-steps/s: R
#   scaled to 8.76e6: Y                    (X * 8.76e6 / R)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="${VOIDWAVE_BIN:-$here/../../build/apps/voidwave}"
scene="$here/../../scenes/seed-dem-u030-vibrated.toml"
anchor="${ANCHOR:-$here/../../../shared/anchors/lammps}"
members="${1:-4}" duration="${2:-2}" reps="${3:-3}"
out="${OUT:-$(mktemp -d)}"
cores=$(nproc)
mkdir -p "$out"
lean=(--set dem.snapshot_interval=0 --set dem.png_interval=0 --set dem.checkpoint_interval=0)
if ! command -v lmp > /dev/null; then
  echo "lmp not found: installing the Debian package lammps" >&2
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq lammps > /dev/null
fi

# The binary's default DEM step N, from a 16-bead run of the scene (a fraction of a second).
"$bin" dem "$scene" --set particles.count=16 --set dem.settle_max_time=0.01 --set dem.fluidize_time=0.01 \
  --set dem.duration=0 "${lean[@]}" --out "$out/default-n" --json > "$out/default-n.json" 2> "$out/default-n.log"
default_n=$(python3 -c 'import json, sys; print("%g" % json.load(open(sys.argv[1]))["derived"]["steps_per_collision"])' \
  "$out/default-n/summary.json")
case " 50 30 20 " in *" $default_n "*) ;; *) echo "default N = $default_n is not one of 50 30 20" >&2; exit 1 ;; esac
echo "the binary's default dem.steps_per_collision: $default_n" >&2

# One settled and fluidized bed per DEM step: settle and fluidize once, restart from it.
for n in 50 30 20; do
  if [ ! -f "$out/start-N$n/dem.ckpt" ]; then
    echo "settling and fluidizing the N = $n bed ..." >&2
    "$bin" dem "$scene" --set dem.duration=0.01 --set dem.steps_per_collision=$n --set dem.threads="$cores" \
      "${lean[@]}" --out "$out/start-N$n" --json > "$out/start-N$n.json" 2> "$out/start-N$n.log"
  fi
done
# The LAMMPS anchor bed, settled once (in.settle), for the serial rate.
lmpdir="$out/lammps"
if [ ! -f "$lmpdir/settled.restart" ]; then
  echo "settling the LAMMPS anchor bed ..." >&2
  mkdir -p "$lmpdir"
  cp "$anchor"/params.lmp "$anchor"/in.settle "$anchor"/in.bench "$anchor"/make_lattice.py "$lmpdir"/
  (cd "$lmpdir" && python3 make_lattice.py > /dev/null && OMP_NUM_THREADS=1 lmp -in in.settle -log settle.log > settle.screen)
fi

# member DIR N THREADS [BIN]: one member restarted from the N bed into DIR.
member() {
  mkdir -p "$1"
  cp "$out/start-N$2/dem.ckpt" "$out/start-N$2/dem.ckpt.json" "$1"/
  "${4:-$bin}" dem "$scene" --set dem.duration="$(awk -v a="$duration" 'BEGIN { print a + 0.01 }')" \
    --set dem.steps_per_collision="$2" --set dem.threads="$3" "${lean[@]}" \
    --restart "$1/dem.ckpt" --out "$1" --json > "$1.json" 2> "$1.log"
}
# ensemble NAME N [BIN]: MEMBERS members, appends "NAME member-simulated-s-per-wall-s wall_s"
# to rates.txt.
ensemble() {
  local name=$1 n=$2 dir="$out/runs/$1-r$rep" t0 t1
  rm -rf "$dir" && mkdir -p "$dir"
  t0=$(date +%s.%N)
  if [ "${name#sequential}" != "$name" ]; then
    for m in $(seq 1 "$members"); do member "$dir/m$m" "$n" "$cores"; done
  else
    local running=0
    for m in $(seq 1 "$members"); do
      member "$dir/m$m" "$n" 1 "${3:-}" &
      running=$((running + 1))
      if [ $running -ge "$cores" ]; then wait -n; running=$((running - 1)); fi
    done
    wait
  fi
  t1=$(date +%s.%N)
  awk -v name="$name" -v m="$members" -v d="$duration" -v t0="$t0" -v t1="$t1" \
    'BEGIN { printf "%s %.5f %.1f\n", name, m * d / (t1 - t0), t1 - t0 }' | tee -a "$out/rates.txt" >&2
}
lammps_serial() {
  (cd "$lmpdir" && OMP_NUM_THREADS=1 lmp -in in.bench -var nsteps 20000 -log "bench-r$rep.log" > /dev/null)
  awk '/^Loop time of/ {k++; if (k == 3) printf "lammps %.6e\n", $12 * $9 / $4}' "$lmpdir/bench-r$rep.log" | tee -a "$out/rates.txt" >&2
}

: > "$out/rates.txt"
for rep in $(seq 1 "$reps"); do
  lammps_serial
  ensemble sequential-N50 50
  ensemble side-by-side-N50 50
  ensemble side-by-side-N30 30
  ensemble side-by-side-N20 20
  if [ -n "${BIN_B:-}" ]; then ensemble side-by-side-N20-B 20 "$BIN_B"; fi
done

python3 - "$out/rates.txt" "$members" "$duration" "$cores" "$default_n" "${BIN_B:-}" <<'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
members, duration, cores, default_n, bin_b = sys.argv[2:7]
med = lambda name, i=1: statistics.median(float(r[i]) for r in rows if r[0] == name)
lmp = med("lammps")
base = med("sequential-N50")
print(f"Ensemble throughput, seed scene U = 0.030 vibrated, 2500 beads, {members} members x {duration} s, {cores} cores")
print("configuration        member-sim s/wall s  wall [s]  vs sequential-N50   (medians)")
names = ["sequential-N50", "side-by-side-N50", "side-by-side-N30", "side-by-side-N20"]
if bin_b:
    names.append("side-by-side-N20-B")
for name in names:
    print(f"{name:<20} {med(name):19.4f} {med(name, 2):9.1f} {med(name) / base:12.2f}x")
if bin_b:  # the ratio within each repetition (alternated runs), then its median
    a = [float(r[1]) for r in rows if r[0] == "side-by-side-N20"]
    b = [float(r[1]) for r in rows if r[0] == "side-by-side-N20-B"]
    ratios = [x / y for x, y in zip(a, b)]
    print(f"side-by-side-N20 against the same with {bin_b}: {statistics.median(ratios):.3f}x "
          f"(median of the repetitions' {', '.join(f'{q:.3f}' for q in ratios)})")
x = med(f"side-by-side-N{default_n}")
print(f"default dem.steps_per_collision: {default_n}")
print(f"member-simulated s per wall s: {x:.4f}")
print(f"LAMMPS anchor serial particle-steps/s: {lmp:.4e}")
print(f"scaled to 8.76e6: {x * 8.76e6 / lmp:.4f}")
for n in ("50", "30", "20"):
    xn = med(f"side-by-side-N{n}")
    print(f"with dem.steps_per_collision = {n}: member-simulated s per wall s: {xn:.4f}, scaled to 8.76e6: {xn * 8.76e6 / lmp:.4f}")
PY
