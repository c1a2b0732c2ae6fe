#!/usr/bin/env python3
"""stress_commands.py's draws: a case of each command from the scene schema (through
stress_stability.py's machinery), its cost kept within the time bounds, and the small base
runs that analyze and fit draws read. See stress_commands.py."""
import collections
import copy
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import stress_stability as ss  # noqa: E402
from stress_outputs import TIMEOUT, run_child  # noqa: E402

DEM_SECTIONS = ["particles", "fluid", "base", "channel", "closures", "dem"]

SWEEPABLE = ["particles.diameter", "particles.density", "fluid.density", "fluid.viscosity",
             "fluid.superficial_velocity", "base.frequency", "closures.added_mass",
             "closures.packing_fraction", "closures.richardson_zaki_exponent",
             "closures.particle_pressure.slope", "closures.particle_pressure.scale",
             "closures.particle_pressure.exponent", "closures.particle_pressure.contact_scale",
             "closures.particle_viscosity.value", "closures.particle_viscosity.exponent"]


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


# dem.steps_per_collision when neither it nor dem.time_step is given
# (dem/include/voidwave/dem/parameters.hpp).
DEFAULT_STEPS_PER_COLLISION = 20.0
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
    dts.append(tc / values.get("dem.steps_per_collision", DEFAULT_STEPS_PER_COLLISION))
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
        if values.get("dem.steps_per_collision", DEFAULT_STEPS_PER_COLLISION) < 20.0:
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
