#!/usr/bin/env bash
# Work-precision of the 1D two-fluid model: voidwave (CVODE BDF, ARKODE IMEX, ARKODE
# explicit; muscl and central4 schemes; tolerances and grids) and, in the same run, the
# scipy method-of-lines anchor (../shared/anchors/twofluid-scipy/) on the anchor's
# benchmark case and error metric (relative L2 of phi at t = 10 s against its converged
# reference). Writes voidwave.csv, scipy.csv, table.md and work-precision.png into OUTDIR.
# usage: bench/twofluid_work_precision.sh [--smoke] [OUTDIR]    (needs build/ built)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
smoke=0
if [ "${1:-}" = "--smoke" ]; then smoke=1; shift; fi
out="${1:-$root/results/twofluid-work-precision}"
anchor="$root/../shared/anchors/twofluid-scipy"
wp="$root/build/bench/twofluid_work_precision"
mkdir -p "$out"

. "$root/scripts/lib/packages.sh"
install_missing twofluid_work_precision python3-numpy python3-scipy

# The anchor reads its reference from ref_cache.npz: rebuild it from the shipped
# ref_profiles.csv in a scratch copy (the anchor folder is read-only).
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cp "$anchor"/*.py "$anchor/ref_profiles.csv" "$tmp/"
/usr/bin/python3 -c "import numpy as np; d = np.loadtxt('$tmp/ref_profiles.csv', delimiter=','); np.savez('$tmp/ref_cache.npz', ref_t2=d[:, 1], ref_t10=d[:, 2])"
ref="$anchor/ref_profiles.csv"

reps=5; [ $smoke = 1 ] && reps=1
run() { "$wp" "$ref" "$@" | tail -n +2 >> "$out/voidwave.csv"; }
echo "method,scheme,cells,rtol,wall_s,err_t2,err_t10,steps,rhs,jac,atol_factor" > "$out/voidwave.csv.tmp"
: > "$out/voidwave.csv"
if [ $smoke = 1 ]; then
  run cvode-bdf central4 64,128 1e-6 1 1e-3
else
  run cvode-bdf central4 64,100,128,160,200,320 1e-5,1e-6,1e-7,1e-8 $reps 1e-3
  run cvode-bdf muscl 200,400,800,1600 1e-6,1e-7 3 1e-3
  run arkode-imex central4 64,128,200 1e-5,1e-6,1e-7 3 1e-3
  run arkode-erk central4 50,64,100 1e-5,1e-6 1 1e-3
fi
awk -F, '{print $0",1e-3"}' "$out/voidwave.csv" >> "$out/voidwave.csv.tmp"
mv "$out/voidwave.csv.tmp" "$out/voidwave.csv"

rm -f "$out/scipy.csv"
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
if [ $smoke = 1 ]; then
  /usr/bin/python3 "$tmp/work_precision.py" sweep BDF central 320 1e-6 1 "$out/scipy.csv" >&2
else
  /usr/bin/python3 "$tmp/work_precision.py" sweep BDF central 320,640,1000,1280,1600,2000 1e-6,1e-7 3 "$out/scipy.csv" >&2
fi

/usr/bin/python3 "$root/results/twofluid-work-precision/summarize.py" "$out/voidwave.csv" "$out/scipy.csv" > "$out/table.md"
cat "$out/table.md"
if command -v gnuplot > /dev/null; then
  gnuplot -e "outdir='$out'" "$root/results/twofluid-work-precision/work-precision.gp"
else
  echo "warning: gnuplot not found, no figure" >&2
fi
