#!/usr/bin/env bash
# mpirun -np 2 against one rank (issue 18): the quick study's DEM phase with 2 members per
# frequency (6 members, 2 shared starts), each variant from an empty directory and stopped
# once it has printed its DEM phase line(s) ("member-simulated s per wall s").
#   usage: VOIDWAVE_BIN=build/apps/voidwave OUT=/tmp/ranks bench/dem/mpi_ranks.sh
set -uo pipefail
bin="${VOIDWAVE_BIN:-build/apps/voidwave}" out="${OUT:-/tmp/voidwave-mpi-ranks}"
command -v mpirun > /dev/null || { echo "mpi_ranks: no mpirun (apt-get install openmpi-bin)" >&2; exit 1; }
"$bin" pipeline --help | grep -q "MPI: yes" || { echo "mpi_ranks: $bin was built without MPI" >&2; exit 1; }
# run NAME LINES COMMAND...: the study into $out/NAME, stopped after LINES DEM phase lines.
run() {
  local name=$1 lines=$2
  shift 2
  rm -rf "$out/$name" && mkdir -p "$out/$name"
  "$@" pipeline --size quick --members 2 --out "$out/$name/study" > /dev/null 2> "$out/$name/log" &
  local pid=$!
  while kill -0 $pid 2> /dev/null && [ "$(grep -c "DEM phase:" "$out/$name/log")" -lt "$lines" ]; do
    sleep 1
  done
  pkill -TERM -f "$out/$name/study"; sleep 3; pkill -9 -f "$out/$name/study"; wait $pid 2> /dev/null
  echo "# $name:"
  grep "DEM phase:" "$out/$name/log"
}
run one-rank 1 "$bin"
OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 run mpirun-np2 2 mpirun --oversubscribe -np 2 "$bin"
