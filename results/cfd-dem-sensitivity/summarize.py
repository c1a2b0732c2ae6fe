#!/usr/bin/env python3
"""Table of the CFD-DEM sensitivity runs (run.sh): each quantity beside the default's and its
relative change. usage: summarize.py OUT_DIR RESULTS_DIR"""
import json, os, sys

out, here = sys.argv[1], sys.argv[2]
cases = [line.split()[0] for line in open(os.path.join(out, "cases.txt")) if line.strip()]
rows = []
for c in cases:
    try:
        run = json.load(open(os.path.join(out, c + ".json")))
        ana = json.load(open(os.path.join(out, c + ".analysis.json")))
    except (OSError, ValueError) as e:
        rows.append((c, None, None, str(e)))
        continue
    wall = float(open(os.path.join(out, c + ".wall")).read().split()[1])
    wave = ana.get("spatial_wave", {})
    probe = min(ana["probes"], key=lambda p: abs(p["height"] - 0.05))
    harm = {}
    for line in open(os.path.join(out, c, "analysis", "harmonic_vs_height.csv")):
        if line[0].isdigit():
            z, m, a, ph, e = map(float, line.split(","))
            harm[z] = (a, e)
    z2 = min(harm, key=lambda z: abs(z - 0.02))
    z5 = min(harm, key=lambda z: abs(z - 0.05))
    rows.append((c, {
        "bed height [mm]": (1e3 * ana["mean_bed_height"], None),
        "2 Hz amplitude at 2 cm [-]": harm[z2],
        "2 Hz amplitude at 5 cm [-]": harm[z5],
        "spatial growth [1/m]": (wave.get("spatial_growth_rate", float("nan")), wave.get("spatial_growth_rate_error")),
        "phase speed [m/s]": (wave.get("phase_speed", float("nan")), wave.get("phase_speed_error")),
        "sim s / wall s": (run.get("simulated_seconds_per_wall_second", float("nan")), None),
    }, wall, None))
base = rows[0][1] if rows and rows[0][0] == cases[0] else None
keys = list(base.keys()) if base else []
with open(os.path.join(here, "table.md"), "w") as t, open(os.path.join(here, "sensitivity.csv"), "w") as csv:
    t.write("| case | " + " | ".join(keys) + " | wall [s] |\n|---|" + "---|" * (len(keys) + 1) + "\n")
    csv.write("case," + ",".join(k.split(" [")[0].replace(" ", "_") + "_rel" for k in keys) + "\n")
    for c, v, wall, err in rows:
        if v is None:
            t.write(f"| {c} | failed: {err} |\n")
            continue
        cells = []
        rel = []
        for k in keys:
            x, e = v[k]
            r = (x - base[k][0]) / abs(base[k][0]) if base[k][0] else float("nan")
            rel.append(r)
            cells.append(f"{x:.4g}" + (f" ± {e:.2g}" if e else "") + ("" if c == cases[0] else f" ({100 * r:+.1f} %)"))
        t.write(f"| {c} | " + " | ".join(cells) + f" | {wall:.0f} |\n")
        csv.write(c + "," + ",".join(f"{r:.6g}" for r in rel) + "\n")
print(open(os.path.join(here, "table.md")).read())
import shutil, subprocess
if shutil.which("gnuplot"):
    subprocess.run(["gnuplot", "-e", f"file='{os.path.join(here, 'sensitivity.csv')}'; outfile='{os.path.join(here, 'sensitivity.png')}'", os.path.join(here, "sensitivity.gp")], check=True)
