#!/usr/bin/env python3
"""Profiles of the still CFD-DEM beds of run.sh (issue 5), standard library only.

usage: profiles.py OUT_DIR DEST_DIR

For every case directory in OUT_DIR/cases.txt, over t > 2 s after the piston start (the
piston stays still; the clock starts after the 3 s fluidization):
  - the interior solid fraction: fields.csv slabs between 0.4 and 1.6 times the bed's mean
    height (H = 2 mean z for a uniform bed, the measure of tests/dem/coupling_test.cpp's
    HomogeneousBed), time-averaged;
  - the vertical profile of fields.csv's solid fraction;
  - the rms of the probe bands' solid fraction (probes.csv), a measure of band structure;
  - the lateral profile over the fluid grid's columns (fluid/*.vti, rows inside the same
    interior band): solid fraction and superficial fluid flux eps*w.
Writes DEST_DIR/summary.csv, vertical.csv, lateral.csv and table.md.
"""
import csv
import glob
import math
import os
import re
import sys

PHI0_DIFELICE = 0.428  # PHYSICS.md §1 at U = 0.030 m/s
PHI0_RZ = 0.421        # Richardson-Zaki with n(Re_t) (tests/dem/coupling_test.cpp)
T_SKIP = 2.0           # s after the piston start


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith('#')))


def case_profiles(d):
    by_time = {}
    for r in rows(os.path.join(d, 'fields.csv')):
        t = float(r['time'])
        if t > T_SKIP:
            by_time.setdefault(t, []).append((float(r['height']), float(r['solid_fraction'])))
    interior, heights, vertical = [], [], {}
    for t, slabs in by_time.items():
        total = sum(p for _, p in slabs)
        mean_z = sum(z * p for z, p in slabs) / total
        inside = [p for z, p in slabs if 0.4 * mean_z <= z < 1.6 * mean_z]
        interior.append(sum(inside) / len(inside))
        heights.append(2.0 * mean_z)
        for z, p in slabs:
            vertical.setdefault(z, []).append(p)
    mean_z = 0.5 * sum(heights) / len(heights)
    probes = {}
    for r in rows(os.path.join(d, 'probes.csv')):
        if float(r['time']) > T_SKIP:
            probes.setdefault(float(r['probe_height']), []).append(float(r['solid_fraction']))
    rms = {}
    for h, v in probes.items():
        m = sum(v) / len(v)
        rms[h] = math.sqrt(sum((x - m) ** 2 for x in v) / len(v)) if m > 0.05 else float('nan')
    # Lateral profile from the fluid grid snapshots.
    files = sorted(glob.glob(os.path.join(d, 'fluid', '*.vti')))
    files = files[len(files) // 3:]  # the last 4 s of 6
    phi_acc = flux_acc = None
    n = 0
    for f in files:
        s = open(f).read()
        ext = re.search(r'WholeExtent="0 (\d+) 0 (\d+)', s)
        nx, nz = int(ext.group(1)), int(ext.group(2))
        origin = [float(x) for x in re.search(r'Origin="([^"]+)"', s).group(1).split()]
        spacing = [float(x) for x in re.search(r'Spacing="([^"]+)"', s).group(1).split()]
        arrays = dict(re.findall(r'<DataArray[^>]*Name="(\w+)"[^>]*>(.*?)</DataArray>', s, re.S))
        eps = [float(x) for x in arrays['voidage'].split()]
        vel = [float(x) for x in arrays['velocity'].split()]
        if phi_acc is None:
            phi_acc, flux_acc = [0.0] * nx, [0.0] * nx
        for j in range(nz):
            z = origin[1] + (j + 0.5) * spacing[1]
            if not (0.4 * mean_z <= z < 1.6 * mean_z):
                continue
            for i in range(nx):
                e = eps[j * nx + i]
                phi_acc[i] += 1.0 - e
                flux_acc[i] += e * vel[3 * (j * nx + i) + 1]
            n += 1
    lateral = []
    if n:
        dx = spacing[0]
        lateral = [((i + 0.5) * dx, phi_acc[i] / n, flux_acc[i] / n) for i in range(len(phi_acc))]
    return {
        'interior': sum(interior) / len(interior),
        'height': 2.0 * mean_z,
        'vertical': sorted((z, sum(v) / len(v)) for z, v in vertical.items()),
        'rms': rms,
        'lateral': lateral,
    }


def main():
    out, dest = sys.argv[1], sys.argv[2]
    cases = [line.split()[0] for line in open(os.path.join(out, 'cases.txt')) if line.strip()]
    summary, vertical, lateral = [], [], []
    for c in cases:
        d = os.path.join(out, c)
        summary_json = os.path.join(d, 'summary.json')
        if not os.path.exists(summary_json) or '"interrupted"' in open(summary_json).read():
            print(f'{c}: not finished (no summary.json); skipped', file=sys.stderr)
            continue
        p = case_profiles(d)
        lat = p['lateral']
        phis = [x[1] for x in lat]
        fluxes = [x[2] for x in lat]
        wall_flux = 0.5 * (fluxes[0] + fluxes[-1])
        core_flux = min(fluxes)
        summary.append({
            'case': c,
            'bed_height_mm': round(1e3 * p['height'], 1),
            'phi_interior': round(p['interior'], 4),
            'vs_difelice_pct': round(100 * (p['interior'] / PHI0_DIFELICE - 1), 1),
            'vs_rz_pct': round(100 * (p['interior'] / PHI0_RZ - 1), 1),
            'rms_2cm': round(p['rms'].get(0.02, float('nan')), 4),
            'rms_11cm': round(p['rms'].get(0.11, float('nan')), 4),
            'lateral_phi_min': round(min(phis), 3),
            'lateral_phi_max': round(max(phis), 3),
            'flux_wall_over_min': round(wall_flux / core_flux, 2),
        })
        vertical += [(c, round(1e3 * z, 2), round(phi, 4)) for z, phi in p['vertical']]
        width = lat[-1][0] + lat[0][0]  # the last cell centre plus half a cell
        lateral += [(c, round(1e3 * x, 3), round(x / width, 4), round(phi, 4), round(q, 5))
                    for x, phi, q in lat]
    with open(os.path.join(dest, 'summary.csv'), 'w', newline='') as f:
        w = csv.DictWriter(f, fieldnames=list(summary[0].keys()))
        w.writeheader()
        w.writerows(summary)
    with open(os.path.join(dest, 'vertical.csv'), 'w', newline='') as f:
        w = csv.writer(f)
        w.writerow(['case', 'height_mm', 'solid_fraction'])
        w.writerows(vertical)
    with open(os.path.join(dest, 'lateral.csv'), 'w', newline='') as f:
        w = csv.writer(f)
        w.writerow(['case', 'x_mm', 'x_over_width', 'solid_fraction', 'superficial_flux_m_per_s'])
        w.writerows(lateral)
    with open(os.path.join(dest, 'table.md'), 'w') as f:
        f.write('| case | bed height [mm] | interior φ | vs Di Felice 0.428 | vs R–Z 0.421 | '
                'rms φ at 2 cm | rms φ at 11 cm | lateral φ min–max | wall flux / min flux |\n')
        f.write('|---|---|---|---|---|---|---|---|---|\n')
        for s in summary:
            f.write(f"| {s['case']} | {s['bed_height_mm']} | {s['phi_interior']} | "
                    f"{s['vs_difelice_pct']:+} % | {s['vs_rz_pct']:+} % | {s['rms_2cm']} | "
                    f"{s['rms_11cm']} | {s['lateral_phi_min']}–{s['lateral_phi_max']} | "
                    f"{s['flux_wall_over_min']} |\n")
    print(open(os.path.join(dest, 'table.md')).read())


if __name__ == '__main__':
    main()
