#!/usr/bin/env python3
"""The held-out table of issue 17 part 3 (held_out.sh), standard library only.

usage: held_out.py OUT_CSV DEM_CASE PRED_DIR FREQUENCY
  DEM_CASE   the held-out ensemble's case directory (results/seed/ensemble.sh): its
             ensemble.json (`voidwave analyze m1 m2 ... --ensemble-out`: growth and phase
             speed with member-scatter errors) and m*/analysis.json (each member's fit range);
  PRED_DIR   the predictions of held_out.sh, per closures C in stress, response, waveform:
             tf-C.json (`voidwave analyze` of the twofluid run, analysed as the DEM is),
             local-C.json (`voidwave stability --json`: k+ of the uniform bed) and
             global-C/forced-<f>Hz.csv (`voidwave stability global`: the forced response of
             the finite bed), whose growth and speed are least-squares slopes of ln|x| and
             of the unwrapped phase over the DEM members' median fit range.
Writes OUT_CSV: frequency, model, closures, growth_dem, growth_dem_error, growth_model,
speed_dem, speed_dem_error, speed_model, members (the keys of summary.json's held_out), and
the goal's verdicts: growth within max(20 %, 2 DEM errors), speed within max(10 %, 2 DEM
errors), and whether the DEM's own growth error is <= max(15 %, 1 1/m).
"""
import csv
import glob
import json
import math
import os
import statistics
import sys


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith('#')))


def slopes(z, amplitude, phase):
    """Unweighted least-squares slopes of ln|x| and of the phase unwrapped upwards."""
    unwrapped, last = [], None
    for p in phase:
        if last is not None:
            while p - last > math.pi:
                p -= 2 * math.pi
            while p - last < -math.pi:
                p += 2 * math.pi
        unwrapped.append(p)
        last = p
    def slope(y):
        zm, ym = statistics.fmean(z), statistics.fmean(y)
        return sum((a - zm) * (b - ym) for a, b in zip(z, y)) / sum((a - zm) ** 2 for a in z)
    return slope([math.log(a) for a in amplitude]), slope(unwrapped)


def main():
    out_csv, case, pred, f = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
    ens = json.load(open(os.path.join(case, 'ensemble.json')))
    ranges = [json.load(open(p))['spatial_wave']['fit_range']
              for p in sorted(glob.glob(os.path.join(case, 'm*', 'analysis.json')))]
    lo = statistics.median(r[0] for r in ranges)
    hi = statistics.median(r[1] for r in ranges)
    g_dem, e_g = ens['spatial_growth_rate'], ens['spatial_growth_rate_error']
    c_dem, e_c = ens['phase_speed'], ens['phase_speed_error']
    members = ens['member_count']
    omega = 2 * math.pi * f
    table = []
    for closures in ('stress', 'response', 'waveform'):
        preds = {}
        tf = os.path.join(pred, f'tf-{closures}.json')
        if os.path.exists(tf):
            w = json.load(open(tf))['spatial_wave']
            preds['twofluid'] = (w['spatial_growth_rate'], w['phase_speed'])
        local = os.path.join(pred, f'local-{closures}.json')
        if os.path.exists(local):
            for k in json.load(open(local))['forcing']:
                if abs(k['frequency'] - f) < 1e-9:
                    preds['local'] = (k['spatial_growth_rate'], k['phase_speed'])
        g = glob.glob(os.path.join(pred, f'global-{closures}', f'forced-{f:g}Hz.csv'))
        if g:
            r = [x for x in rows(g[0]) if lo <= float(x['height']) <= hi]
            growth, dphase = slopes([float(x['height']) for x in r], [float(x['amplitude']) for x in r],
                                    [float(x['phase']) for x in r])
            preds['global'] = (growth, omega / dphase if dphase != 0 else float('nan'))
        for model in ('twofluid', 'local', 'global'):
            if model not in preds:
                continue
            gm, cm = preds[model]
            table.append({
                'frequency': f, 'model': model, 'closures': closures,
                'growth_dem': g_dem, 'growth_dem_error': e_g, 'growth_model': gm,
                'speed_dem': c_dem, 'speed_dem_error': e_c, 'speed_model': cm, 'members': members,
                'growth_within_goal': abs(gm - g_dem) <= max(0.2 * abs(g_dem), 2 * e_g),
                'speed_within_goal': abs(cm - c_dem) <= max(0.1 * abs(c_dem), 2 * e_c),
                'dem_growth_resolved': e_g <= max(0.15 * abs(g_dem), 1.0),
                'fit_range_lo': lo, 'fit_range_hi': hi})
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    case, pred = (os.path.relpath(os.path.abspath(p), root) for p in (case, pred))
    with open(out_csv, 'w', newline='') as fo:
        fo.write(f'# results/loop/held_out.py: held-out f = {f:g} Hz, DEM {case} ({members} members, '
                 f'member-scatter errors), predictions from {pred}; global slopes over {lo:.3f}-{hi:.3f} m\n')
        w = csv.DictWriter(fo, fieldnames=list(table[0].keys()) if table else ['frequency'])
        w.writeheader()
        for r in table:
            w.writerow({k: (f'{v:.6g}' if isinstance(v, float) else v) for k, v in r.items()})
    print(f'held_out: {len(table)} predictions -> {out_csv}', file=sys.stderr)


if __name__ == '__main__':
    main()
