#!/usr/bin/env python3
"""Binned DEM particle pressure and its slope P'(φ) (PHYSICS.md §8), standard library only.

usage: stress_slopes.py OUT_CSV RUN_DIR...

Every (slab, time) sample of each run's fields.csv after DISCARD (1 s) with φ >= 0.30 (inside
the bed, away from its dilute surface) is put in a φ bin of width 0.01; per bin and run the
mean particle pressure −σ_zz = −(stress_zz_kinetic + stress_zz_contact) [Pa]. The slope
P' between neighbouring bins is the difference of their means over 0.01. Each run is one
member: a bin's value and error are the members' mean and scatter s/√n (PHYSICS.md §6
"Statistics"), over the members that have at least MIN_SAMPLES samples in the bin. φ is
the DEM's W-slab solid fraction (PHYSICS.md §4), the definition the fits use.
Columns: phi (bin centre), pressure, pressure_error, slope (at the bin's upper edge, between
it and the next bin), slope_error, members, samples.
"""
import csv
import math
import sys

DISCARD = 1.0
WIDTH = 0.01
PHI_MIN = 0.30
MIN_SAMPLES = 200


def member_bins(run):
    sums = {}
    with open(run + '/fields.csv') as f:
        for r in csv.DictReader(line for line in f if not line.startswith('#')):
            if float(r['time']) < DISCARD:
                continue
            phi = float(r['solid_fraction'])
            if not phi >= PHI_MIN:
                continue
            p = -(float(r['stress_zz_kinetic']) + float(r['stress_zz_contact']))
            if not math.isfinite(p):
                continue
            b = int(math.floor(phi / WIDTH))
            s = sums.setdefault(b, [0, 0.0])
            s[0] += 1
            s[1] += p
    return {b: (n, t / n) for b, (n, t) in sums.items() if n >= MIN_SAMPLES}


def mean_error(values):
    n = len(values)
    if n == 0:
        return float('nan'), float('nan')
    m = sum(values) / n
    if n < 2:
        return m, float('nan')
    return m, math.sqrt(sum((v - m) ** 2 for v in values) / (n - 1) / n)


def main():
    out, runs = sys.argv[1], sys.argv[2:]
    members = [member_bins(r) for r in runs]
    bins = sorted({b for m in members for b in m})
    with open(out, 'w') as f:
        f.write('# results/loop/stress_slopes.py: binned DEM particle pressure -sigma_zz (kinetic + contact) '
                f'versus the W-slab solid fraction, bins of {WIDTH}, {len(runs)} member(s); mean and '
                'member scatter s/sqrt(n)\n')
        f.write('phi,pressure,pressure_error,slope,slope_error,members,samples\n')
        for b in bins:
            have = [m[b][1] for m in members if b in m]
            p, pe = mean_error(have)
            slopes = [(m[b + 1][1] - m[b][1]) / WIDTH for m in members if b in m and b + 1 in m]
            s, se = mean_error(slopes)
            samples = sum(m[b][0] for m in members if b in m)
            f.write(f'{(b + 0.5) * WIDTH:.3f},{p:.6g},{pe:.3g},{s:.6g},{se:.3g},{len(have)},{samples}\n')


if __name__ == '__main__':
    main()
