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

import re

import numpy as np
import yaml


class _CaseLoader(yaml.SafeLoader):
    """YAML 1.1 loader that also reads exponent floats without a dot (5e-4, 1E3) as numbers, as
    YAML 1.2 does; plain PyYAML would keep them as strings and the case check would refuse them."""


_CaseLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"))


def _yaml_load(text):
    return yaml.load(text, Loader=_CaseLoader)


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
        "time_scheme": F("str", default="incremental", choices=("thesis", "incremental", "rotational"),
                         doc="pressure projection: thesis (non-incremental), incremental or "
                             "rotational pressure correction (dlm/timescheme.py, docs/scheme.md)"),
        "footprint": F("str", default="radius", choices=("radius", "volume"),
                       doc="sharp footprint: the points within R + offset (radius), or as many points "
                           "as that sphere holds cells, nearest first (volume; docs/scheme.md)"),
        "multiplier_memory_extrapolation": F("str", default="prescribed", choices=("none", "prescribed", "all"),
                                             doc="multipliers extrapolated linearly in time for no, "
                                                 "fixed/prescribed, or all particles (docs/scheme.md)"),
        "multiplier_memory_frame": F("str", default="body", choices=("body", "grid"),
                                     doc="body: the stored multipliers move with the particle; grid: "
                                         "they stay at their grid points (frame-dependent; docs/scheme.md)"),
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
    raise CaseError(f"{src}: key '{key}' = {value!r}{u}: {why}")


def _is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _check_field(src, key, f: Field, v):
    if f.kind == "float":
        if not _is_number(v):
            _fail(src, key, v, f.unit, "expected a finite number")
        v = float(v)
    elif f.kind == "int":
        if not isinstance(v, int) or isinstance(v, bool):
            _fail(src, key, v, f.unit, "expected an integer")
    elif f.kind == "str":
        if not isinstance(v, str):
            _fail(src, key, v, f.unit, "expected a string")
    elif f.kind == "bool":
        if not isinstance(v, bool):
            _fail(src, key, v, f.unit, "expected true or false")
    elif f.kind == "vec3":
        if not (isinstance(v, (list, tuple)) and len(v) == 3 and all(_is_number(c) for c in v)):
            _fail(src, key, v, f.unit, "expected a list of 3 finite numbers [x, y, z]")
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
            _fail(src, prefix + str(k), data[k], "", "unknown key")
    for k, spec in schema.items():
        key = prefix + k
        if isinstance(spec, dict):
            out[k] = _validate_section(src, key + ".", spec, data.get(k, {}) or {})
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
            raise CaseError(f"{src}: '{item}': expected key=value")
        key, text = item.split("=", 1)
        key = key.strip()
        if _field_at(key) is None or isinstance(_field_at(key), dict):
            raise CaseError(f"{src}: key '{key}' = {text!r}: unknown key")
        try:
            value = _yaml_load(text)
        except yaml.YAMLError as exc:
            raise CaseError(f"{src}: key '{key}' = {text!r}: not valid YAML ({exc.problem})")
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


def particle_positions(case) -> np.ndarray:
    """Initial sphere centres (N, 3) in cm, identical for every simulator."""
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


def _check_particles(src, case):
    arr = case["particles"]["arrangement"]
    if arr["type"] == "lattice":
        c = arr["counts"]
        if not all(isinstance(n, int) and not isinstance(n, bool) and n >= 1 for n in c):
            _fail(src, "particles.arrangement.counts", c, "", "expected 3 integers >= 1")
    elif arr["type"] == "list":
        p = arr["positions_cm"]
        if not all(isinstance(q, list) and len(q) == 3 and all(_is_number(x) for x in q) for q in p):
            _fail(src, "particles.arrangement.positions_cm", p, "cm", "expected a list of [x, y, z]")
    X = particle_positions(case)
    R = case["particles"]["radius_cm"]
    L = np.array(case["domain"]["size_cm"])
    walls = wall_axes(case)
    for n, x in enumerate(X):
        for a in range(3):
            if walls[a] and not (R < x[a] < L[a] - R):
                _fail(src, f"particles[{n}].{AXES[a]}", float(x[a]), "cm",
                      f"sphere of radius {R} cm overlaps the wall (box 0..{L[a]} cm)")
            if not walls[a] and not (0.0 <= x[a] < L[a]):
                _fail(src, f"particles[{n}].{AXES[a]}", float(x[a]), "cm",
                      f"centre outside the periodic box 0..{L[a]} cm")
    if len(X) > 1:
        d = X[:, None, :] - X[None, :, :]
        for a in range(3):
            if not walls[a]:
                d[..., a] -= L[a] * np.round(d[..., a] / L[a])
        dist = np.sqrt((d ** 2).sum(-1)) + np.eye(len(X)) * 1e30
        i, j = np.unravel_index(np.argmin(dist), dist.shape)
        if dist[i, j] <= 2 * R:
            _fail(src, f"particles[{min(i, j)}]", X[min(i, j)].tolist(), "cm",
                  f"overlaps particle {max(i, j)} (centre distance {dist[i, j]:.4g} cm "
                  f"<= 2R = {2 * R} cm)")


def validate(raw: dict, src="case") -> dict:
    if not isinstance(raw, dict):
        raise CaseError(f"{src}: expected a YAML mapping at top level")
    case = _validate_section(src, "", {k: v for k, v in SCHEMA.items() if k != "events"},
                             {k: v for k, v in raw.items() if k != "events"})
    if "events" in raw and not isinstance(raw["events"], list):
        _fail(src, "events", raw["events"], "", "expected a list")
    case["events"] = _validate_events(src, raw.get("events") or [], case)
    _check_particles(src, case)
    _check_contact(src, case)
    return case


def _check_contact(src, case):
    col = case["dlm"]["collision"]
    if col["model"] == "hertz" and col["position_update"] == "thesis":
        _fail(src, "dlm.collision.position_update", "thesis", "",
              "eq. 31 belongs to the thesis repulsion; use trapezoid with model hertz")


def load_case(path, overrides=None) -> dict:
    """Read, override (``["key=value", ...]``) and validate a case file."""
    path = Path(path)
    src = path.name
    try:
        text = path.read_text()
    except OSError as exc:
        raise CaseError(f"{src}: cannot read case file ({exc.strerror})")
    try:
        raw = _yaml_load(text)
    except yaml.YAMLError as exc:
        raise CaseError(f"{src}: not valid YAML: {str(exc).splitlines()[0]}")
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
