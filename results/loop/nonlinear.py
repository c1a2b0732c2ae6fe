#!/usr/bin/env python3
"""Tables of nonlinear.gp (issue 17 part 4), standard library only.

usage: nonlinear.py DEST NAME=PATH ...
  PATH a CSV with height, amplitude, phase (and amplitude_error) columns: an ensemble profile
  or a `voidwave stability global` forced-<f>Hz.csv (its base_solid_fraction as the mean)
  (`voidwave analyze m1 m2 ... --ensemble-out`, ensemble_harmonic_vs_height.csv) or one run's
  analysis/harmonic_vs_height.csv (twofluid): written as DEST/nonlinear-NAME.csv with the phase
  unwrapped upwards from the lowest height;
  NAME=still-noise:CASE_DIR: the mean over CASE_DIR/m*/analysis/harmonic_vs_height.csv of the
  noise_amplitude column (the still bed's 2 Hz block rms scaled to the forced record, from
  `analyze --noise`: one member's noise) and that over the square root of the member count
  (the noise of the members' complex mean).
Columns written: height, mean_solid_fraction, amplitude, phase, amplitude_error, members, phase_unwrapped.
"""
import csv
import glob
import math
import os
import sys


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith('#')))


def main():
    dest = sys.argv[1]
    for arg in sys.argv[2:]:
        name, path = arg.split('=', 1)
        out = os.path.join(dest, f'nonlinear-{name}.csv')
        if path.startswith('still-noise:'):
            case = path.split(':', 1)[1]
            tables = [rows(p) for p in sorted(glob.glob(os.path.join(case, 'm*', 'analysis', 'harmonic_vs_height.csv')))]
            with open(out, 'w') as f:
                f.write(f'# results/loop/nonlinear.py: mean noise_amplitude of {len(tables)} member(s) of {case}\n')
                f.write('height,noise_amplitude,ensemble_noise_amplitude\n')
                for i, r in enumerate(tables[0]):
                    v = [float(t[i]['noise_amplitude']) for t in tables]
                    v = [x for x in v if math.isfinite(x)]
                    n = sum(v) / len(v) if v else float('nan')
                    f.write(f"{r['height']},{n:.6g},{n / math.sqrt(len(tables)):.6g}\n")
            continue
        table = rows(path)
        with open(out, 'w') as f:
            f.write(f'# results/loop/nonlinear.py: from {path}\n')
            f.write('height,mean_solid_fraction,amplitude,phase,amplitude_error,members,phase_unwrapped\n')
            acc, last = 0.0, None
            for r in table:
                p = float(r['phase'])
                if last is not None:
                    d = p - last
                    acc += d - 2 * math.pi * round(d / (2 * math.pi))
                else:
                    acc = p
                last = p
                f.write(f"{r['height']},{r.get('mean_solid_fraction', r.get('base_solid_fraction', 'nan'))},{r['amplitude']},{p},"
                        f"{r.get('amplitude_error', 'nan')},{r.get('members', 1)},{acc:.6g}\n")


if __name__ == '__main__':
    main()
