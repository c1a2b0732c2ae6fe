#!/usr/bin/env python3
"""The numbers behind the seed paper's claims (README "The seed's claims on the reference
grid"), each with the scatter between the ensemble's independent members.

usage: claims.py ENSEMBLE_DIR OUT_STEM
  ENSEMBLE_DIR holds CASE/mK/ (a member's run, analysed: mK/analysis.json and mK/analysis/)
  and CASE/ensemble/ (ensemble_summary.json, ensemble_harmonic_vs_height.csv) for the cases
  u030-vibrated, u030-still, u018-vibrated, u018-still, as results/seed/ensemble.sh writes
  them. Writes OUT_STEM.csv and OUT_STEM.md.

Every value is the members' mean +- s/sqrt(n) (s their sample standard deviation: PHYSICS.md
§6, member-scatter errors), except the ensemble fits of `voidwave analyze` (growth rate, phase
and band speed: its ensemble_summary.json, the same definition) and the ensemble profile's
amplitudes (the complex mean over the members, error per component from their scatter). phi
is the W-slab solid fraction (PHYSICS.md §4) throughout.
"""
import csv
import glob
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from regime_table import ensemble as mean_sem  # noqa: E402  (members' mean, s/sqrt(n), n)


def members(case_dir):
    out = []
    dirs = [d for d in glob.glob(os.path.join(case_dir, "m*")) if os.path.isdir(d) and os.path.basename(d)[1:].isdigit()]
    for d in sorted(dirs, key=lambda p: int(os.path.basename(p)[1:])):
        a = os.path.join(d, "analysis.json")
        if os.path.exists(a):
            with open(a) as f:
                out.append((d, json.load(f)))
    return out


def read_csv(path):
    with open(path) as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#")) if r]
    header = rows[0]
    return [dict(zip(header, map(float, r))) for r in rows[1:]]


def probe(analysis, height):
    for p in analysis["probes"]:
        if abs(p["height"] - height) < 1e-9:
            return p
    raise KeyError(f"no probe at {height} m")


def phase_locked(member_dir, height):
    """v at the densest and at the most dilute phase bin, and corr(phi, v) over the cycle."""
    rows = read_csv(os.path.join(member_dir, "analysis", f"phase_average_{height:.3f}m.csv"))
    phi = [r["solid_fraction_mean"] for r in rows]
    v = [r["particle_velocity_mean"] for r in rows]
    hi, lo = phi.index(max(phi)), phi.index(min(phi))
    mp, mv = sum(phi) / len(phi), sum(v) / len(v)
    cov = sum((a - mp) * (b - mv) for a, b in zip(phi, v))
    corr = cov / math.sqrt(sum((a - mp) ** 2 for a in phi) * sum((b - mv) ** 2 for b in v))
    return max(phi), v[hi], min(phi), v[lo], corr


def profile_at(case_dir, height):
    rows = read_csv(os.path.join(case_dir, "ensemble", "ensemble_harmonic_vs_height.csv"))
    r = min(rows, key=lambda r: abs(r["height"] - height))
    return r["amplitude"], r["amplitude_error"]


def main():
    root, stem = sys.argv[1], sys.argv[2]
    table = []  # (case, quantity, value, error, n, members' values)

    def add(case, quantity, values, unit=""):
        m, e, n = mean_sem(values)
        table.append((case, quantity + (f" [{unit}]" if unit else ""), m, e, n, values))

    def add_fit(case, quantity, summary, key, unit):
        table.append((case, f"{quantity} [{unit}]", summary[key], summary[key + "_error"],
                      summary[key + "_members"], []))

    for case in ["u030-vibrated", "u030-still", "u018-vibrated", "u018-still"]:
        case_dir = os.path.join(root, case)
        ms = members(case_dir)
        if not ms:
            print(f"claims: no analysed members in {case_dir}", file=sys.stderr)
            continue
        with open(os.path.join(case_dir, "ensemble", "ensemble_summary.json")) as f:
            summary = json.load(f)
        vibrated = case.endswith("vibrated")
        heights = [p["height"] for p in ms[0][1]["probes"]]
        for h in heights:
            cm = f"{100 * h:g} cm"
            add(case, f"mean phi at {cm}", [probe(a, h)["mean_solid_fraction"] for _, a in ms])
            add(case, f"rms phi at {cm}", [probe(a, h)["solid_fraction_rms"] for _, a in ms])
            amp, err = profile_at(case_dir, h)
            table.append((case, f"2 Hz amplitude at {cm} (ensemble profile)", amp, err, len(ms), []))
            add(case, f"spectral peak of phi at {cm}", [probe(a, h)["peak_frequency_solid_fraction"] for _, a in ms], "Hz")
            add(case, f"spectral peak of v at {cm}", [probe(a, h)["peak_frequency_particle_velocity"] for _, a in ms], "Hz")
        add_fit(case, "2 Hz -Im k (ensemble fit)", summary, "spatial_growth_rate", "1/m")
        add_fit(case, "2 Hz phase speed (ensemble fit)", summary, "phase_speed", "m/s")
        add_fit(case, "band speed (ridges)", summary, "band_speed", "m/s")
        if vibrated and 0.05 in [round(h, 6) for h in heights]:
            pl = [phase_locked(d, 0.05) for d, _ in ms]
            add(case, "phase-locked phi, densest bin at 5 cm", [x[0] for x in pl])
            add(case, "phase-locked v in the densest bin at 5 cm", [x[1] for x in pl], "m/s")
            add(case, "phase-locked phi, most dilute bin at 5 cm", [x[2] for x in pl])
            add(case, "phase-locked v in the most dilute bin at 5 cm", [x[3] for x in pl], "m/s")
            add(case, "corr(phi, v) over the cycle at 5 cm", [x[4] for x in pl])
        disp = [a.get("dispersion", {}) for _, a in ms]
        add(case, "dispersion coefficient D_x", [d.get("coefficient_x") for d in disp], "m^2/s")
        add(case, "dispersion coefficient D_z", [d.get("coefficient_z") for d in disp], "m^2/s")

    with open(stem + ".csv", "w", newline="") as f:
        w = csv.writer(f)
        f.write("# results/seed/claims.py: the seed claims' numbers, members' mean +- s/sqrt(n) "
                "(ensemble fits: voidwave analyze's ensemble values)\n")
        w.writerow(["case", "quantity", "value", "error", "members", "member_values"])
        for case, q, m, e, n, vals in table:
            w.writerow([case, q, f"{m:.6g}", f"{e:.3g}", n, " ".join(f"{x:.6g}" for x in vals)])
    with open(stem + ".md", "w") as f:
        f.write("| case | quantity | value ± member scatter | n | members |\n|---|---|---|---|---|\n")
        for case, q, m, e, n, vals in table:
            f.write(f"| {case} | {q} | {m:.4g} ± {e:.2g} | {n} | {' '.join(f'{x:.3g}' for x in vals)} |\n")
    print(f"claims: wrote {stem}.csv and {stem}.md ({len(table)} rows)")


if __name__ == "__main__":
    main()
