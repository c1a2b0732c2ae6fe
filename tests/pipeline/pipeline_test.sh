#!/usr/bin/env bash
# The pipeline end to end at its smoke size (issue 8):
#   1. one process running its DEM runs one after another in-process (--jobs 1), killed
#      (kill -9) inside its second DEM run once that has a checkpoint, then the same command
#      again (its DEM runs side by side, the default): it reads the finished DEM run back,
#      continues the killed one from its checkpoint and finishes; report.md with its figures, and the report's
#      numbers are the modules' (check.py compares summary.json with every run's analysis
#      and every fit's closures.toml);
#   2. the same command once more: every step is read back (none recomputed), same results;
#   3. mpirun -np 2 (when voidwave was built with MPI and mpirun exists), uninterrupted, into
#      another directory: the same results as the killed-and-continued single process; without
#      MPI, an uninterrupted single process instead;
#   4. DEM runs side by side (--jobs 2, child processes, issue 18), the pipeline killed
#      (kill -9) once two of them have a checkpoint: its children stop and checkpoint, the
#      same command continues them from their checkpoints: the same results again;
#   5. the linear study (--study linear) uninterrupted: its report and regime table.
# The runs of a member on one fluid grid (its frequencies; in the linear study their
# amplitudes too) share its settle and fluidize run (dem.duration = 0, a directory
# U*-m*-start-*), whose checkpoint each of them begins from.
# usage: pipeline_test.sh VOIDWAVE_BIN WORK_DIR
set -euo pipefail
bin="$1" work="$2"
here="$(cd "$(dirname "$0")" && pwd)"
rm -rf "$work" && mkdir -p "$work"

# killed DIR LOG ARGS...: the smoke pipeline into DIR (stderr to LOG), killed (kill -9) once
# two of its DEM runs have a checkpoint of their own (not their shared start's).
killed() {
  local dir=$1 log=$2
  shift 2
  "$bin" pipeline --size smoke "$@" --out "$dir" > /dev/null 2> "$log" &
  local pid=$!
  for _ in $(seq 2400); do
    [ "$(ls "$dir"/dem/*-f*-m*/dem.ckpt 2> /dev/null | wc -l)" -ge 2 ] && break
    kill -0 $pid 2> /dev/null || break
    sleep 0.05
  done
  kill -9 $pid 2> /dev/null || { echo "FAIL: the pipeline ($*) ended before the kill" >&2; exit 1; }
  wait $pid 2> /dev/null || true
}

# 1. kill -9 inside the second DEM run, then the same command.
killed "$work/one" "$work/killed.log" --jobs 1
"$bin" pipeline --size smoke --out "$work/one" --json > "$work/one.json" 2> "$work/one.log"
grep -q "dem U=.*: done earlier" "$work/one.log" || { echo "FAIL: the finished DEM run was recomputed" >&2; exit 1; }
# continued LOG...: how many of the DEM runs' step.log show a --restart from their own checkpoint.
continued() {
  local n=0 log
  for log in "$@"; do grep -q -- "--restart $(dirname "$log")/dem.ckpt" "$log" && n=$((n + 1)); done
  echo $n
}
[ "$(continued "$work"/one/dem/*/step.log)" -ge 1 ] || { echo "FAIL: the killed DEM run did not continue from its checkpoint" >&2; exit 1; }
grep -q "CFD-DEM run(s) here from [0-9]* shared settle and fluidize run(s)" "$work/killed.log" ||
  { echo "FAIL: the frequencies of a member did not share a settle and fluidize run" >&2; exit 1; }
grep -q -- "--restart $work/one/dem/U[^ ]*-start-[0-9a-f]*/dem.ckpt" "$work"/one/dem/*-f*-m*/step.log ||
  { echo "FAIL: no DEM run began from its shared start's checkpoint" >&2; exit 1; }
python3 "$here/check.py" report "$work/one"
# The watchable pipeline (issue 21), in its non-terminal form (stderr is a file): the DEM's
# simulated time, the fits' iterations and the whole study's progress as plain lines, no \r.
for pattern in "pipeline: dem U=[^:]*: t = [0-9.e+-]* / [0-9.e+-]* s ([0-9]* %), ETA" \
               "pipeline: fit stress: iteration [0-9]*, cost [0-9]" \
               "pipeline: study: [0-9]*/[0-9]* steps ([0-9]* %), elapsed [0-9]* s, ETA" \
               "pipeline: study: finished: [0-9]* steps"; do
  grep -q "$pattern" "$work/one.log" || { echo "FAIL: no progress line '$pattern' in $work/one.log" >&2; exit 1; }
done
if grep -q $'\r' "$work/one.log"; then echo "FAIL: a carriage return in the non-terminal progress" >&2; exit 1; fi

# 2. Again: nothing recomputed, the same results.
"$bin" pipeline --size smoke --out "$work/one" --json > "$work/again.json" 2> "$work/again.log"
if grep -q ": running" "$work/again.log"; then
  echo "FAIL: the rerun recomputed steps:" >&2; grep ": running" "$work/again.log" >&2; exit 1
fi
python3 "$here/check.py" same "$work/one.json" "$work/again.json"

# 3. Uninterrupted, over two MPI ranks when possible: the same results.
if command -v mpirun > /dev/null && "$bin" pipeline --help | grep -q "MPI: yes"; then
  OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 \
    mpirun --oversubscribe -np 2 "$bin" pipeline --size smoke --out "$work/mpi" --json > "$work/mpi.json" 2> "$work/mpi.log"
  grep -q "pipeline\[rank 1\]: dem" "$work/mpi.log" || { echo "FAIL: rank 1 ran no DEM run" >&2; exit 1; }
  python3 "$here/check.py" same "$work/one.json" "$work/mpi.json"
  python3 "$here/check.py" report "$work/mpi"
else
  echo "note: no MPI build or no mpirun: an uninterrupted single process instead of mpirun -np 2"
  "$bin" pipeline --size smoke --out "$work/plain" --json > "$work/plain.json" 2> "$work/plain.log"
  python3 "$here/check.py" same "$work/one.json" "$work/plain.json"
fi
# 4. Side by side, the parent killed: its children checkpoint and stop; the rerun continues them.
killed "$work/side" "$work/side-killed.log" --jobs 2
grep -q "2 side by side on 1 thread(s) each" "$work/side-killed.log" || { echo "FAIL: the DEM runs did not run side by side" >&2; exit 1; }
"$bin" pipeline --size smoke --jobs 2 --out "$work/side" --json > "$work/side.json" 2> "$work/side.log"
[ "$(continued "$work"/side/dem/*/step.log)" -ge 1 ] || { echo "FAIL: no killed child continued from its checkpoint" >&2; exit 1; }
grep -q "DEM phase: [0-9]* member(s) in [0-9.e+-]* s wall, [0-9.e+-]* member-simulated s per wall s" "$work/side.log" ||
  { echo "FAIL: no DEM phase rate line in $work/side.log" >&2; exit 1; }
python3 "$here/check.py" same "$work/one.json" "$work/side.json"
# 5. The linear study (issue 17; two frequencies, to keep it short): every frequency at the
# same piston velocity amplitude, on the reference grid; the report says which regime each
# case is in.
"$bin" pipeline --size smoke --study linear --frequencies 2,3 --out "$work/linear" --json > "$work/linear.json" 2> "$work/linear.log"
python3 "$here/check.py" report "$work/linear"
grep -q "Study \*\*linear\*\*" "$work/linear/report.md" || { echo "FAIL: the linear study's report does not say so" >&2; exit 1; }
grep -q "^cell_size = 0.01$" "$work/linear/scene.toml" || { echo "FAIL: the linear study is not on the reference grid" >&2; exit 1; }
# Its frequencies' amplitudes differ, all within the cell below the piston: one grid, one start.
grep -q "CFD-DEM run(s) here from 1 shared settle and fluidize run(s)" "$work/linear.log" ||
  { echo "FAIL: the linear study's frequencies did not share a settle and fluidize run" >&2; exit 1; }
echo "pipeline test: passed"
