#!/usr/bin/env python3
"""The still bed as a noise amplifier (PHYSICS.md §6 "Noise amplifier"), standard library only.

usage: noise_amplifier.py OUT_CSV RUN_DIR...   (still CFD-DEM members, fields.csv)

Per member: the solid fraction φ(z, t) of fields.csv's 2 mm slabs after DISCARD, cut into
segments of SEGMENT s overlapping by half, each detrended (its mean per height removed) and
Hann-windowed; X(z, f) is the segment's Fourier coefficient in the analysis' convention
φ ~ Re[X exp(−i2πft)]. Between the window's ends Z1, Z2 the cross-spectrum
S_21 = ⟨X(Z2) X*(Z1)⟩ over segments gives the transfer H = S_21/S_11 ≈ exp[i k+ (Z2 − Z1)]
and the coherence γ² = |S_21|²/(S_11 S_22): −Im k = ln|H|/(Z2 − Z1) (biased low where noise
born at Z1 does not reach Z2: read it where γ² is high). The phase is unwrapped along z:
the phases of the neighbouring slabs' cross-spectra (2 mm apart, far below a wavelength,
2 cm at 3 Hz) add up to Re k (Z2 − Z1); the phase speed c = 2πf/Re k. Each member gives
one estimate; the value is the members' mean and the error their scatter s/√n (§6
"Statistics").
Columns: frequency, coherence, growth, growth_error, speed, speed_error, members, segments.
"""
import cmath
import csv
import math
import sys

DISCARD = 2.0     # s after the piston start (the still bed's clock)
SEGMENT = 4.0     # s: 0.25 Hz resolution
Z1, Z2 = 0.02, 0.04  # m: the window (above the base's layers, inside a 15 cm bed)
FREQUENCIES = [0.5 + 0.25 * k for k in range(19)]  # 0.5 .. 5 Hz


def load(run):
    series = {}
    with open(run + '/fields.csv') as f:
        for r in csv.DictReader(line for line in f if not line.startswith('#')):
            t = float(r['time'])
            z = float(r['height'])
            if t >= DISCARD and Z1 - 1e-9 <= z <= Z2 + 1e-9:
                series.setdefault(z, []).append((t, float(r['solid_fraction'])))
    heights = sorted(series)
    times = [t for t, _ in series[heights[0]]]
    return heights, times, [[p for _, p in series[z]] for z in heights]


def member_estimates(run):
    heights, times, phi = load(run)
    dt = (times[-1] - times[0]) / (len(times) - 1)
    n = int(round(SEGMENT / dt))
    window = [0.5 - 0.5 * math.cos(2 * math.pi * i / (n - 1)) for i in range(n)]
    starts = list(range(0, len(times) - n + 1, n // 2))
    out = {}
    for f in FREQUENCIES:
        rot = [cmath.exp(2j * math.pi * f * i * dt) for i in range(n)]
        coeff = []  # coeff[s][j]
        for s in starts:
            row = []
            for series in phi:
                seg = series[s:s + n]
                m = sum(seg) / n
                row.append(sum(w * (p - m) * e for w, p, e in zip(window, seg, rot)))
            coeff.append(row)
        phase = 0.0
        for j in range(len(heights) - 1):  # the phase, unwrapped slab by slab
            phase += cmath.phase(sum(c[j + 1] * c[j].conjugate() for c in coeff))
        s21 = sum(c[-1] * c[0].conjugate() for c in coeff)
        s11 = sum(abs(c[0]) ** 2 for c in coeff)
        s22 = sum(abs(c[-1]) ** 2 for c in coeff)
        span = heights[-1] - heights[0]
        re_k = phase / span
        out[f] = {'growth': math.log(abs(s21 / s11)) / span,
                  'speed': 2 * math.pi * f / re_k if re_k != 0 else float('nan'),
                  'coherence': abs(s21) ** 2 / (s11 * s22), 'segments': len(starts)}
    return out


def stats(v):
    v = [x for x in v if math.isfinite(x)]
    if not v:
        return float('nan'), float('nan')
    m = sum(v) / len(v)
    if len(v) < 2:
        return m, float('nan')
    return m, math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1) / len(v))


def main():
    out, runs = sys.argv[1], sys.argv[2:]
    members = [member_estimates(r) for r in runs]
    with open(out, 'w') as f:
        f.write(f'# results/loop/noise_amplifier.py: still-bed transfer function between {Z1} and {Z2} m '
                f'(2 mm slabs, unwrapped along z), segments of {SEGMENT} s, {len(runs)} member(s); '
                'growth = -Im k [1/m], speed = 2 pi f / Re k [m/s]; mean and member scatter s/sqrt(n)\n')
        f.write('frequency,coherence,growth,growth_error,speed,speed_error,members,segments\n')
        for fr in FREQUENCIES:
            g, ge = stats([m[fr]['growth'] for m in members])
            c, ce = stats([m[fr]['speed'] for m in members])
            coh, _ = stats([m[fr]['coherence'] for m in members])
            seg = sum(m[fr]['segments'] for m in members)
            f.write(f'{fr},{coh:.4f},{g:.6g},{ge:.3g},{c:.6g},{ce:.3g},{len(members)},{seg}\n')


if __name__ == '__main__':
    main()
