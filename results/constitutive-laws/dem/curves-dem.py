#!/usr/bin/env python3
"""Gnuplot data for closures-dem.gp: each fit's P_p(phi), mu_p(phi) with standard errors
([fit.curves] of the closures files run.sh wrote) and a sample of the DEM stress it was
fitted to (-sigma_zz and its contact part, every 29th slab sample after 1 s, from the 1
and 3 Hz runs' fields.csv). usage: curves-dem.py FITS_DIR FORCED_DIR U (u030|u018) OUT"""
import os
import sys
import tomllib

fits, forced, u, out = sys.argv[1:5]
os.makedirs(out, exist_ok=True)
for m in ("stress", "response", "waveform"):
    p = os.path.join(fits, u, f"{m}.toml")
    if not os.path.exists(p):
        continue
    c = tomllib.load(open(p, "rb"))["fit"]["curves"]
    with open(os.path.join(out, f"curves-{u}-{m}.dat"), "w") as g:
        g.write("# phi P_p[Pa] err mu_p[Pa s] err\n")
        for row in zip(c["solid_fraction"], c["particle_pressure"], c["particle_pressure_error"],
                       c["particle_viscosity"], c["particle_viscosity_error"]):
            g.write(" ".join(repr(x) for x in row) + "\n")
with open(os.path.join(out, f"stress-{u}.dat"), "w") as g:
    g.write("# phi -sigma_zz[Pa] -sigma_zz_contact[Pa] (DEM, 1 and 3 Hz runs, every 29th sample after 1 s)\n")
    for f in ("f1", "f3"):
        path = os.path.join(forced, f"dem-{u}-{f}", "fields.csv")
        header = None
        for k, line in enumerate(open(path)):
            if line.startswith("#"):
                continue
            if header is None:
                header = line.strip().split(",")
                it, ip, ik, ic = (header.index(n) for n in ("time", "solid_fraction", "stress_zz_kinetic", "stress_zz_contact"))
                continue
            if k % 29:
                continue
            r = line.split(",")
            if float(r[it]) >= 1.0 and float(r[ip]) > 0.05:
                g.write(f"{r[ip]} {-(float(r[ik]) + float(r[ic]))!r} {-float(r[ic])!r}\n")
