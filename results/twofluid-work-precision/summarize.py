#!/usr/bin/python3
"""Table of the fastest run reaching each error target (relative L2 of phi at t = 10 s),
per method, and voidwave's speed-up over the scipy anchor at equal error.
usage: summarize.py voidwave.csv scipy.csv"""
import csv
import sys


def load(path, method_cols, err_col, wall_col):
    with open(path) as fh:
        rows = [r for r in csv.DictReader(fh) if r.get(err_col)]
    return [dict(method=' '.join(r[c] for c in method_cols), N=r[method_cols[-1] if False else 'cells' if 'cells' in r else 'N'],
                 rtol=r['rtol'], err=float(r[err_col]), wall=float(r[wall_col])) for r in rows]


vw = load(sys.argv[1], ['method', 'scheme'], 'err_t10', 'wall_s')
sp = load(sys.argv[2], ['method', 'flux'], 'err10', 'wall_median')
for r in sp:
    r['method'] = 'scipy ' + r['method']
rows = vw + sp
methods = sorted({r['method'] for r in rows}, key=lambda m: (m.startswith('scipy'), m))
print('| method | target (rel. L2 of phi, t = 10 s) | fastest run: wall s (median) | error | cells | rtol |')
print('|---|---|---|---|---|---|')
best = {}
for m in methods:
    for target in (1e-3, 1e-4):
        ok = [r for r in rows if r['method'] == m and r['err'] <= target]
        if ok:
            b = min(ok, key=lambda r: r['wall'])
            best[(m, target)] = b['wall']
            print(f"| {m} | {target:g} | {b['wall']:.3g} | {b['err']:.2e} | {b['N']} | {b['rtol']} |")
        else:
            c = min((r for r in rows if r['method'] == m), key=lambda r: r['err'])
            print(f"| {m} | {target:g} | not reached (best {c['err']:.2e} in {c['wall']:.3g} s) | | {c['N']} | {c['rtol']} |")
print()
print('| target | scipy BDF (fastest) s | voidwave fastest s (method) | speed-up |')
print('|---|---|---|---|')
for target in (1e-3, 1e-4):
    s = [v for (m, t), v in best.items() if t == target and m.startswith('scipy')]
    v = [(w, m) for (m, t), w in best.items() if t == target and not m.startswith('scipy')]
    if s and v:
        w, m = min(v)
        print(f'| {target:g} | {min(s):.3g} | {w:.3g} ({m}) | {min(s) / w:.0f}x |')
    else:
        print(f'| {target:g} | {min(s) if s else "not reached"} | {min(v)[0] if v else "not reached"} | n/a |')
