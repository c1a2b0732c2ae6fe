#!/bin/sh
# Constitutive laws from simulation (issue 7): the three fits of `voidwave fit` on
# synthetic data made by voidwave's own 1D model with known closures (scene.toml: contact
# P_p with c = 0.4214 Pa, mu_p = 1 Pa s), then the table and the figure.
#   ./run.sh           full study (~2-4 min on one core)
#   ./run.sh --smoke   CI size: shorter runs, the stress and waveform fits only (~30 s)
# VOIDWAVE_BIN=path/to/voidwave overrides the binary (default ../../build/apps/voidwave).
# The smoke run writes out/table.md only (the committed table.md and closures.png are the
# full study's).
set -eu
cd "$(dirname "$0")"
VW=${VOIDWAVE_BIN:-../../build/apps/voidwave}
SMOKE=0
[ "${1:-}" = "--smoke" ] && SMOKE=1
OUT=out
rm -rf "$OUT" && mkdir -p "$OUT"
START="--start closures.particle_pressure.contact_scale=0.3 --start closures.particle_viscosity.value=0.7"

# 1. The "truth": a forced nonlinear run (A = 1 mm, 2 Hz).
END=6.0; [ $SMOKE = 1 ] && END=3.0
"$VW" twofluid scene.toml --set twofluid.end_time=$END --out "$OUT/truth" 2>/dev/null

# 2. Stress: DEM-like stress columns on the truth run's fields (make_stress.py), stress fit.
python3 make_stress.py "$OUT/truth" "$OUT/stress-run"
"$VW" fit "$OUT/stress-run" --method stress $START --out "$OUT/stress.toml" > "$OUT/stress.log"

# 3. Waveform: the truth run's phase-locked probes against time-integrated model runs.
"$VW" fit "$OUT/truth" --method waveform --discard $( [ $SMOKE = 1 ] && echo 1 || echo 2 ) $START \
  --out "$OUT/waveform.toml" > "$OUT/waveform.log"

# 4. Forced response: small-amplitude runs (A = 0.03 mm) at 1, 2, 3 Hz against the global
#    linear response.
if [ $SMOKE = 0 ]; then
  for f in 1 2 3; do
    "$VW" twofluid scene.toml --set base.amplitude=3e-5 --set base.frequency=$f --set twofluid.end_time=12 \
      --out "$OUT/response-$f" 2>/dev/null
  done
  "$VW" fit "$OUT/response-1" "$OUT/response-2" "$OUT/response-3" --method response --discard 6 $START \
    --out "$OUT/response.toml" > "$OUT/response.log"
fi

if [ $SMOKE = 1 ]; then
  python3 table.py "$OUT" > "$OUT/table.md" && cat "$OUT/table.md"
  exit 0
fi
python3 table.py "$OUT" > table.md
cat table.md
for m in stress response waveform; do cp "$OUT/$m.toml" "closures-$m.toml"; done
if command -v gnuplot > /dev/null; then gnuplot closures.gp; else echo "warning: no gnuplot: no figure" >&2; fi
