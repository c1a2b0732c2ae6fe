#!/usr/bin/env python3
"""Schema-driven property-based stress test of `voidwave stability` (issue 19).

Draws random scenes that the scene schema allows (voidwave_scene_schema_dump prints it),
runs `voidwave stability SCENE --json [--frequencies ...]` on each in a child process and
classifies the outcome:

  pass     exit 0, one JSON object whose numbers are finite (null only where the command
           documents "not defined": wavenumber_at_max_growth, neutral_wavenumber) and that
           holds the invariants below;
  refused  exit 2 with an "error: ..." message and nothing on stdout (bad input, refused
           before any work: a pass too);
  failure  anything else: exit 1 or 3, a signal, a timeout, unparsable JSON, NaN/inf, a
           broken invariant. Each is written as a reproducer scene (the command's extra
           arguments and the outcome in its header comments) to --failures DIR.

Draws. Each key of the drawn sections is set with probability 0.6 (else its default), and
always when it has no default and applies. Each draw has a style: "close" (25 %: a number
is near its default, x 10^U(-0.1, 0.1), with probability 0.85, anywhere in its range 0.1,
at an edge 0.05), "local" (30 %: 0.7 / 0.2 / 0.1, near = x 10^U(-0.5, 0.5)), "wide" (35 %:
0.4 / 0.4 / 0.2) or "corner" (10 %: every drawn number at an edge). "Anywhere" is
log-uniform where the drawing window spans more than two decades; an edge is a closed end,
the last double inside an open end (5e-324 above an open 0), or an end of the window.
Infinite or zero ends are replaced for drawing by the default (or the finite end) times
10^+-6. Strings: one of the choices; booleans: either; lists: 1-3 numbers. Keys that apply
only under a selector are drawn only when it holds. Optional sections: [fluid] in 95 % of
draws, [base] in 80 %; DEM sections are not drawn (`stability` does not read them;
--sections changes the set). With probability 0.2 a --frequencies list of 1-3 values,
log-uniform in [1e-3, 1e3] Hz.

Invariants of a pass: 0 < phi0 < closures.packing_fraction; u0 = U/(1 - phi0) to 1e-9;
classification one of stable, convective, absolute (ill-posed models are refused);
c+ >= c-; and, from the JSON's coefficients of (D) evaluated here independently: the
absolute mode (w0, k0) is a double root (|D|, |dD/dk| < 1e-8 of their terms), no root of
the double-root cubic (Durand-Kerner, when it converges) has a larger Im; absolute iff
Im w0 > 0; the maximum temporal growth is not below a 2001-point scan over k spanning the
drag and viscous scales, equals Im w at its wavenumber, is <= 0 when stable and >= 0
otherwise; each forced k+ is a root of (D) at its frequency.

Usage: stress_stability.py --voidwave BIN --schema-dump BIN [--draws N] [--seed S]
       [--timeout 10] [--failures DIR] [--replay DIR] [--shrink N]
--replay DIR first runs every reproducer in DIR (regressions: they must now pass or be
refused). --shrink N drops the keys of the first N reproducers of each kind of failure
while the same kind of failure stays (smaller reproducers). Exit status 0 if no failure, 1
otherwise. Summary on stdout.
"""

import argparse
import cmath
import collections
import hashlib
import json
import math
import os
import random
import re
import subprocess
import sys
import tempfile
import time

NULL_ALLOWED = {"wavenumber_at_max_growth", "neutral_wavenumber"}
DEFAULT_SECTIONS = ["particles", "fluid", "base", "channel", "twofluid", "closures",
                    "closures.particle_pressure", "closures.particle_viscosity"]
OPTIONAL_PROBABILITY = {"fluid": 0.95, "base": 0.8}


def parse_toml_literal(text):
    """The schema's defaults are TOML literals: numbers, strings, booleans, arrays."""
    text = text.strip()
    if text == "":
        return None
    if text in ("true", "false"):
        return text == "true"
    if text.startswith('"'):
        return text[1:-1]
    if text.startswith("["):
        inner = text[1:-1].strip()
        return [float(x) for x in inner.split(",")] if inner else []
    return float(text) if any(c in text for c in ".eE") else int(text)


class Key:
    def __init__(self, j):
        self.path = j["path"]
        self.section, _, self.name = self.path.rpartition(".")
        self.kind = j["kind"]
        self.default = parse_toml_literal(j["default"])
        self.derived = j["derived"]
        self.lo = -math.inf if j["lo"] is None else j["lo"]
        self.hi = math.inf if j["hi"] is None else j["hi"]
        self.lo_open, self.hi_open = j["lo_open"], j["hi_open"]
        self.choices = j["choices"]
        self.selector = j["only_if"]["selector"]
        self.selector_values = j["only_if"]["values"]

    def window(self):
        """Finite drawing bounds inside the range."""
        ref = self.default if isinstance(self.default, (int, float)) and not isinstance(self.default, bool) \
            and self.default > 0 else None
        if isinstance(self.default, list) and self.default:
            ref = max(self.default) or None
        lo, hi = self.lo, self.hi
        if not math.isfinite(hi):
            hi = (ref if ref else (lo if lo > 0 else 1.0)) * 1e6
        if lo <= 0.0:
            lo_draw = (ref if ref else hi) * 1e-6
            lo_draw = min(lo_draw, hi)
        else:
            lo_draw = lo
        return lo_draw, hi

    def edges(self):
        lo_draw, hi = self.window()
        e = [lo_draw, hi]
        if math.isfinite(self.lo):
            e.append(math.nextafter(self.lo, math.inf) if self.lo_open else self.lo)
        if math.isfinite(self.hi):
            e.append(math.nextafter(self.hi, -math.inf) if self.hi_open else self.hi)
        return [x for x in e if self.contains(x)]

    def contains(self, x):
        if not math.isfinite(x):
            return False
        if (x <= self.lo) if self.lo_open else (x < self.lo):
            return False
        if (x >= self.hi) if self.hi_open else (x > self.hi):
            return False
        return True


# Per draw a style: "close" (most numbers within 10^+-0.1 of their defaults: mostly scenes
# that reach the analysis), "local" (within 10^+-0.5), "wide", or "corner" (every drawn
# number at an edge); for each, the weights of near / range / edge and the near spread.
STYLES = {"close": ((0.85, 0.1, 0.05), 0.1), "local": ((0.7, 0.2, 0.1), 0.5),
          "wide": ((0.4, 0.4, 0.2), 0.5), "corner": ((0.0, 0.0, 1.0), 0.5)}
STYLE_PROBABILITY = {"close": 0.25, "local": 0.3, "wide": 0.35, "corner": 0.1}


def draw_number(rng, key, style, integer=False):
    lo, hi = key.window()
    weights, spread = STYLES[style]
    mode = rng.choices(["near", "range", "edge"], weights)[0]
    ref = key.default if isinstance(key.default, (int, float)) and not isinstance(key.default, bool) else None
    x = None
    if mode == "near" and ref and ref > 0:
        x = ref * 10 ** rng.uniform(-spread, spread)
    elif mode == "edge":
        x = rng.choice(key.edges())
    if x is None or not key.contains(x):
        if lo > 0 and hi / lo > 100:
            x = math.exp(rng.uniform(math.log(lo), math.log(hi)))
        else:
            x = rng.uniform(lo, hi)
    if integer:
        x = int(round(x))
        x = max(x, int(math.ceil(key.lo)) if math.isfinite(key.lo) else x)
        x = min(x, int(math.floor(key.hi)) if math.isfinite(key.hi) else x)
    if not key.contains(x):  # an open end hit by rounding: step inside
        x = math.nextafter(x, (lo + hi) / 2)
    return x


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    raise TypeError(v)


def draw_values(rng, schema, sections, optional_probability=None, adjust_key=None, always=()):
    """The drawing rules of the module docstring: returns (present sections, {path: value}).

    optional_probability: per top-level optional section (default OPTIONAL_PROBABILITY);
    adjust_key(Key) -> Key may narrow a key's drawing range (stress_commands.py's cost
    budget); keys in `always` are drawn whenever they apply."""
    if optional_probability is None:
        optional_probability = OPTIONAL_PROBABILITY
    keys = [Key(k) for k in schema["keys"]]
    if adjust_key is not None:
        keys = [adjust_key(k) for k in keys]
    implicit = {s["path"]: s["implicit"] for s in schema["sections"]}
    present = set()
    for s in sections:
        top = s.split(".")[0]
        if implicit.get(top, True) or rng.random() < optional_probability.get(top, 0.5):
            present.add(s)
    present = {s for s in present if s.split(".")[0] in present}
    style = rng.choices(list(STYLE_PROBABILITY), list(STYLE_PROBABILITY.values()))[0]
    values = {}
    # Selectors (unconditional keys) first, so that conditions can be evaluated.
    for pass_ in (0, 1):
        for k in keys:
            if k.section not in present or (pass_ == 0) != (k.selector == ""):
                continue
            if k.selector:
                chosen = values.get(k.selector, next(kk.default for kk in keys if kk.path == k.selector))
                if chosen not in k.selector_values:
                    continue
            required = (k.default is None and not k.derived) or k.path in always
            if not required and rng.random() >= 0.6:
                continue
            if k.kind == "string":
                values[k.path] = rng.choice(k.choices) if k.choices else "x"
            elif k.kind == "boolean":
                values[k.path] = rng.random() < 0.5
            elif k.kind == "integer":
                values[k.path] = draw_number(rng, k, style, integer=True)
            elif k.kind == "number":
                values[k.path] = float(draw_number(rng, k, style))
            elif k.kind == "number_list":
                values[k.path] = [float(draw_number(rng, k, style)) for _ in range(rng.randint(1, 3))]
    return present, values


def scene_text(sections, present, values):
    """TOML text of drawn values: the present sections in the order of `sections`."""
    by_section = collections.OrderedDict((s, []) for s in sections if s in present)
    for path, v in values.items():
        section, _, name = path.rpartition(".")
        by_section[section].append((name, v))
    lines = []
    for s, entries in by_section.items():
        lines.append("[%s]" % s)
        lines.extend("%s = %s" % (n, toml_value(v)) for n, v in entries)
        lines.append("")
    return "\n".join(lines)


def draw_scene(rng, schema, sections):
    present, values = draw_values(rng, schema, sections)
    text = scene_text(sections, present, values)
    args = []
    if rng.random() < 0.2:
        fs = [10 ** rng.uniform(-3, 3) for _ in range(rng.randint(1, 3))]
        args = ["--frequencies", ",".join(repr(f) for f in fs)]
    return text, args


# --- an independent evaluation of the dispersion relation (D) of PHYSICS.md §6 ----------
# w^2 - 2a w k + b k^2 + i nu k^2 w + (i/tau)(w - c_k k) = 0 from the JSON's coefficients.

def coefficients(j):
    rt = j["rho1"] + j["rho2"]
    u0 = j["interstitial_velocity"]
    return (j["rho2"] * u0 / rt, (j["rho2"] * u0 * u0 - j["pressure_slope"]) / rt, j["nu"], j["tau"],
            j["kinematic_wave_speed"])


def relative_residual(terms):
    scale = sum(abs(t) for t in terms)
    return abs(sum(terms)) / scale if scale > 0 else 0.0


def dispersion_terms(w, k, a, b, nu, tau, ck):
    return [w * w, -2 * a * w * k, b * k * k, 1j * nu * k * k * w, 1j * w / tau, -1j * ck * k / tau]


def dispersion_k_terms(w, k, a, b, nu, tau, ck):  # d(D)/dk
    return [-2 * a * w, 2 * b * k, 2j * nu * k * w, -1j * ck / tau]


def temporal_growth(k, a, b, nu, tau, ck):
    """max Im w(k) over both roots, and a bound on its round-off."""
    c1 = -2 * a * k + 1j * (nu * k * k + 1 / tau)
    c0 = b * k * k - 1j * ck * k / tau
    s = cmath.sqrt(c1 * c1 - 4 * c0)
    if (c1.conjugate() * s).real < 0:
        s = -s
    q = -0.5 * (c1 + s)
    roots = [q, c0 / q] if q != 0 else [0j, 0j]
    return max(r.imag for r in roots), 1e-13 * max(abs(r) for r in roots)


def cubic_roots_durand_kerner(c):
    """Roots of c[0] w^3 + c[1] w^2 + c[2] w + c[3] (Weierstrass/Durand-Kerner iteration)."""
    p = [x / c[0] for x in c]
    R = 1 + max(abs(x) for x in p[1:])
    z = [R * (0.4 + 0.9j) ** n for n in range(3)]
    f = lambda x: ((x + p[1]) * x + p[2]) * x + p[3]
    for _ in range(5000):
        new = []
        for i in range(3):
            den = 1
            for m in range(3):
                if m != i:
                    den *= z[i] - z[m]
            new.append(z[i] - f(z[i]) / den if den != 0 else z[i] + 1e-9 * R)
        done = all(abs(new[i] - z[i]) <= 1e-15 * abs(new[i]) for i in range(3))
        z = new
        if done:
            break
    return z


def check_dispersion(j, problems):
    a, b, nu, tau, ck = coefficients(j)
    cls = j["classification"]
    # Absolute mode: a double root in k of (D), and the one of largest Im w.
    w0 = complex(j["absolute_frequency_re"], j["absolute_frequency_im"])
    k0 = complex(j["absolute_wavenumber_re"], j["absolute_wavenumber_im"])
    for name, terms in (("D", dispersion_terms(w0, k0, a, b, nu, tau, ck)),
                        ("dD/dk", dispersion_k_terms(w0, k0, a, b, nu, tau, ck))):
        r = relative_residual(terms)
        if not r <= 1e-8:
            problems.append("absolute mode (w0 = %r, k0 = %r) is not a double root: |%s| = %.2e relative"
                            % (w0, k0, name, r))
    c3, c2 = -4j * nu, 4 * (a * a - b + nu / tau)
    c1, c0 = 4j * (a * ck - b) / tau, -ck * ck / (tau * tau)
    try:
        roots = cubic_roots_durand_kerner([c3, c2, c1, c0])
        worst = max(relative_residual([c3 * z ** 3, c2 * z * z, c1 * z, c0]) for z in roots)
    except (OverflowError, ZeroDivisionError):  # the reference itself out of range: no verdict
        worst = math.inf
    if worst < 1e-10:  # the reference converged
        top = max(roots, key=lambda z: z.imag)
        if top.imag > w0.imag + 1e-6 * (abs(top) + 1 / tau):
            problems.append("absolute frequency Im w0 = %r, but a double root has Im %r (w = %r)"
                            % (w0.imag, top.imag, top))
    if (cls == "absolute") != (w0.imag > 0):
        problems.append("classification %s with Im w0 = %r" % (cls, w0.imag))
    # Temporal growth: the reported maximum against a scan over k across the drag and the
    # viscous scales.
    speed = max(abs(ck), abs(a), math.sqrt(abs(b)), 1e-300)
    kd, ks = 1 / (speed * tau), 1 / math.sqrt(nu * tau)
    lo, hi = math.log(min(kd, ks)) - 4 * math.log(10), math.log(max(kd, ks)) + 4 * math.log(10)
    best, best_k, noise = -math.inf, None, 0.0
    for i in range(2001):
        k = math.exp(lo + (hi - lo) * i / 2000)
        g, e = temporal_growth(k, a, b, nu, tau, ck)
        if g > best:
            best, best_k, noise = g, k, e
    rate = j["max_temporal_growth_rate"]
    if best > rate + 1e-6 * abs(best) + noise + 1e-12 / tau:
        problems.append("max_temporal_growth_rate = %r, but Im w(k = %.4g) = %r" % (rate, best_k, best))
    if cls == "stable" and rate > 1e-9 / tau:
        problems.append("stable, but max_temporal_growth_rate = %r" % rate)
    if cls != "stable" and rate < 0:
        problems.append("%s, but max_temporal_growth_rate = %r" % (cls, rate))
    kmax = j["wavenumber_at_max_growth"]
    if kmax is not None and kmax > 0:
        g, e = temporal_growth(kmax, a, b, nu, tau, ck)
        if abs(g - rate) > 1e-6 * abs(rate) + e + 1e-12 / tau:
            problems.append("Im w at wavenumber_at_max_growth = %r is %r, not %r" % (kmax, g, rate))
    # Forced spatial branch: a root of (D) at the real forcing frequency.
    for f in j["forcing"]:
        w = 2 * math.pi * f["frequency"]
        k = complex(f["wavenumber"], f["wavenumber_im"])
        r = relative_residual(dispersion_terms(w, k, a, b, nu, tau, ck))
        if not r <= 1e-8:
            problems.append("forcing at %r Hz: k+ = %r is not a root of (D): %.2e relative" % (f["frequency"], k, r))


def check_json(j):
    """Returns a list of problems (empty: pass)."""
    problems = []

    def walk(x, where):
        if isinstance(x, dict):
            for k, v in x.items():
                if where == "" and k == "scene":
                    continue
                walk(v, where + "." + k if where else k)
        elif isinstance(x, list):
            for i, v in enumerate(x):
                walk(v, "%s[%d]" % (where, i))
        elif x is None:
            if where.split(".")[-1] not in NULL_ALLOWED:
                problems.append("%s is null (NaN or inf)" % where)
        elif isinstance(x, float) and not math.isfinite(x):
            problems.append("%s = %r" % (where, x))

    walk(j, "")
    try:
        phi0 = j["phi0"]
        packing = j["scene"]["closures"]["packing_fraction"]
        U = j["scene"]["fluid"]["superficial_velocity"]
        if not (0.0 < phi0 < packing):
            problems.append("phi0 = %r outside (0, packing_fraction = %r)" % (phi0, packing))
        u0 = j["interstitial_velocity"]
        if abs(u0 - U / (1.0 - phi0)) > 1e-9 * abs(u0):
            problems.append("interstitial_velocity %r != U/(1-phi0) = %r" % (u0, U / (1.0 - phi0)))
        if j["classification"] not in ("stable", "convective", "absolute"):
            problems.append("classification %r" % j["classification"])
        if not (j["dynamic_wave_speed_plus"] >= j["dynamic_wave_speed_minus"]):
            problems.append("c+ = %r < c- = %r" % (j["dynamic_wave_speed_plus"], j["dynamic_wave_speed_minus"]))
        if not problems:
            check_dispersion(j, problems)
    except (KeyError, TypeError, ValueError, ZeroDivisionError, OverflowError) as e:
        if not problems:
            problems.append("JSON check failed: %s: %s" % (type(e).__name__, e))
    return problems


def run_one(voidwave, scene_path, args, timeout):
    start = time.monotonic()
    try:
        p = subprocess.run([voidwave, "stability", scene_path, "--json"] + args, capture_output=True,
                           text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return "failure", "timeout after %g s" % timeout, time.monotonic() - start
    seconds = time.monotonic() - start
    lines = p.stderr.strip().splitlines()
    err_lines = [l for l in lines if l.startswith(("error:", "numerical error:"))]
    message = err_lines[-1] if err_lines else (lines[-1] if lines else "")
    if p.returncode == 0:
        try:
            j = json.loads(p.stdout)
        except ValueError as e:
            return "failure", "exit 0 but stdout is not JSON (%s)" % e, seconds
        problems = check_json(j)
        if problems:
            return "failure", "exit 0 but " + "; ".join(problems), seconds
        return "pass", j["classification"], seconds
    if p.returncode == 2 and p.stdout.strip() == "" and message.startswith("error: "):
        return "refused", message, seconds
    what = "signal %d" % -p.returncode if p.returncode < 0 else "exit %d" % p.returncode
    return "failure", "%s: %s" % (what, message), seconds


def refusal_kind(message):
    """A refusal message without its numbers and source, to count refusals by rule."""
    m = re.sub(r"^error: (<[^>]*>|[^:]*\.toml(:\d+)?|--set [^:]*): ", "error: ", message)
    m = re.sub(r"[-+]?\d[\d.]*(e[-+]?\d+)?", "#", m)
    return m[:110]


def failure_kind(detail):
    return re.sub(r"[-+]?\d[\d.]*(e[-+]?\d+)?", "#", detail)[:70]


def shrink(voidwave, scene, args, detail, timeout, work):
    """Drops keys (then empty sections) one at a time while the same kind of failure stays."""
    kind = failure_kind(detail)
    lines = scene.splitlines()
    timeout = min(timeout, 3.0)  # a stall is a stall: shrinking a timeout needs no 10 s a try

    def fails(candidate):
        path = os.path.join(work, "shrink.toml")
        with open(path, "w") as f:
            f.write("\n".join(candidate) + "\n")
        outcome, d, _ = run_one(voidwave, path, args, timeout)
        os.remove(path)
        return outcome == "failure" and failure_kind(d) == kind, d

    i = 0
    while i < len(lines):
        if lines[i].startswith("[") or not lines[i].strip():
            i += 1
            continue
        ok, d = fails(lines[:i] + lines[i + 1:])
        if ok:
            lines, detail = lines[:i] + lines[i + 1:], d
        else:
            i += 1
    for s in [l for l in lines if l.startswith("[")]:
        j = lines.index(s)
        if j + 1 >= len(lines) or lines[j + 1].startswith("[") or not lines[j + 1].strip():
            ok, d = fails(lines[:j] + lines[j + 1:])
            if ok:
                lines, detail = lines[:j] + lines[j + 1:], d
    return "\n".join(lines) + "\n", detail


def save_failure(directory, scene, args, outcome):
    os.makedirs(directory, exist_ok=True)
    h = hashlib.sha1((scene + "\0" + " ".join(args)).encode()).hexdigest()[:12]
    path = os.path.join(directory, "stability-%s.toml" % h)
    with open(path, "w") as f:
        f.write("# stress_stability.py reproducer: voidwave stability THIS_FILE --json%s\n"
                % ("".join(" " + a for a in args)))
        f.write("# args: %s\n" % json.dumps(args))
        for line in outcome.splitlines() or [""]:
            f.write("# outcome: %s\n" % line[:2000])
        f.write(scene)
    return path


def reproducer_files(directory):
    """(name, path) of the reproducers (*.toml) in `directory`, sorted; none if it is absent."""
    if not directory or not os.path.isdir(directory):
        return []
    return [(n, os.path.join(directory, n)) for n in sorted(os.listdir(directory)) if n.endswith(".toml")]


def reproducer_args(path):
    with open(path) as f:
        for line in f:
            if line.startswith("# args: "):
                return json.loads(line[len("# args: "):])
    return []


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--voidwave", required=True)
    ap.add_argument("--schema-dump", required=True)
    ap.add_argument("--draws", type=int, default=300)
    ap.add_argument("--seed", type=int, default=19)
    ap.add_argument("--timeout", type=float, default=10.0)
    ap.add_argument("--failures", default=None, help="directory for reproducers (default: a temporary one)")
    ap.add_argument("--replay", default=None, help="directory of reproducers to run first")
    ap.add_argument("--sections", default=",".join(DEFAULT_SECTIONS))
    ap.add_argument("--show-refusals", type=int, default=12)
    ap.add_argument("--shrink", type=int, default=0,
                    help="shrink the first N reproducers of each kind of failure (drop keys while it still fails)")
    a = ap.parse_args()

    schema = json.loads(subprocess.run([a.schema_dump], capture_output=True, text=True, check=True).stdout)
    sections = a.sections.split(",")
    failures_dir = a.failures or os.path.join(tempfile.gettempdir(), "voidwave_stress_failures_%d" % os.getpid())
    work = tempfile.mkdtemp(prefix="voidwave_stress_scenes_")
    start = time.monotonic()
    failures = []

    replayed = 0
    for name, path in reproducer_files(a.replay):
        outcome, detail, _ = run_one(a.voidwave, path, reproducer_args(path), a.timeout)
        replayed += 1
        if outcome == "failure":
            failures.append(("replay " + name, detail, path))

    rng = random.Random(a.seed)
    counts = collections.Counter()
    classes = collections.Counter()
    refusals = collections.Counter()
    kinds = collections.Counter()
    slowest = (0.0, None)
    for n in range(a.draws):
        scene, args = draw_scene(rng, schema, sections)
        path = os.path.join(work, "draw-%05d.toml" % n)
        with open(path, "w") as f:
            f.write(scene)
        outcome, detail, seconds = run_one(a.voidwave, path, args, a.timeout)
        counts[outcome] += 1
        if seconds > slowest[0]:
            slowest = (seconds, n)
        if outcome == "pass":
            classes[detail] += 1
        elif outcome == "refused":
            refusals[refusal_kind(detail)] += 1
        else:
            kind = failure_kind(detail)
            kinds[kind] += 1
            if a.shrink and kinds[kind] <= a.shrink:
                scene, detail = shrink(a.voidwave, scene, args, detail, a.timeout, work)
            saved = save_failure(failures_dir, scene, args, detail)
            failures.append(("draw %d" % n, detail, saved))
        os.remove(path)
    os.rmdir(work)

    elapsed = time.monotonic() - start
    print("stress_stability: seed %d, %d draws in %.1f s (%.1f ms a draw, slowest %.2f s: draw %s)"
          % (a.seed, a.draws, elapsed, 1e3 * elapsed / max(1, a.draws + replayed), slowest[0], slowest[1]))
    print("  pass %d (%s), refused %d, failure %d; %d reproducers replayed"
          % (counts["pass"], ", ".join("%s %d" % kv for kv in sorted(classes.items())), counts["refused"],
             counts["failure"], replayed))
    print_kinds(refusals, kinds, a.show_refusals)
    print_failures(failures)
    return 1 if failures else 0


def print_kinds(refusals, kinds, show):
    """The summary's refusals by rule and failures by kind (Counters), most common first."""
    if refusals:
        print("  refusals by rule (most common first):")
        for kind, c in refusals.most_common(show):
            print("    %5d  %s" % (c, kind))
    if kinds:
        print("  failures by kind:")
        for kind, c in kinds.most_common():
            print("    %5d  %s" % (c, kind))


def print_failures(failures):
    for where, detail, saved in failures:
        print("FAILURE %s: %s\n  reproducer: %s" % (where, detail[:600], saved))


if __name__ == "__main__":
    sys.exit(main())
