#!/usr/bin/env python3
"""The amplitude ladder (issue 17, PHYSICS.md §6 "Linear regime"), standard library only.

usage: ladder.py SEED_GRID_DIR DEST_DIR

SEED_GRID_DIR/<case>/m<k>/ are the members of results/loop/ladder.sh (results/seed/ensemble.sh
on the seed grid): u030-vibrated (A = 1.5 mm) and u030-vibrated-a<A>mm, each analysed by
`voidwave analyze --noise` (analysis.json, analysis/harmonic_vs_height.csv). The amplitude of
each case is read from its members' scene.toml (base.amplitude).

Per case, over its members:
  - the forcing harmonic X(z) of φ (2 mm slabs): the complex mean over the members; its
    modulus |X̄| and the error s/√n of the members' projections on the mean phase
    (member scatter, §6 "Statistics"); the response per unit amplitude |X̄|/A at every
    slab (ladder-profiles.csv) and at RESPONSE_HEIGHTS (ladder.csv);
  - the still bed's noise level at those heights (the noise_amplitude column: rms of the
    still member's block harmonic at the forcing frequency), members' mean;
  - the spatial growth −Im k and phase speed of `analyze`'s weighted fit above the near field,
    and the band speed: members' mean ± s/√n, with the noise verdicts;
  - the piston-frame flux swing U ± 2πfA.
The linear regime: from the smallest amplitude up, a case is linear while at every one of
CRITERION_HEIGHTS (1.1, 2.1, 3.1 cm) where both it and a smaller amplitude's case are above
twice the noise level its |X̄|/A agrees with that case's within two combined errors (every
smaller amplitude, not only the smallest, whose response is the least resolved), and at
least one height was compared. Growth and speed are compared the same way where the
noise verdicts of both cases are "above noise" (otherwise they cannot show a dependence on A). linear_amplitude_max is the largest
amplitude of that unbroken run (ladder.json, with every comparison).
"""
import cmath
import csv
import glob
import json
import math
import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'seed'))
from regime_table import ensemble as mean_error, scene_number  # noqa: E402  (members' mean, s/sqrt(n), n)

RESPONSE_HEIGHTS = [0.005, 0.011, 0.021, 0.031]  # m: slab centres (2 mm slabs) near the piston
# The linearity test leaves out 0.005 m: within 3 A + d of the mean piston the slab holds the
# piston's own bead layer, whose displacement, not the suspension's response, makes X there.
CRITERION_HEIGHTS = [0.011, 0.021, 0.031]


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith('#')))


def case_summary(members):
    scene = open(os.path.join(members[0], 'scene.toml')).read()
    amplitude = scene_number(scene, 'base', 'amplitude')
    frequency = scene_number(scene, 'base', 'frequency')
    velocity = scene_number(scene, 'fluid', 'superficial_velocity')
    profiles = [{float(r['height']): r for r in rows(os.path.join(d, 'analysis', 'harmonic_vs_height.csv'))}
                for d in members]
    heights = sorted(set.intersection(*(set(p) for p in profiles)))
    profile = []
    for z in heights:
        xs = [float(p[z]['amplitude']) * cmath.exp(1j * float(p[z]['phase'])) for p in profiles]
        mean = sum(xs) / len(xs)
        unit = cmath.exp(-1j * cmath.phase(mean)) if abs(mean) > 0 else 1
        _, error, _ = mean_error([(x * unit).real for x in xs])
        noise = [float(p[z]['noise_amplitude']) for p in profiles]
        noise_mean, _, _ = mean_error(noise)
        profile.append({'height': z, 'mean_solid_fraction': sum(float(p[z]['mean_solid_fraction'])
                                                                for p in profiles) / len(profiles),
                        'response': abs(mean), 'response_error': error, 'noise': noise_mean})
    out = {'amplitude': amplitude, 'frequency': frequency, 'members': len(members),
           'flux_min': velocity - 2 * math.pi * frequency * amplitude,
           'flux_max': velocity + 2 * math.pi * frequency * amplitude, 'profile': profile}
    analyses = [json.load(open(os.path.join(d, 'analysis.json'))) for d in members]
    for key, name in (('spatial_growth_rate', 'growth'), ('phase_speed', 'speed'), ('band_speed', 'band_speed')):
        out[name], out[name + '_error'], out[name + '_members'] = mean_error(
            [a.get('spatial_wave', {}).get(key) for a in analyses])
    out['verdicts'] = sorted({str(a.get('noise', {}).get('verdict', '')) for a in analyses})
    out['above_noise'] = 'above noise' in out['verdicts']
    return out


def at(profile, z):
    return min(profile, key=lambda p: abs(p['height'] - z))


def agree(a, ea, b, eb):
    return abs(a - b) <= 2 * math.hypot(ea, eb)


def linear_range(cases):
    """linear_amplitude_max and every comparison made (see the module's docstring)."""
    checks, amax, broken = [], cases[0]['amplitude'], False
    for i, c in enumerate(cases[1:], start=1):
        ok_case, compared = True, 0
        for ref in cases[:i]:
            for z in CRITERION_HEIGHTS:
                p, q = at(c['profile'], z), at(ref['profile'], z)
                if not (p['response'] > 2 * p['noise'] and q['response'] > 2 * q['noise']):
                    continue  # one of them at the noise: not compared
                ra, ea = p['response'] / c['amplitude'], p['response_error'] / c['amplitude']
                rb, eb = q['response'] / ref['amplitude'], q['response_error'] / ref['amplitude']
                ok = agree(ra, ea, rb, eb)
                checks.append({'amplitude': c['amplitude'], 'against': ref['amplitude'],
                               'quantity': f'response per amplitude at {p["height"]} m', 'value': ra, 'error': ea,
                               'reference': rb, 'reference_error': eb, 'agrees': ok})
                ok_case &= ok
                compared += 1
            for name in ('growth', 'speed'):
                if not (c['above_noise'] and ref['above_noise']):
                    continue  # a noise verdict is not "above noise": growth and speed not compared
                ok = agree(c[name], c[name + '_error'], ref[name], ref[name + '_error'])
                checks.append({'amplitude': c['amplitude'], 'against': ref['amplitude'], 'quantity': name,
                               'value': c[name], 'error': c[name + '_error'], 'reference': ref[name],
                               'reference_error': ref[name + '_error'], 'agrees': ok})
                ok_case &= ok
        ok_case &= compared > 0  # nothing comparable above noise: linearity not shown
        if not broken and ok_case:
            amax = c['amplitude']
        else:
            broken = True
    return amax, checks


def main():
    src, dest = sys.argv[1], sys.argv[2]
    cases = []
    for case in sorted(os.listdir(src)):
        if not re.fullmatch(r'u030-vibrated(-a[0-9.]+mm)?', case):
            continue
        members = sorted(d for d in glob.glob(os.path.join(src, case, 'm*'))
                         if os.path.isdir(d) and os.path.exists(os.path.join(d, 'analysis.json'))
                         and os.path.getsize(os.path.join(d, 'analysis.json')) > 0)
        if members:
            cases.append(case_summary(members))
    cases.sort(key=lambda c: c['amplitude'])
    if len(cases) < 2:
        raise SystemExit(f'ladder: fewer than two amplitudes analysed under {src}')
    amax, checks = linear_range(cases)
    with open(os.path.join(dest, 'ladder.csv'), 'w') as f:
        f.write('# results/loop/ladder.py: amplitude ladder, seed grid, U = 0.030 m/s, f = 2 Hz; members mean and '
                'scatter/sqrt(n); response = |complex member mean of the 2 Hz harmonic of phi| per unit piston '
                'amplitude [1/m] at the slab heights [m]; noise = still bed block harmonic rms [-]; growth -Im k '
                '[1/m], speeds [m/s], flux = U -+ 2 pi f A [m/s]\n')
        head = ['amplitude', 'members', 'flux_min', 'flux_max']
        for z in RESPONSE_HEIGHTS:
            head += [f'response_{z}', f'response_{z}_error', f'noise_{z}']
        head += ['growth', 'growth_error', 'speed', 'speed_error', 'band_speed', 'band_speed_error', 'verdicts']
        f.write(','.join(head) + '\n')
        for c in cases:
            v = [c['amplitude'], c['members'], c['flux_min'], c['flux_max']]
            for z in RESPONSE_HEIGHTS:
                p = at(c['profile'], z)
                v += [p['response'] / c['amplitude'], p['response_error'] / c['amplitude'], p['noise']]
            v += [c['growth'], c['growth_error'], c['speed'], c['speed_error'], c['band_speed'],
                  c['band_speed_error'], '; '.join(c['verdicts'])]
            f.write(','.join(f'{x:.6g}' if isinstance(x, float) else str(x) for x in v) + '\n')
    with open(os.path.join(dest, 'ladder-profiles.csv'), 'w') as f:
        f.write('# results/loop/ladder.py: |X|/A [1/m] of the 2 Hz harmonic against height [m], per amplitude '
                '(gnuplot: one block per amplitude, blank lines between); member scatter errors; noise/A\n')
        f.write('amplitude,height,mean_solid_fraction,response_per_amplitude,error,noise_per_amplitude\n')
        for c in cases:
            for p in c['profile']:
                if p['height'] > 0.16:
                    break
                a = c['amplitude']
                f.write(f"{a},{p['height']:.4f},{p['mean_solid_fraction']:.5f},{p['response'] / a:.6g},"
                        f"{p['response_error'] / a:.4g},{p['noise'] / a:.4g}\n")
            f.write('\n\n')
    with open(os.path.join(dest, 'ladder.json'), 'w') as f:
        json.dump({'linear_amplitude_max': amax, 'reference_amplitude': cases[0]['amplitude'],
                   'criterion': __doc__.split('The linear regime: ')[1].split('\n\n')[0].replace('\n', ' '),
                   'checks': checks,
                   'cases': [{k: v for k, v in c.items() if k != 'profile'} for c in cases]}, f, indent=1)
    print(f'ladder: {len(cases)} amplitudes, linear up to {amax * 1e3:g} mm; {dest}/ladder.csv', file=sys.stderr)


if __name__ == '__main__':
    main()
