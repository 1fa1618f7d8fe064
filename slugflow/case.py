"""Case files: the single source of truth read by both simulators (dlm/ and cfddem/).

A case is a YAML file in CGS units; every dimensional key carries its unit in its name
(``viscosity_P``, ``size_cm``, ``mean_pressure_gradient_dyn_cm3`` ...).  ``load_case`` validates
the file against ``SCHEMA`` and returns a plain nested dict with every default filled in.
Problems raise ``CaseError`` with a one-line message naming the key, the value and the unit.

Conventions
-----------
* Axes are (x, y, z) = indices (0, 1, 2).  The thesis cases: walls in x, gravity along -x,
  flow along -z.
* ``forcing.mean_pressure_gradient_dyn_cm3`` is the imposed mean pressure gradient vector
  grad(p_mean); the fluid is driven by the body force  -grad(p_mean)  (so [0, 0, 100] drives the
  flow along -z, as in the thesis).
* Gravity acts on the particles' excess mass only; the fluid's own weight is balanced by a
  hydrostatic pressure that neither simulator needs to resolve.
* ``events`` change forcing, viscosity or particle density at given times (thesis cases C, D).
"""
from __future__ import annotations

import copy
import math
from pathlib import Path


import numpy as np

from slugflow import caseyaml
from slugflow.caseyaml import CaseYAMLError, short

# the largest magnitude a number in a case file may have (CGS; far beyond any physical case, small
# enough that products of a few of them stay finite)
MAX_MAGNITUDE = 1e15
MAX_PARTICLES = 1_000_000


def _yaml_load(text):
    return caseyaml.load(text)


class CaseError(ValueError):
    """Bad case input: the message is one line naming key, value and unit."""


# ----------------------------------------------------------------------------------------------
# Schema: nested dict of  key -> Field  or  key -> dict (a section).
# ----------------------------------------------------------------------------------------------
class Field:
    def __init__(self, kind, default=None, required=False, unit="", positive=False,
                 nonneg=False, choices=None, length=None, doc=""):
        self.kind = kind            # 'float', 'int', 'str', 'bool', 'vec3', 'list', 'axes3', 'any'
        self.default = default
        self.required = required
        self.unit = unit
        self.positive = positive
        self.nonneg = nonneg
        self.choices = choices
        self.length = length
        self.doc = doc


F = Field
SCHEMA = {
    "name": F("str", required=True),
    "description": F("str", default=""),
    "notes": F("list", default=[], doc="where the thesis is ambiguous and what was chosen"),
    "domain": {
        "size_cm": F("vec3", required=True, unit="cm", positive=True),
        "boundaries": F("axes3", default=["wall", "periodic", "periodic"],
                        choices=("wall", "periodic")),
    },
    "fluid": {
        "density_g_cm3": F("float", default=1.0, unit="g/cm^3", positive=True),
        "viscosity_P": F("float", required=True, unit="P", positive=True),
    },
    "forcing": {
        "mean_pressure_gradient_dyn_cm3": F("vec3", default=[0.0, 0.0, 0.0], unit="dyn/cm^3"),
        "gravity_cm_s2": F("vec3", default=[-981.0, 0.0, 0.0], unit="cm/s^2"),
    },
    "particles": {
        "radius_cm": F("float", default=0.1, unit="cm", positive=True),
        "density_g_cm3": F("float", default=1.01, unit="g/cm^3", positive=True),
        "arrangement": {
            "type": F("str", default="lattice", choices=("lattice", "list", "none")),
            # lattice: counts along x, y, z; centre spacing; centre of the first sphere
            "counts": F("list", default=[1, 1, 1], length=3),
            "spacing_cm": F("vec3", default=[0.0, 0.0, 0.0], unit="cm", nonneg=True),
            "first_center_cm": F("vec3", default=[0.0, 0.0, 0.0], unit="cm"),
            # list: explicit centres
            "positions_cm": F("list", default=[]),
            # initial-condition ensembles: a uniform random displacement in [-jitter, jitter] of
            # every centre component, drawn with numpy's default_rng(seed) (particle_positions);
            # bounded by jitter_limit_cm (docs/ensembles.md)
            "jitter_cm": F("float", default=0.0, unit="cm", nonneg=True),
            "seed": F("int", default=0, unit="-", nonneg=True),
        },
        # verification cases: 'free' (default), 'fixed' (held at rest) or 'prescribed'
        "motion": F("str", default="free", choices=("free", "fixed", "prescribed")),
        "prescribed_velocity_cm_s": F("vec3", default=[0.0, 0.0, 0.0], unit="cm/s"),
    },
    "contact": {
        # Hertz-Mindlin parameters shared by LIGGGHTS and dlm's matched-contact model
        "young_modulus_dyn_cm2": F("float", default=5.0e7, unit="dyn/cm^2", positive=True),
        "poisson_ratio": F("float", default=0.3, unit="-", nonneg=True),
        "restitution": F("float", default=0.9, unit="-", positive=True),
        "friction": F("float", default=0.3, unit="-", nonneg=True),
    },
    "run": {
        "end_time_s": F("float", required=True, unit="s", positive=True),
        "output_interval_s": F("float", default=0.01, unit="s", positive=True),
        "field_output_interval_s": F("float", default=0.1, unit="s", positive=True),
        "snapshot_times_s": F("list", default=[], doc="times of the particle-distribution figures"),
    },
    "events": F("list", default=[]),
    "dlm": {
        "h_cm": F("float", default=0.025, unit="cm", positive=True),
        "cfl": F("float", default=0.4, unit="-", positive=True),
        "dt_max_s": F("float", default=1.0e-3, unit="s", positive=True),
        "dt_min_s": F("float", default=1.0e-7, unit="s", positive=True),
        "indicator_width_h": F("float", default=0.0, unit="h", nonneg=True),
        "footprint_offset_h": F("float", default=0.25, unit="h",
                                doc="footprint radius = R + offset x h (dlm/geometry.py)"),
        "multiplier_memory": F("bool", default=True,
                               doc="apply the last constraint multiplier as a body force (dlm/constraint.py)"),
        "time_scheme": F("str", default="rotational", choices=("thesis", "incremental", "rotational"),
                         doc="pressure projection: thesis (non-incremental), incremental or "
                             "rotational pressure correction (dlm/timescheme.py, docs/scheme.md)"),
        "viscous_scheme": F("str", default="backward_euler", choices=("backward_euler", "crank_nicolson"),
                            doc="viscous step: backward Euler or Crank-Nicolson (dlm/timescheme.py, "
                                "docs/scheme.md section 7)"),
        "footprint": F("str", default="markers", choices=("radius", "volume", "markers"),
                       doc="surface markers with a smoothed kernel (markers, needs the coupling: "
                           "dlm/markers.py; docs/scheme.md, sections 6 and 11), or a sharp grid "
                           "footprint: the points within R + offset (radius), or as many points as "
                           "that sphere holds cells, nearest first (volume)"),
        "marker_retraction_h": F("float", default=0.367, unit="h", nonneg=True,
                                 doc="markers: the shell lies at R - retraction x h (calibrated on "
                                     "c = 0.064 at d/h = 16, docs/scheme.md section 6)"),
        "multiplier_memory_extrapolation": F("str", default="prescribed", choices=("none", "prescribed", "all"),
                                             doc="multipliers extrapolated linearly in time for no, "
                                                 "fixed/prescribed, or all particles (docs/scheme.md)"),
        "multiplier_memory_frame": F("str", default="body", choices=("body", "grid"),
                                     doc="body: the stored multipliers move with the particle; grid: "
                                         "they stay at their grid points (frame-dependent; docs/scheme.md)"),
        "coupling_iterations": F("int", default=2, unit="-", nonneg=True,
                                 doc="GMRES iterations of the implicit coupling per step; 0 = off "
                                     "(dlm/coupling.py, docs/scheme.md)"),
        "coupling_tolerance": F("float", default=1.0e-3, unit="-", positive=True,
                                doc="the coupling stops once its residual has fallen by this factor"),
        "collision": {
            # thesis: eqs 12-13 repulsion; hertz: the matched contact law of the CFD-DEM reference
            # (contact: section; dlm/particles/hertz.py); none: no collision force
            "model": F("str", default="thesis", choices=("thesis", "hertz", "none")),
            "range_h": F("float", default=1.5, unit="h", positive=True),
            "eps_w": F("float", default=1.0e-5, unit="cm^3/dyn", positive=True),
            "eps_p": F("float", default=2.0e-5, unit="cm^3/dyn", positive=True),
            "substeps": F("int", default=20, unit="-", positive=True),
            # 'trapezoid': X^{n+1} = X^n + dt (U^n + U^{n+1})/2; 'thesis': eq. 31 as printed, which
            # adds the collision displacement a second time (docs/design.md, "Position update")
            "position_update": F("str", default="trapezoid", choices=("trapezoid", "thesis")),
        },
        "checkpoint_every_steps": F("int", default=500, unit="steps", positive=True),
        "threads": F("int", default=0, unit="-", nonneg=True, doc="0 = all cores"),
    },
    "cfddem": {
        "cell_size_cm": F("float", default=0.2, unit="cm", positive=True),
        "dt_s": F("float", default=2.0e-4, unit="s", positive=True),
        "coupling_interval": F("int", default=20, unit="steps", positive=True),
        "drag": F("str", default="difelice", choices=("difelice", "beetstra", "ergun"),
                  doc="ergun: packed beds only (verification)"),
        "smoothing_length_cm": F("float", default=0.5, unit="cm", positive=True),
        "wall_layer": F("str", default="brinkman", choices=("resolved", "brinkman"),
                        doc="brinkman: the wall shear of the bed's unresolved Brinkman layer "
                            "(cfddem/src/wallLayer.H); resolved: the mesh's own"),
        "young_modulus_softening": F("float", default=1.0, unit="-", positive=True),
    },
}

# keys an event may change, with their unit (the same as in the case file)
EVENT_KEYS = {
    "forcing.gravity_cm_s2": "cm/s^2",
    "forcing.mean_pressure_gradient_dyn_cm3": "dyn/cm^3",
    "fluid.viscosity_P": "P",
    "particles.density_g_cm3": "g/cm^3",
}

AXES = "xyz"


def event_values(case) -> dict:
    """{key: value} of the EVENT_KEYS at t = 0, in the case file's units (events then replace them)."""
    out = {}
    for key in EVENT_KEYS:
        section, name = key.split(".")
        out[key] = case[section][name]
    return out


def _fail(src, key, value, unit, why):
    u = f" {unit}" if unit and unit != "-" else ""
    raise CaseError(f"{src}: key '{key}' = {short(value)}{u}: {why}")


def _is_number(v):
    if not isinstance(v, (int, float)) or isinstance(v, bool):
        return False
    try:
        return math.isfinite(v) and abs(v) <= MAX_MAGNITUDE
    except OverflowError:       # an int too large for a float
        return False


def _check_field(src, key, f: Field, v):
    if f.kind == "float":
        if not _is_number(v):
            _fail(src, key, v, f.unit, f"expected a finite number of magnitude <= {MAX_MAGNITUDE:g}")
        v = float(v)
    elif f.kind == "int":
        if not isinstance(v, int) or isinstance(v, bool):
            _fail(src, key, v, f.unit, "expected an integer")
        if abs(v) > MAX_MAGNITUDE:
            _fail(src, key, v, f.unit, f"must be <= {MAX_MAGNITUDE:g}")
    elif f.kind == "str":
        if not isinstance(v, str):
            _fail(src, key, v, f.unit, "expected a string")
    elif f.kind == "bool":
        if not isinstance(v, bool):
            _fail(src, key, v, f.unit, "expected true or false")
    elif f.kind == "vec3":
        if not (isinstance(v, (list, tuple)) and len(v) == 3 and all(_is_number(c) for c in v)):
            _fail(src, key, v, f.unit, f"expected a list of 3 finite numbers [x, y, z] of magnitude "
                  f"<= {MAX_MAGNITUDE:g}")
        v = [float(c) for c in v]
    elif f.kind == "axes3":
        if not (isinstance(v, (list, tuple)) and len(v) == 3):
            _fail(src, key, v, f.unit, "expected a list of 3 entries [x, y, z]")
        for c in v:
            if c not in f.choices:
                _fail(src, key, v, f.unit, f"each entry must be one of {', '.join(f.choices)}")
        v = list(v)
    elif f.kind == "list":
        if not isinstance(v, list):
            _fail(src, key, v, f.unit, "expected a list")
        if f.length is not None and len(v) != f.length:
            _fail(src, key, v, f.unit, f"expected {f.length} entries")
    if f.choices is not None and f.kind == "str" and v not in f.choices:
        _fail(src, key, v, f.unit, f"must be one of {', '.join(f.choices)}")
    vals = v if f.kind == "vec3" else [v]
    if f.positive and any(c <= 0 for c in vals):
        _fail(src, key, v, f.unit, "must be > 0")
    if f.nonneg and any(c < 0 for c in vals):
        _fail(src, key, v, f.unit, "must be >= 0")
    return v


def _validate_section(src, prefix, schema, data):
    if not isinstance(data, dict):
        _fail(src, prefix.rstrip("."), data, "", "expected a mapping")
    out = {}
    for k in data:
        if k not in schema:
            _fail(src, short(prefix + str(k))[1:-1], data[k], "", "unknown key")
    for k, spec in schema.items():
        key = prefix + k
        if isinstance(spec, dict):
            sub = data.get(k)
            out[k] = _validate_section(src, key + ".", spec, {} if sub is None else sub)
        elif k in data:
            out[k] = _check_field(src, key, spec, data[k])
        elif spec.required:
            _fail(src, key, None, spec.unit, "required key is missing")
        else:
            out[k] = copy.deepcopy(spec.default)
    return out


def _field_at(dotted):
    spec = SCHEMA
    for part in dotted.split("."):
        if not isinstance(spec, dict) or part not in spec:
            return None
        spec = spec[part]
    return spec


def apply_overrides(raw: dict, overrides, src="--set") -> dict:
    """Apply ``key.sub=value`` strings (values parsed as YAML) to a raw case dict."""
    raw = copy.deepcopy(raw)
    for item in overrides or []:
        if "=" not in item:
            raise CaseError(f"{src}: {short(item)}: expected key=value")
        key, text = item.split("=", 1)
        key = key.strip()
        if not isinstance(raw, dict):
            raise CaseError(f"{src}: key '{key}': the case file's top level is not a mapping")
        if _field_at(key) is None or isinstance(_field_at(key), dict):
            raise CaseError(f"{src}: key {short(key)} = {short(text)}: unknown key")
        try:
            value = _yaml_load(text)
        except CaseYAMLError as exc:
            raise CaseError(f"{src}: key '{key}' = {short(text)}: not valid YAML ({exc})")
        node = raw
        parts = key.split(".")
        for part in parts[:-1]:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise CaseError(f"{src}: key '{key}': parent is not a mapping")
        node[parts[-1]] = value
    return raw


def _validate_events(src, events, case):
    out = []
    for n, ev in enumerate(events):
        where = f"events[{n}]"
        if not isinstance(ev, dict) or set(ev) - {"time_s", "set", "note"} or "time_s" not in ev \
                or "set" not in ev:
            _fail(src, where, ev, "", "expected a mapping with time_s, set (and optional note)")
        t = ev["time_s"]
        if not _is_number(t) or t < 0:
            _fail(src, where + ".time_s", t, "s", "must be a number >= 0")
        if not isinstance(ev["set"], dict) or not ev["set"]:
            _fail(src, where + ".set", ev["set"], "", "expected a non-empty mapping")
        changes = {}
        for key, v in ev["set"].items():
            if key not in EVENT_KEYS:
                _fail(src, f"{where}.set.{key}", v, "",
                      "an event may change only " + ", ".join(EVENT_KEYS))
            changes[key] = _check_field(src, f"{where}.set.{key}", _field_at(key), v)
        out.append({"time_s": float(t), "set": changes, "note": str(ev.get("note", ""))})
    out.sort(key=lambda e: e["time_s"])
    if out and out[-1]["time_s"] > case["run"]["end_time_s"]:
        _fail(src, "events", out[-1]["time_s"], "s", "event after run.end_time_s")
    return out


def arrangement_positions(case) -> np.ndarray:
    """The unperturbed centres (N, 3) in cm: the lattice or the listed centres."""
    arr = case["particles"]["arrangement"]
    if arr["type"] == "none":
        return np.zeros((0, 3))
    if arr["type"] == "list":
        return np.asarray(arr["positions_cm"], dtype=float).reshape(-1, 3)
    counts = arr["counts"]
    grids = [arr["first_center_cm"][a] + arr["spacing_cm"][a] * np.arange(counts[a])
             for a in range(3)]
    X, Y, Z = np.meshgrid(*grids, indexing="ij")
    return np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])


def particle_positions(case) -> np.ndarray:
    """Initial sphere centres (N, 3) in cm, identical for every simulator: the arrangement plus,
    with ``jitter_cm`` > 0, a displacement uniform in [-jitter, jitter] per component drawn from
    ``numpy.random.default_rng(seed)`` (a pure function of the case); centres are wrapped into
    [0, L) along periodic axes.  Both simulators call this function and nothing else."""
    X = arrangement_positions(case)
    arr = case["particles"]["arrangement"]
    jitter = float(arr.get("jitter_cm", 0.0))
    if jitter > 0 and len(X):
        rng = np.random.default_rng(int(arr.get("seed", 0)))
        X = X + rng.uniform(-jitter, jitter, size=X.shape)
        L = np.asarray(case["domain"]["size_cm"], dtype=float)
        for a, b in enumerate(case["domain"]["boundaries"]):
            if b == "periodic":
                X[:, a] %= L[a]
    return X


def positions_digest(case) -> str:
    """First 16 hex digits of the sha256 of the initial centres (float64, C order): recorded in
    run.json by both simulators, equal when they started from the same positions."""
    import hashlib
    X = np.ascontiguousarray(particle_positions(case), dtype=np.float64)
    return hashlib.sha256(X.tobytes()).hexdigest()[:16]


def contact_ranges_cm(case) -> tuple[float, float]:
    """(pair, wall) surface gaps below which a collision force acts at t = 0.  dlm's thesis repulsion
    (eqs 12-13): rho = range_h x h between spheres, rho/2 to a wall (the distance to the image sphere
    is 2 x the centre's distance).  dlm's Hertz law, no collisions and LIGGGHTS (cfddem): overlap
    only, range 0.  The stricter of the two methods binds, since both start from the same positions."""
    col = case["dlm"]["collision"]
    if col["model"] != "thesis":
        return 0.0, 0.0
    rho = col["range_h"] * case["dlm"]["h_cm"]
    return rho, 0.5 * rho


def _worst_gaps(X, R, L, walls, jitter):
    """Smallest pair and wall surface gaps (cm) of centres X after any displacement of at most
    `jitter` per component: a pair's separation d can shrink to sqrt(sum_a max(|d_a| - 2 jitter, 0)^2)
    (the distance from the origin to the box d + [-2 jitter, 2 jitter]^3), a wall gap by jitter."""
    wall = math.inf
    for a in range(3):
        if walls[a] and len(X):
            wall = min(wall, float(np.min(np.minimum(X[:, a], L[a] - X[:, a]))) - R - jitter)
    pair = math.inf
    if len(X) > 1:
        d = np.abs(X[:, None, :] - X[None, :, :])
        for a in range(3):
            if not walls[a]:
                d[..., a] = np.minimum(d[..., a] % L[a], L[a] - d[..., a] % L[a])
        shrunk = np.sqrt((np.maximum(d - 2 * jitter, 0.0) ** 2).sum(-1))
        shrunk[np.diag_indices(len(X))] = math.inf
        pair = float(shrunk.min()) - 2 * R
    # a sphere and its own periodic image move together: their gap does not change
    return pair, wall


def _jitter_test(case):
    X = arrangement_positions(case)
    R = case["particles"]["radius_cm"]
    L = np.asarray(case["domain"]["size_cm"], dtype=float)
    walls = [b == "wall" for b in case["domain"]["boundaries"]]
    rp, rw = contact_ranges_cm(case)
    ok = lambda j: all(g >= r and g > 0 for g, r in zip(_worst_gaps(X, R, L, walls, j), (rp, rw)))
    return ok, X, R, L, walls, rp, rw


def jitter_admissible(case, jitter) -> bool:
    """True when no displacement of at most `jitter` per component can bring a pair gap below the
    pair range or a wall gap below the wall range (contact_ranges_cm), nor make spheres touch."""
    return _jitter_test(case)[0](float(jitter))


def jitter_limit_cm(case) -> float:
    """Largest admissible jitter_cm (jitter_admissible): the bound holds for every seed.  Negative
    when the unperturbed arrangement already violates it."""
    ok, X, R, L, walls, rp, rw = _jitter_test(case)
    pair0, wall0 = _worst_gaps(X, R, L, walls, 0.0)
    if not ok(0.0):
        return min(pair0 - rp, wall0 - rw)
    lo, hi = 0.0, max(float(L.max()), 1e-300)
    for _ in range(200):                 # bisection on a monotone condition, to round-off
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
        if hi - lo <= 1e-15 * hi:
            break
    return lo


def _check_particles(src, case):
    arr = case["particles"]["arrangement"]
    if arr["type"] == "lattice":
        c = arr["counts"]
        if not all(isinstance(n, int) and not isinstance(n, bool) and n >= 1 for n in c):
            _fail(src, "particles.arrangement.counts", c, "", "expected 3 integers >= 1")
        if math.prod(c) > MAX_PARTICLES:
            _fail(src, "particles.arrangement.counts", c, "",
                  f"{math.prod(c)} spheres; at most {MAX_PARTICLES}")
    p = arr["positions_cm"]
    if arr["type"] == "list" or p:
        if len(p) > MAX_PARTICLES:
            _fail(src, "particles.arrangement.positions_cm", p, "cm", f"at most {MAX_PARTICLES} spheres")
        if not all(isinstance(q, list) and len(q) == 3 and all(_is_number(x) for x in q) for q in p):
            _fail(src, "particles.arrangement.positions_cm", p, "cm", "expected a list of [x, y, z]")
    jitter = arr["jitter_cm"]
    if jitter > 0 and not jitter_admissible(case, jitter):
        limit = jitter_limit_cm(case)
        rp, rw = contact_ranges_cm(case)
        _fail(src, "particles.arrangement.jitter_cm", jitter, "cm",
              f"too large: a displacement of up to {jitter:g} cm per component could bring a gap "
              f"below the contact range ({rp:.4g} cm between spheres, {rw:.4g} cm to a wall; "
              f"dlm.collision.range_h x dlm.h_cm for the thesis repulsion) or make spheres "
              f"overlap; " + (f"this arrangement allows at most {limit:.4g} cm" if limit >= 0 else
                              "the unperturbed arrangement is already closer than that range"))
    X = particle_positions(case)
    R = case["particles"]["radius_cm"]
    L = np.array(case["domain"]["size_cm"])
    walls = wall_axes(case)
    if len(X):
        for a in range(3):
            if 2 * R >= L[a]:
                _fail(src, "particles.radius_cm", R, "cm", f"a sphere of diameter {2 * R:.4g} cm does "
                      f"not fit in domain.size_cm[{a}] = {L[a]} cm" + ("" if walls[a] else
                                                                     " (it would overlap its own periodic image)"))
    for n, x in enumerate(X):
        for a in range(3):
            if walls[a] and not (R < x[a] < L[a] - R):
                _fail(src, f"particles[{n}].{AXES[a]}", float(x[a]), "cm",
                      f"sphere of radius {R} cm overlaps the wall (box 0..{L[a]} cm)")
            if not walls[a] and not (0.0 <= x[a] < L[a]):
                _fail(src, f"particles[{n}].{AXES[a]}", float(x[a]), "cm",
                      f"centre outside the periodic box 0..{L[a]} cm")
    if len(X) > 1:
        pair = closest_overlap(X, 2 * R, L, walls)
        if pair is not None:
            i, j, dist = pair
            _fail(src, f"particles[{i}]", X[i].tolist(), "cm",
                  f"overlaps particle {j} (centre distance {dist:.4g} cm <= 2R = {2 * R} cm)")


def closest_overlap(X, reach, L, walls):
    """(i, j, distance) of the closest pair of centres nearer than ``reach`` (periodic images along the
    axes that are not walls), or None.  A k-d tree: memory and time ~ N log N, not N^2."""
    from scipy.spatial import cKDTree
    L = np.asarray(L, dtype=float)
    # a wall axis gets a box twice as long, so no image comes within reach
    box = np.where(walls, 2 * L + 2 * reach, L)
    pts = np.mod(np.asarray(X, dtype=float), box)
    tree = cKDTree(pts, boxsize=box)
    pairs = tree.query_pairs(reach, output_type="ndarray")
    if not len(pairs):
        return None
    dist = _pair_dist(pts, pairs, box)
    k = int(np.argmin(dist))
    i, j = sorted(int(v) for v in pairs[k])
    return i, j, float(dist[k])


def _pair_dist(pts, pairs, box):
    d = np.abs(pts[pairs[:, 0]] - pts[pairs[:, 1]])
    d = np.minimum(d, box - d)
    return np.sqrt((d ** 2).sum(-1))


def validate(raw: dict, src="case") -> dict:
    if not isinstance(raw, dict):
        raise CaseError(f"{src}: expected a YAML mapping at top level")
    case = _validate_section(src, "", {k: v for k, v in SCHEMA.items() if k != "events"},
                             {k: v for k, v in raw.items() if k != "events"})
    if "events" in raw and not isinstance(raw["events"], list):
        _fail(src, "events", raw["events"], "", "expected a list")
    case["events"] = _validate_events(src, raw.get("events") or [], case)
    _check_run(src, case)
    _check_particles(src, case)
    _check_contact(src, case)
    return case


def _check_run(src, case):
    """Rules between keys that a single field's check cannot see."""
    run, c = case["run"], case["contact"]
    if run["output_interval_s"] > run["end_time_s"]:
        _fail(src, "run.output_interval_s", run["output_interval_s"], "s",
              f"longer than run.end_time_s = {run['end_time_s']} s (slug.csv would hold t = 0 only)")
    for n, t in enumerate(run["snapshot_times_s"]):
        if not _is_number(t) or t < 0:       # later than end_time_s: left out by the figures
            _fail(src, f"run.snapshot_times_s[{n}]", t, "s", "expected a time >= 0")
    run["snapshot_times_s"] = [float(t) for t in run["snapshot_times_s"]]
    if not 0 < c["restitution"] <= 1:
        _fail(src, "contact.restitution", c["restitution"], "", "must be in (0, 1]")
    if not 0 <= c["poisson_ratio"] < 0.5:
        _fail(src, "contact.poisson_ratio", c["poisson_ratio"], "", "must be in [0, 0.5)")
    if c["friction"] > 10:
        _fail(src, "contact.friction", c["friction"], "", "must be in [0, 10]")
    off = case["dlm"]["footprint_offset_h"]
    if not -1.0 <= off <= 2.0:
        _fail(src, "dlm.footprint_offset_h", off, "h", "must be in [-1, 2] (footprint radius R + offset h)")
    if case["dlm"]["coupling_iterations"] and not case["dlm"]["multiplier_memory"]:
        _fail(src, "dlm.coupling_iterations", case["dlm"]["coupling_iterations"], "",
              "the implicit coupling stores its forcing with the multipliers; needs dlm.multiplier_memory: true")
    if case["dlm"]["footprint"] == "markers" and not case["dlm"]["coupling_iterations"]:
        _fail(src, "dlm.footprint", "markers", "",
              "needs the implicit coupling (dlm.coupling_iterations > 0): the markers have no closed form")
    if case["dlm"]["footprint"] == "markers" and not (
            case["dlm"]["marker_retraction_h"] * case["dlm"]["h_cm"] < case["particles"]["radius_cm"]):
        _fail(src, "dlm.marker_retraction_h", case["dlm"]["marker_retraction_h"], "h",
              "must leave the marker shell inside the sphere (retraction x h < particles.radius_cm)")
    if case["dlm"]["footprint"] == "markers" and case["particles"]["motion"] == "free" \
            and case["particles"]["arrangement"]["type"] != "none":
        rho_l = case["fluid"]["density_g_cm3"]
        densities = [("particles.density_g_cm3", case["particles"]["density_g_cm3"])] + [
            (f"events[{n}].set.particles.density_g_cm3", ev["set"]["particles.density_g_cm3"])
            for n, ev in enumerate(case["events"]) if "particles.density_g_cm3" in ev["set"]]
        for key, rho in densities:
            if not rho > rho_l:
                _fail(src, key, rho, "g/cm^3",
                      f"free spheres with dlm.footprint: markers must be denser than the fluid "
                      f"({rho_l} g/cm^3: the coupling weighs their excess mass); use dlm.footprint: radius")
    if not case["dlm"]["coupling_tolerance"] < 1:
        _fail(src, "dlm.coupling_tolerance", case["dlm"]["coupling_tolerance"], "",
              "must be below 1 (the factor by which the coupling's residual falls)")
    if case["dlm"]["dt_min_s"] > case["dlm"]["dt_max_s"]:
        _fail(src, "dlm.dt_min_s", case["dlm"]["dt_min_s"], "s",
              f"above dlm.dt_max_s = {case['dlm']['dt_max_s']} s")


def _check_contact(src, case):
    col = case["dlm"]["collision"]
    if col["model"] == "hertz" and col["position_update"] == "thesis":
        _fail(src, "dlm.collision.position_update", "thesis", "",
              "eq. 31 belongs to the thesis repulsion; use trapezoid with model hertz")


def load_case(path, overrides=None) -> dict:
    """Read, override (``["key=value", ...]``) and validate a case file."""
    path = Path(path)
    src = path.name or str(path)
    try:
        if path.is_dir():
            raise CaseError(f"{src}: is a directory, not a case file")
        with open(path, "rb") as fh:
            data = fh.read(caseyaml.MAX_BYTES + 1)
    except OSError as exc:
        raise CaseError(f"{src}: cannot read case file ({exc.strerror or exc})")
    try:
        raw = _yaml_load(caseyaml.decode(data))
    except CaseYAMLError as exc:
        raise CaseError(f"{src}: not a valid case file: {exc}")
    if raw is not None and not isinstance(raw, dict):
        raise CaseError(f"{src}: expected a YAML mapping (key: value lines) at top level, "
                        f"found a {type(raw).__name__}")
    raw = apply_overrides(raw or {}, overrides, src=src + " --set")
    return validate(raw, src)


# ----------------------------------------------------------------------------------------------
# Derived quantities
# ----------------------------------------------------------------------------------------------
def wall_axes(case) -> tuple:
    """Per axis: True for walls at 0 and L, False for periodic."""
    return tuple(b == "wall" for b in case["domain"]["boundaries"])


def flow_axis(case) -> int:
    g = np.abs(case["forcing"]["mean_pressure_gradient_dyn_cm3"])
    return int(np.argmax(g))


def wall_height(case) -> float:
    """Distance between the walls normal to gravity (the thesis's channel height h)."""
    g = np.abs(case["forcing"]["gravity_cm_s2"])
    return case["domain"]["size_cm"][int(np.argmax(g))]


def reynolds_thesis(case, gradient=None) -> float:
    """Thesis ch. 5: Re = R h^2/(8 mu^2) * dp/dx  (fluid density 1 g/cm^3 implied)."""
    G = gradient if gradient is not None else np.linalg.norm(
        case["forcing"]["mean_pressure_gradient_dyn_cm3"])
    mu = case["fluid"]["viscosity_P"]
    return case["particles"]["radius_cm"] * wall_height(case) ** 2 / (8 * mu ** 2) * G


def reynolds_particle(case, gradient=None) -> float:
    """Our definition: particle Reynolds number rho_L U_max (2R) / mu with the clear-channel
    plane-Poiseuille centreline velocity U_max = G H^2 / (8 mu)."""
    G = gradient if gradient is not None else np.linalg.norm(
        case["forcing"]["mean_pressure_gradient_dyn_cm3"])
    mu = case["fluid"]["viscosity_P"]
    rho = case["fluid"]["density_g_cm3"]
    umax = G * wall_height(case) ** 2 / (8 * mu)
    return rho * umax * 2 * case["particles"]["radius_cm"] / mu
