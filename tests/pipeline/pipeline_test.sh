#!/usr/bin/env bash
# The pipeline end to end at its smoke size (issue 8), three ways:
#   1. one process: report.md with its figures, and the report's numbers are the modules'
#      (check.py compares summary.json with every run's analysis and every fit's closures.toml);
#   2. the same command again: every step is read back (none recomputed), same results;
#   3. killed (kill -9) inside its second DEM run, then rerun: continues from the DEM
#      checkpoint, recomputes none of the finished steps, same results;
#   4. mpirun -np 2 (when voidwave was built with MPI and mpirun exists) into another
#      directory: the same results as one process.
# usage: pipeline_test.sh VOIDWAVE_BIN WORK_DIR
set -euo pipefail
bin="$1" work="$2"
here="$(cd "$(dirname "$0")" && pwd)"
rm -rf "$work" && mkdir -p "$work"

"$bin" pipeline --size smoke --out "$work/one" --json > "$work/one.json" 2> "$work/one.log"
python3 "$here/check.py" report "$work/one"

"$bin" pipeline --size smoke --out "$work/one" --json > "$work/again.json" 2> "$work/again.log"
if grep -q ": running" "$work/again.log"; then
  echo "FAIL: the rerun recomputed steps:" >&2; grep ": running" "$work/again.log" >&2; exit 1
fi
python3 "$here/check.py" same "$work/one.json" "$work/again.json"

# 3. kill -9 inside the second DEM run (once it has a checkpoint), then the same command.
"$bin" pipeline --size smoke --out "$work/killed" > /dev/null 2> "$work/killed.log" &
pid=$!
for _ in $(seq 1200); do
  [ "$(ls "$work"/killed/dem/*/dem.ckpt 2> /dev/null | wc -l)" -ge 2 ] && break
  kill -0 $pid 2> /dev/null || break
  sleep 0.05
done
kill -9 $pid 2> /dev/null || { echo "FAIL: the pipeline ended before the kill" >&2; exit 1; }
wait $pid 2> /dev/null || true
"$bin" pipeline --size smoke --out "$work/killed" --json > "$work/resumed.json" 2> "$work/resumed.log"
[ "$(grep -c "dem U=.*: done earlier" "$work/resumed.log")" -ge 1 ] || { echo "FAIL: the finished DEM run was recomputed" >&2; exit 1; }
grep -q -- "--restart" "$work"/killed/dem/*/step.log || { echo "FAIL: the killed DEM run did not continue from its checkpoint" >&2; exit 1; }
python3 "$here/check.py" same "$work/one.json" "$work/resumed.json"

if command -v mpirun > /dev/null && "$bin" pipeline --help | grep -q "MPI: yes"; then
  OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 \
    mpirun --oversubscribe -np 2 "$bin" pipeline --size smoke --out "$work/mpi" --json > "$work/mpi.json" 2> "$work/mpi.log"
  grep -q "pipeline\[rank 1\]: dem" "$work/mpi.log" || { echo "FAIL: rank 1 ran no DEM run" >&2; exit 1; }
  python3 "$here/check.py" same "$work/one.json" "$work/mpi.json"
  python3 "$here/check.py" report "$work/mpi"
else
  echo "note: no MPI build or no mpirun: the mpirun -np 2 part is skipped"
fi
echo "pipeline test: passed"
