#!/usr/bin/env python3
"""Schema-driven property-based stress test of the other voidwave commands (issue 19).

stress_stability.py's drawing machinery (imported, its rules unchanged) applied to
`voidwave twofluid`, `stability map`, `stability global`, `dem` (dry), `dem` with [fluid]
("cfd-dem"), and CLI-option draws of `analyze` and `fit` over small generated runs. Each draw
runs in a child process (its own session, in a fresh working directory holding only its
inputs) and is classified:

  pass     exit 0 and valid outputs (below);
  refused  exit 2, an "error: ..." message, nothing on stdout, and nothing written: the
           working directory unchanged but for empty directories (the output directory not
           created or left empty), no input modified;
  slow     (twofluid) past its time bound but not hung: on SIGTERM at the bound it stops
           within 5 s with exit 4, having written a restartable checkpoint (or, in the
           start-up, nothing); counted apart, not a failure;
  failure  anything else: a signal, exit 1, 3, 4 (but for slow) or any other code, a
           refusal that wrote files, a time bound passed (--timeout-scale x 60 s twofluid,
           global, analyze; 90 s fit; 120 s dem, cfd-dem; 20 s map), memory past --memory-gib
           (default 4 GiB: the child's address space is limited to it, and its maximum RSS,
           os.wait4, must stay below), NaN/inf in any output CSV, JSON, TOML, VTK or LAMMPS
           data file (null/NaN only where the command documents "not defined", listed in
           NULLABLE and allowed_nan below), or a broken invariant (below). Each is written as
           a reproducer (--failures DIR) with `# command:`, `# args:` and `# replay:` header
           lines; --shrink N drops scene keys and options of the first N of each kind (runs
           under 5 s, not timeouts) while the same kind of failure stays.

Valid outputs, every command: every CSV written parses (commented header, a column line,
rows of as many numbers), every number finite; summary.json / the --json stdout is a JSON
object of finite numbers; TOML outputs (scene.toml, closures.toml) parse and are finite;
inputs (scene, run directories) unmodified. Per command:
  twofluid  status "done", time_reached = end_time, outputs = end_time/output_interval + 1,
            fields.csv rows = outputs x cells and probes.csv = outputs x probes, every phi in
            [0, closures.packing_fraction] (1e-9), particle_volume_drift <= 1e-8 (the bound
            twofluid/run.hpp states); NaN only at heights below the piston's top position
            (run.hpp: "NaN below the piston");
  map       points = Nx Ny = map.csv rows = sum of the JSON counts, which match the CSV's
            classifications (0-4); x, y inside their LO:HI; NaN only as map.cpp defines
            ("NaN: not defined there": everything but x, y at class 4; wavenumber, growth,
            phase speed and the absolute growth at class 3; the absolute growth at class 0;
            the forced columns without a forcing frequency); phi in (0, phi_max) at classes
            0-3; absolute growth > 0 at class 2, <= 0 at class 1;
  global    forced CSVs finite, base phi in [0, phi_max], modes ordered least stable first;
  dem       status "done", particles = particles.count, every snapshot position (.vtp Points,
            settled.data) finite and inside the channel (|x - clamp(x, 0, width)| <= d,
            z <= container_height + d); with [fluid] the drag on the particles equals the
            reaction on the fluid (1e-6 relative); NaN particle_velocity only in empty slabs
            (solid_fraction 0: coarse_grain.cpp); "fluid": null in a dry run;
  analyze   every CSV under analysis/ (and the ensemble directory) and summary.json finite
            (NaN noise_amplitude only where above_noise = -1, "unknown"; block_amplitude_error
            only with valid_blocks < 2, coherence with valid_blocks 0 or amplitude 0; a phase
            bin's mean only with samples (velocity_samples) 0, its spread with < 2; a probe's
            particle_velocity_psd only NaN throughout (an undefined velocity sample); an
            ensemble's amplitude_error only with members 1; null only in the
            fields analysis.cpp writes through finite_or_null and the "no signal" peak
            frequencies);
  fit       the closures file exists, parses and its numbers are finite.

Draws ("short runs"). Scenes: ss.draw_values over the schema printed by --schema-dump (the
sections each command reads; optional [dem] 97 % for dem, [fluid] always for cfd-dem), but
the keys that set a run's cost are drawn inside a budget window and always written (and
shrinking keeps them). Half the twofluid, global, dem and cfd-dem draws are "viable": the
suspension (d, densities, viscosity, U) redrawn within 10^+-0.1 of its defaults, packing
fraction in [0.6, 0.7], derived keys (Richardson-Zaki exponent, twofluid.length, t_c, dt,
CFD cell sizes) left derived, no central scheme on a piston bed: without it ~95 % of the draws
stop at the same few refusals (beads lighter than the fluid, U outside (U_mf, V_t), k_n and
t_c both given).
  twofluid  twofluid.end_time in (0, 0.2] s (drawn around 0.1 s); 85 % of draws set
            output_interval = end_time / n, n in [1, 200] (else a schema draw, >= end_time/200:
            mostly refused as not a divisor), checkpoint_interval = m output_interval (50 %),
            0 (30 %) or drawn; twofluid.cells in [8, 1000]; twofluid.fixed_step 0 or
            >= end_time / 2e4; probe heights 80 % inside [0, 0.1] m (else the schema's 0-100 m);
            arkode-erk with adaptive steps: end_time (and its intervals) scaled down to
            cells x end_time / (dx^2 / 2 nu) <= 1e7, nu = mu_p / (rho_p (phi + phi_min)) (the
            explicit method's viscous step bound: ~2e-9 s above the seed's piston bed);
  global    as twofluid with twofluid.cells in [8, 128]; --modes 0-12 (edges 2 cells, -1);
            --frequencies 30 %;
  map       the stability scene; --x/--y: 90 % sweepable keys that apply to the scene, else
            any numeric key (refused); LO, HI drawn from the key's range, N in [1, 30];
  dem       particles.count in [1, 300]; dem.duration, dem.settle_max_time,
            dem.settle_check_interval, dem.fluidize_time in (0, 0.3] s; dem.threads in [0, 2];
            then the phases are scaled down together until count x steps <= 3e7
            particle-steps, steps <= 5e5 and fluid cells x fluid steps <= 1e7 (dt from the
            contact law as dem/src/parameters.cpp derives it); output intervals raised (0 kept)
            to at most 30
            snapshots, 3 PNGs, 3000 statistics rows, 3e5 field rows x slabs, 5 checkpoints;
  analyze,  over base runs generated once per stress run (3 twofluid runs, 8 s, 32 cells:
  fit       forced at 2 and 3 Hz and still; 2-3 tiny DEM runs: CFD-DEM vibrated with
            snapshots, CFD-DEM still 6 s with dem.snapshot_interval = 0.5, dry vibrated): 1-3
            runs and random options from each --help (values in their domains and at their
            edges, 10 % outside them), fit --max-iterations <= 10 (waveform), 40 (response),
            200 (stress); analyze --resamples <= 500, --frames COUNT <= 5.
Sizes (draws twofluid/map/global/dem/cfd-dem/fit/analyze): --size ci, seed 19,
40/40/5/10/8/6/12, ~35 s; --size long, seed 2026, 1000/600/60/80/60/60/120, ~25-30 min on 2
cores, one draw at a time (--jobs 2: two). --draws-COMMAND N overrides a size's count.
--replay DIR first replays DIR's reproducers (stress_stability.py's too: no `# command:`
line). Summary on stdout: per command pass / refused (by rule) / failures (by kind). Exit
status 0 if no failure, 1 otherwise.

Usage: stress_commands.py --voidwave BIN --schema-dump BIN [--command C|all] [--size ci|long]
       [--seed S] [--draws-twofluid N ...] [--failures DIR] [--replay DIR] [--shrink N]
       [--jobs 1|2] [--timeout-scale X] [--memory-gib G]

Its parts: stress_outputs.py (the child process, the output checks), stress_draws.py (the
draws and the base runs); here the classification, the reproducers and the driver.
"""
import argparse
import collections
import concurrent.futures
import hashlib
import json
import os
import random
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
import tomllib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import stress_stability as ss  # noqa: E402
from stress_draws import COST_KEYS, base_command, draw_case, make_base_runs  # noqa: E402
from stress_outputs import (STOP_GRACE, STOPPABLE, TIMEOUT, case_tokens, check_outputs,  # noqa: E402
                            run_child, tree_state)

COMMANDS = ["twofluid", "map", "global", "dem", "cfd-dem", "fit", "analyze"]
SIZES = {
    "ci": {"seed": 19, "twofluid": 40, "map": 40, "global": 5, "dem": 10, "cfd-dem": 8, "fit": 6,
           "analyze": 12},
    "long": {"seed": 2026, "twofluid": 1000, "map": 600, "global": 60, "dem": 80, "cfd-dem": 60,
             "fit": 60, "analyze": 120},
}


# --- classification ----------------------------------------------------------------------

def argv_of(case, runs_dir=None):
    toks = []
    for t in case_tokens(case):
        toks.append(t.replace("{scene}", "scene.toml").replace("{out}", "out"))
    return toks


def classify(case, wd, before, after, child, memory_bytes, timeout):
    """(outcome, detail)."""
    lines = child.stderr.strip().splitlines()
    err_lines = [l for l in lines if l.startswith(("error:", "numerical error:"))]
    message = err_lines[-1] if err_lines else (lines[-1] if lines else "")
    changed_inputs = sorted(p for p, s in before.items() if s[0] == "file" and after.get(p) != s)
    problems = []
    if changed_inputs:
        problems.append("modified or removed its inputs: %s" % ", ".join(changed_inputs[:5]))
    if child.timed_out:
        # A twofluid run that is still responsive at the bound, stopping on SIGTERM within
        # STOP_GRACE s with exit 4 and its stop message, having written a restartable
        # checkpoint (or, in its start-up, nothing), is slow, not hung: counted apart.
        stopped = child.stopped_in is not None and child.code == 4
        said = re.search(r"stopped by SIGTERM (at t = \S+ s of .*Continue with:|in the start-up.*before anything "
                         r"was written)", child.stderr, re.S)
        ckpt = "Continue with:" not in child.stderr or os.path.exists(os.path.join(wd, "out", "twofluid.ckpt"))
        if stopped and said and ckpt:
            return "slow", "past the %g s bound, stopped by SIGTERM in %.2f s (exit 4: %s)" % (
                timeout, child.stopped_in, "checkpoint written" if "Continue with:" in child.stderr else "in the start-up")
        if child.stopped_in is not None:
            return "failure", "timeout after %g s; on SIGTERM exit %d in %.2f s without a clean stop: %s" % (
                timeout, child.code, child.stopped_in, message[:200])
        return "failure", "timeout after %g s (killed%s)" % (
            timeout, ", no stop within %g s of SIGTERM" % STOP_GRACE if case["command"] in STOPPABLE else "")
    if memory_bytes and child.maxrss_kb * 1024 > memory_bytes:
        return "failure", "memory: max RSS %.2f GiB above the %.2f GiB bound" % (child.maxrss_kb / 2 ** 20, memory_bytes / 2 ** 30)
    if child.code == 2:
        new_files = sorted(p for p, s in after.items() if s[0] == "file" and before.get(p) != s)
        if not message.startswith("error: "):
            problems.append("exit 2 without an 'error: ' message (last stderr line %r)" % message[:200])
        if child.stdout.strip():
            problems.append("exit 2 but stdout is not empty")
        if new_files:
            problems.append("refused after writing %d file(s): %s" % (len(new_files), ", ".join(new_files[:4])))
        if problems:
            return "failure", "exit 2 (%s) but %s" % (message[:300], "; ".join(problems))
        return "refused", message
    if child.code != 0:
        what = "signal %d" % -child.code if child.code < 0 else "exit %d" % child.code
        hint = ""
        if memory_bytes and re.search(r"bad_alloc|cannot allocate|out of memory", child.stderr, re.I):
            hint = " (the address space is limited to %.3g GiB)" % (memory_bytes / 2 ** 30)
        return "failure", "%s: %s%s" % (what, message[:400], hint)
    check_outputs(case, wd, before, after, child, problems)
    if problems:
        return "failure", "exit 0 but " + "; ".join(problems)
    return "pass", ""


def execute(case, ctx):
    """Runs one case in a fresh working directory: (outcome, detail, seconds, maxrss_kb)."""
    wd = tempfile.mkdtemp(prefix="case-", dir=ctx.work)
    try:
        if case.get("scene") is not None:
            with open(os.path.join(wd, "scene.toml"), "w") as f:
                f.write(case["scene"])
        for name in case.get("runs", []):
            shutil.copytree(ctx.base[name], os.path.join(wd, name), symlinks=True)
        before = tree_state(wd)
        timeout = TIMEOUT[case["command"]] * ctx.timeout_scale
        child = run_child([ctx.voidwave] + argv_of(case), wd, timeout, ctx.memory_bytes,
                          STOP_GRACE if case["command"] in STOPPABLE else 0.0)
        after = tree_state(wd)
        outcome, detail = classify(case, wd, before, after, child, ctx.memory_bytes, timeout)
        return outcome, detail, child.seconds, child.maxrss_kb
    finally:
        shutil.rmtree(wd, ignore_errors=True)


def refusal_kind(message):
    m = re.sub(r"^error: (<[^>]*>|[^:]*\.toml(:\d+(:\d+)?)?|--set [^:]*): ", "error: ", message)
    m = re.sub(r"(scene|closures|out)\.toml", "FILE", m)
    m = re.sub(r"[-+]?(\d[\d.]*(e[-+]?\d+)?|inf|nan)", "#", m)
    return m[:110]


def problem_signature(p):
    """A problem without its numbers, run names and per-file indices."""
    p = re.sub(r"\b(tf|cfd|dem)-[a-z0-9-]+", "RUN", p)
    p = re.sub(r"snapshot_\d+|frame_\d+|spectrum_[\d.]+m|phase_average_[\d.]+m|forced-[\d.e+-]+Hz", "F", p)
    p = re.sub(r"\[\d+\]", "[]", p)
    p = re.sub(r" in \d+ of \d+ rows.*| \(e\.g\..*", "", p)
    p = re.sub(r"\b(exit|signal) (\d+)", r"\1 <\2>", p)
    p = re.sub(r"(?<![<\w])[-+]?(\d[\d.]*(e[-+]?\d+)?|inf|nan)(?![\w>])", "#", p)
    return p.strip()


def failure_kind(command, detail):
    """exit 0 but P1; P2; ...: the sorted set of the problems' signatures (a NaN in one column
    of one file is one signature); other failures: the normalised message."""
    if detail.startswith("exit 0 but "):
        sigs = sorted(set(problem_signature(p) for p in detail[len("exit 0 but "):].split("; ")))
        return "%s: exit 0 but %s" % (command, " + ".join(sigs)[:240])
    return "%s: %s" % (command, problem_signature(detail)[:110])


# --- reproducers -----------------------------------------------------------------------

def replay_line(case, path, failures_dir):
    toks = []
    for t in case_tokens(case):
        toks.append(t.replace("{scene}", path).replace("{out}", "out"))
    prefix = "cd $(mktemp -d) && "
    if case.get("runs"):
        prefix += " && ".join("cp -r %s ." % shlex.quote(os.path.join(failures_dir, "base-runs", r))
                              for r in case["runs"]) + " && "
    return prefix + "voidwave " + " ".join(shlex.quote(t) for t in toks)


def save_failure(ctx, case, detail):
    d = ctx.failures_dir
    os.makedirs(d, exist_ok=True)
    blob = json.dumps([case["command"], case.get("scene"), case["args"], case.get("runs")])
    h = hashlib.sha1(blob.encode()).hexdigest()[:12]
    path = os.path.abspath(os.path.join(d, "%s-%s.toml" % (case["command"], h)))
    for r in case.get("runs", []):  # the base runs it reads, once
        dest = os.path.join(d, "base-runs", r)
        if not os.path.isdir(dest):
            shutil.copytree(ctx.base[r], dest, symlinks=True)
            with open(dest + ".toml", "w") as f:
                f.write("# generated by: voidwave %s\n" % " ".join(base_command(r)))
                f.write(ctx.base_scenes[r])
    with open(path, "w") as f:
        f.write("# stress_commands.py reproducer (%s)\n" % case["command"])
        f.write("# command: %s\n" % case["command"])
        f.write("# args: %s\n" % json.dumps(case["args"]))
        if case.get("runs"):
            f.write("# runs: %s\n" % json.dumps(case["runs"]))
        extra = {k: case[k] for k in ("json_stdout", "axes", "fit_out", "present") if k in case}
        f.write("# case: %s\n" % json.dumps(extra))
        f.write("# replay: %s\n" % replay_line(case, path, os.path.abspath(d)))
        for line in detail.splitlines() or [""]:
            f.write("# outcome: %s\n" % line[:2000])
        if case.get("scene") is not None:
            f.write(case["scene"])
    return path


def load_reproducer(path):
    header, body = {}, []
    with open(path) as f:
        for line in f:
            m = re.match(r"# (command|args|runs|case): (.*)", line)
            if m:
                header[m.group(1)] = m.group(2).strip()
            elif not line.startswith("#"):
                body.append(line)
    if "command" not in header:
        return None
    case = {"command": header["command"], "args": json.loads(header["args"])}
    case["runs"] = json.loads(header["runs"]) if "runs" in header else []
    case.update(json.loads(header.get("case", "{}")))
    text = "".join(body)
    case["scene"] = text if case["command"] not in ("fit", "analyze") else None
    if case["scene"] is not None:
        case["scene_values"] = scene_values_of(text)
    return case


def scene_values_of(text):
    try:
        t = tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        return {}
    out = {}

    def walk(x, prefix):
        for k, v in x.items():
            if isinstance(v, dict):
                walk(v, prefix + k + ".")
            else:
                out[prefix + k] = v
    walk(t, "")
    return out


def shrink_case(ctx, case, detail):
    """Drops scene keys, then optional argument groups, while the same kind of failure stays."""
    kind = failure_kind(case["command"], detail)
    scale = ctx.timeout_scale
    ctx.timeout_scale = min(scale, 10.0 / TIMEOUT[case["command"]])  # a slower candidate is another kind

    def same(candidate):
        outcome, d, _, _ = execute(candidate, ctx)
        return outcome == "failure" and failure_kind(case["command"], d) == kind, d

    section = ""
    if case.get("scene") is not None:
        lines = case["scene"].splitlines()
        i = 0
        while i < len(lines):
            if lines[i].startswith("["):
                section = lines[i].strip("[] ")
            key = section + "." + lines[i].split("=")[0].strip()
            if lines[i].startswith("[") or not lines[i].strip() or key in COST_KEYS:
                i += 1  # the budget's keys stay: their defaults are long runs
                continue
            cand = dict(case, scene="\n".join(lines[:i] + lines[i + 1:]) + "\n")
            ok, d = same(cand)
            if ok:
                lines, detail, case = lines[:i] + lines[i + 1:], d, cand
            else:
                i += 1
        case["scene_values"] = scene_values_of(case["scene"])
    i = 0
    while i < len(case["args"]):
        if not case["args"][i][0]:
            i += 1
            continue
        cand = dict(case, args=case["args"][:i] + case["args"][i + 1:])
        ok, d = same(cand)
        if ok:
            case, detail = cand, d
        else:
            i += 1
    ctx.timeout_scale = scale
    return case, detail


# --- main ------------------------------------------------------------------------------

class Context:
    pass


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--voidwave", required=True)
    ap.add_argument("--schema-dump", required=True)
    ap.add_argument("--command", default="all", choices=COMMANDS + ["all"])
    ap.add_argument("--size", default="ci", choices=sorted(SIZES))
    ap.add_argument("--seed", type=int, default=None, help="default: the size's (ci 19, long 2026)")
    for c in COMMANDS:
        ap.add_argument("--draws-" + c, type=int, default=None, help="draws of %s (default: the size's)" % c)
    ap.add_argument("--failures", default=None, help="directory for reproducers (default: a temporary one)")
    ap.add_argument("--replay", default=None, help="directory of reproducers to run first")
    ap.add_argument("--shrink", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=1, choices=[1, 2])
    ap.add_argument("--timeout-scale", type=float, default=1.0)
    ap.add_argument("--memory-gib", type=float, default=4.0)
    ap.add_argument("--show-refusals", type=int, default=6)
    ap.add_argument("--log-draws", action="store_true", help="a line per draw (outcome, seconds)")
    a = ap.parse_args()

    size = SIZES[a.size]
    seed = size["seed"] if a.seed is None else a.seed
    commands = COMMANDS if a.command == "all" else [a.command]
    draws = {c: (getattr(a, "draws_" + c.replace("-", "_")) if getattr(a, "draws_" + c.replace("-", "_")) is not None
                 else size[c]) for c in commands}
    ctx = Context()
    ctx.voidwave = os.path.abspath(a.voidwave)
    ctx.timeout_scale = a.timeout_scale
    ctx.memory_bytes = int(a.memory_gib * 2 ** 30) if a.memory_gib > 0 else 0
    ctx.failures_dir = os.path.abspath(a.failures or os.path.join(tempfile.gettempdir(),
                                                                    "voidwave_stress_commands_%d" % os.getpid()))
    ctx.work = tempfile.mkdtemp(prefix="voidwave_stress_commands_")
    ctx.base, ctx.base_scenes = {}, {}
    schema = json.loads(subprocess.run([a.schema_dump], capture_output=True, text=True, check=True).stdout)
    start = time.monotonic()
    failures = []  # (where, detail, reproducer)
    counts = {c: collections.Counter() for c in commands}
    refusals = {c: collections.Counter() for c in commands}
    kinds = {c: collections.Counter() for c in commands}
    seconds = {c: 0.0 for c in commands}
    slowest = {c: (0.0, None) for c in commands}
    rss = {c: 0 for c in commands}

    replayed = 0
    slow = []  # draws past their time bound that stopped cleanly on SIGTERM
    for name, path in ss.reproducer_files(a.replay):
        case = load_reproducer(path)
        if case is None:  # a stress_stability.py reproducer
            outcome, detail, _ = ss.run_one(ctx.voidwave, path, ss.reproducer_args(path), TIMEOUT["stability"])
        else:
            for r in case["runs"]:
                ctx.base.setdefault(r, os.path.join(a.replay, "base-runs", r))
            outcome, detail, _, _ = execute(case, ctx)
        replayed += 1
        if outcome == "failure":
            failures.append(("replay " + name, detail, path))

    print("stress_commands: seed %d, size %s, draws %s" % (seed, a.size, ", ".join("%s %d" % kv for kv in draws.items())),
          flush=True)
    if any(draws.get(c, 0) for c in ("fit", "analyze")):
        ctx.base.update(make_base_runs(ctx, a.size, failures))
    names = sorted(n for n in ctx.base if os.path.dirname(ctx.base[n]) == os.path.join(ctx.work, "base-runs"))

    for command in commands:
        rng = random.Random("%d-%s" % (seed, command))
        if command in ("fit", "analyze") and not names:
            continue
        cases = [draw_case(command, rng, schema, names) for _ in range(draws[command])]
        t0 = time.monotonic()

        def run(n):
            return n, execute(cases[n], ctx)

        to_shrink = []
        with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
            for n, (outcome, detail, sec, maxrss) in pool.map(run, range(len(cases))):
                if a.log_draws:
                    print("    %s %d: %s %.2f s %.0f MiB %s" % (command, n, outcome, sec, maxrss / 1024, detail[:150]),
                          flush=True)
                counts[command][outcome] += 1
                rss[command] = max(rss[command], maxrss)
                if sec > slowest[command][0]:
                    slowest[command] = (sec, n)
                if outcome == "refused":
                    refusals[command][refusal_kind(detail)] += 1
                elif outcome == "slow":
                    slow.append("%s draw %d: %s" % (command, n, detail))
                elif outcome == "failure":
                    kind = failure_kind(command, detail)
                    kinds[command][kind] += 1
                    # shrinking re-runs the case once a dropped key: not for slow cases or
                    # stalls; after the draws, so that one child runs at a time with --jobs 1
                    if a.shrink and kinds[command][kind] <= a.shrink and sec < 5.0 and "timeout" not in detail:
                        to_shrink.append((n, detail))
                    else:
                        failures.append(("%s draw %d" % (command, n), detail, save_failure(ctx, cases[n], detail)))
        for n, detail in to_shrink:
            case, detail = shrink_case(ctx, cases[n], detail)
            failures.append(("%s draw %d (shrunk)" % (command, n), detail, save_failure(ctx, case, detail)))
        seconds[command] = time.monotonic() - t0
        c = counts[command]
        print("  %-9s %4d draws in %6.1f s: pass %d, refused %d, slow %d, failure %d (slowest %.1f s: draw %s; max RSS %.0f MiB)"
              % (command, draws[command], seconds[command], c["pass"], c["refused"], c["slow"], c["failure"],
                 slowest[command][0], slowest[command][1], rss[command] / 1024), flush=True)

    shutil.rmtree(ctx.work, ignore_errors=True)
    elapsed = time.monotonic() - start
    print("stress_commands: %.1f s in all; %d reproducers replayed" % (elapsed, replayed))
    for command in commands:
        c = counts[command]
        print("%s: pass %d, refused %d, slow %d, failure %d" % (command, c["pass"], c["refused"], c["slow"], c["failure"]))
        ss.print_kinds(refusals[command], kinds[command], a.show_refusals)
    for line in slow:
        print("slow (not a failure): " + line)
    ss.print_failures(failures)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
