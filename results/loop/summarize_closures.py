#!/usr/bin/env python3
"""Table of results/loop/closures.sh, standard library only.

usage: summarize_closures.py OUT_DIR DEST_DIR
Reads OUT_DIR/stress-<grid>-<packing>.toml (voidwave fit), OUT_DIR/stability-<grid>-<packing>.json
(voidwave stability --closures) and DEST_DIR/stress-slopes-<grid>.csv; writes
DEST_DIR/closures-table.md: per grid and φ_max choice the packing, P'(φ0) with its fit error,
the Wallis threshold and classification, the local k+ growth and speed at 1, 2, 3 Hz, and the
binned DEM slope P' over the bins 0.42-0.46 (member mean ± scatter) beside it.
"""
import csv
import json
import math
import os
import re
import sys


def toml_value(text, key):
    m = re.search(r'^' + re.escape(key) + r'\s*=\s*(.+?)\s*(#.*)?$', text, re.M)
    return m.group(1).strip().strip('"') if m else None


def slopes(path, lo=0.42, hi=0.46):
    if not os.path.exists(path):
        return []
    with open(path) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith('#')))
    return [(float(r['phi']), float(r['slope']), float(r['slope_error'])) for r in rows
            if lo <= float(r['phi']) <= hi and r['slope'] != 'nan']


def main():
    out, dest = sys.argv[1], sys.argv[2]
    lines = ['| grid | φ_max | source | P′(φ0) fit [Pa] | Wallis [Pa] | class | −Im k+ at 1 / 2 / 3 Hz [1/m] | '
             'c at 1 / 2 / 3 Hz [m/s] | binned DEM P′ at φ = 0.425 … 0.455 [Pa] |', '|' + '---|' * 9]
    for grid in ('seed', 'fine'):
        s = slopes(os.path.join(dest, f'stress-slopes-{grid}.csv'))
        binned = ', '.join(f'{p:.3f}: {v:.1f} ± {e:.1f}' for p, v, e in s) if s else 'n/a'
        for packing in ('measured', 'scene'):
            f = os.path.join(out, f'stress-{grid}-{packing}.toml')
            if not os.path.exists(f):
                continue
            text = open(f).read()
            phi_max = toml_value(text, 'packing_fraction')
            source = re.search(r'\[provenance\].*?^packing_fraction\s*=\s*"([^"]*)"', text, re.S | re.M)
            st = os.path.join(out, f'stability-{grid}-{packing}.json')
            j = json.load(open(st)) if os.path.exists(st) and os.path.getsize(st) else {}
            forcing = j.get('forcing', [])
            growth = ' / '.join(f"{x['spatial_growth_rate']:.1f}" for x in forcing) or 'n/a'
            speed = ' / '.join(f"{x['phase_speed']:.3f}" for x in forcing) or 'n/a'
            pe = toml_value(text, 'pressure_slope_error')
            lines.append(f"| {grid} | {phi_max} | {source.group(1) if source else packing} | "
                         f"{float(j.get('pressure_slope', math.nan)):.2f} ± {float(pe) if pe else math.nan:.2g} | "
                         f"{float(j.get('wallis_threshold', math.nan)):.2f} | {j.get('classification', 'n/a')} | "
                         f"{growth} | {speed} | {binned} |")
    with open(os.path.join(dest, 'closures-table.md'), 'w') as f:
        f.write('\n'.join(lines) + '\n')
    print('\n'.join(lines))


if __name__ == '__main__':
    main()
