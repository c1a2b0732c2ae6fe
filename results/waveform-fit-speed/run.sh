#!/usr/bin/env bash
# The waveform fit's speed (issue 18): the quick study's 1 and 3 Hz DEM runs fitted to
# convergence (contact P_p, constant mu_p, --discard 1, at most 25 iterations: the pipeline's
# fit) by each configuration, one after another on an otherwise idle machine; the fits'
# values, errors and costs beside their wall times.
# usage: results/waveform-fit-speed/run.sh [RUN_1HZ RUN_3HZ] [--repeats N]
#   default runs: results/pipeline/out/quick/dem/U0.03-f{1,3}-* (results/pipeline/run.sh makes them)
# env: VOIDWAVE_BIN, OUT (logs and closures; default results/waveform-fit-speed/out)
# Writes fit-speed.csv and fit-speed.txt here.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="${VOIDWAVE_BIN:-$here/../../build/apps/voidwave}"
out="${OUT:-$here/out}"
repeats=1
runs=()
while [ $# -gt 0 ]; do
  case "$1" in
    --repeats) repeats="$2"; shift 2 ;;
    *) runs+=("$1"); shift ;;
  esac
done
if [ ${#runs[@]} -eq 0 ]; then
  q="$here/../pipeline/out/quick/dem"
  runs=("$(ls -d "$q"/U0.03-f1-* | head -1)" "$(ls -d "$q"/U0.03-f3-* | head -1)")
fi
mkdir -p "$out"
common=(--method waveform --pressure contact --viscosity constant --discard 1 --max-iterations 25)
# name | cores | options
configs=(
  "central-1core|0|--jacobian central --model-tolerance 1e-8"
  "central-2cores|0,1|--jacobian central --model-tolerance 1e-8"
  "sensitivities-1e-8|0,1|--jacobian sensitivities --model-tolerance 1e-8"
  "sensitivities-1e-6|0,1|--jacobian sensitivities --model-tolerance 1e-6"
)
csv="$here/fit-speed.csv"
echo "configuration,repeat,wall_s,iterations,final_cost,contact_scale,contact_scale_error,viscosity,viscosity_error" > "$csv"
for r in $(seq 1 "$repeats"); do
  for c in "${configs[@]}"; do
    IFS='|' read -r name cores opts <<< "$c"
    threads=$(( $(tr -cd , <<< "$cores" | wc -c) + 1 ))
    log="$out/$name-$r.log"
    start=$(date +%s.%N)
    # shellcheck disable=SC2086
    OMP_NUM_THREADS=$threads taskset -c "$cores" "$bin" fit "${runs[@]}" "${common[@]}" $opts \
      --out "$out/$name-$r.toml" > "$log" 2>&1
    wall=$(echo "$(date +%s.%N) $start" | awk '{printf "%.1f", $1 - $2}')
    python3 - "$out/$name-$r.toml" "$log" "$name" "$r" "$wall" >> "$csv" <<'PY'
import re, sys, tomllib
toml, log, name, rep, wall = sys.argv[1:]
d = tomllib.load(open(toml, "rb"))
fit = d["fit"]
its = re.findall(r"iteration (\d+), cost ([0-9.e+-]+)", open(log).read())
def value(key):
    for k, v, e in zip(fit["parameters"], fit["values"], fit["standard_errors"]):
        if k.endswith(key): return v, e
    return float("nan"), float("nan")
cs, cse = value("contact_scale"); mu, mue = value("value")
print(f"{name},{rep},{wall},{its[-1][0]},{its[-1][1]},{cs},{cse},{mu},{mue}")
PY
    tail -1 "$csv"
  done
done
python3 - "$csv" > "$here/fit-speed.txt" <<'PY'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))
names = list(dict.fromkeys(r["configuration"] for r in rows))
med = {n: statistics.median(float(r["wall_s"]) for r in rows if r["configuration"] == n) for n in names}
base = med[names[0]]
print("configuration | runs | median wall [s] | speed-up vs " + names[0] + " | iterations | final cost | contact_scale | mu_p")
for n in names:
    r = [x for x in rows if x["configuration"] == n][-1]
    print(f"{n} | {sum(1 for x in rows if x['configuration'] == n)} | {med[n]:.1f} | {base / med[n]:.2f} | "
          f"{r['iterations']} | {r['final_cost']} | {float(r['contact_scale']):.5f} +- {float(r['contact_scale_error']):.4f} | "
          f"{float(r['viscosity']):.5f} +- {float(r['viscosity_error']):.4f}")
PY
cat "$here/fit-speed.txt"
