#!/usr/bin/env bash
# The same small dry bed in LAMMPS (imported with `voidwave import lammps`) and in voidwave's own
# DEM (`voidwave dem`), side by side: the settled phi(z), -sigma_zz(phi) of the vibrated bed, and
# the stress fit's P_p(phi) with its standard-error band (README.md). Public tools only: lmp
# (Debian package lammps), the voidwave binary, python3 (tomllib), gnuplot.
#   results/import-lammps/run.sh [--smoke]     # --smoke: 0.2 s of vibration instead of 0.5 s
# Raw output in out/ (ignored); the small tables in data/ and import-lammps.png are rewritten.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
bin="${VOIDWAVE_BIN:-$root/build/apps/voidwave}"
lmp="$(command -v lmp || command -v lmp_serial || true)"
[ -n "$lmp" ] || { echo "run.sh: no lmp on PATH (apt-get install lammps, or scripts/setup.sh)" >&2; exit 1; }
vibrate=0.5
[ "${1:-}" = "--smoke" ] && vibrate=0.2
out="$here/out"
rm -rf "$out" && mkdir -p "$out" "$here/data"
scene="$root/tests/import/vibrated_bed.toml"

# LAMMPS: the bed with flat side walls at x = 0 and 15 mm, as voidwave dem's channel (walls=1).
(cd "$out" && nice -n 5 "$lmp" -in "$root/tests/import/in.vibrated_bed" -log log.lammps -screen none \
  -var walls 1 -var t_vibrate "$vibrate" -var dump dump.txt)
"$bin" import lammps "$out/dump.txt" --scene "$scene" --out "$out/lammps" --vertical y --discard 0.4 \
  --lammps-input "$out/log.lammps"
# voidwave: the same scene (lattice of 12 columns, settled until the kinetic energy < 1e-10 J).
nice -n 5 "$bin" dem "$scene" --set dem.duration="$vibrate" --out "$out/voidwave" > "$out/voidwave.txt"
for run in lammps voidwave; do
  "$bin" fit "$out/$run" --method stress --discard 0.1 --out "$out/$run-closures.toml" | tee "$out/$run-fit.txt"
done

python3 - "$out" "$here/data" <<'PY'
import csv, sys, tomllib, json
out, data = sys.argv[1], sys.argv[2]
def fields(run):
    rows = [l for l in open(f"{out}/{run}/fields.csv") if not l.startswith("#")]
    return list(csv.DictReader(rows))
with open(f"{data}/settled_profile.csv", "w") as f:
    f.write("# settled bed (time 0: the piston start) phi(z) in the W = d slab definition\n"
            "height,phi_lammps,phi_voidwave\n")
    a = [r for r in fields("lammps") if float(r["time"]) == 0.0]
    b = [r for r in fields("voidwave") if float(r["time"]) == 0.0]
    for x, y in zip(a, b):
        if float(x["height"]) < 0.03:
            f.write(f'{x["height"]},{x["solid_fraction"]},{y["solid_fraction"]}\n')
with open(f"{data}/stress_samples.csv", "w") as f:
    f.write("# vibrated bed after 0.1 s, slabs with phi >= 0.05: -sigma_zz = -(kinetic + contact) [Pa]\n"
            "code,time,height,phi,minus_sigma_zz\n")
    for run in ("lammps", "voidwave"):
        for r in fields(run):
            phi = float(r["solid_fraction"])
            if float(r["time"]) >= 0.1 and phi >= 0.05:
                s = -(float(r["stress_zz_kinetic"]) + float(r["stress_zz_contact"]))
                f.write(f'{run},{r["time"]},{r["height"]},{phi:.6g},{s:.6g}\n')
with open(f"{data}/fits.csv", "w") as f:
    f.write("# stress fits (voidwave fit --method stress, scene closure families): P_p(phi) +- standard error [Pa]\n"
            "phi,pp_lammps,pp_lammps_error,pp_voidwave,pp_voidwave_error\n")
    c = {run: tomllib.load(open(f"{out}/{run}-closures.toml", "rb"))["fit"]["curves"] for run in ("lammps", "voidwave")}
    for i, phi in enumerate(c["lammps"]["solid_fraction"]):
        f.write(f'{phi},{c["lammps"]["particle_pressure"][i]},{c["lammps"]["particle_pressure_error"][i]},'
                f'{c["voidwave"]["particle_pressure"][i]},{c["voidwave"]["particle_pressure_error"][i]}\n')
for run in ("lammps", "voidwave"):
    s = json.load(open(f"{out}/{run}/summary.json"))
    print(f"{run}: settled packing {s['settle']['solid_fraction']:.4f}")
PY
if command -v gnuplot > /dev/null; then
  (cd "$here" && gnuplot plot.gp) && echo "wrote $here/import-lammps.png"
else
  echo "warning: gnuplot not on PATH: no figure" >&2
fi
