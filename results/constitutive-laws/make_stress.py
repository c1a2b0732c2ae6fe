#!/usr/bin/env python3
"""Synthetic DEM stress from a twofluid run: -sigma_zz = P_p(phi) - mu_p dv/dz + noise.

Reads RUN/fields.csv (time,height,solid_fraction,particle_velocity), writes OUT/fields.csv with
the DEM columns step,...,stress_zz_kinetic,stress_zz_contact [Pa] (PHYSICS.md §8) and copies
scene.toml. Truth: contact pressure c phi/(phi_max - phi), c = 0.4214 Pa, phi_max = 0.64;
mu_p = 1 Pa s. Noise: Gaussian, 0.02 Pa, seeded; split 30 % kinetic (with the viscous
stress), 70 % contact. Standard library only.
"""
import random, shutil, sys
from pathlib import Path

run, out = Path(sys.argv[1]), Path(sys.argv[2])
c, phi_max, mu, noise = 0.4214, 0.64, 1.0, 0.02
out.mkdir(parents=True, exist_ok=True)
shutil.copy(run / "scene.toml", out / "scene.toml")
rows = [l.strip().split(",") for l in open(run / "fields.csv") if l.strip() and not l.startswith("#")][1:]
rng = random.Random(20261215)
by_time = {}
for r in rows:
    by_time.setdefault(float(r[0]), []).append([float(x) for x in r])
with open(out / "fields.csv", "w") as f:
    f.write("# synthetic DEM fields from a twofluid run (results/constitutive-laws/make_stress.py)\n")
    f.write("step,time,height,solid_fraction,particle_velocity,stress_zz_kinetic,stress_zz_contact\n")
    for step, (t, slab) in enumerate(sorted(by_time.items())):
        for i, (tt, z, phi, v) in enumerate(slab):
            if 0 < i < len(slab) - 1 and phi == phi and slab[i - 1][3] == slab[i - 1][3] and slab[i + 1][3] == slab[i + 1][3]:
                dvdz = (slab[i + 1][3] - slab[i - 1][3]) / (slab[i + 1][1] - slab[i - 1][1])
            else:
                dvdz = 0.0
            p = c * phi / (phi_max - phi) if phi == phi else float("nan")
            kin = -(0.3 * p - mu * dvdz + rng.gauss(0, noise / 2 ** 0.5))
            con = -(0.7 * p + rng.gauss(0, noise / 2 ** 0.5))
            f.write(f"{step},{t},{z},{phi!r},{v!r},{kin!r},{con!r}\n")
