#!/usr/bin/env bash
# Closures of the seed ensembles with the DEM's own packing (issue 16, PHYSICS.md §4 "One
# definition of φ", §8): for each fluid grid of results/seed/ensemble.sh,
#   - `voidwave fit --method stress` on every U = 0.030 member (vibrated and still) with
#     --packing measured: φ_max is the members' settled packing (summary.json
#     settle.solid_fraction, W-slab), contact P_p, constant μ_p (as
#     results/constitutive-laws/dem/);
#   - the same with --packing scene (φ_max = 0.64, the 3D number used before), to show what
#     the definition changes;
#   - the measured packing fitted below a cap on φ (--max-solid-fraction 0.47, 0.50, 0.53):
#     the interior bed without the packed piston layer and the top plugs;
#   - stress_slopes.py: the binned DEM −σ_zz(φ) and its slope P' with member scatter;
#   - `voidwave stability --closures` of each fit at 1, 2, 3 Hz (the local k+ branch);
#   - noise_amplifier.py on the still members (PHYSICS.md §6 "Noise amplifier"), beside the
#     linear k+ of the phi_max = 0.64 fit, and its figure (noise_amplifier.gp).
# usage: results/loop/closures.sh [ENSEMBLE_DIR]   (default results/seed/out/ensemble)
# Writes out/ (closures files, logs, JSON) and the small CSV tables here.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="${VOIDWAVE_BIN:-$here/../../build/apps/voidwave}"
ens="${1:-$here/../seed/out/ensemble}"
out="$here/out"
mkdir -p "$out"
for g in seed fine; do
  vib=() still=()
  for d in "$ens/$g/u030-vibrated"/m*/; do [ -f "$d/summary.json" ] && vib+=("${d%/}"); done
  for d in "$ens/$g/u030-still"/m*/; do [ -f "$d/summary.json" ] && still+=("${d%/}"); done
  runs=("${vib[@]}" "${still[@]}")
  [ ${#runs[@]} -gt 0 ] || continue
  for packing in measured scene; do
    f="$out/stress-$g-$packing.toml"
    if "$bin" fit "${runs[@]}" --method stress --pressure contact --viscosity constant --discard 1 \
         --packing $packing --out "$f" > "$out/stress-$g-$packing.log" 2>&1; then
      "$bin" stability --closures "$f" --frequencies 1,2,3 --json > "$out/stability-$g-$packing.json" \
        2> "$out/stability-$g-$packing.log" || echo "closures: stability with $f failed" >&2
    else
      echo "closures: stress fit $g $packing failed ($out/stress-$g-$packing.log)" >&2
    fi
  done
  # The interior fit: the measured packing without the packed piston layer and top plugs.
  for cap in 0.47 0.50 0.53; do
    f="$out/stress-$g-measured-cap$cap.toml"
    "$bin" fit "${runs[@]}" --method stress --pressure contact --viscosity constant --discard 1 \
      --packing measured --max-solid-fraction $cap --out "$f" > "${f%.toml}.log" 2>&1 &&
      "$bin" stability --closures "$f" --frequencies 1,2,3 --json > "${f%.toml}-stability.json" 2> /dev/null ||
      echo "closures: interior stress fit $g cap $cap failed (${f%.toml}.log)" >&2
  done
  python3 "$here/stress_slopes.py" "$here/stress-slopes-$g.csv" "${runs[@]}"
  if [ ${#still[@]} -gt 0 ]; then  # beside the linear k+ of the phi_max = 0.64 fit (the measured one is ill-posed)
    python3 "$here/noise_amplifier.py" "$here/noise-amplifier-$g.csv" "${still[@]}" \
      --closures "$out/stress-$g-scene.toml" --bin "$bin"
    png="$here/noise-amplifier$([ $g = seed ] || echo "-$g").png"
    command -v gnuplot > /dev/null &&
      gnuplot -e "csv='$here/noise-amplifier-$g.csv'; png='$png'; grid='$g'" "$here/noise_amplifier.gp"
  fi
done
python3 "$here/summarize_closures.py" "$out" "$here"
