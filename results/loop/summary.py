#!/usr/bin/env python3
"""results/loop/summary.json (issue 17), the machine-readable summary scripts read.

usage: summary.py [DIR]   (DIR: results/loop, holding ladder/ladder.json, noise-amplifier-seed.csv
                           and, once the held-out loop has run, held-out.csv)

Keys, SI units (m, Hz, 1/m, m/s):
  linear_amplitude_max: the largest piston amplitude of the linear regime (ladder.py);
  held_out: one entry per held-out (frequency, model, closures) prediction from held-out.csv
    (frequency, model twofluid|local|global, closures stress|response|waveform, growth_dem,
    growth_dem_error, growth_model, speed_dem, speed_dem_error, speed_model, members); an
    empty list while that study has not run;
  noise_amplifier: one entry per frequency of noise_amplifier.py (DEM: pooled still-bed
    segments, jackknife errors over members; linear: WKB k+ on the measured φ(z)).
"""
import csv
import json
import math
import os
import sys


def number(x):
    v = float(x)
    return v if math.isfinite(v) else None  # JSON has no NaN: null


def table(path):
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith('#')))


def main():
    d = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    ladder = json.load(open(os.path.join(d, 'ladder', 'ladder.json')))
    noise = [{'frequency': number(r['frequency']), 'coherence': number(r['coherence']),
              'growth_dem': number(r['growth']), 'growth_dem_error': number(r['growth_error']),
              'growth_linear': number(r['growth_linear']), 'speed_dem': number(r['speed']),
              'speed_dem_error': number(r['speed_error']), 'speed_linear': number(r['speed_linear'])}
             for r in table(os.path.join(d, 'noise-amplifier-seed.csv'))]
    held_out = []
    path = os.path.join(d, 'held-out.csv')
    if os.path.exists(path):
        for r in table(path):
            held_out.append({k: (r[k] if k in ('model', 'closures') else
                                 int(r[k]) if k == 'members' else number(r[k]))
                             for k in ('frequency', 'model', 'closures', 'growth_dem', 'growth_dem_error',
                                       'growth_model', 'speed_dem', 'speed_dem_error', 'speed_model',
                                       'members')})
    out = {'linear_amplitude_max': ladder['linear_amplitude_max'], 'held_out': held_out,
           'noise_amplifier': noise}
    with open(os.path.join(d, 'summary.json'), 'w') as f:
        json.dump(out, f, indent=1)
        f.write('\n')
    print(f'summary: {os.path.join(d, "summary.json")}', file=sys.stderr)


if __name__ == '__main__':
    main()
