#!/usr/bin/env python3
"""Table of the three fits (closures.toml files in OUT) against the truth of scene.toml, and
the gnuplot data: OUT/curves_<method>.dat (phi, P_p, err, mu_p, err) and OUT/stress_binned.dat
(the stress data by solid-fraction bin), OUT/stress_samples.dat. Digits = -log10 |estimate - truth| / |truth|."""
import math, sys, tomllib
from pathlib import Path

out = Path(sys.argv[1])
truth = {"closures.particle_pressure.contact_scale": 0.4214, "closures.particle_viscosity.value": 1.0}
print("| method | parameter | truth | estimate | std. error | (est - truth)/err | digits | determined | reduced chi^2 | P'(phi0) [Pa] | verdict |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for method in ("stress", "response", "waveform"):
    f = out / f"{method}.toml"
    if not f.exists():
        continue
    t = tomllib.load(open(f, "rb"))
    fit = t["fit"]
    s = t["sanity"][0] if t.get("sanity") else {}
    for k, v, e, d in zip(fit["parameters"], fit["values"], fit["standard_errors"], fit["determined"]):
        tr = truth[k]
        dig = -math.log10(abs(v - tr) / tr) if v != tr else float("inf")
        print(f"| {method} | {k.split('closures.')[1]} | {tr} | {v:.6g} | {e:.3g} | {(v - tr) / e:.2f} | {dig:.1f} | {d} | "
              f"{fit['residuals']['reduced_chi_square']:.3g} | {s.get('pressure_slope', float('nan')):.4g} ± "
              f"{s.get('pressure_slope_error', float('nan')):.2g} | {s.get('verdict', '')} |")
    c = fit["curves"]
    with open(out / f"curves_{method}.dat", "w") as g:
        for row in zip(c["solid_fraction"], c["particle_pressure"], c["particle_pressure_error"],
                       c["particle_viscosity"], c["particle_viscosity_error"]):
            g.write(" ".join(repr(x) for x in row) + "\n")
    if method == "stress":
        rows = [l.split(",") for l in open(out / "stress-run" / "fields.csv") if l[0].isdigit()]
        with open(out / "stress_samples.dat", "w") as g:  # every 13th slab sample: phi, -sigma_zz, contact part
            for r in rows[::13]:
                if r[3] != "nan" and float(r[3]) >= 0.05:
                    g.write(f"{r[3]} {-(float(r[5]) + float(r[6]))!r} {-float(r[6])!r}\n")
    if method == "stress" and "stress_parts" in t:
        p = t["stress_parts"]
        with open(out / "stress_binned.dat", "w") as g:
            for row in zip(p["solid_fraction"], p["kinetic"], p["contact"], p["samples"]):
                g.write(" ".join(repr(x) for x in row) + "\n")
