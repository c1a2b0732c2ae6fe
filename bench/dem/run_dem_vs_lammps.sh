#!/bin/bash
# voidwave DEM vs LAMMPS, side by side on the anchor workload (../shared/anchors/lammps/):
# the same lattice (make_lattice.py, seed 12345), settled the same way (in.settle: chunks
# of 20000 steps until KE < 1e-10 J), the same k_n, e, friction, k_t, γ_t, dt, skin; then
# 1000 warm-up steps and NSTEPS timed steps on the settled bed by each code. Then the
# fair race of issue 18, the same bed vibrated (bench/dem/in.vibrated: the base at
# z_b = A sin(2πf t), A = 1.5 mm, f = 20 Hz, Γ = 2.41; LAMMPS `fix wall/gran ... wiggle`,
# voidwave's piston): WARMUP = 400000 steps (2 s) of vibration, then NSTEPS timed steps
# in which both codes rebuild their neighbour lists (the counts are printed). The warm-up
# is long because the two bases start differently (LAMMPS's wiggle A (1 - cos ωt) at rest,
# voidwave's piston A sin ωt at full speed): after 0.2 s the beds still differ (1221 against
# 840 rebuilds), after 2 s they agree (772 against 822; results/dem-vs-lammps/README.md).
#
#   bench/dem/run_dem_vs_lammps.sh            # REPS=5 NSTEPS=20000, writes the table
#   bench/dem/run_dem_vs_lammps.sh --smoke    # REPS=1 NSTEPS=2000, no table written
#
# Runs alternate (lmp serial, voidwave serial, lmp 2 MPI ranks, voidwave 2 threads, static
# then vibrated; about 10 minutes for REPS=3) so that
# load from other jobs on a shared machine hits both codes alike; each run first waits (up
# to IDLE_WAIT s) for an idle machine and records the CPU time other processes used during
# it. The metric is particle-steps per second of the timed loop (LAMMPS: N·steps / the
# third "Loop time"); the table reports medians and the voidwave/LAMMPS ratio.
# Environment: BUILD (voidwave build dir, default <repo>/build-dem), ANCHOR, WORK, REPS,
# NSTEPS, IDLE_WAIT, OUT (table file; default results/dem-vs-lammps/table.md).
set -eu
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
SMOKE=0
[ "${1:-}" = "--smoke" ] && SMOKE=1
REPS=${REPS:-$([ $SMOKE = 1 ] && echo 1 || echo 5)}
NSTEPS=${NSTEPS:-$([ $SMOKE = 1 ] && echo 2000 || echo 20000)}
IDLE_WAIT=${IDLE_WAIT:-60}
BUILD=${BUILD:-$ROOT/build-dem}
ANCHOR=${ANCHOR:-$ROOT/../shared/anchors/lammps}
WORK=${WORK:-$BUILD/dem-vs-lammps}
OUT=${OUT:-$ROOT/results/dem-vs-lammps/table.md}

if ! command -v lmp > /dev/null; then
  echo "lmp not found: installing the Debian package lammps" >&2
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq lammps > /dev/null
fi
if [ ! -f "$BUILD/CMakeCache.txt" ]; then
  cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release > /dev/null
fi
cmake --build "$BUILD" -j1 --target dem_vs_lammps > /dev/null
VW=$BUILD/bench/dem/dem_vs_lammps

mkdir -p "$WORK/logs"
cp "$ANCHOR"/params.lmp "$ANCHOR"/in.settle "$ANCHOR"/in.bench "$ANCHOR"/make_lattice.py "$HERE"/in.vibrated "$WORK"/
WARMUP=${WARMUP:-$([ $SMOKE = 1 ] && echo 4000 || echo 400000)}
AMPLITUDE=1.5e-3 FREQUENCY=20
cd "$WORK"
python3 make_lattice.py > /dev/null
export OMP_NUM_THREADS=1
echo "settling (LAMMPS, then voidwave) ..." >&2
lmp -in in.settle -log logs/lmp_settle.log > logs/lmp_settle.screen
"$VW" settle lattice.data settled.vwck > logs/vw_settle.txt

busy() { awk '/^cpu /{print $2+$3+$4+$6+$7+$8+$9, $5+$6}' /proc/stat; }
wait_idle() {
  local deadline=$((SECONDS + IDLE_WAIT))
  while [ $SECONDS -lt $deadline ]; do
    read -r b0 i0 < <(busy); sleep 1; read -r b1 i1 < <(busy)
    awk -v b=$((b1 - b0)) -v i=$((i1 - i0)) 'BEGIN{exit !(b/(b+i) < 0.05)}' && return 0
  done
  echo "note: machine not idle after ${IDLE_WAIT}s, running anyway" >&2
}
# run_one NAME KIND COMMAND...: appends "NAME KIND rate foreign_cpu_s" to logs/rates.txt
run_one() {
  local name=$1 kind=$2; shift 2
  wait_idle
  read -r b0 _ < <(busy)
  /usr/bin/time -f "%U %S" -o "logs/$name.time" "$@" > "logs/$name.out" 2>&1
  read -r b1 _ < <(busy)
  local hz=$(getconf CLK_TCK) rate
  if [ "$kind" = lmp ]; then  # in.bench: the third run is the timed one; in.vibrated: the second
    local timed=$(case $name in *vib*) echo 2 ;; *) echo 3 ;; esac)
    rate=$(awk -v timed="$timed" '/^Loop time of/ {k++; if (k == timed) printf "%.6e", $12 * $9 / $4}' "logs/$name.log")
  else
    rate=$(awk '/particle-steps\/s/ {for (i = 1; i <= NF; i++) if ($i == "particle-steps/s") print $(i-1)}' "logs/$name.out")
  fi
  # CPU seconds the whole machine was busy minus the run's own user + system time.
  local foreign=$(awk -v tb=$((b1 - b0)) -v hz="$hz" 'NR == 1 {printf "%.2f", tb/hz - $1 - $2}' "logs/$name.time")
  echo "$name $kind $rate $foreign" | tee -a logs/rates.txt >&2
}

: > logs/rates.txt
for rep in $(seq 1 "$REPS"); do
  run_one lmp_serial_r$rep lmp lmp -in in.bench -var nsteps "$NSTEPS" -log logs/lmp_serial_r$rep.log
  run_one vw_serial_r$rep vw "$VW" time settled.vwck "$NSTEPS" 1
  run_one lmp_mpi2_r$rep lmp mpirun --allow-run-as-root -np 2 lmp -in in.bench -var nsteps "$NSTEPS" -log logs/lmp_mpi2_r$rep.log
  run_one vw_omp2_r$rep vw "$VW" time settled.vwck "$NSTEPS" 2
  lvib=(lmp -in in.vibrated -var nsteps "$NSTEPS" -var warmup "$WARMUP" -var amplitude $AMPLITUDE -var period "$(awk -v f=$FREQUENCY 'BEGIN {print 1 / f}')")
  run_one lmp_vib_serial_r$rep lmp "${lvib[@]}" -log logs/lmp_vib_serial_r$rep.log
  run_one vw_vib_serial_r$rep vw "$VW" vibrated settled.vwck "$NSTEPS" 1 $AMPLITUDE $FREQUENCY "$WARMUP"
  run_one lmp_vib_mpi2_r$rep lmp mpirun --allow-run-as-root -np 2 "${lvib[@]}" -log logs/lmp_vib_mpi2_r$rep.log
  run_one vw_vib_omp2_r$rep vw "$VW" vibrated settled.vwck "$NSTEPS" 2 $AMPLITUDE $FREQUENCY "$WARMUP"
done

median() { sort -g | awk '{a[NR] = $1} END {if (NR % 2) print a[(NR + 1) / 2]; else printf "%.6e\n", (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
m_ls=$(awk '$1 ~ /^lmp_serial/ {print $3}' logs/rates.txt | median)
m_vs=$(awk '$1 ~ /^vw_serial/ {print $3}' logs/rates.txt | median)
m_lm=$(awk '$1 ~ /^lmp_mpi2/ {print $3}' logs/rates.txt | median)
m_vo=$(awk '$1 ~ /^vw_omp2/ {print $3}' logs/rates.txt | median)
v_ls=$(awk '$1 ~ /^lmp_vib_serial/ {print $3}' logs/rates.txt | median)
v_vs=$(awk '$1 ~ /^vw_vib_serial/ {print $3}' logs/rates.txt | median)
v_lm=$(awk '$1 ~ /^lmp_vib_mpi2/ {print $3}' logs/rates.txt | median)
v_vo=$(awk '$1 ~ /^vw_vib_omp2/ {print $3}' logs/rates.txt | median)
# Neighbour rebuilds in the timed window of the first vibrated runs (LAMMPS: "Neighbor list builds").
v_lr=$(awk '/^Neighbor list builds/ {n = $5} END {print n}' logs/lmp_vib_serial_r1.log)  # the timed run's (the warm-up prints none)
v_vr=$(awk '/rebuilds=/ {for (i = 1; i <= NF; i++) if ($i ~ /^rebuilds=/) {sub("rebuilds=", "", $i); print $i}}' logs/vw_vib_serial_r1.out | head -1)
lmp_bed=$(grep -m1 '^BEFORE' logs/lmp_serial_r1.log || true)
lmp_settled=$(grep -m1 '^SETTLED' logs/lmp_settle.screen || true)
vw_settled=$(grep -m1 '^SETTLED' logs/vw_settle.txt || true)
vw_bed=$(grep -m1 '^BED' logs/vw_settle.txt || true)
table=$(awk -v ls="$m_ls" -v vs="$m_vs" -v lm="$m_lm" -v vo="$m_vo" -v reps="$REPS" -v n="$NSTEPS" \
  -v vls="$v_ls" -v vvs="$v_vs" -v vlm="$v_lm" -v vvo="$v_vo" -v lr="$v_lr" -v vr="$v_vr" -v wu="$WARMUP" 'BEGIN{
  printf "| configuration | LAMMPS particle-steps/s | voidwave particle-steps/s | voidwave / LAMMPS |\n"
  printf "|---|---|---|---|\n"
  printf "| serial (1 rank / 1 thread) | %.3e | %.3e | **%.2f** |\n", ls, vs, vs/ls
  printf "| 2 cores (2 MPI ranks / 2 OpenMP threads) | %.3e | %.3e | **%.2f** |\n", lm, vo, vo/lm
  printf "| vibrated, serial | %.3e | %.3e | **%.2f** |\n", vls, vvs, vvs/vls
  printf "| vibrated, 2 cores | %.3e | %.3e | **%.2f** |\n", vlm, vvo, vvo/vlm
  printf "\nMedians of %d alternating runs of %d timed steps each (2500 particles). Vibrated: the base at\n", reps, n
  printf "A = 1.5 mm, f = 20 Hz (Gamma = 2.41), %d steps of vibration before the timed ones; neighbour\n", wu
  printf "rebuilds in the timed window (first serial runs): LAMMPS %s, voidwave %s.\n", lr, vr
}')
echo "$table"
if [ $SMOKE = 0 ]; then
  {
    echo "$table"
    echo
    echo "Per-run rates (name, code, particle-steps/s, CPU seconds used by other processes during the run):"
    echo
    echo '```'
    cat logs/rates.txt
    echo '```'
    echo
    echo "Settled beds:"
    echo
    echo '```'
    echo "LAMMPS:   $lmp_settled"
    echo "LAMMPS:   $lmp_bed"
    echo "voidwave: $vw_settled"
    echo "voidwave: $vw_bed"
    echo '```'
    echo
    echo "Machine: $(getconf _NPROCESSORS_ONLN) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); LAMMPS $(dpkg-query -W -f='${Version}' lammps 2>/dev/null || echo '?') (Debian package); $(date -u +%Y-%m-%d)."
  } > "$OUT"
  echo "wrote $OUT" >&2
fi
