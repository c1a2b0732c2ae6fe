#!/usr/bin/env python3
"""stress_commands.py's child processes and output checks: how a draw is run (its own
session, a time bound, a memory limit) and what its outputs must satisfy (every CSV, JSON,
TOML, VTK and LAMMPS data file finite, the per-command invariants). See stress_commands.py."""
import collections
import json
import math
import os
import re
import resource
import signal
import subprocess
import tempfile
import threading
import time
import tomllib

# Commands that checkpoint and stop on SIGTERM (common/interrupt.hpp): at the time bound
# they get SIGTERM and STOP_GRACE s to stop before they are killed ("slow", classify).
STOPPABLE = {"twofluid"}
STOP_GRACE = 5.0
TIMEOUT = {"twofluid": 60.0, "map": 20.0, "global": 60.0, "dem": 120.0, "cfd-dem": 120.0,
           "fit": 90.0, "analyze": 60.0, "base": 300.0, "stability": 10.0}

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


def case_tokens(case):
    return [t for g in case["args"] for t in g[1]]
