#!/usr/bin/env python3
"""The regime table of the seed ensembles (issue 16), standard library only.

usage: regime_table.py ENSEMBLE_DIR DEST_DIR

ENSEMBLE_DIR/<grid>/<case>/m<k>/ are the members of results/seed/ensemble.sh, each with
fields.csv, snapshots/*.vtp, analysis.json (`voidwave analyze --json`). Per member, over
t > DISCARD (1 s; 0.25 s for 300-bead smoke runs):
  - homogeneity from fields.csv (2 mm slabs, the DEM's φ: the W = d slab definition of
    PHYSICS.md §4): the time-mean φ and its rms at each height, reported at 2, 5, 8, 11 cm;
  - the lateral spread from the bead centres (snapshots), grid-independent: the channel cut
    into 8 columns of 2.5 mm and rows of 1 cm; per row the variance over the columns of the
    column's solid fraction (centres counted, V_p each, over Δx Δz W) relative to the row's
    mean squared, less the counting noise of independent centres (var n = n), time-averaged,
    its square root: the relative lateral spread beyond counting noise (0 for a laterally
    uniform random bed; the walls' excluded layer alone, 15 % fewer centres in the wall
    columns, gives 0.07);
  - the 2 Hz harmonic's spatial growth −Im k and phase speed (analysis.json
    "spatial_wave", fitted above the near field, weighted by signal-to-noise), the band
    speed of the space-time ridges ("band_speed"), the fit window and the noise verdict
    ("noise": the forced harmonic against the still member's of the same seed and grid).
The ensemble value of each statistic is the members' mean and its error the members'
scatter, s/√n (PHYSICS.md §6 "Statistics"); n is given. Writes DEST_DIR/regimes-table.csv
and DEST_DIR/regimes-table.md.
"""
import csv
import glob
import json
import math
import os
import re
import sys

HEIGHTS = [0.02, 0.05, 0.08, 0.11]  # m above the mean piston position (the seed probes)
CASES = ['u030-vibrated', 'u030-still', 'u018-vibrated', 'u018-still']
GRIDS = ['seed', 'fine', 'seed15']
# The seed paper's claims (results/seed/README.md's table), one line a case.
CLAIMS = {
    'u030-vibrated': 'bands travel up the bed (convective growth)',
    'u030-still': 'homogeneous without vibration',
    'u018-vibrated': 'waves die within a short distance of the piston',
    'u018-still': 'homogeneous without vibration',
}


def claim_of(case):
    """The claim of a case outside the seed's four: an amplitude of the ladder (issue 17)."""
    m = re.match(r'(u\d+-vibrated)(?:-a([0-9.]+)mm)?(?:-f([0-9.]+)hz)?$', case)
    if not m or m.group(1) not in CLAIMS:
        return ''
    at = [f'A = {m.group(2)} mm'] if m.group(2) else []
    at += [f'f = {m.group(3)} Hz'] if m.group(3) else []
    return f"{CLAIMS[m.group(1)]}, at {', '.join(at)}"


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith('#')))


def scene_number(text, section, key):
    m = re.search(r'\[' + section + r'\][^\[]*?\n\s*' + key + r'\s*=\s*([0-9.eE+-]+)', text, re.S)
    return float(m.group(1)) if m else None


def homogeneity(d, discard):
    by_z = {}
    for r in rows(os.path.join(d, 'fields.csv')):
        if float(r['time']) > discard and r['solid_fraction'] not in ('', 'nan'):
            by_z.setdefault(float(r['height']), []).append(float(r['solid_fraction']))
    out = {}
    for h in HEIGHTS:
        z = min(by_z, key=lambda x: abs(x - h))
        v = by_z[z]
        m = sum(v) / len(v)
        out[h] = (m, math.sqrt(sum((x - m) ** 2 for x in v) / len(v)))
    return out


def lateral_spread(d, discard):
    """Relative column spread of the solid fraction per 1 cm row, time-averaged."""
    text = open(os.path.join(d, 'scene.toml')).read()
    width = scene_number(text, 'channel', 'width')
    diam = scene_number(text, 'particles', 'diameter')
    summary = json.load(open(os.path.join(d, 'summary.json')))
    fields_end = max(float(r['time']) for r in rows(os.path.join(d, 'probes.csv')))
    t_start = summary['end_time'] - fields_end  # snapshot clock minus the fields' clock
    ncol, dz = 8, 0.01
    vp_area = math.pi * diam ** 3 / 6.0 / (width / ncol * dz * diam)
    acc = {}  # row -> [sum of relative spreads, count]
    for f in sorted(glob.glob(os.path.join(d, 'snapshots', '*.vtp'))):
        s = open(f).read()
        t = float(re.search(r'Name="TIME"[^>]*>([^<]*)<', s).group(1))
        if t < t_start + discard:
            continue
        pts = [float(x) for x in re.search(r'<Points><DataArray[^>]*>(.*?)</DataArray>', s, re.S).group(1).split()]
        counts = {}
        for i in range(len(pts) // 3):
            x, z = pts[3 * i], pts[3 * i + 2]
            col = min(ncol - 1, max(0, int(x / width * ncol)))
            counts.setdefault(int(z / dz), [0] * ncol)[col] += 1
        for row, c in counts.items():
            phis = [n * vp_area for n in c]
            m = sum(phis) / ncol
            if m < 0.2:  # above the bed's surface
                continue
            var = sum((p - m) ** 2 for p in phis) / ncol
            a = acc.setdefault(row, [0.0, 0, 0.0])
            a[0] += var / (m * m)
            a[1] += 1
            a[2] += vp_area / m  # counting noise: var(n) = n, var(φ)/φ² = V_p/(φ Δx Δz W)
    out = {}
    for h in HEIGHTS:
        row = int(h / dz)
        if row in acc and acc[row][1]:
            a = acc[row]
            out[h] = math.sqrt(max(a[0] - a[2], 0.0) / a[1])
        else:
            out[h] = float('nan')
    return out


def ensemble(values):
    v = [x for x in values if x is not None and math.isfinite(x)]
    if not v:
        return float('nan'), float('nan'), 0
    m = sum(v) / len(v)
    if len(v) < 2:
        return m, float('nan'), 1
    s = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1))
    return m, s / math.sqrt(len(v)), len(v)


def fmt(m, e, digits=3):
    if not math.isfinite(m):
        return 'n/a'
    if not math.isfinite(e):
        return f'{m:.{digits}g}'
    return f'{m:.{digits}g} ± {e:.2g}'


def main():
    src, dest = sys.argv[1], sys.argv[2]
    table = []
    # the seed's cases, then any other case found (the amplitude ladder's u030-vibrated-a0.50mm, ...)
    found = sorted({os.path.basename(p) for p in glob.glob(os.path.join(src, '*', '*')) if os.path.isdir(p)})
    for case in CASES + [c for c in found if c not in CASES]:
        for grid in GRIDS:
            members = sorted(d for d in glob.glob(os.path.join(src, grid, case, 'm*'))
                             if os.path.isdir(d) and os.path.exists(os.path.join(d, 'summary.json')))
            if not members:
                continue
            smoke = scene_number(open(os.path.join(members[0], 'scene.toml')).read(), 'particles', 'count') < 1000
            discard = 0.25 if smoke else 1.0
            stats = {}
            for d in members:
                hom = homogeneity(d, discard)
                lat = lateral_spread(d, discard)
                for h in HEIGHTS:
                    stats.setdefault(f'phi_{h}', []).append(hom[h][0])
                    stats.setdefault(f'rms_{h}', []).append(hom[h][1])
                    stats.setdefault(f'lateral_{h}', []).append(lat[h])
                a = {}
                path = os.path.join(d, 'analysis.json')
                if os.path.exists(path) and os.path.getsize(path) > 0:
                    a = json.load(open(path))
                w = a.get('spatial_wave', {})
                stats.setdefault('growth', []).append(w.get('spatial_growth_rate'))
                stats.setdefault('speed', []).append(w.get('phase_speed'))
                stats.setdefault('band', []).append(w.get('band_speed'))
                stats.setdefault('verdict', []).append(str(a.get('noise', {}).get('verdict', '')))
                stats.setdefault('window', []).append(w.get('fit_range'))
            row = {'case': case, 'grid': grid, 'members': len(members)}
            for k, v in stats.items():
                if k in ('verdict', 'window'):
                    continue
                row[k], row[k + '_error'], _ = ensemble(v)
            verdicts = sorted(set(x for x in stats['verdict'] if x))
            row['noise_verdict'] = '; '.join(verdicts)
            windows = [w for w in stats['window'] if w]
            row['fit_window'] = (f'{min(w[0] for w in windows) * 100:.1f}-{max(w[1] for w in windows) * 100:.1f} cm'
                                 if windows else '')
            table.append(row)
    keys = ['case', 'grid', 'members'] + sorted({k for r in table for k in r} - {'case', 'grid', 'members'})
    with open(os.path.join(dest, 'regimes-table.csv'), 'w', newline='') as f:
        f.write('# results/seed/regime_table.py: seed ensembles, members mean and scatter/sqrt(n); '
                'phi in the W = d slab definition (PHYSICS.md §4); heights in m above the mean piston\n')
        w = csv.DictWriter(f, fieldnames=keys, restval='')
        w.writeheader()
        for r in table:
            w.writerow(r)
    with open(os.path.join(dest, 'regimes-table.md'), 'w') as f:
        f.write('| case | grid | n | φ at 2 / 5 / 8 / 11 cm | rms φ at 2 / 5 / 8 / 11 cm | lateral spread '
                'at 2 / 5 / 8 / 11 cm | band speed [m/s] | 2 Hz −Im k [1/m] | 2 Hz phase speed [m/s] | '
                'fit window | noise verdict | seed claim |\n')
        f.write('|' + '---|' * 12 + '\n')
        for r in table:
            cell = lambda k, dg=3: ' / '.join(fmt(r[f'{k}_{h}'], r[f'{k}_{h}_error'], dg) for h in HEIGHTS)
            f.write(f"| {r['case']} | {r['grid']} | {r['members']} | {cell('phi')} | {cell('rms', 2)} | "
                    f"{cell('lateral', 2)} | {fmt(r['band'], r['band_error'])} | "
                    f"{fmt(r['growth'], r['growth_error'])} | {fmt(r['speed'], r['speed_error'])} | "
                    f"{r['fit_window']} | {r['noise_verdict']} | {CLAIMS.get(r['case'], claim_of(r['case']))} |\n")
    print(f'regime_table: {len(table)} rows into {dest}/regimes-table.md', file=sys.stderr)


if __name__ == '__main__':
    main()
