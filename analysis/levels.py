"""Convergence study of one profile: run levels -> convergence.csv, bands.csv, trajectory bands.

A *spec* per simulator (built by workflow/rules/convergence.smk from the profile's `convergence` key):
  {"simulator": "dlm", "production": "dlm",
   "axes": {"space": {"formal_order": 2, "cases": ["A", ...], "levels": ["dlm-res2", "dlm", "dlm-h16"]},
            "time":  {"formal_order": 1, "cases": [...], "levels": ["dlm", "dlm-dt2", "dlm-dt4"]}}}
An axis may limit a level to some of its cases: "level_cases": {"dlm-res2": ["A-duct", "E"]} (a coarse
grid that the other cases cannot run at); each case then uses the levels it has.
Levels are run directories <results>/<level>/<case>/ (slug.csv, run.json, and metrics.json or
particles.parquet); the production run directory is one level of every axis.  The step size of a
level is measured from its run: the grid spacing (space; cfddem: cube root of the cell volume), the
mean time step (time: dlm's run.json dt_s.mean, cfddem's CFD step, refined at a fixed DEM step) or
cfddem's DEM step at a fixed CFD step (coupling: more DEM sub-steps per coupling interval).

Quantities: every number the claims use (analysis.claims) per case -- steady slug speed per phase,
time to 90 %, rise or fall of the centre of mass, speed ratio after / before an event, layer speeds
and rises, onset of lift -- and each claim row's own value (case = the row's cases, quantity
"claim<k>#<row>", list elements as [i]), evaluated at every level where all its cases were run, so
that ratios between cases carry their correlated errors.

Outputs (analysis.convergence does the estimates):
  convergence.csv  simulator, case, quantity, axis, level, h_cm, dt_s, value   (one row per run level)
  bands.csv        simulator, case, quantity, axis, value_finest, value_extrapolated, observed_order,
                   convergence, levels, band_abs, band_rel, + value_production, band_production_abs,
                   order_used, order_source, safety, notes.  Per axis: value_finest / band_abs are the
                   finest level's (Celik's GCI_fine); band_production_abs is the band of the production
                   run.  axis = combined: one row per simulator, case and quantity, about the production
                   run (the one level every axis shares): value_finest = its value, band_abs = the
                   root-sum-square of the axes' production bands, value_extrapolated = production + the
                   axes' corrections, convergence = the least favourable axis.
                   axis = model_form: alternatives of a sub-model (e.g. cfddem's drag law), not
                   refinements: band_abs = the largest distance of an alternative from the production
                   value (model-form uncertainty), reported beside the combined band and not in it.
  trajectories/<simulator>/<case>.csv   t_s and per trajectory its production value, band per axis and
                   combined band at every common output time.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

from . import claims as claims_mod
from .convergence import combine, combined_extrapolation, estimate, trajectory_band, worst, common_times
from .metrics import flow_speed

CONVERGENCE_COLUMNS = ["simulator", "case", "quantity", "axis", "level", "h_cm", "dt_s", "value"]
BAND_COLUMNS = ["simulator", "case", "quantity", "axis", "value_finest", "value_extrapolated", "observed_order",
                "convergence", "levels", "band_abs", "band_rel", "value_production", "band_production_abs",
                "order_used", "order_source", "safety", "notes"]
TRAJECTORY_COLUMNS = ["com_x_cm", "com_y_cm", "com_z_cm", "vel_x_cm_s", "vel_y_cm_s", "vel_z_cm_s",
                      "slug_speed_cm_s"]
MODEL = "model_form"          # alternatives of a sub-model (a drag law), not refinements: not in the combined band
NUMERICAL_AXES = ("space", "time", "coupling")
AXES = NUMERICAL_AXES + (MODEL,)
COMBINED = "combined"


# ---------------------------------------------------------------------------------------------
# one level: its metrics, step sizes and quantities
# ---------------------------------------------------------------------------------------------
class Level:
    def __init__(self, path):
        from .runs import load_run
        self.path = Path(path)
        self.run = load_run(self.path)
        mj = self.path / "metrics.json"
        if mj.exists():
            self.metrics = json.loads(mj.read_text())
        else:
            from .metrics import run_metrics
            self.metrics = run_metrics(self.run)

    @property
    def h_cm(self) -> float:
        from .crossval import spacing_cm
        return spacing_cm(self.run)

    @property
    def dt_s(self) -> float:
        info = self.run.info
        if self.run.simulator == "cfddem":
            dt = (info.get("settings") or {}).get("dt")
            return float(dt if dt is not None else self.run.case["cfddem"]["dt_s"])
        try:
            return float(info["dt_s"]["mean"])
        except (KeyError, TypeError):
            return math.nan

    @property
    def dt_dem_s(self) -> float:
        """cfddem's DEM step [s] (cfddem.dt_s / cfddem.coupling_interval)."""
        dt = (self.run.info.get("settings") or {}).get("dt_dem")
        if dt is None:
            c = self.run.case.get("cfddem") or {}
            return float(c["dt_s"]) / float(c["coupling_interval"]) if c else math.nan
        return float(dt)

    def step(self, axis) -> float:
        if axis == "space":
            return self.h_cm
        if axis == "time":
            return self.dt_s
        if axis == "coupling":
            return self.dt_dem_s
        if axis == MODEL:
            return math.nan
        raise ValueError(f"axis {axis!r}: expected one of {AXES}")


def quantities(m: dict) -> dict:
    """Scalar quantities of one run's metrics (analysis.metrics.run_metrics)."""
    q = {}
    for k in ("slug_speed_steady_cm_s", "time_to_90pct_s", "com_up_change_cm", "com_up_max_rise_cm",
              "slug_speed_final_cm_s", "lift_onset_s"):
        if m.get(k) is not None:
            q[k] = float(m[k])
    ph = m.get("phases") or []
    if len(ph) > 1:
        for k, p in enumerate(ph):
            for key in ("slug_speed_steady_cm_s", "time_to_90pct_s", "com_up_change_cm"):
                q[f"phase{k}.{key}"] = float(p[key])
        u0 = ph[0]["slug_speed_steady_cm_s"]
        q["speed_ratio_after_event"] = float(ph[1]["slug_speed_steady_cm_s"] / u0) if u0 else math.nan
    for key in ("layer_speed_initial_cm_s", "layer_up_change_cm"):
        for i, v in enumerate(m.get(key) or []):
            q[f"{key}[{i}]"] = float(v)
    return q


def _elements(value):
    """A claim value as {suffix: number}: '' for a number, '[i]' for a list's elements."""
    if value is None:
        return {}
    if isinstance(value, (list, tuple)):
        return {f"[{i}]": (float(v) if v is not None else math.nan) for i, v in enumerate(value)}
    return {"": float(value)}


def claim_quantities(metrics_by_case: dict) -> dict:
    """{(cases, 'claim<k>#<row>' + element): value} of the claims evaluated on one level's metrics."""
    out = {}
    for j, r in enumerate(claims_mod.evaluate(metrics_by_case)):
        for suffix, v in _elements(r["value"]).items():
            out[(r["cases"], f"claim{r['claim']}#{j}{suffix}")] = v
    return out


# ---------------------------------------------------------------------------------------------
# the study
# ---------------------------------------------------------------------------------------------
def axis_levels(a: dict, case: str) -> list[str]:
    """The levels of axis ``a`` that ``case`` has (a level may name its cases in a["level_cases"])."""
    only = a.get("level_cases") or {}
    return [n for n in a["levels"] if n not in only or case in only[n]]


def _check_spec(spec):
    for key in ("simulator", "production", "axes"):
        if key not in spec:
            raise KeyError(f"convergence spec: key {key!r} missing")
    for axis, a in spec["axes"].items():
        if axis not in AXES:
            raise ValueError(f"convergence spec: axis {axis!r}: expected one of {AXES}")
        if spec["production"] not in a["levels"]:
            raise ValueError(f"convergence spec: axis {axis!r}: the production run {spec['production']!r} "
                             f"is not one of its levels {a['levels']}")
        if len(set(a["levels"])) != len(a["levels"]):
            raise ValueError(f"convergence spec: axis {axis!r}: a level is listed twice")
        if spec["production"] in (a.get("level_cases") or {}):
            raise ValueError(f"convergence spec: axis {axis!r}: the production run belongs to every case")


def study(results, spec) -> tuple[list[dict], list[dict], dict]:
    """(convergence rows, band rows, {case: trajectory DataFrame}) of one simulator."""
    _check_spec(spec)
    results, sim, prod = Path(results), spec["simulator"], spec["production"]
    cases = list(dict.fromkeys(list(spec.get("cases") or []) + [c for a in spec["axes"].values() for c in a["cases"]]))
    cache = {}

    def level(name, case):
        if (name, case) not in cache:
            cache[name, case] = Level(results / name / case)
        return cache[name, case]

    conv_rows, per_axis = [], {}     # per_axis[(case, quantity)][axis] = (steps, values, production step, spec, dts)
    traj_levels = {}                 # traj_levels[case][axis] = [(step, Level)]
    for axis, a in spec["axes"].items():
        lv = {c: [(name, level(name, c)) for name in axis_levels(a, c)] for c in a["cases"]}
        for case, runs in lv.items():
            if axis != MODEL:
                traj_levels.setdefault(case, {})[axis] = (float(a["formal_order"]), [(L.step(axis), L) for _, L in runs])
            qs = [(name, L, quantities(L.metrics)) for name, L in runs]
            for name, L, q in qs:
                for key, v in q.items():
                    conv_rows.append({"simulator": sim, "case": case, "quantity": key, "axis": axis, "level": name,
                                      "h_cm": L.h_cm, "dt_s": L.dt_s, "value": v})
            for key in dict.fromkeys(k for _, _, q in qs for k in q):
                per_axis.setdefault((case, key), {})[axis] = (
                    [L.step(axis) for _, L, _ in qs], [q.get(key, math.nan) for _, _, q in qs],
                    level(prod, case).step(axis), a, [L.dt_s for _, L, _ in qs])
        # claims at each level: the cases of this axis that have that level
        have = {name: [c for c in lv if name in axis_levels(a, c)] for name in a["levels"]}
        by_level = [(name, {c: level(name, c).metrics for c in have[name]}) for name in a["levels"]]
        steps = {name: {c: level(name, c).step(axis) for c in have[name]} for name in a["levels"]}
        cq = [(name, claim_quantities(ms)) for name, ms in by_level]
        for (cs, key) in dict.fromkeys(k for _, q in cq for k in q):
            members = cs.split(" vs ")
            if not all(c in lv for c in members):
                continue
            at = [(name, q) for name, q in cq if all(c in steps[name] for c in members)]
            if prod not in [name for name, _ in at]:
                continue
            vals = [q.get((cs, key), math.nan) for _, q in at]
            # the claim's step: that of its first case (all its cases share the level's settings)
            st = [steps[name][members[0]] for name, _ in at]
            for (name, _), s, v in zip(at, st, vals):
                conv_rows.append({"simulator": sim, "case": cs, "quantity": key, "axis": axis, "level": name,
                                  "h_cm": s if axis == "space" else math.nan,
                                  "dt_s": s if axis != "space" else math.nan, "value": v})
            per_axis.setdefault((cs, key), {})[axis] = (st, vals, steps[prod][members[0]], a,
                                                        [level(name, members[0]).dt_s for name, _ in at])
    # production values of every case and claim, also where no axis has levels
    prod_q = {}
    for c in cases:
        for key, v in quantities(level(prod, c).metrics).items():
            prod_q[(c, key)] = v
    prod_q.update(claim_quantities({c: level(prod, c).metrics for c in cases}))
    band_rows = []
    for (case, key), v_prod in prod_q.items():
        axes = per_axis.get((case, key), {})
        band_rows += _band_rows(sim, case, key, v_prod, axes)
    traj = {case: trajectory_frame(level(prod, case), axes) for case, axes in traj_levels.items()}
    return conv_rows, band_rows, traj


def _rel(b, v):
    return abs(b / v) if v and math.isfinite(v) and math.isfinite(b) else math.nan


def _estimate(steps, vals, a):
    """The estimate of one numerical axis (spec ``a``: its formal order, and whether it caps)."""
    return estimate(steps, vals, assumed_order=float(a["formal_order"]),
                    order_max=float(a["formal_order"]) if a.get("cap_order", True) else None)


def _time_model(e, prod_step, v_prod):
    """(phi0, order, dt_prod) of the time axis' error model phi = phi0 + C dt^p from its estimate
    ``e``, or None where it has none (a single level, or an oscillatory or divergent series)."""
    if e.order_source not in ("observed", "capped", "assumed") or not (
            math.isfinite(e.extrapolated) and math.isfinite(v_prod) and prod_step > 0):
        return None
    return e.extrapolated, e.order, prod_step


def _at_production_step(vals, dts, model, v_prod):
    """Space levels moved to the production run's time step with the time axis' model (the additive
    error model the combination assumes): v_k - (v_prod - phi0) ((dt_k / dt_prod)^p - 1)."""
    phi0, p, dt0 = model
    return [v - (v_prod - phi0) * ((dt / dt0) ** p - 1.0) if math.isfinite(dt) and dt > 0 else math.nan
            for v, dt in zip(vals, dts)]


def _band_rows(sim, case, key, v_prod, axes) -> list[dict]:
    rows, prod_bands, exts, kinds, levels = [], [], [], [], []
    est = {}                  # the time axis first: the space levels are moved with its model
    if "time" in axes:
        steps, vals, prod_step, a, _ = axes["time"]
        est["time"] = _estimate(steps, vals, a)
    tmodel = _time_model(est["time"], axes["time"][2], v_prod) if "time" in est else None
    for axis, (steps, vals, prod_step, a, dts) in axes.items():
        if axis == MODEL:
            rows.append(_model_row(sim, case, key, v_prod, vals))
            continue
        moved = ""
        if axis == "space" and tmodel and any(math.isfinite(d) and abs(d / tmodel[2] - 1) > 1e-6 for d in dts):
            vals = _at_production_step(vals, dts, tmodel, v_prod)
            moved = (f"levels moved to the production time step ({tmodel[2]:.3g} s) with the time axis' "
                     f"model (order {tmodel[1]:.2g}): their steps differ (CFL limit)")
        e = est.get(axis) or _estimate(steps, vals, a)
        bp = e.band_at(prod_step)
        prod_bands.append(bp)
        exts.append(e.extrapolated)
        kinds.append(e.convergence)
        levels.append(f"{axis} {e.levels}")
        rows.append({"simulator": sim, "case": case, "quantity": key, "axis": axis,
                     "value_finest": e.finest if e.values else math.nan, "value_extrapolated": e.extrapolated,
                     "observed_order": e.observed_order, "convergence": e.convergence, "levels": e.levels,
                     "band_abs": e.band, "band_rel": _rel(e.band, e.finest if e.values else math.nan),
                     "value_production": v_prod, "band_production_abs": bp, "order_used": e.order,
                     "order_source": e.order_source, "safety": e.safety,
                     "notes": "; ".join(e.notes + ([moved] if moved else []))})
    band = combine(prod_bands) if prod_bands else math.nan
    ext = combined_extrapolation(v_prod, exts) if exts and math.isfinite(v_prod) else math.nan
    rows.append({"simulator": sim, "case": case, "quantity": key, "axis": COMBINED, "value_finest": v_prod,
                 "value_extrapolated": ext, "observed_order": math.nan,
                 "convergence": worst(kinds) if kinds else "single level", "levels": ", ".join(levels) or "1",
                 "band_abs": band, "band_rel": _rel(band, v_prod), "value_production": v_prod,
                 "band_production_abs": band, "order_used": math.nan,
                 "order_source": "rss of axes" if kinds else "none", "safety": math.nan,
                 "notes": "" if kinds else "no levels: no band"})
    return rows


def _model_row(sim, case, key, v_prod, vals) -> dict:
    """Model-form uncertainty: the largest distance of an alternative sub-model's value from the
    production run's (no extrapolation, no order); reported beside the numerical band, not in it."""
    alt = [v for v in vals if math.isfinite(v)]
    spread = max((abs(v - v_prod) for v in alt), default=math.nan) if math.isfinite(v_prod) else math.nan
    lo, hi = (min(alt), max(alt)) if alt else (math.nan, math.nan)
    return {"simulator": sim, "case": case, "quantity": key, "axis": MODEL, "value_finest": v_prod,
            "value_extrapolated": math.nan, "observed_order": math.nan, "convergence": "alternatives",
            "levels": len(alt), "band_abs": spread, "band_rel": _rel(spread, v_prod), "value_production": v_prod,
            "band_production_abs": spread, "order_used": math.nan, "order_source": "model spread",
            "safety": math.nan, "notes": f"values of the alternatives {lo:.6g} to {hi:.6g}" if alt else "no alternative ran"}


def _trajectories(run) -> pd.DataFrame:
    df = run.slug.copy()
    df["slug_speed_cm_s"] = flow_speed(df, run.case)
    return df


def trajectory_frame(production, axes) -> pd.DataFrame:
    """Band over time of each trajectory of a case (see the module docstring).
    axes: {axis: (formal order, [(step, Level)])}."""
    series = {axis: (order, [(s, _trajectories(L.run)) for s, L in lv]) for axis, (order, lv) in axes.items()}
    t = common_times([(df["t_s"].to_numpy(), None) for _, lv in series.values() for _, df in lv])
    p = _trajectories(production.run)
    out = {"t_s": t}
    for col in TRAJECTORY_COLUMNS:
        out[col] = np.interp(t, p["t_s"].to_numpy(), p[col].to_numpy())
        bands = []
        for axis, (order, lv) in series.items():
            _, _, b, _ = trajectory_band([s for s, _ in lv],
                                         [(df["t_s"].to_numpy(), df[col].to_numpy()) for _, df in lv],
                                         production.step(axis), assumed_order=order, order_max=order, times=t)
            out[f"{col}_band_{axis}"] = b
            bands.append(b)
        out[f"{col}_band"] = np.sqrt(np.sum(np.square(bands), axis=0))
    return pd.DataFrame(out)


def specs_from_config(config: dict, profile: str, results=None) -> list[dict]:
    """The study specs of a profile's `convergence` key.  With `results`, only the levels whose run
    directories exist there, and per axis only the cases with at least two of them (e.g. the committed
    runs of docs/results: two levels, assumed order)."""
    conv = config["profiles"][profile].get("convergence") or {}
    cases = list(config["cases"])
    specs = []
    for sim in config["simulators"]:
        if sim not in conv:
            continue
        axes = {}
        for axis, a in conv[sim].items():
            names = [lv["name"] for lv in a["levels"]]
            acases = list(a.get("cases") or cases)
            only = {lv["name"]: list(lv["cases"]) for lv in a["levels"] if "cases" in lv}
            if results is not None:
                have = lambda n, c: (Path(results) / n / c / "run.json").exists()
                acases = [c for c in acases if have(sim, c) and sum(have(n, c) for n in names) >= 2]
                names = [n for n in names if all(have(n, c) for c in acases if c in only.get(n, [c]))] if acases else []
            if acases and len(names) >= 2:
                axes[axis] = {"formal_order": float(a.get("formal_order", math.nan)), "cases": acases, "levels": names}
                if only:
                    axes[axis]["level_cases"] = {n: cs for n, cs in only.items() if n in names}
        specs.append({"simulator": sim, "production": sim, "cases": cases, "axes": axes})
    return specs


def run_study(results, specs, conv_csv, bands_csv, traj_dir) -> pd.DataFrame:
    """All simulators' studies into the two tables and the trajectory files."""
    conv, bands = [], []
    traj_dir = Path(traj_dir)
    for spec in specs:
        c, b, tr = study(results, spec)
        conv += c
        bands += b
        for case, df in tr.items():
            p = traj_dir / spec["simulator"] / f"{case}.csv"
            p.parent.mkdir(parents=True, exist_ok=True)
            df.to_csv(p, index=False, float_format="%.6g")
    from slugflow.runio import atomic_write_text
    atomic_write_text(conv_csv, pd.DataFrame(conv, columns=CONVERGENCE_COLUMNS).to_csv(index=False, float_format="%.8g"))
    bdf = pd.DataFrame(bands, columns=BAND_COLUMNS)
    atomic_write_text(bands_csv, bdf.to_csv(index=False, float_format="%.8g"))
    return bdf


# ---------------------------------------------------------------------------------------------
# reading bands back
# ---------------------------------------------------------------------------------------------
def load_bands(path) -> pd.DataFrame:
    return pd.read_csv(path, keep_default_na=False, na_values=[""])


# bands.csv's production value against a run's own: the same scheme on another machine repeats dlm's
# steady speeds only to round-off amplified by the contacts (up to 1.8e-4 measured between sittings,
# docs/results-next/README.md); the scheme changes of docs/scheme.md moved them by 0.8 % or more, and one
# below 1e-3 would keep a band at least 30 times wider than itself (the narrowest is 3.6 %)
SAME_RUN_RTOL = 1e-3


def claim_band(bands: pd.DataFrame, simulator, row_index, claim, cases, value, rel_tol=SAME_RUN_RTOL):
    """The combined band of a claim row's value (a number, or a list per element); None if absent, or
    if bands.csv's production value differs from `value` (bands of other runs, e.g. of an older scheme,
    or a claims table whose rows moved, never attach to this one)."""
    if bands is None or value is None:
        return None
    b = bands[(bands["simulator"] == simulator) & (bands["axis"] == COMBINED) & (bands["case"] == cases)]
    key = f"claim{claim}#{row_index}"
    els = _elements(value)
    out = []
    for suffix, v in els.items():
        r = b[b["quantity"] == key + suffix]
        if r.empty or not math.isclose(float(r["value_production"].iloc[0]), v, rel_tol=rel_tol, abs_tol=1e-12):
            return None
        out.append(float(r["band_abs"].iloc[0]))
    if not out or any(not math.isfinite(x) for x in out):
        return None
    return out if isinstance(value, (list, tuple)) else out[0]


def speed_rows(bands, sim, case) -> dict:
    """bands.csv's rows of the steady slug speed of (sim, case), by axis (space, time, ..., combined)."""
    if bands is None or bands.empty:
        return {}
    own = bands[(bands["simulator"] == sim) & (bands["case"] == case) & (bands["quantity"] == "slug_speed_steady_cm_s")]
    return {r.axis: r for r in own.itertuples()}


def speed_band(bands, sim, case, fallback):
    """Combined band of the steady slug speed of (sim, case) from bands.csv, else `fallback`."""
    r = speed_rows(bands, sim, case).get(COMBINED)
    if r is not None and math.isfinite(float(r.band_abs)):
        return float(r.band_abs)
    return float(fallback) if fallback is not None else math.nan


BAND_QUANTITIES = {"slug_speed_steady_cm_s": "steady speed (cm/s)", "time_to_90pct_s": "time to 90 % (s)",
                   "com_up_change_cm": "rise of the COM (cm)", "speed_ratio_after_event": "speed after / before event"}


def band_table(bands: pd.DataFrame) -> pd.DataFrame:
    """Combined bands of the headline quantities, one row per simulator and case, with the orders and
    kinds of convergence of each axis."""
    rows = []
    comb = bands[bands["axis"] == "combined"]
    has_model = bool((bands["axis"] == MODEL).any())
    for (sim, case), g in comb.groupby(["simulator", "case"], sort=False):
        if " vs " in str(case):
            continue
        row = {"simulator": sim, "case": case}
        for q, lab in BAND_QUANTITIES.items():
            r = g[g["quantity"] == q]
            if r.empty:
                continue
            r = r.iloc[0]
            row[lab] = r["value_production"]
            row[f"± band ({lab.split(' (')[0]})"] = r["band_abs"]
            if q == "slug_speed_steady_cm_s":
                row["band / speed"] = r["band_rel"]
                # issue 10's target for the finest levels: a band of at most 10 % of the slug speed
                row["≤ 10 %"] = ("yes" if r["band_rel"] <= 0.10 else "no") if math.isfinite(r["band_rel"]) else ""
                row["convergence"] = r["convergence"]
                row["levels"] = r["levels"]
                own = bands[(bands["simulator"] == sim) & (bands["case"] == case) & (bands["quantity"] == q)]
                ax = own[own["axis"].isin(NUMERICAL_AXES)]
                row["order per axis"] = ", ".join(
                    f"{a.axis} {a.convergence}" if a.order_source in ("spread", "exact", "none")
                    else f"{a.axis} {a.order_used:.2g} ({a.order_source})" for a in ax.itertuples()) or "-"
                if has_model:
                    mf = own[own["axis"] == MODEL]
                    row["model form (not in band)"] = (f"± {mf.iloc[0]['band_abs']:.3g} ({mf.iloc[0]['band_rel']:.1%})"
                                                       if not mf.empty else "")
        rows.append(row)
    return pd.DataFrame(rows)


def bands_section(bands, bands_csv, source, rel, md_table) -> list[str]:
    """The report's subsection on the convergence bands (markdown lines); rel: path -> link,
    md_table: DataFrame -> markdown table (analysis.report)."""
    md = ["### Numerical bands from the convergence levels\n"]
    if bands is None:
        md.append("No convergence study (profile key `convergence`, `make convergence`).\n")
        return md
    md.append(f"Source: {source or bands_csv}. Grid Convergence Index of Celik et al. (2008) per axis (space, "
              "time, coupling) with the observed order from three levels (Fs = 1.25), or the assumed order from "
              "two (Fs = 3, labelled assumed); oscillatory or divergent quantities get the spread of their "
              "levels; axes combined in quadrature, about the production run (analysis/convergence.py, "
              "docs/convergence.md). Where a column *model form* appears, it is the largest change from an "
              "alternative sub-model (cfddem: the Beetstra drag law in place of Di Felice's): model-form "
              "uncertainty, not part of the numerical band or of the verdicts. "
              f"All bands, per axis and per claim: [{Path(bands_csv).name}]({rel(bands_csv)}).\n")
    bt = band_table(bands)
    if not bt.empty:
        # one key column, which a table split into groups of columns repeats
        key = bt["simulator"].astype(str) + " " + bt["case"].astype(str)
        bt = bt.drop(columns=["simulator", "case"])
        bt.insert(0, "simulator case", key)
        md.append(md_table(bt) + "\n")
    return md
