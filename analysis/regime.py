"""Regime map: one base case swept over gravity x pressure gradient x viscosity (config key `regime`,
rules in workflow/rules/regime.smk), metrics and a named regime per point, the map's table and figures.

Points.  A point is named  g<gravity>_G<gradient>_mu<viscosity>  (CGS: cm/s^2, dyn/cm^3, P; a decimal
point is written 'p': mu0p5), e.g. g371_G200_mu5.  Its case is the base case file with three `--set`
overrides: gravity and gradient keep the base case's directions, scaled to the point's magnitudes.

Metrics of one run (``point_metrics``), over the steady window (the last STEADY_FRACTION of the run):
  slug speed U along the flow, mobility U/G, and U over the clear channel's mean Poiseuille speed
  G H^2/(12 mu) (so points of different viscosity compare);
  lift or settling: rise of the centre of mass from t = 0 (cm and in radii);
  layer speeds: three equal-count layers by current height (analysis.metrics); shear index = their
  spread (top - bottom) over the spread passive tracers would have at the same heights in the clear
  channel's Poiseuille profile u ~ x (H - x): 0 for a rigid plug, about 1 for particles that follow the
  undisturbed fluid;
  slug length: axial extent of the particle cloud on the periodic axis (period minus the largest empty
  arc between sphere centres, plus one diameter; the whole period when no empty arc could hold another
  sphere) and its solid fraction (particle volume over the
  cloud's extent along the flow x its extent across it x the channel width), against their initial
  values;
  steady: the speed changed by at most STEADY_DRIFT of itself across the window, and the centre of
  mass moved up or down by at most STEADY_RISE_R radii across it.

Regimes (``classify``), in this order of precedence, thresholds below with their reasons:
  lifted / dispersed  the centre of mass rose by more than LIFT_R radii, or the cloud's height grew by
                      more than DISPERSED_HEIGHT times its initial height;
  settled bed         the centre of mass rose by at most STEADY_RISE_R radii (no more than the small
                      motion allowed in a steady state) and the bottom layer moves at less than
                      SETTLED_BOTTOM of the slug's mean speed (the thesis's static bottom layer);
  plug                shear index below PLUG_SHEAR: the layers move more like one rigid body than like
                      tracers of the fluid;
  sheared slug        everything else (layers at clearly different speeds, the thesis's three layers).

Usage (the rules call these):
  python -m analysis.regime metrics RUN_DIR OUT.json --point NAME
  python -m analysis.regime table --csv regime.csv --md regime.md [--band-dir SIM=DIR2:ORDER ...] M.json ...
  python -m analysis.regime figures --csv regime.csv --outdir DIR
Errors: one line on stderr, exit status 1, nothing written.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import re
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from slugflow.runio import atomic_write_text

from .metrics import (AXES, STEADY_FRACTION, flow_direction, flow_speed, layer_velocities, up_axis,
                      window_drift, window_mean)

# --- thresholds (see the module docstring) ----------------------------------------------------------
# 5 %: the speed of a slug still accelerating changes by more than this across the last quarter of the
# run (the smoke runs: 20-60 %); the steady thesis cases A, E, F, G change by 1-6 %.
STEADY_DRIFT = 0.05
# a quarter radius of vertical motion across the window: an order below the 1-radius lift threshold.
STEADY_RISE_R = 0.25
# one radius: the centre of mass of the whole slug moved up by half a particle diameter, i.e. by more
# than the 0.08 cm surface gap between the base lattice's layers: the slug left its initial layering.
LIFT_R = 1.0
# 1.5: the base case's three-row bed (0.76 cm of the 1.8 cm channel) then spans more than 1.14 cm, beyond
# the lower half of the channel: spheres spread through its core.  Not the solid fraction: a slug that
# covers 60 % of the period spreads over all of it under any shear (measured: length ratio 1.67 = 3.6/2.16
# at every point run), so its solid fraction falls to 0.5-0.6 of the initial one without dispersing.
DISPERSED_HEIGHT = 1.5
# a tenth: the bottom layer is nearly at rest (the thesis's "static" bottom layer).
SETTLED_BOTTOM = 0.1
# one half: halfway between a rigid plug (0) and passive tracers of the clear-channel profile (1).
PLUG_SHEAR = 0.5

REGIMES = ["plug", "sheared slug", "settled bed", "lifted / dispersed"]
REGIME_COLOURS = {"plug": "tab:blue", "sheared slug": "tab:green", "settled bed": "tab:brown",
                  "lifted / dispersed": "tab:red"}
AXIS_KEYS = {"gravity_cm_s2": "g", "gradient_dyn_cm3": "G", "viscosity_P": "mu"}
POINT_RE = re.compile(r"^g(?P<g>[0-9p]+)_G(?P<G>[0-9p]+)_mu(?P<mu>[0-9p]+)$")
FIGURES = {"regime_map": "Regime map: G x gravity per viscosity, each method",
           "regime_mobility": "Mobility U/G against gravity, both methods, with bands where known",
           "regime_disagreement": "Where dlm and cfddem disagree beyond their bands"}


# --- points -----------------------------------------------------------------------------------------
def _num(v) -> str:
    s = f"{float(v):g}"
    if "e" in s or "-" in s:
        raise ValueError(f"regime axis value {v!r}: expected a positive number without exponent")
    return s.replace(".", "p")


def point_name(gravity, gradient, viscosity) -> str:
    return f"g{_num(gravity)}_G{_num(gradient)}_mu{_num(viscosity)}"


def parse_point(name) -> dict:
    m = POINT_RE.match(name)
    if not m:
        raise ValueError(f"regime point {name!r}: expected g<gravity>_G<gradient>_mu<viscosity>, e.g. g371_G200_mu5")
    f = lambda s: float(s.replace("p", "."))
    return {"gravity_cm_s2": f(m["g"]), "gradient_dyn_cm3": f(m["G"]), "viscosity_P": f(m["mu"])}


def sweep_points(regime: dict) -> list[str]:
    """Every point of the sweep's axes (gravity slowest, viscosity fastest), or the `points` listed."""
    names = [point_name(g, G, mu) for g in regime["gravity_cm_s2"] for G in regime["gradient_dyn_cm3"]
             for mu in regime["viscosity_P"]]
    return names


def _scaled(vec, magnitude):
    v = np.asarray(vec, float)
    n = np.linalg.norm(v)
    if n == 0:
        raise ValueError("base case: zero vector cannot be scaled to a regime axis value")
    return [float(c) for c in v / n * magnitude]


def point_overrides(base_case: dict, name: str) -> list[str]:
    """`--set key=value` strings turning the (loaded) base case into the point `name`."""
    p = parse_point(name)
    g = _scaled(base_case["forcing"]["gravity_cm_s2"], p["gravity_cm_s2"])
    G = _scaled(base_case["forcing"]["mean_pressure_gradient_dyn_cm3"], p["gradient_dyn_cm3"])
    fmt = lambda v: "[" + ", ".join(f"{c:g}" for c in v) + "]"
    return [f"forcing.gravity_cm_s2={fmt(g)}", f"forcing.mean_pressure_gradient_dyn_cm3={fmt(G)}",
            f"fluid.viscosity_P={p['viscosity_P']:g}"]


# --- geometry of the particle cloud -----------------------------------------------------------------
def periodic_extent(x, period, diameter) -> float:
    """Extent of spheres with centres x on a circle of length `period`: the period minus the largest
    arc between neighbouring centres, plus one diameter (surface to surface); the whole period when no
    empty arc between surfaces could hold another sphere (a cloud that wraps around)."""
    x = np.sort(np.mod(np.asarray(x, float), period))
    if len(x) == 0:
        return 0.0
    gaps = np.diff(np.concatenate([x, [x[0] + period]]))
    if gaps.max() - diameter < diameter:
        return float(period)
    return float(min(period, period - gaps.max() + diameter))


def cloud_geometry(frame: pd.DataFrame, case) -> dict:
    """Axial extent (along the flow), height extent and solid fraction of one output time's particles."""
    L = np.asarray(case["domain"]["size_cm"], float)
    periodic = [b == "periodic" for b in case["domain"]["boundaries"]]
    R = float(case["particles"]["radius_cm"])
    a_flow = int(np.argmax(np.abs(flow_direction(case))))
    a_up = up_axis(case)
    a_side = 3 - a_flow - a_up
    ext = []
    for a in range(3):
        x = frame[f"{AXES[a]}_cm"].to_numpy()
        if periodic[a]:
            ext.append(periodic_extent(x, L[a], 2 * R))
        else:
            ext.append(float(min(L[a], x.max() - x.min() + 2 * R)))
    volume = len(frame) * 4.0 / 3.0 * math.pi * R ** 3
    box = ext[a_flow] * ext[a_up] * ext[a_side]
    return {"length_cm": ext[a_flow], "height_cm": ext[a_up], "width_cm": ext[a_side],
            "solid_fraction": volume / box}


# --- metrics ----------------------------------------------------------------------------------------
def _poiseuille(x, H):
    return x * (H - x)


def shear_index(layer_speeds, layer_heights, H) -> float:
    """Spread of the layer speeds over that of passive tracers at the same heights (module docstring)."""
    u = np.asarray(layer_speeds, float)
    h = np.asarray(layer_heights, float)
    tracer = _poiseuille(h, H)
    ref = (tracer[-1] - tracer[0]) / tracer.mean()
    mean = u.mean()
    if mean == 0 or ref == 0:
        return float("nan")
    return float(((u[-1] - u[0]) / abs(mean)) / ref)


def _layer_heights(p: pd.DataFrame, case, n_layers=3):
    """Mean height of the current-height layers (equal counts), averaged over the output times of p."""
    a = f"{AXES[up_axis(case)]}_cm"
    out = []
    for _, g in p.groupby("t_s"):
        h = np.sort(g[a].to_numpy())
        k = np.arange(len(h)) * n_layers // len(h)
        out.append([h[k == j].mean() for j in range(n_layers)])
    return np.mean(out, axis=0)


def point_metrics(run, point=None) -> dict:
    """Metrics of one run of a regime point (JSON-ready, CGS units in the key names)."""
    case, slug = run.case, run.slug
    t = slug["t_s"].to_numpy()
    t0, t1 = float(t[0]), float(t[-1])
    lo = t1 - STEADY_FRACTION * (t1 - t0)
    u = flow_speed(slug, case)
    a = up_axis(case)
    com = slug[f"com_{AXES[a]}_cm"].to_numpy()
    R = float(case["particles"]["radius_cm"])
    H = float(case["domain"]["size_cm"][a])
    G = float(np.linalg.norm(case["forcing"]["mean_pressure_gradient_dyn_cm3"]))
    g = float(np.linalg.norm(case["forcing"]["gravity_cm_s2"]))
    mu = float(case["fluid"]["viscosity_P"])
    U = window_mean(t, u, t0, t1)
    win = (t >= lo - 1e-12)
    rise_window = float(np.interp(t1, t, com) - np.interp(lo, t, com))
    out = {
        "point": point or run.name, "simulator": run.simulator,
        "gravity_cm_s2": g, "gradient_dyn_cm3": G, "viscosity_P": mu,
        "t_end_s": t1, "window_s": [lo, t1],
        "slug_speed_cm_s": U,
        "mobility_cm4_dyn_s": U / G,
        "speed_over_poiseuille_mean": U / (G * H ** 2 / (12 * mu)),
        "speed_drift": window_drift(t, u, t0, t1),
        "com_rise_cm": float(np.mean(com[win]) - com[0]),
        "com_rise_R": float((np.mean(com[win]) - com[0]) / R),
        "com_rise_window_R": rise_window / R,
        "run_info": {k: run.info.get(k) for k in ("steps", "wall_time_s", "ms_per_step", "git_revision")},
    }
    out["steady"] = bool(abs(out["speed_drift"]) <= STEADY_DRIFT and abs(out["com_rise_window_R"]) <= STEADY_RISE_R)
    p = run.particles
    pw = p[(p["t_s"] >= lo - 1e-12) & (p["t_s"] <= t1 + 1e-12)]
    layers = layer_velocities(p, case, lo, t1, by="current")
    heights = _layer_heights(pw, case)
    out["layer_speed_cm_s"] = layers
    out["layer_height_cm"] = [float(h) for h in heights]
    out["shear_index"] = shear_index(layers, heights, H)
    out["bottom_over_mean"] = float(layers[0] / U) if U else float("nan")
    first = p[p["t_s"] == p["t_s"].min()]
    geo0 = cloud_geometry(first, case)
    geo = [cloud_geometry(f, case) for _, f in pw.groupby("t_s")]
    for k in ("length_cm", "height_cm", "solid_fraction"):
        out[f"slug_{k}"] = float(np.mean([x[k] for x in geo]))
        out[f"slug_{k}_initial"] = geo0[k]
    out["slug_length_ratio"] = out["slug_length_cm"] / geo0["length_cm"]
    out["slug_height_ratio"] = out["slug_height_cm"] / geo0["height_cm"]
    out["solid_fraction_ratio"] = out["slug_solid_fraction"] / geo0["solid_fraction"]
    out["regime"] = classify(out)
    return out


def classify(m: dict) -> str:
    """Named regime of one point's metrics (thresholds and precedence in the module docstring)."""
    if m["com_rise_R"] > LIFT_R or m["slug_height_ratio"] > DISPERSED_HEIGHT:
        return "lifted / dispersed"
    if m["com_rise_R"] <= STEADY_RISE_R and m["bottom_over_mean"] < SETTLED_BOTTOM:
        return "settled bed"
    if m["shear_index"] < PLUG_SHEAR:
        return "plug"
    return "sheared slug"


# --- the map's table ---------------------------------------------------------------------------------
COLUMNS = ["point", "simulator", "gravity_cm_s2", "gradient_dyn_cm3", "viscosity_P", "regime", "steady",
           "slug_speed_cm_s", "band_cm_s", "band_source", "mobility_cm4_dyn_s", "speed_over_poiseuille_mean",
           "speed_drift", "com_rise_cm", "com_rise_R", "shear_index", "bottom_over_mean", "slug_length_cm",
           "slug_length_ratio", "slug_height_ratio", "slug_solid_fraction", "solid_fraction_ratio", "layer_speed_cm_s", "t_end_s",
           "wall_time_s", "ms_per_step", "steps"]


def band(main: dict, second: dict, h_main, h_second, order) -> float:
    """Richardson band of the main run's steady speed from a second resolution (analysis.crossval)."""
    from .crossval import band_two_levels
    return float(band_two_levels(main["slug_speed_cm_s"], h_main, second["slug_speed_cm_s"], h_second,
                                 order)["band"])


def regime_table(metrics: list[dict], bands: dict | None = None) -> pd.DataFrame:
    """One row per (point, simulator); bands: {(point, simulator): band in cm/s}."""
    bands = bands or {}
    rows = []
    for m in metrics:
        r = {k: m.get(k) for k in COLUMNS if k in m}
        info = m.get("run_info") or {}
        r.update(wall_time_s=info.get("wall_time_s"), ms_per_step=info.get("ms_per_step"), steps=info.get("steps"))
        b = bands.get((m["point"], m["simulator"]))
        r["band_cm_s"] = b if b is not None else float("nan")
        r["band_source"] = "second resolution" if b is not None else ""
        r["layer_speed_cm_s"] = " / ".join(f"{v:.3g}" for v in m["layer_speed_cm_s"])
        rows.append(r)
    df = pd.DataFrame(rows, columns=COLUMNS)
    return df.sort_values(["simulator", "viscosity_P", "gravity_cm_s2", "gradient_dyn_cm3"],
                          ascending=[True, True, False, True], ignore_index=True)


def relative_band(df: pd.DataFrame, sim: str, mu: float) -> float:
    """Largest relative band measured for a simulator at one viscosity (nan where none was run): the band
    assumed at that simulator's other points of the same viscosity in the disagreement map."""
    d = df[(df["simulator"] == sim) & (df["viscosity_P"] == mu) & df["band_cm_s"].notna()]
    if d.empty:
        return float("nan")
    return float((d["band_cm_s"] / d["slug_speed_cm_s"].abs()).max())


def disagreement(df: pd.DataFrame, test="dlm", ref="cfddem") -> pd.DataFrame:
    """Per point run by both: |U_test - U_ref| over the sum of their bands (measured at the point, else
    the relative band of relative_band), and whether the regimes differ."""
    a = df[df["simulator"] == test].set_index("point")
    b = df[df["simulator"] == ref].set_index("point")
    rows = []
    for pt in a.index.intersection(b.index):
        ra, rb = a.loc[pt], b.loc[pt]
        bands, sources = [], []
        for sim, r in ((test, ra), (ref, rb)):
            if not math.isnan(r["band_cm_s"]):
                bands.append(r["band_cm_s"]); sources.append("measured")
            else:
                bands.append(relative_band(df, sim, r["viscosity_P"]) * abs(r["slug_speed_cm_s"]))
                sources.append("assumed")
        total = bands[0] + bands[1]
        diff = float(ra["slug_speed_cm_s"] - rb["slug_speed_cm_s"])
        rows.append({"point": pt, "gravity_cm_s2": ra["gravity_cm_s2"], "gradient_dyn_cm3": ra["gradient_dyn_cm3"],
                     "viscosity_P": ra["viscosity_P"], f"U_{test}_cm_s": ra["slug_speed_cm_s"],
                     f"U_{ref}_cm_s": rb["slug_speed_cm_s"], "difference_cm_s": diff, "combined_band_cm_s": total,
                     "band_sources": "/".join(sources),
                     "difference_over_band": abs(diff) / total if total > 0 else float("nan"),
                     "regimes_differ": ra["regime"] != rb["regime"]})
    return pd.DataFrame(rows)


# --- figures -----------------------------------------------------------------------------------------
def _axes_values(df):
    return (sorted(df["gradient_dyn_cm3"].unique()), sorted(df["gravity_cm_s2"].unique(), reverse=True),
            sorted(df["viscosity_P"].unique()))


def fig_map(df: pd.DataFrame, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch, Rectangle
    Gs, gs, mus = _axes_values(df)
    sims = sorted(df["simulator"].unique())
    fig, axes = plt.subplots(len(mus), len(sims), figsize=(4.2 * len(sims), 3.4 * len(mus)), squeeze=False)
    for i, mu in enumerate(mus):
        for j, sim in enumerate(sims):
            ax = axes[i, j]
            d = df[(df["simulator"] == sim) & (df["viscosity_P"] == mu)]
            for _, r in d.iterrows():
                x, y = Gs.index(r["gradient_dyn_cm3"]), gs.index(r["gravity_cm_s2"])
                ax.add_patch(Rectangle((x - 0.5, y - 0.5), 1, 1, color=REGIME_COLOURS[r["regime"]],
                                       alpha=0.85 if r["steady"] else 0.4))
                ax.text(x, y, f"{r['slug_speed_cm_s']:.3g}" + ("" if r["steady"] else "*"), ha="center",
                        va="center", fontsize=8)
            ax.set_xlim(-0.5, len(Gs) - 0.5); ax.set_ylim(len(gs) - 0.5, -0.5)
            ax.set_xticks(range(len(Gs)), [f"{v:g}" for v in Gs]); ax.set_yticks(range(len(gs)), [f"{v:g}" for v in gs])
            ax.set_xlabel("G (dyn/cm³)"); ax.set_ylabel("gravity (cm/s²)")
            ax.set_title(f"{sim}, μ = {mu:g} P", fontsize=10)
    fig.legend(handles=[Patch(color=c, label=k) for k, c in REGIME_COLOURS.items()], loc="lower center",
               ncol=4, fontsize=8)
    fig.suptitle("Regime per point; number: steady slug speed (cm/s); * and pale: not steady", fontsize=9)
    fig.tight_layout(rect=(0, 0.06, 1, 0.96))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fig_mobility(df: pd.DataFrame, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    Gs, gs, mus = _axes_values(df)
    fig, axes = plt.subplots(1, len(mus), figsize=(5.2 * len(mus), 4.0), squeeze=False)
    styles = {"dlm": ("-", "o"), "cfddem": ("--", "s")}
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, mu in enumerate(mus):
        ax = axes[0, i]
        for k, G in enumerate(Gs):
            for sim in sorted(df["simulator"].unique()):
                d = df[(df["simulator"] == sim) & (df["viscosity_P"] == mu) & (df["gradient_dyn_cm3"] == G)]
                d = d.sort_values("gravity_cm_s2")
                if d.empty:
                    continue
                ls, mk = styles.get(sim, (":", "^"))
                y = d["slug_speed_cm_s"] / G
                ax.plot(d["gravity_cm_s2"], y, ls, marker=mk, color=colours[k % len(colours)], lw=1.2,
                        label=f"{sim}, G = {G:g}")
                b = d["band_cm_s"] / G
                if b.notna().any():
                    ax.errorbar(d["gravity_cm_s2"], y, yerr=b, fmt="none", ecolor=colours[k % len(colours)],
                                capsize=3)
        ax.set_xscale("log"); ax.set_xlabel("gravity (cm/s²)"); ax.set_ylabel("U/G (cm⁴/(dyn·s))")
        ax.set_title(f"μ = {mu:g} P (bars: Richardson bands where a second resolution was run)", fontsize=8)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fig_disagreement(dis: pd.DataFrame, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle
    fig_w = 4.6
    if dis.empty:
        fig, ax = plt.subplots(figsize=(fig_w, 2))
        ax.text(0.5, 0.5, "no point run by both methods", ha="center", va="center"); ax.axis("off")
        fig.savefig(path, dpi=110); plt.close(fig)
        return
    Gs, gs, mus = _axes_values(dis)
    fig, axes = plt.subplots(1, len(mus), figsize=(fig_w * len(mus), 3.8), squeeze=False)
    for i, mu in enumerate(mus):
        ax = axes[0, i]
        d = dis[dis["viscosity_P"] == mu]
        z = np.full((len(gs), len(Gs)), np.nan)
        for _, r in d.iterrows():
            y, x = gs.index(r["gravity_cm_s2"]), Gs.index(r["gradient_dyn_cm3"])
            z[y, x] = r["difference_over_band"]
            txt = "n/a" if math.isnan(r["difference_over_band"]) else f"{r['difference_over_band']:.2g}"
            ax.text(x, y, txt + (" R" if r["regimes_differ"] else ""), ha="center", va="center", fontsize=8)
        im = ax.imshow(z, cmap="RdYlGn_r", vmin=0, vmax=2, aspect="auto")
        for (y, x), v in np.ndenumerate(z):
            if v > 1:      # beyond the bands: framed
                ax.add_patch(Rectangle((x - 0.5, y - 0.5), 1, 1, fill=False, edgecolor="k", lw=2))
        ax.set_xticks(range(len(Gs)), [f"{v:g}" for v in Gs]); ax.set_yticks(range(len(gs)), [f"{v:g}" for v in gs])
        ax.set_xlabel("G (dyn/cm³)"); ax.set_ylabel("gravity (cm/s²)"); ax.set_title(f"μ = {mu:g} P", fontsize=10)
        fig.colorbar(im, ax=ax, label="|U_dlm − U_cfddem| / combined band")
    fig.suptitle("> 1 (framed): the methods disagree beyond their bands; R: regimes differ; n/a: no band", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_figures(csv, outdir) -> list[Path]:
    df = pd.read_csv(csv)
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    paths = [outdir / f"{name}.png" for name in FIGURES]
    fig_map(df, paths[0])
    fig_mobility(df, paths[1])
    fig_disagreement(disagreement(df), paths[2])
    return paths


# --- report ------------------------------------------------------------------------------------------
def report_section(results, rel=lambda p: os.fspath(p)) -> str:
    """Markdown section of the report (analysis.report): the map's table and figures, or a line saying
    that the profile ran no sweep.  `rel` turns a path into a link relative to the report."""
    results = Path(results)
    csv = results / "regime.csv"
    md = ["## Regime map: gravity × gradient × viscosity\n"]
    if not csv.exists():
        md.append("Not run (the profile has no `regime` block in config/config.yaml).\n")
        return "\n".join(md) + "\n"
    df = pd.read_csv(csv)
    md.append(f"{df['point'].nunique()} points of the base case swept over gravity, gradient and viscosity "
              f"(config key `regime`), {len(df)} runs. Regimes (analysis/regime.py states the thresholds): "
              f"lifted / dispersed if the centre of mass rose by more than {LIFT_R:g} R or the cloud's height "
              f"grew beyond {DISPERSED_HEIGHT:g} times its initial height; settled bed if the bottom layer moves "
              f"at less than {SETTLED_BOTTOM:g} of the mean speed; plug if the shear index is below "
              f"{PLUG_SHEAR:g}; sheared slug otherwise. Steady: speed drift ≤ {STEADY_DRIFT:g} and vertical "
              f"motion ≤ {STEADY_RISE_R:g} R over the last quarter of the run. "
              f"Table: [{csv.name}]({rel(csv)}).\n")
    counts = df.groupby(["simulator", "regime"]).size().unstack(fill_value=0).reset_index()
    md.append(_md_table(counts) + "\n")
    cols = ["point", "simulator", "regime", "steady", "slug_speed_cm_s", "band_cm_s", "mobility_cm4_dyn_s",
            "com_rise_R", "shear_index", "slug_length_ratio", "slug_height_ratio", "solid_fraction_ratio"]
    md.append(_md_table(df[cols]) + "\n")
    dis = disagreement(df)
    if not dis.empty:
        md.append("dlm against cfddem per point (difference over the combined band; a band measured at the "
                  "point, else the largest relative band measured at that method's points of the same "
                  "viscosity, 'assumed'):\n")
        md.append(_md_table(dis.drop(columns=["gravity_cm_s2", "gradient_dyn_cm3", "viscosity_P"])) + "\n")
    for name, cap in FIGURES.items():
        png = results / "regime" / f"{name}.png"
        if png.exists():
            md.append(f"![{cap}]({rel(png)})\n")
    return "\n".join(md) + "\n"


def _md_table(df: pd.DataFrame) -> str:
    def cell(v):
        if isinstance(v, float):
            return "" if math.isnan(v) else f"{v:.4g}"
        return str(v).replace("|", "\\|")
    lines = ["| " + " | ".join(map(str, df.columns)) + " |", "|" + "---|" * len(df.columns)]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join(lines)


# --- command line --------------------------------------------------------------------------------------
def _metrics_cmd(a):
    from .runs import load_run
    m = point_metrics(load_run(a.run_dir), a.point)
    atomic_write_text(a.out, json.dumps(m, indent=1) + "\n")


def _spacing(run_dir):
    from .crossval import spacing_cm
    from .runs import load_run
    return spacing_cm(load_run(run_dir))


def _table_cmd(a):
    metrics = [json.loads(Path(p).read_text()) for p in a.metrics]
    bands = {}
    for spec in a.band or []:
        # MAIN_METRICS=SECOND_METRICS:ORDER  (run dirs are the metrics files' folders)
        main, rest = spec.split("=", 1)
        second, order = rest.rsplit(":", 1)
        m1, m2 = json.loads(Path(main).read_text()), json.loads(Path(second).read_text())
        bands[(m1["point"], m1["simulator"])] = band(m1, m2, _spacing(Path(main).parent),
                                                     _spacing(Path(second).parent), float(order))
    df = regime_table(metrics, bands)
    atomic_write_text(a.csv, df.to_csv(index=False))
    if a.md:
        atomic_write_text(a.md, _md_table(df) + "\n")


def _figures_cmd(a):
    for p in write_figures(a.csv, a.outdir):
        print(p)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m analysis.regime")
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("metrics"); p.add_argument("run_dir"); p.add_argument("out"); p.add_argument("--point")
    p.set_defaults(f=_metrics_cmd)
    p = sub.add_parser("table"); p.add_argument("--csv", required=True); p.add_argument("--md")
    p.add_argument("--band", action="append", help="MAIN_METRICS=SECOND_METRICS:ORDER (a second resolution)")
    p.add_argument("metrics", nargs="+"); p.set_defaults(f=_table_cmd)
    p = sub.add_parser("figures"); p.add_argument("--csv", required=True); p.add_argument("--outdir", required=True)
    p.set_defaults(f=_figures_cmd)
    a = ap.parse_args(argv)
    from .cli import run_command
    return run_command(a.f, a)


if __name__ == "__main__":
    sys.exit(main())
