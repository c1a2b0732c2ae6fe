#!/usr/bin/env python3
"""The DEM step N against the member scatter (run.sh): for each N, the member mean of the bed
height, the 2 Hz harmonic's amplitude at 2 cm (near the piston) and 5 cm, the band speed and
the run speed, with the member standard deviation s and the standard error s/sqrt(M); then each
N's mean against the first N's: the difference, the standard error of the difference
sqrt(se1^2 + se2^2), and their ratio. Writes ensemble.md and ensemble.csv into RESULTS_DIR.
usage: summarize.py OUT_DIR RESULTS_DIR"""
import csv, json, math, os, re, statistics, sys

out, here = sys.argv[1], sys.argv[2]
cases = [line.split()[0] for line in open(os.path.join(out, "cases.txt")) if line.strip()]
KEYS = ["bed height [mm]", "2 Hz amplitude at 2 cm", "2 Hz amplitude at 5 cm", "band speed [m/s]",
        "sim s / wall s"]


def member(c):
    try:
        run = json.load(open(os.path.join(out, c + ".json")))
        ana = json.load(open(os.path.join(out, c + ".analysis.json")))
    except (OSError, ValueError):
        return None
    harm = {}
    with open(os.path.join(out, c, "analysis", "harmonic_vs_height.csv")) as f:
        for r in csv.DictReader(line for line in f if not line.startswith("#")):
            harm[float(r["height"])] = float(r["amplitude"])
    at = lambda z0: harm[min(harm, key=lambda z: abs(z - z0))]
    return [1e3 * ana["mean_bed_height"], at(0.02), at(0.05),
            ana.get("spatial_wave", {}).get("band_speed", float("nan")),
            run.get("simulated_seconds_per_wall_second", float("nan"))]


by_n = {}
for c in cases:
    n = int(re.match(r"N(\d+)-m\d+", c).group(1))
    v = member(c)
    if v is not None:
        by_n.setdefault(n, []).append((c, v))
if not by_n:
    sys.exit("summarize.py: no finished member in " + out)
stats = {}
for n, ms in by_n.items():
    cols = list(zip(*[v for _, v in ms]))
    m = len(ms)
    stats[n] = [(statistics.fmean(x), statistics.stdev(x) if m > 1 else float("nan"),
                 statistics.stdev(x) / math.sqrt(m) if m > 1 else float("nan")) for x in cols]
ns = list(by_n)
ref = ns[0]
with open(os.path.join(here, "ensemble.csv"), "w") as f:
    f.write("# one row per member (run.sh): N, member, " + ", ".join(KEYS) + "\n")
    f.write("N,member," + ",".join(k.replace(",", "") for k in KEYS) + "\n")
    for n, ms in by_n.items():
        for c, v in ms:
            f.write(f"{n},{c.split('-m')[1]}," + ",".join(f"{x:.6g}" for x in v) + "\n")
fmt = lambda x, d: f"{x:.{d}f}"
digits = [1, 4, 4, 4, 4]
lines = ["| N | members | " + " | ".join(KEYS) + " |", "|---" * (len(KEYS) + 2) + "|"]
for n in ns:
    lines.append(f"| {n} | {len(by_n[n])} | " + " | ".join(
        f"{fmt(mu, d)} ± {fmt(se, d)} (s = {fmt(s, d)})" for (mu, s, se), d in zip(stats[n], digits)) + " |")
for n in ns[1:]:
    cells = []
    for (a, _, sa), (b, _, sb), d in zip(stats[ref], stats[n], digits):
        se = math.hypot(sa, sb)
        cells.append(f"{100 * (b - a) / a:+.1f} % ({(b - a) / se:+.1f} se)")
    lines.append(f"| {n} − {ref} | | " + " | ".join(cells) + " |")
text = ("Member mean ± standard error (s = member standard deviation); the last rows: each N's mean "
        f"against N = {ref}'s, in per cent and in standard errors of the difference.\n\n" + "\n".join(lines) + "\n")
open(os.path.join(here, "ensemble.md"), "w").write(text)
print(text)
