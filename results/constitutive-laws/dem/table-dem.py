#!/usr/bin/env python3
"""The table of issue 7 on CFD-DEM data (run.sh): per superficial velocity, the DEM forcing
harmonic at 1, 2, 3 Hz; the three fits on the 1 and 3 Hz runs (P'(phi0) and mu_p with their
standard errors, reduced chi^2, classification); and each fit's prediction of the held-out
2 Hz run (spatial growth rate and phase speed) against the DEM. Every number is read from
the files `voidwave analyze` and `voidwave fit` wrote. usage: table-dem.py OUT_DIR"""
import json
import os
import sys
import tomllib

out = sys.argv[1]


def load_json(p):
    try:
        return json.load(open(p))
    except (OSError, ValueError):
        return None


def wave(a):
    w = (a or {}).get("spatial_wave")
    return (w["spatial_growth_rate"], w["spatial_growth_rate_error"], w["phase_speed"], w["phase_speed_error"]) if w else None


def g(x, p=3):
    return "n/a" if x is None else f"{x:.{p}g}"


for u, label in (("u030", "0.030"), ("u018", "0.018")):
    d = os.path.join(out, u)
    if not os.path.isdir(d):
        continue
    print(f"\n### U = {label} m/s\n")
    print("| DEM run | −Im k [1/m] | phase speed [m/s] | cycles at the lowest probe |\n|---|---|---|---|")
    for name in (f"dem-{u}-f1", f"seed-{u}-vibrated", f"dem-{u}-f3", f"dem-{u}-a05"):
        a = load_json(os.path.join(d, f"analysis-{name}.json"))
        if a is None:
            continue
        w = wave(a)
        cyc = a["probes"][0]["cycles_averaged"] if a.get("probes") else "n/a"
        f = a.get("forcing_frequency")
        print(f"| {name} ({g(f)} Hz) | " + (f"{g(w[0])} ± {g(w[1], 2)} | {g(w[2])} ± {g(w[3], 2)}" if w else "n/a | n/a") + f" | {cyc} |")
    held = wave(load_json(os.path.join(d, f"analysis-seed-{u}-vibrated.json")))
    print("\n| fit (1 + 3 Hz) | P'(φ0) [Pa] | μ_p [Pa s] | reduced χ² | class | held-out 2 Hz −Im k (DEM) | error | speed (DEM) | error |")
    print("|---|---|---|---|---|---|---|---|---|")
    for m in ("stress", "response", "waveform", "response-a05"):
        p = os.path.join(d, f"{m}.toml")
        if not os.path.exists(p):
            if m != "response-a05":
                print(f"| {m} | did not converge (see {m}.log) | | | | | | | |")
            continue
        t = tomllib.load(open(p, "rb"))
        s = t["sanity"][0]
        mu = t["closures"].get("particle_viscosity", {}).get("value")
        fit = t["fit"]
        mu_err = None
        mu_cell = None
        if "closures.particle_viscosity.value" in fit["parameters"]:
            k = fit["parameters"].index("closures.particle_viscosity.value")
            mu_err = fit["standard_errors"][k]
            if mu is None:  # not determined by these data: the fit's value, flagged
                mu_cell = f"not determined ({g(fit['values'][k], 2)} ± {g(mu_err, 2)})"
        if mu_cell is None:
            mu_cell = f"{g(mu, 3)} ± {g(mu_err, 2)}"
        row = f"| {m if m != 'response-a05' else 'response, A = 0.5 mm at 2 Hz alone'} | {g(s['pressure_slope'], 4)} ± {g(s['pressure_slope_error'], 2)} | "
        row += f"{mu_cell} | {g(fit['residuals']['reduced_chi_square'], 3)} | {s['classification']} | "
        pw = wave(load_json(os.path.join(d, f"heldout-{m}.json")))
        if pw and held:
            row += f"{g(pw[0])} ({g(held[0])}) | {100 * (pw[0] - held[0]) / abs(held[0]):.0f} % | {g(pw[2])} ({g(held[2])}) | {100 * (pw[2] - held[2]) / abs(held[2]):.0f} % |"
        else:
            row += "n/a | | n/a | |"
        print(row)
