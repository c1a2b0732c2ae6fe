#!/usr/bin/env python3
"""Table of the CFD-DEM sensitivity runs (run.sh): each quantity beside the default's and its
relative change. The growth rate's and phase speed's errors are those `voidwave analyze`
reports: a block bootstrap over whole cycles (one run each); the amplitudes' errors the spread
between blocks. usage: summarize.py OUT_DIR RESULTS_DIR"""
import csv, json, os, sys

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
    # The amplitude's error from the spread between blocks of whole cycles where the analysis
    # gives it (block_amplitude_error), else its white-noise formal error.
    harm = {}
    with open(os.path.join(out, c, "analysis", "harmonic_vs_height.csv")) as f:
        for r in csv.DictReader(line for line in f if not line.startswith("#")):
            e = r.get("block_amplitude_error") or r["amplitude_error"]
            harm[float(r["height"])] = (float(r["amplitude"]), float(e))
    z2 = min(harm, key=lambda z: abs(z - 0.02))
    z5 = min(harm, key=lambda z: abs(z - 0.05))
    rows.append((c, {
        "bed height [mm]": (1e3 * ana["mean_bed_height"], None),
        "2 Hz amplitude at 2 cm [-]": harm[z2],
        "2 Hz amplitude at 5 cm [-]": harm[z5],
        "spatial growth [1/m]": (wave.get("spatial_growth_rate", float("nan")), wave.get("spatial_growth_rate_error")),
        "phase speed [m/s]": (wave.get("phase_speed", float("nan")), wave.get("phase_speed_error")),
        "band speed [m/s]": (wave.get("band_speed", float("nan")), wave.get("band_speed_error")),
        "sim s / wall s": (run.get("simulated_seconds_per_wall_second", float("nan")), None),
    }, wall, None))
base = rows[0][1] if rows and rows[0][0] == cases[0] else None
keys = list(base.keys()) if base else []
with open(os.path.join(here, "table.md"), "w") as t, open(os.path.join(here, "sensitivity.csv"), "w") as out_csv:
    t.write("| case | " + " | ".join(keys) + " | wall [s] |\n|---|" + "---|" * (len(keys) + 1) + "\n")
    names = [k.split(" [")[0].replace(" ", "_") for k in keys]
    out_csv.write("# results/cfd-dem-sensitivity/summarize.py: each quantity and its error (growth, speeds: block "
                  "bootstrap of voidwave analyze; amplitudes: spread between blocks), then its change "
                  "against the default run\n")
    out_csv.write("case," + ",".join(f"{n},{n}_error" for n in names) + "," + ",".join(n + "_rel" for n in names) + "\n")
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
        out_csv.write(c + "," + ",".join(f"{v[k][0]:.6g},{v[k][1] if v[k][1] else float('nan'):.6g}" for k in keys) + ","
                      + ",".join(f"{r:.6g}" for r in rel) + "\n")
print(open(os.path.join(here, "table.md")).read())
import shutil, subprocess
if shutil.which("gnuplot"):
    subprocess.run(["gnuplot", "-e", f"file='{os.path.join(here, 'sensitivity.csv')}'; outfile='{os.path.join(here, 'sensitivity.png')}'", os.path.join(here, "sensitivity.gp")], check=True)
