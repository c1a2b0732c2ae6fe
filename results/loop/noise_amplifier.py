#!/usr/bin/env python3
"""The still bed as a noise amplifier (PHYSICS.md §6 "Noise amplifier"), standard library only.

usage: noise_amplifier.py OUT_CSV [--z1 Z1] [--z2 Z2] [--segment S] [--discard S]
                          [--closures FILE --bin VOIDWAVE] RUN_DIR...
       (RUN_DIR: still CFD-DEM members, their fields.csv)

Per member: the solid fraction φ(z, t) of fields.csv's 2 mm slabs after DISCARD, cut into
segments of SEGMENT s overlapping by half, each detrended (its mean per height removed) and
Hann-windowed; X(z, f) is the segment's Fourier coefficient in the analysis' convention
φ ~ Re[X exp(−i2πft)]. The cross-spectra are pooled over every segment of every member
(the members are independent beds with the same statistics; a coherence from one member's
three segments is biased up by ~1/3, so it is never estimated per member):
S_j1 = ⟨X(z_j) X*(z_1)⟩ gives the transfer H_j = S_j1/S_11 ≈ exp[i k+ (z_j − z_1)] from the
window's bottom slab z_1 = Z1 to every slab z_j up to Z2; −Im k is the least-squares slope of
ln|H_j| against z_j − z_1 and Re k that of the phase, unwrapped slab by slab along z (the
neighbouring slabs' cross-spectra, 2 mm apart, far below a wavelength, 2 cm at 3 Hz, add
up); the phase speed c = 2πf/Re k. The coherence γ² = |S_21|²/(S_11 S_22) is that of the
window's two ends (read an estimate only where it is high: noise born between the heights
lowers γ² and biases |H| up). The error of growth and speed is the delete-one-member
jackknife over the members (PHYSICS.md §6 "Statistics": the scatter between independent
members, here of the pooled estimate).

With --closures (a closures.toml of `voidwave fit`) the linear solver's k+(f) is put beside
it: `voidwave stability map` over the superficial velocity and the frequency gives the
uniform bed's φ0(U) and k+(f, U); at each slab of the window the still bed's time- and
member-mean φ(z) is taken as a local uniform state (local equilibrium, U_eq(φ(z)), read off
the map's φ0(U)) and the WKB relation of §6 averages k+ over [Z1, Z2]: growth_linear =
mean −Im k+, speed_linear = 2πf / mean Re k+. growth_uniform / speed_uniform: the uniform
bed at the scene's U (the first run's fluid.superficial_velocity).
Columns: frequency, coherence, growth, growth_error, speed, speed_error, members, segments,
mean_solid_fraction, growth_linear, speed_linear, growth_uniform, speed_uniform.
"""
import argparse
import cmath
import csv
import math
import os
import re
import subprocess
import tempfile

FREQUENCIES = [0.5 + 0.25 * k for k in range(19)]  # 0.5 .. 5 Hz


def load(run, z1, z2, discard):
    series = {}
    with open(os.path.join(run, 'fields.csv')) as f:
        for r in csv.DictReader(line for line in f if not line.startswith('#')):
            t = float(r['time'])
            z = float(r['height'])
            if t >= discard and z1 - 1e-9 <= z <= z2 + 1e-9:
                series.setdefault(z, []).append((t, float(r['solid_fraction'])))
    heights = sorted(series)
    if len(heights) < 2:
        raise SystemExit(f'noise_amplifier: {run}/fields.csv has fewer than 2 slabs in [{z1}, {z2}] m')
    times = [t for t, _ in series[heights[0]]]
    return heights, times, [[p for _, p in series[z]] for z in heights]


def coefficients(run, z1, z2, discard, segment):
    """Per frequency, the list over segments of the list over slabs of X(z_j, f)."""
    heights, times, phi = load(run, z1, z2, discard)
    dt = (times[-1] - times[0]) / (len(times) - 1)
    n = int(round(segment / dt))
    window = [0.5 - 0.5 * math.cos(2 * math.pi * i / (n - 1)) for i in range(n)]
    starts = list(range(0, len(times) - n + 1, n // 2))
    detrended = [[[p - sum(s[a:a + n]) / n for p in s[a:a + n]] for s in phi] for a in starts]
    out = {}
    for f in FREQUENCIES:
        rot = [w * cmath.exp(2j * math.pi * f * i * dt) for i, w in enumerate(window)]
        out[f] = [[sum(p * e for p, e in zip(seg, rot)) for seg in segs] for segs in detrended]
    mean_phi = [sum(s) / len(s) for s in phi]
    return heights, out, mean_phi


def slope(x, y):
    mx, my = sum(x) / len(x), sum(y) / len(y)
    return sum((a - mx) * (b - my) for a, b in zip(x, y)) / sum((a - mx) ** 2 for a in x)


def estimate(heights, segs):
    """Growth −Im k, phase speed factor Re k, and the ends' coherence from pooled segments."""
    s11 = sum(abs(c[0]) ** 2 for c in segs)
    dz = [z - heights[0] for z in heights]
    log_h, phase, acc = [], [], 0.0
    for j in range(len(heights)):
        s_j1 = sum(c[j] * c[0].conjugate() for c in segs)
        log_h.append(math.log(abs(s_j1) / s11))
        if j > 0:
            acc += cmath.phase(sum(c[j] * c[j - 1].conjugate() for c in segs))
        phase.append(acc)
    s21 = sum(c[-1] * c[0].conjugate() for c in segs)
    s22 = sum(abs(c[-1]) ** 2 for c in segs)
    return slope(dz, log_h), slope(dz, phase), abs(s21) ** 2 / (s11 * s22)


def jackknife(values):
    n = len(values)
    if n < 2:
        return float('nan')
    mean = sum(values) / n
    return math.sqrt((n - 1) / n * sum((v - mean) ** 2 for v in values))


def scene_velocity(run):
    text = open(os.path.join(run, 'scene.toml')).read()
    m = re.search(r'^\[fluid\][^\[]*?^superficial_velocity\s*=\s*([0-9.eE+-]+)', text, re.M | re.S)
    return float(m.group(1))


def linear_map(binary, closures, u_lo, u_hi, count):
    """(U, f) -> (φ0, −Im k+, Re k+) of `voidwave stability map` with the closures."""
    with tempfile.TemporaryDirectory() as tmp:
        f_lo, f_hi = FREQUENCIES[0], FREQUENCIES[-1]
        subprocess.run([binary, 'stability', 'map', '--closures', closures,
                        '--x', f'fluid.superficial_velocity={u_lo}:{u_hi}:{count}',
                        '--y', f'base.frequency={f_lo}:{f_hi}:{len(FREQUENCIES)}', '--out', tmp],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        table = {}
        with open(os.path.join(tmp, 'map.csv')) as f:
            for r in csv.DictReader(line for line in f if line.strip() and not line.startswith('#')):
                table[(float(r['x']), round(float(r['y']), 9))] = (
                    float(r['solid_fraction']), float(r['spatial_growth_rate']), float(r['wavenumber']))
    return table


def interpolate(table, f, key, value):
    """Linear interpolation of the map at frequency f where component `key` equals value
    (key 0: φ0, the map's monotone function of U) or at U = value (key None)."""
    rows = sorted((u, v) for (u, fr), v in table.items() if fr == round(f, 9))
    xs = [u for u, _ in rows] if key is None else [v[0] for _, v in rows]
    for i in range(len(rows) - 1):
        a, b = xs[i], xs[i + 1]
        if min(a, b) <= value <= max(a, b) and a != b:
            w = (value - a) / (b - a)
            return [p + w * (q - p) for p, q in zip(rows[i][1], rows[i + 1][1])]
    raise SystemExit(f'noise_amplifier: {value} is outside the stability map ({min(xs)}..{max(xs)})')


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('out')
    ap.add_argument('runs', nargs='+')
    ap.add_argument('--z1', type=float, default=0.02, help='window bottom [m] (default 0.02: above the base layers)')
    ap.add_argument('--z2', type=float, default=0.04, help='window top [m] (default 0.04)')
    ap.add_argument('--segment', type=float, default=4.0, help='segment length [s] (default 4: 0.25 Hz)')
    ap.add_argument('--discard', type=float, default=1.0, help='start-up discarded [s] (default 1, as analyze)')
    ap.add_argument('--closures', help='closures.toml: the linear k+(f) beside the DEM')
    ap.add_argument('--bin', default='voidwave', help='the voidwave binary for --closures')
    a = ap.parse_args()

    members = [coefficients(r, a.z1, a.z2, a.discard, a.segment) for r in a.runs]
    heights = members[0][0]
    if any(m[0] != heights for m in members):
        raise SystemExit('noise_amplifier: the members do not share their slab heights')
    mean_phi = [sum(m[2][j] for m in members) / len(members) for j in range(len(heights))]
    table = None
    if a.closures:
        table = linear_map(a.bin, a.closures, 0.014, 0.036, 221)  # U_eq for phi 0.40-0.55
        u_scene = scene_velocity(a.runs[0])
    with open(a.out, 'w') as f:
        f.write(f'# results/loop/noise_amplifier.py: still-bed transfer function from {a.z1} to {a.z2} m '
                f'(2 mm slabs, phase unwrapped along z, least-squares slopes), segments of {a.segment} s '
                f'pooled over {len(members)} member(s); growth = -Im k [1/m], speed = 2 pi f / Re k [m/s]; '
                'errors: delete-one-member jackknife; coherence of the window ends')
        if table:
            f.write(f'; linear: voidwave stability map with {os.path.basename(a.closures)}, WKB over the '
                    f'measured mean phi(z) (local equilibrium); uniform: U = {u_scene} m/s')
        f.write('\nfrequency,coherence,growth,growth_error,speed,speed_error,members,segments,'
                'mean_solid_fraction,growth_linear,speed_linear,growth_uniform,speed_uniform\n')
        for fr in FREQUENCIES:
            pooled = [seg for m in members for seg in m[1][fr]]
            g, rek, coh = estimate(heights, pooled)
            c = 2 * math.pi * fr / rek if rek else float('nan')
            leave = [estimate(heights, [s for k, m in enumerate(members) if k != i for s in m[1][fr]])
                     for i in range(len(members))]
            ge = jackknife([x[0] for x in leave])
            ce = jackknife([2 * math.pi * fr / x[1] for x in leave])
            lin = ['nan'] * 4
            if table:
                local = [interpolate(table, fr, 0, p) for p in mean_phi]
                mean_growth = sum(x[1] for x in local) / len(local)
                mean_rek = sum(x[2] for x in local) / len(local)
                uniform = interpolate(table, fr, None, u_scene)
                lin = [f'{mean_growth:.6g}', f'{2 * math.pi * fr / mean_rek:.6g}',
                       f'{uniform[1]:.6g}', f'{2 * math.pi * fr / uniform[2]:.6g}']
            phi_bar = sum(mean_phi) / len(mean_phi)
            f.write(f'{fr},{coh:.4f},{g:.6g},{ge:.3g},{c:.6g},{ce:.3g},{len(members)},{len(pooled)},'
                    f'{phi_bar:.5f},' + ','.join(lin) + '\n')


if __name__ == '__main__':
    main()
