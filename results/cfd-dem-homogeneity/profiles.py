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
    interior band): solid fraction and superficial fluid flux eps*w;
  - the wall layer from the particle snapshots (snapshots/*.vtp, the same band): the number
    of bead centres per bin of d/4 across the channel, relative to the channel's mean,
    and the beads' mean vertical velocity in each bin (the time-mean circulation).
  - the cells' voidage spread per row (fluid/*.vti) and the excess solid fraction a bed
    of parallel Richardson-Zaki columns with that spread would need (heterogeneity()).
Writes DEST_DIR/summary.csv, vertical.csv, lateral.csv, wall_layer.csv, heterogeneity.csv
and table.md.
"""
import csv
import glob
import json
import math
import os
import re
import sys

PHI0_DIFELICE = 0.428  # PHYSICS.md §1 at U = 0.030 m/s
PHI0_RZ = 0.421        # Richardson-Zaki with n(Re_t) (tests/dem/coupling_test.cpp)
RZ_EXPONENT = 2.7389   # n = 4.45 Re_t^-0.1 at Re_t = 134 (the same)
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
    rows_acc = {}  # per row of cells: count, sum and sum of squares of the voidage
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
            row = rows_acc.setdefault(round(z, 6), [0, 0.0, 0.0])
            for e in eps[j * nx:(j + 1) * nx]:
                row[0] += 1
                row[1] += e
                row[2] += e * e
            if not (0.4 * mean_z <= z < 1.6 * mean_z):
                continue
            for i in range(nx):
                e = eps[j * nx + i]
                phi_acc[i] += 1.0 - e
                flux_acc[i] += e * vel[3 * (j * nx + i) + 1]
            n += 1
    # The wall layer: bead centres and vertical velocities from the snapshots, whose clock
    # (simulation time) runs ahead of fields.csv's (time since the piston start) by t_start.
    t_start = json.load(open(os.path.join(d, 'summary.json')))['end_time'] - max(by_time)
    width = float(re.search(r'\[channel\]\s*width\s*=\s*([0-9.eE+-]+)',
                                  open(os.path.join(d, 'scene.toml')).read()).group(1))
    snaps = sorted(glob.glob(os.path.join(d, 'snapshots', '*.vtp')))
    bins = None
    for f in snaps:
        s = open(f).read()
        t = float(re.search(r'Name="TIME"[^>]*>([^<]*)<', s).group(1))
        if t < t_start + T_SKIP:
            continue
        arrays = dict(re.findall(r'<DataArray[^>]*Name="(\w+)"[^>]*>(.*?)</DataArray>', s, re.S))
        pts = [float(x) for x in re.search(r'<Points><DataArray[^>]*>(.*?)</DataArray>', s, re.S).group(1).split()]
        vel = [float(x) for x in arrays['velocity'].split()]
        diam = float(arrays['diameter'].split()[0])
        if bins is None:
            nb = int(round(4 * width / diam))
            bins = [[0, 0.0] for _ in range(nb)]
        for i in range(len(pts) // 3):
            z = pts[3 * i + 2]
            if 0.4 * mean_z <= z < 1.6 * mean_z:
                # A bead pressed into the wall (overlap ~1e-7 m) counts as touching it.
                x = min(max(pts[3 * i], 0.5 * diam), width - 0.5 * diam)
                b = min(len(bins) - 1, int(x / width * len(bins)))
                bins[b][0] += 1
                bins[b][1] += vel[3 * i + 2]
    wall_layer = []
    if bins:
        # Relative to the mean over the bins a centre can reach (at least d/2 from a wall).
        dx = width / len(bins)
        reach = [b for k, b in enumerate(bins) if min(k * dx, width - (k + 1) * dx) >= 0.5 * diam - 1e-12]
        mean_count = sum(b[0] for b in reach) / len(reach)
        wall_layer = [((k + 0.5) * dx, b[0] / mean_count, b[1] / b[0] if b[0] else float('nan'))
                      for k, b in enumerate(bins)]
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
        'wall_layer': wall_layer,
        'heterogeneity': heterogeneity(rows_acc, mean_z),
        'width': width,
        'diameter': diam if bins else float('nan'),
    }


def heterogeneity(rows_acc, mean_z):
    """Per row of cells inside the bed (0 < z < 1.8 mean z): the time-mean solid fraction,
    the rms of the cells' voidage about the row's mean (over columns and time), and the
    excess solid fraction a bed of parallel columns with that spread needs to pass U when
    each column's beads are carried by Richardson-Zaki, U_i = V_t eps_i^n: <eps^n> = U/V_t
    lowers the mean voidage by (n - 1)/2 var(eps)/eps to second order."""
    out = []
    for z in sorted(rows_acc):
        c, s1, s2 = rows_acc[z]
        if not (0.0 < z < 1.8 * mean_z):
            continue
        m = s1 / c
        var = max(s2 / c - m * m, 0.0)
        out.append((z, 1.0 - m, math.sqrt(var), (RZ_EXPONENT - 1.0) / 2.0 * var / m))
    return out


def wall_summary(p):
    """The wall columns' bead centres and their beads' mean vertical velocity: the bins a
    centre can reach within one fluid cell (2.5 mm) of either wall, the centres against the
    channel's mean over its reachable bins (1 for centres spread uniformly), the velocity
    beside the core's (the middle fifth of the channel)."""
    near = [(n, v) for x, n, v in p['wall_layer']
            if 0.5 * p['diameter'] < min(x, p['width'] - x) < 2.5e-3 and n > 0]
    core = [(x, n, v) for x, n, v in p['wall_layer'] if abs(x / p['width'] - 0.5) < 0.1 and n > 0]
    if not near:
        return {'wall_centres_rel': float('nan'), 'vz_wall_mm_s': float('nan'), 'vz_core_mm_s': float('nan')}
    return {
        'wall_centres_rel': round(sum(n for n, _ in near) / len(near), 3),
        'vz_wall_mm_s': round(1e3 * sum(n * v for n, v in near) / sum(n for n, _ in near), 2),
        'vz_core_mm_s': round(1e3 * sum(n * v for x, n, v in core) / sum(n for _, n, _ in core), 2),
    }


def main():
    out, dest = sys.argv[1], sys.argv[2]
    cases = [line.split()[0] for line in open(os.path.join(out, 'cases.txt')) if line.strip()]
    summary, vertical, lateral, wall_layer, hetero = [], [], [], [], []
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
            **wall_summary(p),
        })
        vertical += [(c, round(1e3 * z, 2), round(phi, 4)) for z, phi in p['vertical']]
        width = lat[-1][0] + lat[0][0]  # the last cell centre plus half a cell
        lateral += [(c, round(1e3 * x, 3), round(x / width, 4), round(phi, 4), round(q, 5))
                    for x, phi, q in lat]
        hetero += [(c, round(1e3 * z, 2), round(phi, 4), round(rms, 4), round(dphi, 5))
                   for z, phi, rms, dphi in p['heterogeneity']]
        wall_layer += [(c, round(1e3 * x, 3), round(x / p['width'], 5), round(1e3 * min(x, p['width'] - x), 3),
                        round(n, 4), round(1e3 * v, 3)) for x, n, v in p['wall_layer']]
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
    with open(os.path.join(dest, 'heterogeneity.csv'), 'w', newline='') as f:
        w = csv.writer(f)
        w.writerow(['case', 'height_mm', 'solid_fraction', 'rms_cell_voidage', 'parallel_column_excess_phi'])
        w.writerows(hetero)
    with open(os.path.join(dest, 'wall_layer.csv'), 'w', newline='') as f:
        w = csv.writer(f)
        w.writerow(['case', 'x_mm', 'x_over_width', 'distance_from_wall_mm', 'centres_over_uniform',
                    'particle_vz_mm_per_s'])
        w.writerows(wall_layer)
    with open(os.path.join(dest, 'table.md'), 'w') as f:
        f.write('| case | bed height [mm] | interior φ | vs Di Felice 0.428 | vs R–Z 0.421 | '
                'rms φ at 2 cm | rms φ at 11 cm | lateral φ min–max | wall flux / min flux | '
                'wall-cell centres / uniform | bead v_z at the walls, in the core [mm/s] |\n')
        f.write('|---|---|---|---|---|---|---|---|---|---|---|\n')
        for s in summary:
            f.write(f"| {s['case']} | {s['bed_height_mm']} | {s['phi_interior']} | "
                    f"{s['vs_difelice_pct']:+} % | {s['vs_rz_pct']:+} % | {s['rms_2cm']} | "
                    f"{s['rms_11cm']} | {s['lateral_phi_min']}–{s['lateral_phi_max']} | "
                    f"{s['flux_wall_over_min']} | {s['wall_centres_rel']} | "
                    f"{s['vz_wall_mm_s']:+}, {s['vz_core_mm_s']:+} |\n")
    print(open(os.path.join(dest, 'table.md')).read())


if __name__ == '__main__':
    main()
