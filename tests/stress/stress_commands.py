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
"""

import argparse
import collections
import concurrent.futures
import copy
import hashlib
import json
import math
import os
import random
import re
import resource
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import tomllib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import stress_stability as ss  # noqa: E402

COMMANDS = ["twofluid", "map", "global", "dem", "cfd-dem", "fit", "analyze"]
# Commands that checkpoint and stop on SIGTERM (common/interrupt.hpp): at the time bound
# they get SIGTERM and STOP_GRACE s to stop before they are killed ("slow", classify).
STOPPABLE = {"twofluid"}
STOP_GRACE = 5.0
TIMEOUT = {"twofluid": 60.0, "map": 20.0, "global": 60.0, "dem": 120.0, "cfd-dem": 120.0,
           "fit": 90.0, "analyze": 60.0, "base": 300.0, "stability": 10.0}
SIZES = {
    "ci": {"seed": 19, "twofluid": 40, "map": 40, "global": 5, "dem": 10, "cfd-dem": 8, "fit": 6,
           "analyze": 12},
    "long": {"seed": 2026, "twofluid": 1000, "map": 600, "global": 60, "dem": 80, "cfd-dem": 60,
             "fit": 60, "analyze": 120},
}
DEM_SECTIONS = ["particles", "fluid", "base", "channel", "closures", "dem"]

# JSON leaves a command documents as "not defined" (null): analysis.cpp's finite_or_null
# fields, PowerSpectrum::peak_frequency's "no signal", the dry run's absent fluid state.
NULLABLE = {
    "analyze": {"near_field_top", "spatial_growth_rate_error", "formal_spatial_growth_rate_error",
                "wavenumber_error", "formal_wavenumber_error", "phase_speed_error",
                "formal_phase_speed_error", "phase_speed_interval", "band_speed", "band_speed_error",
                "peak_frequency_solid_fraction", "peak_frequency_particle_velocity",
                "spatial_growth_rate", "phase_speed", "spatial_growth_rate_scatter",
                "phase_speed_scatter", "band_speed_scatter"},
    "dem": {"fluid"},
}
NULLABLE["cfd-dem"] = NULLABLE["dem"]
NULLABLE["fit"] = NULLABLE["analyze"]
# analyze's ensemble quantities may be null only in the ensemble summary (no member fitted)
ENSEMBLE_ONLY_NULLABLE = {"spatial_growth_rate", "phase_speed", "spatial_growth_rate_scatter",
                          "phase_speed_scatter", "band_speed_scatter"}

SWEEPABLE = ["particles.diameter", "particles.density", "fluid.density", "fluid.viscosity",
             "fluid.superficial_velocity", "base.frequency", "closures.added_mass",
             "closures.packing_fraction", "closures.richardson_zaki_exponent",
             "closures.particle_pressure.slope", "closures.particle_pressure.scale",
             "closures.particle_pressure.exponent", "closures.particle_pressure.contact_scale",
             "closures.particle_viscosity.value", "closures.particle_viscosity.exponent"]


# --- the child process -----------------------------------------------------------------

class Child:
    def __init__(self, code, seconds, maxrss_kb, stdout, stderr, timed_out):
        self.code, self.seconds, self.maxrss_kb = code, seconds, maxrss_kb
        self.stdout, self.stderr, self.timed_out = stdout, stderr, timed_out


def run_child(argv, cwd, timeout, memory_bytes, term_grace=0.0):
    """Runs argv in cwd in its own session; at the time bound sends SIGTERM to the child
    and waits term_grace seconds for it to stop (a command that checkpoints on a signal),
    then kills that session's process group. Returns the exit code (-signal if killed), wall
    time, max RSS (os.wait4), whether the bound passed and the seconds from SIGTERM to exit
    (None if it did not stop by itself)."""
    def limits():
        if memory_bytes:
            resource.setrlimit(resource.RLIMIT_AS, (memory_bytes, memory_bytes))
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))

    with tempfile.TemporaryFile() as fo, tempfile.TemporaryFile() as fe:
        start = time.monotonic()
        p = subprocess.Popen(argv, cwd=cwd, stdin=subprocess.DEVNULL, stdout=fo, stderr=fe,
                             start_new_session=True, preexec_fn=limits)
        got = {}

        def wait():
            _, status, usage = os.wait4(p.pid, 0)
            got["status"], got["usage"] = status, usage

        t = threading.Thread(target=wait, daemon=True)
        t.start()
        t.join(timeout)
        timed_out = t.is_alive()
        stopped_in = None
        if timed_out and term_grace > 0.0:
            sent = time.monotonic()
            try:
                os.kill(p.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
            t.join(term_grace)
            if not t.is_alive():
                stopped_in = time.monotonic() - sent
        if t.is_alive():
            try:
                os.killpg(p.pid, signal.SIGKILL)  # the session we started: the child and its gnuplot
            except ProcessLookupError:
                pass
            t.join()
        seconds = time.monotonic() - start
        status = got["status"]
        code = -os.WTERMSIG(status) if os.WIFSIGNALED(status) else os.WEXITSTATUS(status)
        p.returncode = code  # reaped by wait4 above
        fo.seek(0), fe.seek(0)
        out = fo.read().decode("utf-8", "replace")
        err = fe.read().decode("utf-8", "replace")
    child = Child(code, seconds, got["usage"].ru_maxrss, out, err, timed_out)
    child.stopped_in = stopped_in
    return child


def tree_state(root):
    state = {}
    for d, dirs, files in os.walk(root):
        for name in dirs + files:
            path = os.path.join(d, name)
            st = os.lstat(path)
            rel = os.path.relpath(path, root)
            state[rel] = ("dir", 0, 0) if os.path.isdir(path) else ("file", st.st_size, st.st_mtime_ns)
    return state


# --- output checks -----------------------------------------------------------------------

def finite(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def read_csv(path, problems, rel):
    """(columns, rows of floats); problems for unparsable lines."""
    columns, rows = None, []
    with open(path, errors="replace") as f:
        for n, line in enumerate(f, 1):
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            cells = line.split(",")
            if columns is None:
                columns = cells
                continue
            try:
                row = [float(c) for c in cells]
            except ValueError:
                problems.append("%s:%d: not a row of numbers: %r" % (rel, n, line[:80]))
                return columns, rows
            if len(row) != len(columns):
                problems.append("%s:%d: %d values for %d columns" % (rel, n, len(row), len(columns)))
                return columns, rows
            rows.append(row)
    if columns is None:
        problems.append("%s: no column line" % rel)
        columns = []
    return columns, rows


def allowed_nan(command, rel, columns, row, c, info):
    """NaN the commands document (see the module docstring)."""
    name = columns[c]
    base = os.path.basename(rel)
    col = {n: i for i, n in enumerate(columns)}
    if command == "twofluid" and base in ("fields.csv", "probes.csv"):
        h = row[col["height"]] if "height" in col else row[col["probe_height"]] if "probe_height" in col else None
        # twofluid/run.hpp: "NaN below the piston" (lab heights under the piston's top position)
        return h is not None and name != "time" and h <= info.get("amplitude", 0.0) * (1 + 1e-12)
    if command in ("dem", "cfd-dem") and base in ("fields.csv", "probes.csv") and \
            name == "particle_velocity" and "solid_fraction" in col and row[col["solid_fraction"]] == 0.0:
        return True  # an empty slab: its volume-weighted velocity is not defined (coarse_grain.cpp)
    if base == "map.csv":
        cls = row[col["classification"]] if "classification" in col else None
        if cls == 4 and name not in ("x", "y", "classification"):
            return True
        if cls == 3 and name in ("wavenumber", "spatial_growth_rate", "phase_speed", "absolute_growth_rate"):
            return True
        if cls == 0 and name == "absolute_growth_rate":
            return True
        if not info.get("forced", True) and name in ("wavenumber", "spatial_growth_rate", "phase_speed"):
            return True  # no base.frequency: no forced branch
        return False
    if base == "harmonic_vs_height.csv" and name == "noise_amplitude" and \
            "above_noise" in col and row[col["above_noise"]] == -1:
        return True  # no noise reference: "above_noise ... -1 unknown"
    # The header's "not defined (nan)": a harmonic's block error with fewer than 2 valid
    # blocks, its coherence with none or at a height where phi never changes; a phase bin's
    # mean with no samples, its spread with fewer than 2 (common/src/analysis.cpp).
    if base == "harmonic_vs_height.csv" and "valid_blocks" in col:
        blocks = row[col["valid_blocks"]]
        if name == "block_amplitude_error":
            return blocks < 2
        if name == "coherence":
            return blocks == 0 or row[col["amplitude"]] == 0.0
    if base.startswith("phase_average_") and "samples" in col and "velocity_samples" in col:
        n = row[col["velocity_samples" if name.startswith("particle_velocity") else "samples"]]
        if name.endswith("_mean"):
            return n == 0
        if name.endswith("_spread"):
            return n < 2
    if base.startswith("spectrum_") and name == "particle_velocity_psd":
        return info.get("column_all_nan", {}).get((rel, name), False)  # "nan throughout"
    if base == "ensemble_harmonic_vs_height.csv" and name == "amplitude_error":
        return "members" in col and row[col["members"]] == 1
    return False


def check_csv(command, path, rel, problems, info):
    columns, rows = read_csv(path, problems, rel)
    info = dict(info)
    info["column_all_nan"] = {(rel, name): bool(rows) and all(math.isnan(r[c]) for r in rows)
                              for c, name in enumerate(columns)}
    bad = collections.Counter()
    first = {}
    for r, row in enumerate(rows):
        for c, v in enumerate(row):
            if not math.isfinite(v) and not allowed_nan(command, rel, columns, row, c, info):
                bad[columns[c]] += 1
                first.setdefault(columns[c], (r, v))
    for name, n in bad.items():
        r, v = first[name]
        problems.append("%s: %s = %r in %d of %d rows (first: row %d)" % (rel, name, v, n, len(rows), r + 1))
    return columns, rows


def check_json_value(j, where, nullable, problems, limit=6):
    def walk(x, path, leaf):
        if len(problems) > limit:
            return
        if isinstance(x, dict):
            for k, v in x.items():
                walk(v, path + "." + k if path else k, k)
        elif isinstance(x, list):
            for i, v in enumerate(x):
                walk(v, "%s[%d]" % (path, i), leaf)
        elif x is None:
            if leaf not in nullable:
                problems.append("%s: %s is null (NaN or inf)" % (where, path))
        elif isinstance(x, float) and not math.isfinite(x):
            problems.append("%s: %s = %r" % (where, path, x))

    walk(j, "", "")


def check_toml_file(path, rel, problems):
    try:
        with open(path, "rb") as f:
            t = tomllib.load(f)
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        problems.append("%s: not TOML (%s)" % (rel, e))
        return None
    check_json_value(undetermined_masked(t), rel, set(), problems)
    return t


def undetermined_masked(t):
    """A closures file with the NaN it documents as "not defined" set to 0: a parameter's
    standard error, covariance and correlation row and column, and its linearisation
    statistical_error, where fit.determined is false; the curves' errors ("nan: not
    determined") and the sanity tables' pressure_slope_error when any is; a sanity table's
    absolute_boundary unless it is classified absolute (none exists when it is not hyperbolic
    or no P' makes it absolute: fitting/src/result.cpp, response_fit.cpp)."""
    fit = t.get("fit") if isinstance(t, dict) else None
    if not isinstance(fit, dict) or not isinstance(fit.get("determined"), list):
        return t
    t = json.loads(json.dumps(t, default=str))  # a copy (NaN survives json round trips)
    fit = t["fit"]
    free = [not d for d in fit["determined"]]
    nan0 = lambda x: 0.0 if isinstance(x, float) and math.isnan(x) else x
    for i, undetermined in enumerate(free):
        if not undetermined:
            continue
        if i < len(fit.get("standard_errors", [])):
            fit["standard_errors"][i] = nan0(fit["standard_errors"][i])
        for m in ("covariance", "correlation"):
            rows = fit.get(m, [])
            for j, row in enumerate(rows):
                for k in range(len(row)):
                    if j == i or k == i:
                        row[k] = nan0(row[k])
    lin = t.get("linearisation")
    if isinstance(lin, dict) and isinstance(lin.get("statistical_error"), list):
        lin["statistical_error"] = [nan0(x) if i < len(free) and free[i] else x
                                    for i, x in enumerate(lin["statistical_error"])]
    for sanity in t.get("sanity", []) if isinstance(t.get("sanity"), list) else []:
        if any(free):
            sanity["pressure_slope_error"] = nan0(sanity.get("pressure_slope_error"))
        if sanity.get("hyperbolic") is False or sanity.get("classification") != "absolute":
            sanity["absolute_boundary"] = nan0(sanity.get("absolute_boundary"))
    curves = fit.get("curves")
    if any(free) and isinstance(curves, dict):
        for key, values in curves.items():
            if key.endswith("_error") and isinstance(values, list):
                curves[key] = [nan0(x) for x in values]
    return t


VTK_ARRAY = re.compile(r"<DataArray([^>]*)>(.*?)</DataArray>", re.S)


def check_vtk(path, rel, problems):
    """Every ASCII DataArray finite; returns the Points (x, y, z) of a .vtp."""
    with open(path, errors="replace") as f:
        text = f.read()
    points = []
    for m in VTK_ARRAY.finditer(text):
        attrs, body = m.group(1), m.group(2)
        try:
            values = [float(t) for t in body.split()]
        except ValueError:
            problems.append("%s: a DataArray is not numbers" % rel)
            return points
        name = re.search(r'Name="([^"]*)"', attrs)
        name = name.group(1) if name else "Points"
        nonfinite = [v for v in values if not math.isfinite(v)]
        if nonfinite:
            problems.append("%s: DataArray %s holds %d non-finite values (%r)" % (rel, name, len(nonfinite), nonfinite[0]))
        if name == "Points":
            points = [values[i:i + 3] for i in range(0, len(values) - 2, 3)]
    return points


def check_lammps_data(path, rel, problems):
    points, in_atoms = [], False
    with open(path, errors="replace") as f:
        for line in f:
            s = line.split("#")[0].split()
            if not s:
                continue
            if s[0] in ("Atoms", "Velocities"):
                in_atoms = s[0] == "Atoms"
                continue
            try:
                v = [float(x) for x in s]
            except ValueError:
                continue
            if any(not math.isfinite(x) for x in v):
                problems.append("%s: non-finite value in %r" % (rel, line.strip()[:80]))
                return points
            if in_atoms and len(v) >= 7:  # id type diameter density x y z: a 2D bed in x-y
                points.append([v[4], 0.0, v[5]])
    return points


def check_outputs(case, wd, before, after, child, problems):
    """The output checks of the module docstring for a run that exited 0."""
    command = case["command"]
    nullable = NULLABLE.get(command, set())
    stdout_json = None
    if case.get("json_stdout"):
        try:
            stdout_json = json.loads(child.stdout)
        except ValueError as e:
            problems.append("stdout is not JSON (%s)" % e)
        else:
            # settle.solid_fraction: NaN (null) "without a settle phase" (dem/run.hpp)
            settle = stdout_json.get("settle") if isinstance(stdout_json, dict) else None
            if command in ("dem", "cfd-dem") and isinstance(settle, dict) and settle.get("enabled") is False:
                nullable = nullable | {"solid_fraction"}
            check_json_value(stdout_json, "stdout", nullable - (ENSEMBLE_ONLY_NULLABLE if command == "analyze"
                                                                 and "member_count" not in stdout_json else set()),
                             problems)
    written = sorted(p for p, s in after.items() if s[0] == "file" and before.get(p) != s)
    info = {}
    if command == "map":
        info["forced"] = "base" in case.get("present", ["base"]) or any(
            ax[0] == "base.frequency" for ax in case.get("axes", []))
    if isinstance(stdout_json, dict) and isinstance(stdout_json.get("scene"), dict):
        b = stdout_json["scene"].get("base")
        if isinstance(b, dict) and finite(b.get("amplitude")):
            info["amplitude"] = b["amplitude"]
    tables, tomls, points = {}, {}, {}
    for rel in written:
        path = os.path.join(wd, rel)
        if rel.endswith(".csv"):
            tables[rel] = check_csv(command, path, rel, problems, info)
        elif rel.endswith(".json"):
            try:
                with open(path) as f:
                    j = json.load(f)
            except ValueError as e:
                problems.append("%s: not JSON (%s)" % (rel, e))
                continue
            extra = ENSEMBLE_ONLY_NULLABLE if command == "analyze" and not rel.endswith("ensemble_summary.json") else set()
            check_json_value(j, rel, nullable - extra, problems)
        elif rel.endswith(".toml"):
            tomls[rel] = check_toml_file(path, rel, problems)
        elif rel.endswith((".vtp", ".vti", ".pvd")):
            pts = check_vtk(path, rel, problems)
            if rel.endswith(".vtp"):
                points[rel] = pts
        elif rel.endswith(".data"):
            points[rel] = check_lammps_data(path, rel, problems)
    if command == "fit":
        out = case.get("fit_out", "closures.toml")
        if out not in after:
            problems.append("exit 0 but no %s written" % out)
        if "--print" in case_tokens(case):
            try:
                t = tomllib.loads(child.stdout)
                check_json_value(undetermined_masked(t), "stdout (--print)", set(), problems)
            except tomllib.TOMLDecodeError as e:
                problems.append("--print stdout is not TOML (%s)" % e)
    if problems or stdout_json is None:
        return
    try:
        if command == "twofluid":
            check_twofluid(stdout_json, tables, problems)
        elif command == "map":
            check_map(case, stdout_json, tables, problems)
        elif command == "global":
            check_global(stdout_json, tables, problems)
        elif command in ("dem", "cfd-dem"):
            check_dem(stdout_json, points, problems)
    except (KeyError, TypeError, ValueError, ZeroDivisionError, IndexError) as e:
        problems.append("output check failed: %s: %s" % (type(e).__name__, e))


def column(tables, name, col):
    for rel, (columns, rows) in tables.items():
        if os.path.basename(rel) == name and col in columns:
            i = columns.index(col)
            return [r[i] for r in rows]
    return None


def check_twofluid(j, tables, problems):
    scene = j["scene"]
    tf = scene["twofluid"]
    packing = scene["closures"]["packing_fraction"]
    if j.get("status") != "done":
        problems.append("status %r" % j.get("status"))
    if abs(j["time_reached"] - tf["end_time"]) > 1e-9 * tf["end_time"]:
        problems.append("time_reached %r != end_time %r" % (j["time_reached"], tf["end_time"]))
    n_out = round(tf["end_time"] / tf["output_interval"]) + 1
    if j["outputs"] != n_out:
        problems.append("outputs %r != end_time / output_interval + 1 = %r" % (j["outputs"], n_out))
    drift = j["particle_volume_drift"]
    if not (abs(drift) <= 1e-8):
        problems.append("particle_volume_drift %r above 1e-8" % drift)
    for name, per in (("fields.csv", tf["cells"]), ("probes.csv", len(tf["probe_heights"]))):
        phi = column(tables, name, "solid_fraction")
        if phi is None:
            problems.append("no %s with a solid_fraction column" % name)
            continue
        if len(phi) != j["outputs"] * per:
            problems.append("%s: %d rows, expected outputs x %d = %d" % (name, len(phi), per, j["outputs"] * per))
        out = [p for p in phi if math.isfinite(p) and not (-1e-9 <= p <= packing + 1e-9)]
        if out:
            problems.append("%s: solid_fraction outside [0, packing_fraction = %r] in %d rows (e.g. %r)"
                            % (name, packing, len(out), max(out, key=lambda p: abs(p - packing / 2))))


def check_map(case, j, tables, problems):
    cols_rows = [v for k, v in tables.items() if os.path.basename(k) == "map.csv"]
    if not cols_rows:
        problems.append("no map.csv")
        return
    columns, rows = cols_rows[0]
    c = {n: i for i, n in enumerate(columns)}
    (xk, xlo, xhi, xn), (yk, ylo, yhi, yn) = case["axes"]
    if j["points"] != xn * yn or len(rows) != xn * yn:
        problems.append("points %r, map.csv rows %d, --x N x --y N = %d" % (j["points"], len(rows), xn * yn))
    counts = collections.Counter(int(r[c["classification"]]) for r in rows)
    names = ["stable", "convective", "absolute", "ill-posed", "no uniform state"]
    want = {names[k]: counts.get(k, 0) for k in range(5)}
    if any(k not in range(5) for k in counts):
        problems.append("classifications outside 0-4: %r" % sorted(counts))
    if j["counts"] != want:
        problems.append("JSON counts %r != map.csv's %r" % (j["counts"], want))
    packing = case["scene_values"].get("closures.packing_fraction", 0.64)
    bad = collections.Counter()
    for r in rows:
        x, y, cls = r[c["x"]], r[c["y"]], int(r[c["classification"]])
        for v, lo, hi, axis in ((x, xlo, xhi, "x"), (y, ylo, yhi, "y")):
            tol = 1e-8 * max(abs(lo), abs(hi))  # map.csv prints 9 digits
            if not (min(lo, hi) - tol <= v <= max(lo, hi) + tol):
                bad["%s outside its LO:HI" % axis] += 1
        # the --y value is set after the --x value (the same key on both axes: y's holds)
        pmax = y if yk == "closures.packing_fraction" else x if xk == "closures.packing_fraction" else packing
        phi = r[c["solid_fraction"]]
        if cls <= 3 and not (0.0 < phi < pmax):
            bad["solid_fraction outside (0, packing_fraction) at class %d" % cls] += 1
        a = r[c["absolute_growth_rate"]]
        if cls == 2 and not a > 0:
            bad["absolute but absolute_growth_rate <= 0"] += 1
        if cls == 1 and not a <= 0:
            bad["convective but absolute_growth_rate > 0"] += 1
    for what, n in bad.items():
        problems.append("map.csv: %s in %d of %d points" % (what, n, len(rows)))


def check_global(j, tables, problems):
    packing = j["scene"]["closures"]["packing_fraction"]
    rates = [m["growth_rate"] for m in j.get("modes", [])]
    if any(a < b - 1e-9 * (abs(a) + abs(b)) for a, b in zip(rates, rates[1:])):
        problems.append("modes not ordered least stable first: growth rates %r" % rates[:8])
    for rel, (columns, rows) in tables.items():
        if "base_solid_fraction" in columns:
            i = columns.index("base_solid_fraction")
            out = [r[i] for r in rows if not (-1e-9 <= r[i] <= packing + 1e-9)]
            if out:
                problems.append("%s: base_solid_fraction outside [0, %r] in %d rows (e.g. %r)" % (rel, packing, len(out), out[0]))


def check_dem(j, points, problems):
    scene = j["scene"]
    if j.get("status") != "done":
        problems.append("status %r" % j.get("status"))
    if j["particles"] != scene["particles"]["count"]:
        problems.append("particles %r != particles.count %r" % (j["particles"], scene["particles"]["count"]))
    d, width = scene["particles"]["diameter"], scene["channel"]["width"]
    height = scene["dem"]["container_height"]
    for rel, pts in points.items():
        outside = [p for p in pts if abs(p[0] - min(max(p[0], 0.0), width)) > d or p[2] > height + d]
        if outside:
            problems.append("%s: %d of %d particles outside the channel (e.g. x = %r, z = %r)"
                            % (rel, len(outside), len(pts), outside[0][0], outside[0][2]))
    fl = j.get("fluid")
    if isinstance(fl, dict) and finite(fl.get("drag_on_particles_z")) and finite(fl.get("drag_reaction_on_fluid_z")):
        a, b = fl["drag_on_particles_z"], fl["drag_reaction_on_fluid_z"]
        if abs(a - b) > 1e-6 * max(abs(a), abs(b)) + 1e-300:
            problems.append("drag on the particles %r != its reaction on the fluid %r" % (a, b))


# --- classification ----------------------------------------------------------------------

def case_tokens(case):
    return [t for g in case["args"] for t in g[1]]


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


# --- draws ---------------------------------------------------------------------------------

def narrowed(key, hi=None, lo=None, default=None):
    k = copy.copy(key)
    if hi is not None and hi < k.hi:
        k.hi, k.hi_open = hi, False
    if lo is not None and lo > k.lo:
        k.lo, k.lo_open = lo, False
    if default is not None:
        k.default = default
    return k


def budget_adjust(windows):
    def adjust(key):
        w = windows.get(key.path)
        return narrowed(key, **w) if w else key
    return adjust


def draw_style(rng):
    return rng.choices(list(ss.STYLE_PROBABILITY), list(ss.STYLE_PROBABILITY.values()))[0]


def keys_by_path(schema):
    return {k["path"]: ss.Key(k) for k in schema["keys"]}


def value_of(values, keys, path):
    return values[path] if path in values else keys[path].default


def with_scene(command, sections, present, values, args, **extra):
    case = {"command": command, "scene": ss.scene_text(sections, present, values), "args": args,
            "scene_values": dict(values), "present": sorted(present)}
    case.update(extra)
    return case


TWOFLUID_WINDOWS = {"twofluid.end_time": {"hi": 0.2, "default": 0.1},
                    "twofluid.cells": {"hi": 1000, "default": 256}}


def twofluid_fixups(rng, values, keys, max_cells=None):
    end = values["twofluid.end_time"]
    oi_key = keys["twofluid.output_interval"]
    if rng.random() < 0.85:
        n = int(round(math.exp(rng.uniform(0, math.log(200)))))
        values["twofluid.output_interval"] = end / n
    else:
        oi = float(ss.draw_number(rng, narrowed(oi_key, lo=end / 200), draw_style(rng)))
        values["twofluid.output_interval"] = oi
    oi = values["twofluid.output_interval"]
    u = rng.random()
    if u < 0.5 and oi > 0:
        n = max(1, int(round(end / oi)))
        values["twofluid.checkpoint_interval"] = oi * rng.randint(1, n)
    elif u < 0.8:
        values["twofluid.checkpoint_interval"] = 0.0
    fs = values.get("twofluid.fixed_step")
    if fs is not None and 0 < fs < end / 2e4:
        values["twofluid.fixed_step"] = math.exp(rng.uniform(math.log(end / 2e4), 0.0))
    if "twofluid.probe_heights" in values and rng.random() < 0.8:
        values["twofluid.probe_heights"] = [rng.uniform(0, 0.1) for _ in values["twofluid.probe_heights"]]
    if max_cells is not None:
        values["twofluid.cells"] = min(values.get("twofluid.cells", 256), max_cells)
    scale = erk_scale(values, keys)
    if scale < 1.0:
        for p in ("twofluid.end_time", "twofluid.output_interval", "twofluid.checkpoint_interval"):
            if p in values:
                values[p] *= scale


ERK_CELL_STEPS = 1e7


def erk_scale(values, keys):
    """The explicit method's step is bounded by the particle viscosity's diffusion,
    dx^2 / (2 nu) with nu = mu_p / (rho_p (phi + phi_min)): above a piston bed phi ~ 0, so on
    the seed bed dt ~ 2e-9 s (4e5 steps a simulated ms). Returns the factor that brings
    end_time down to cells x steps <= ERK_CELL_STEPS (1 if not arkode-erk with adaptive steps)."""
    v = lambda p: value_of(values, keys, p)  # noqa: E731
    if v("twofluid.method") != "arkode-erk" or (v("twofluid.fixed_step") or 0.0) > 0.0:
        return 1.0
    try:
        cells, d, rho = v("twofluid.cells"), v("particles.diameter"), v("particles.density")
        piston = v("twofluid.boundary") == "piston"
        length = values.get("twofluid.length")
        if length is None:
            depth = values.get("channel.depth", d)
            solid = v("particles.count") * math.pi / 6 * d ** 3 / (v("channel.width") * depth)
            length = 2 * solid / 0.4 if piston else 0.05
        mu = v("closures.particle_viscosity.value")
        if v("closures.particle_viscosity.model") == "divergent":  # (1 - phi/phi_max)^-n at 0.9 phi_max
            mu *= 10.0 ** min(v("closures.particle_viscosity.exponent"), 100.0)
        phi = (0.0 if piston else 0.2) + v("twofluid.dilute_floor")
        nu = mu / (rho * max(phi, 1e-300))
        dt = (length / cells) ** 2 / (2 * nu)
        steps = v("twofluid.end_time") / dt
        return min(1.0, ERK_CELL_STEPS / (cells * steps))
    except (TypeError, ValueError, OverflowError, ZeroDivisionError):
        return 1.0


SUSPENSION = ["particles.diameter", "particles.density", "fluid.density", "fluid.viscosity",
              "fluid.superficial_velocity"]


def make_viable(rng, present, values, keys, sections):
    """Half the draws: the suspension keys redrawn near their defaults (x 10^U(-0.1, 0.1)),
    closures.packing_fraction in [0.6, 0.7], particles.count in 2500 x 10^[-0.5, 0.3], the
    Richardson-Zaki exponent and twofluid.length derived, [fluid]
    present and no central scheme on a piston bed, the refusals that otherwise take ~95 % of
    twofluid draws (beads lighter than the fluid, U outside (U_mf, V_t), central schemes)."""
    if rng.random() >= 0.5:
        return False
    if "fluid" in sections:
        present.add("fluid")
    for p in SUSPENSION:
        ref = keys[p].default
        if p in values and isinstance(ref, float) and ref > 0:
            values[p] = ref * 10 ** rng.uniform(-0.1, 0.1)
    if "closures.packing_fraction" in values:
        values["closures.packing_fraction"] = rng.uniform(0.6, 0.7)
    values.pop("closures.richardson_zaki_exponent", None)  # derived from V_t
    values.pop("twofluid.length", None)  # derived: twice the bed height
    if "particles.count" in values:
        values["particles.count"] = int(round(2500 * 10 ** rng.uniform(-0.5, 0.3)))
    if values.get("twofluid.scheme", "muscl") != "muscl" and values.get("twofluid.boundary", "piston") == "piston":
        values["twofluid.scheme"] = "muscl"
    return True


def draw_twofluid(rng, schema):
    keys = keys_by_path(schema)
    sections = ss.DEFAULT_SECTIONS
    present, values = ss.draw_values(rng, schema, sections, adjust_key=budget_adjust(TWOFLUID_WINDOWS),
                                     always={"twofluid.end_time"})
    make_viable(rng, present, values, keys, sections)
    twofluid_fixups(rng, values, keys)
    args = [[False, ["twofluid", "{scene}", "--json", "--out", "{out}"]]]
    return with_scene("twofluid", sections, present, values, args, json_stdout=True)


def draw_global(rng, schema):
    keys = keys_by_path(schema)
    sections = ss.DEFAULT_SECTIONS
    windows = dict(TWOFLUID_WINDOWS)
    windows["twofluid.cells"] = {"hi": 128, "default": 64}
    present, values = ss.draw_values(rng, schema, sections, adjust_key=budget_adjust(windows),
                                     always={"twofluid.cells", "twofluid.end_time"})
    if make_viable(rng, present, values, keys, sections):
        values.pop("twofluid.boundary", None)  # global analyses the piston bed only
    twofluid_fixups(rng, values, keys)  # stability global reads the twofluid run keys too
    args = [[False, ["stability", "global", "{scene}", "--json", "--out", "{out}"]]]
    cells = values["twofluid.cells"]
    u = rng.random()
    if u < 0.7:
        args.append([True, ["--modes", str(rng.randint(0, 12))]])
    elif u < 0.8:
        args.append([True, ["--modes", str(rng.choice([2 * cells, 2 * cells + 1, -1, 0]))]])
    if rng.random() < 0.3:
        fs = [10 ** rng.uniform(-1, 1.3) for _ in range(rng.randint(1, 2))]
        args.append([True, ["--frequencies", ",".join(repr(f) for f in fs)]])
    return with_scene("global", sections, present, values, args, json_stdout=True)


def draw_map(rng, schema):
    keys = keys_by_path(schema)
    sections = ss.DEFAULT_SECTIONS
    present, values = ss.draw_values(rng, schema, sections)

    def applies(path):
        k = keys[path]
        if k.section not in present:
            return False
        return not k.selector or value_of(values, keys, k.selector) in k.selector_values

    axes, specs = [], []
    for flag in ("--x", "--y"):
        u = rng.random()
        ok = [p for p in SWEEPABLE if applies(p)]
        if u < 0.9 and ok:
            path = rng.choice(ok)
        else:
            path = rng.choice([p for p, k in keys.items() if k.kind in ("number", "integer")])
        k = keys[path]
        style = draw_style(rng)
        lo = float(ss.draw_number(rng, k, style))
        hi = float(ss.draw_number(rng, k, style))
        if rng.random() < 0.6 and lo > hi:
            lo, hi = hi, lo
        n = rng.randint(1, 30) if rng.random() < 0.95 else rng.choice([0, -1, 31])
        axes.append((path, lo, hi, n))
        specs.append([False, [flag, "%s=%r:%r:%d" % (path, lo, hi, n)]])
    args = [[False, ["stability", "map", "{scene}", "--json", "--out", "{out}"]]] + specs
    return with_scene("map", sections, present, values, args, json_stdout=True, axes=axes)


DEM_WINDOWS = {
    "particles.count": {"hi": 300, "default": 150},
    "dem.duration": {"hi": 0.3, "default": 0.2},
    "dem.settle_max_time": {"hi": 0.3, "default": 0.15},
    "dem.settle_check_interval": {"hi": 0.3, "default": 0.05},
    "dem.fluidize_time": {"hi": 0.3, "default": 0.15},
    "dem.threads": {"hi": 2},
}
COST_KEYS = {"twofluid.end_time", "twofluid.output_interval", "twofluid.checkpoint_interval",
             "twofluid.cells", "twofluid.fixed_step", "twofluid.method", "particles.count", "dem.duration",
             "dem.settle_max_time", "dem.settle_check_interval", "dem.fluidize_time", "dem.threads",
             "dem.snapshot_interval", "dem.png_interval", "dem.statistics_interval", "dem.field_interval",
             "dem.checkpoint_interval", "dem.normal_stiffness", "dem.steps_per_collision"}
PARTICLE_STEPS, STEPS, FLUID_CELL_STEPS = 3e7, 5e5, 1e7


def dem_cost(values, keys, fluid):
    """(particle-steps, steps, fluid cell-steps) estimated as dem/src/parameters.cpp derives dt."""
    v = lambda p: value_of(values, keys, p)  # noqa: E731
    d, rho, e = v("particles.diameter"), v("particles.density"), v("dem.restitution")
    m_pair = 0.5 * rho * math.pi / 6 * d ** 3
    pi2_log2 = math.pi ** 2 + math.log(e) ** 2
    if "dem.normal_stiffness" in values:
        kn = values["dem.normal_stiffness"]
    elif "dem.collision_time" in values:
        kn = m_pair * pi2_log2 / values["dem.collision_time"] ** 2
    else:
        kn = 1000.0
    tc = math.sqrt(pi2_log2 * m_pair / kn) if kn > 0 else math.inf
    dts = [values["dem.time_step"]] if "dem.time_step" in values else []
    dts.append(tc / values.get("dem.steps_per_collision", 50.0))
    dt = max(min(dts), 1e-300)
    t = phase_times(values, keys, fluid)
    total = sum(t)
    psteps = v("particles.count") * total / dt
    fsteps = 0.0
    if fluid:
        cs = values.get("fluid.cell_size", 2.5 * d)
        ch = values.get("fluid.cell_height", cs)
        cells = (v("channel.width") / cs) * (v("dem.container_height") / ch)
        fsteps = cells * total / max(v("fluid.time_step"), dt)
    return psteps, total / dt, fsteps


def phase_times(values, keys, fluid):
    v = lambda p: value_of(values, keys, p)  # noqa: E731
    settle = 0.0
    if v("dem.settle"):
        check, longest = v("dem.settle_check_interval"), v("dem.settle_max_time")
        settle = longest + check  # checks at whole intervals: at most one past settle_max_time
    return [settle, v("dem.fluidize_time") if fluid else 0.0, v("dem.duration")]


def draw_dem(rng, schema, fluid):
    keys = keys_by_path(schema)
    sections = DEM_SECTIONS if fluid else [s for s in DEM_SECTIONS if s != "fluid"]
    prob = {"dem": 0.97, "fluid": 1.0, "base": 0.7 if fluid else 0.85}
    always = {"particles.count", "dem.duration", "dem.settle_max_time", "dem.settle_check_interval"}
    if fluid:
        always.add("dem.fluidize_time")
    present, values = ss.draw_values(rng, schema, sections, optional_probability=prob,
                                     adjust_key=budget_adjust(DEM_WINDOWS), always=always)
    if rng.random() < 0.5:  # viable: the refusals that otherwise take most dem draws
        for p in SUSPENSION + ["dem.neighbour_skin", "dem.initial_overlap_tolerance", "channel.width"]:
            ref = keys[p].default
            if p in values and isinstance(ref, float) and ref > 0:
                values[p] = ref * 10 ** rng.uniform(-0.1, 0.1)
        values.pop("dem.collision_time", None)  # derived from k_n (both given is refused)
        if values.get("dem.steps_per_collision", 50.0) < 20.0:
            values.pop("dem.steps_per_collision")
        for p in ("fluid.cell_size", "fluid.cell_height", "fluid.smoothing_width"):  # derived from d
            values.pop(p, None)
        if "fluid.time_step" in values:
            values["fluid.time_step"] = 5e-4 * 10 ** rng.uniform(-0.3, 0.1)
        values.pop("dem.time_step", None)  # derived: t_c / steps_per_collision
        if values.get("dem.initial_condition") == "file":
            values["dem.initial_condition"] = "lattice"
            values.pop("dem.initial_file", None)
        present.add("dem")
    # The budget: scale the phases down together (settle check interval with them).
    try:
        psteps, steps, fsteps = dem_cost(values, keys, fluid)
        scale = min(1.0, PARTICLE_STEPS / max(psteps, 1e-300), STEPS / max(steps, 1e-300),
                    FLUID_CELL_STEPS / max(fsteps, 1e-300))
    except (ValueError, OverflowError, ZeroDivisionError):
        scale = 1.0
    if scale < 1.0:
        for p in ("dem.duration", "dem.settle_max_time", "dem.settle_check_interval", "dem.fluidize_time"):
            if p in values:
                values[p] = max(values[p] * scale, 5e-324) if keys[p].lo_open else values[p] * scale
    duration = value_of(values, keys, "dem.duration")
    total = sum(phase_times(values, keys, fluid))
    limits = {"dem.snapshot_interval": duration / 30, "dem.png_interval": duration / 3,
              "dem.statistics_interval": duration / 3000, "dem.checkpoint_interval": total / 5}
    slab = value_of(values, keys, "dem.field_slab")
    slabs = value_of(values, keys, "dem.container_height") / slab if slab > 0 else 1
    limits["dem.field_interval"] = duration * max(slabs, 1.0) / 3e5
    for p, lo in limits.items():
        x = value_of(values, keys, p)
        if x != 0 and x < lo and math.isfinite(lo) and "dem" in present:
            values[p] = lo * 10 ** rng.uniform(0, 0.5)
    command = "cfd-dem" if fluid else "dem"
    args = [[False, ["dem", "{scene}", "--json", "--out", "{out}"]]]
    return with_scene(command, sections, present, values, args, json_stdout=True)


# --- base runs for analyze and fit ---------------------------------------------------------

TF_BASE = """[particles]
diameter = 1.0e-3
density = 2500.0
count = 2500

[fluid]
density = 1000.0
viscosity = 1.0e-3
superficial_velocity = 0.030
%s
[channel]
width = 0.02

[twofluid]
cells = 32
end_time = 8.0
output_interval = 0.01
checkpoint_interval = 0.0
probe_heights = [0.02, 0.04, 0.06]

[closures.particle_pressure]
model = "contact"
contact_scale = 0.2107
"""

CFD_BASE = """[particles]
diameter = 1.0e-3
density = 2500.0
count = %(count)d
%(fluid)s%(base)s
[channel]
width = 0.02

[dem]
normal_stiffness = 200.0
container_height = 0.06
settle_max_time = 0.3
settle_check_interval = 0.1
fluidize_time = %(fluidize)r
duration = %(duration)r
snapshot_interval = %(snapshots)r
statistics_interval = 0.01
png_interval = 0.0
checkpoint_interval = 0.0
field_interval = 0.01
probe_heights = [0.004, 0.008, 0.012]
"""


def base_runs(size):
    small = size == "ci"
    fluid = "\n[fluid]\nsuperficial_velocity = 0.030\n"
    runs = collections.OrderedDict()
    runs["tf-2hz"] = TF_BASE % "\n[base]\namplitude = 5.0e-4\nfrequency = 2.0\n"
    runs["tf-3hz"] = TF_BASE % "\n[base]\namplitude = 5.0e-4\nfrequency = 3.0\n"
    runs["tf-still"] = TF_BASE % ""
    runs["cfd-vibrated"] = CFD_BASE % {"count": 100 if small else 200, "fluid": fluid,
                                       "base": "\n[base]\namplitude = 1.0e-3\nfrequency = 2.0\n",
                                       "fluidize": 0.3, "duration": 3.0 if small else 5.0,
                                       "snapshots": 0.1}
    # The known bug's case: a 6 s still CFD-DEM run written with dem.snapshot_interval = 0.5
    # (analyze --frequency 2 used to stop at "fit: need at least 3 points").
    runs["cfd-still"] = CFD_BASE % {"count": 100 if small else 200, "fluid": fluid, "base": "",
                                    "fluidize": 0.3, "duration": 6.0, "snapshots": 0.5}
    if not small:
        runs["dem-dry"] = CFD_BASE % {"count": 200, "fluid": "",
                                      "base": "\n[base]\namplitude = 1.5e-3\nfrequency = 15.0\n",
                                      "fluidize": 0.0, "duration": 1.0, "snapshots": 0.02}
    return runs


def base_command(name):
    return ["twofluid", "scene.toml", "--out", name] if name.startswith("tf-") else \
        ["dem", "scene.toml", "--out", name]


def make_base_runs(ctx, size, failures):
    """Generates the base run directories once; returns {name: path}."""
    base = {}
    root = os.path.join(ctx.work, "base-runs")
    os.makedirs(root, exist_ok=True)
    for name, scene in base_runs(size).items():
        wd = os.path.join(root, "gen-" + name)
        os.makedirs(wd)
        with open(os.path.join(wd, "scene.toml"), "w") as f:
            f.write(scene)
        child = run_child([ctx.voidwave] + base_command(name), wd, TIMEOUT["base"] * ctx.timeout_scale,
                          ctx.memory_bytes)
        if child.code != 0 or child.timed_out:
            lines = child.stderr.strip().splitlines()
            failures.append(("base run " + name, "exit %d: %s" % (child.code, lines[-1] if lines else ""), None))
            continue
        os.rename(os.path.join(wd, name), os.path.join(root, name))
        base[name] = os.path.join(root, name)
        ctx.base_scenes[name] = scene
        print("  base run %s: %.1f s" % (name, child.seconds), flush=True)
    return base


def pick_runs(rng, names, kinds, k_max=3):
    pool = [n for n in names if any(n.startswith(p) for p in kinds)]
    if not pool:
        pool = list(names)
    k = min(len(pool), rng.choice([1, 1, 1, 2, 2, 3][: 2 * k_max]))
    return rng.sample(pool, k)


def number_edge(rng, lo, hi, integer=False, log=False, invalid=()):
    """A value in [lo, hi] (log-uniform if asked), at an edge 15 %, outside (invalid) 10 %."""
    u = rng.random()
    if u < 0.1 and invalid:
        return rng.choice(invalid)
    if u < 0.25:
        x = rng.choice([lo, hi])
    elif log and lo > 0:
        x = math.exp(rng.uniform(math.log(lo), math.log(hi)))
    else:
        x = rng.uniform(lo, hi)
    if integer:
        return str(int(round(x))) if not isinstance(x, str) else x
    return repr(float(x)) if not isinstance(x, str) else x


def draw_analyze(rng, names):
    still = [n for n in names if n.endswith("still")]
    u = rng.random()
    if u < 0.45:
        runs = pick_runs(rng, names, ["tf-2hz", "tf-3hz"])
    elif u < 0.75:
        runs = pick_runs(rng, names, ["cfd-", "dem-"])
    else:
        runs = pick_runs(rng, names, [""], 2)
    args = [[False, ["analyze"] + runs + ["--json"]]]
    still_run = any(r.endswith("still") for r in runs)
    opt = lambda *t: args.append([True, list(t)])  # noqa: E731
    if still_run or rng.random() < 0.4:
        opt("--frequency", number_edge(rng, 0.1, 20.0, log=True, invalid=("0", "-1", "1e6", "5e-324")))
    if still and rng.random() < 0.3:
        opt("--noise", rng.choice(still))
    if rng.random() < 0.2:
        opt("--ensemble-out", "ensemble-out")
    if rng.random() < 0.4:
        opt("--cycles-per-block", number_edge(rng, 1, 8, integer=True, invalid=("0", "-1", "1000")))
    if rng.random() < 0.4:
        opt("--resamples", number_edge(rng, 2, 500, integer=True, log=True, invalid=("0", "1", "-5")))
    if rng.random() < 0.5:
        opt("--discard", number_edge(rng, 0.0, 7.0, invalid=("-1", "1e9", "nan")))
    if rng.random() < 0.4:
        opt("--bins", number_edge(rng, 1, 100, integer=True, log=True, invalid=("0", "-3", "100000")))
    if rng.random() < 0.3:
        opt("--fit-bottom", number_edge(rng, 0.0, 0.1, invalid=("-0.5", "10", "inf")))
    if rng.random() < 0.3:
        opt("--dispersion-lags", number_edge(rng, 0.0, 4.0, invalid=("-1", "1e9", "nan")))
    if rng.random() < 0.2:
        start = number_edge(rng, 0.0, 6.0)
        step = number_edge(rng, 0.01, 2.0, log=True, invalid=("0", "-1"))
        count = number_edge(rng, 1, 5, integer=True, invalid=("0",))
        opt("--frames", "%s:%s:%s" % (start, step, count))
    return {"command": "analyze", "scene": None, "args": args, "runs": sorted(set(runs) | set(
        t for g in args for t in g[1] if t in names)), "json_stdout": True}


FAMILY_KEYS = {"linear": ["closures.particle_pressure.slope"],
               "contact": ["closures.particle_pressure.contact_scale"],
               "kinetic": ["closures.particle_pressure.scale", "closures.particle_pressure.exponent"],
               "kinetic-contact": ["closures.particle_pressure.scale", "closures.particle_pressure.exponent",
                                   "closures.particle_pressure.contact_scale"],
               "constant": ["closures.particle_viscosity.value"],
               "divergent": ["closures.particle_viscosity.value", "closures.particle_viscosity.exponent"]}


def draw_fit(rng, names):
    method = rng.choice(["stress", "response", "waveform"])
    if method == "stress":
        runs = pick_runs(rng, names, ["cfd-", "dem-"] if rng.random() < 0.85 else ["tf-"])
    else:
        runs = pick_runs(rng, names, ["tf-2hz", "tf-3hz"] if rng.random() < 0.85 else [""], 2)
    args = [[False, ["fit"] + runs]]
    opt = lambda *t: args.append([True, list(t)])  # noqa: E731
    if rng.random() < 0.92:
        opt("--method", method)
    elif rng.random() < 0.5:
        opt("--method", "bogus")
    out = "closures.toml"
    if rng.random() < 0.8:
        out = rng.choice(["fitted.toml", "sub/fitted.toml"]) if rng.random() < 0.2 else "fitted.toml"
        args.append([False, ["--out", out]])
    pressure = viscosity = None
    if rng.random() < 0.4:
        pressure = rng.choice(["linear", "contact", "kinetic", "kinetic-contact"] + (["quadratic"] if rng.random() < 0.1 else []))
        opt("--pressure", pressure)
    if rng.random() < 0.4:
        viscosity = rng.choice(["constant", "divergent"] + (["power"] if rng.random() < 0.1 else []))
        opt("--viscosity", viscosity)
    if rng.random() < 0.3:
        fam = FAMILY_KEYS.get(pressure or "contact", []) + FAMILY_KEYS.get(viscosity or "constant", [])
        key = rng.choice(fam + ["closures.bogus"]) if rng.random() < 0.1 else rng.choice(fam)
        opt("--start", "%s=%s" % (key, number_edge(rng, 1e-3, 1e3, log=True,
                                                    invalid=("0", "-1", "nan", "inf", "1e308", "x"))))
    if rng.random() < 0.4:
        opt("--packing", rng.choice(["measured", "scene"]) if rng.random() < 0.95 else "guess")
    if rng.random() < 0.4:
        opt("--discard", number_edge(rng, 0.0, 7.0, invalid=("-1", "1e9", "nan")))
    cap = {"stress": 200, "response": 40, "waveform": 10}[method]
    if method != "stress" or rng.random() < 0.4:
        opt("--max-iterations", number_edge(rng, 1, cap, integer=True, invalid=("0", "-1")))
    if rng.random() < 0.3:
        opt("--print")
    return {"command": "fit", "scene": None, "args": args, "runs": runs, "fit_out": out}


def draw_case(command, rng, schema, names):
    if command == "twofluid":
        return draw_twofluid(rng, schema)
    if command == "global":
        return draw_global(rng, schema)
    if command == "map":
        return draw_map(rng, schema)
    if command in ("dem", "cfd-dem"):
        return draw_dem(rng, schema, command == "cfd-dem")
    if command == "analyze":
        return draw_analyze(rng, names)
    if command == "fit":
        return draw_fit(rng, names)
    raise ValueError(command)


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
