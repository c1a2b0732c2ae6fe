#!/usr/bin/env python3
"""Checks of the pipeline test (pipeline_test.sh).

check.py report DIR   report.md and its figures exist; summary.json's numbers equal the
                      modules' own outputs (each DEM run's analysis/summary.json, each fit's
                      closures.toml), exactly: the report copies nothing by hand.
check.py same A B     the "results" of two pipeline --json outputs are identical (timings
                      and absolute paths are not part of them).
"""
import json
import math
import os
import sys
import tomllib


def fail(msg):
    print("FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


def same_number(a, b):
    if a is None or b is None:
        return a is None and b is None
    return a == b or (math.isnan(a) and math.isnan(b))


def report(d):
    s = json.load(open(os.path.join(d, "summary.json")))
    r = s["results"]
    text = open(os.path.join(d, "report.md")).read()
    for section in ("## Summary", "## Regime of the forcing", "## Fits", "## Held-out prediction", "## Run times"):
        if section not in text:
            fail(f"{d}/report.md has no '{section}'")
    for png in s["figures"]:
        if not os.path.getsize(os.path.join(d, "figures", png)) > 1000:
            fail(f"figure {png} missing or empty")
        if f"figures/{png}" not in text:
            fail(f"report.md does not show {png}")
    if os.system("command -v gnuplot > /dev/null") == 0:
        for png in ("harmonic.png", "closures.png", "map.png"):
            if png not in s["figures"]:
                fail(f"gnuplot is installed but {png} was not drawn")
    if len(r["runs"]) != len(r["velocities"]) * len(r["frequencies"]) * r["members"]:
        fail("not every (U, f, member) has a run")
    for run in r["runs"]:
        a = json.load(open(os.path.join(d, run["directory"], "analysis", "summary.json")))
        for k in ("spatial_growth_rate", "phase_speed"):
            if not same_number(run["wave"][k], a.get("spatial_wave", {}).get(k)):
                fail(f"{run['directory']}: summary {k} {run['wave'][k]} != analysis {a.get('spatial_wave', {}).get(k)}")
    converged = 0
    for m, f in r["fits"].items():
        if not f["converged"]:
            continue
        converged += 1
        t = tomllib.load(open(os.path.join(d, f["closures"]), "rb"))
        if not same_number(f["pressure_slope"], t["sanity"][0]["pressure_slope"]):
            fail(f"fit {m}: P' {f['pressure_slope']} != closures.toml {t['sanity'][0]['pressure_slope']}")
        if f["classification"] != t["sanity"][0]["classification"]:
            fail(f"fit {m}: classification differs from closures.toml")
        if f"| {m}" not in text:
            fail(f"report.md has no row for the {m} fit")
    if converged == 0:
        fail("no fit converged")
    held = [c for c in r["cases"] if c["held_out"]]
    if not held or not r["held_out"]:
        fail("no held-out case or prediction")
    for c in r["cases"]:
        if c["dem"]["spatial_growth_rate"] is None:
            fail(f"case U={c['superficial_velocity']} f={c['frequency']}: no DEM growth rate")
    # The regime of every case: its swing is 2 pi f A / U, its verdict follows from the swing
    # limit and U_mf; in the linear study every swing is the requested one.
    for c in r["cases"]:
        g = c["regime"]
        swing = 2 * math.pi * c["frequency"] * c["amplitude"] / c["superficial_velocity"]
        if not math.isclose(g["swing"], swing, rel_tol=1e-12):
            fail(f"case f={c['frequency']}: swing {g['swing']} != 2 pi f A / U = {swing}")
        linear = g["swing"] <= r["linear_swing"] * (1 + 1e-6) and g["lowest_flux"] > g["minimum_fluidization_velocity"]
        if g["linear"] != linear:
            fail(f"case f={c['frequency']}: regime verdict {g['linear']} disagrees with its numbers")
        if r["study"] == "linear" and not math.isclose(swing, r["linear_swing"], rel_tol=1e-5):
            fail(f"linear study: case f={c['frequency']} is forced at swing {swing}, not {r['linear_swing']}")
    print(f"{d}: report and summary consistent ({len(r['runs'])} runs, {converged} fits, {len(s['figures'])} figures)")


def same(a, b):
    ra, rb = json.load(open(a))["results"], json.load(open(b))["results"]
    if ra != rb:
        for k in ra:
            if ra[k] != rb.get(k):
                fail(f"results differ in '{k}': {json.dumps(ra[k])[:400]} vs {json.dumps(rb.get(k))[:400]}")
        fail("results differ")
    print(f"{a} and {b}: identical results")


if __name__ == "__main__":
    {"report": lambda: report(sys.argv[2]), "same": lambda: same(sys.argv[2], sys.argv[3])}[sys.argv[1]]()
