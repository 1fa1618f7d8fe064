"""Cross-validation of one case: DLM/FD (test) against CFD-DEM (reference).

Outputs of ``write_comparison`` (rule ``compare``):
  overlay.png    centre of mass x, y, z and mean velocity components vs t, both methods overlaid
  snapshots.png  the per-run snapshot figure (analysis.figures.fig_snapshots) of each method, stacked,
                 at the same times (the case's snapshot times)
  compare.json   trajectory differences (analysis.compare.trajectory_differences, RMS and max |test - ref|
                 on the common time grid, normalised by the range of the reference trajectory), slug
                 comparison (steady speed ratio, time-to-90 % difference, rise/fall of the centre of mass)
                 and each method's band on the steady slug speed where it has one (below), and whether
                 the two agree within the combined band (sum of the bands)
  compare.csv    one row with the headline numbers of compare.json
Uncertainty: where ``bands`` (the convergence study's bands.csv, analysis.levels) has the steady
slug speed of a run, with its production value the run's within 0.1 %, each method's band is that combined
band (Celik GCI per axis, space and time, root-sum-square); else, where a second resolution was run, a
two-level band with an *assumed* order (config second_resolution.<sim>.order) and Roache's safety
factor 3 (analysis.compare.uncertainty).
The test run's contact model (dlm.collision.model: thesis repulsion or the matched Hertz law) is
recorded, so that the report can set the thesis-repulsion and matched-contact comparisons side by side.
"""
from __future__ import annotations

import io
import json
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from slugflow.runio import atomic_write_text  # noqa: E402

from .compare import SAFETY_ASSUMED, agree_within_bands, richardson, slug_comparison, trajectory_differences  # noqa: E402
from .figures import DPI, fig_snapshots, snapshot_times  # noqa: E402
from .levels import COMBINED, SAME_RUN_RTOL, speed_rows  # noqa: E402
from .metrics import run_metrics  # noqa: E402

OVERLAY_COLUMNS = [("com_x_cm", "x of COM (cm)"), ("com_y_cm", "y of COM (cm)"), ("com_z_cm", "z of COM (cm)"),
                   ("vel_x_cm_s", "u (cm/s)"), ("vel_y_cm_s", "v (cm/s)"), ("vel_z_cm_s", "w (cm/s)")]
SCALE = "range"     # normalising scale of the trajectory differences (analysis.compare.reference_scale)


def spacing_cm(run) -> float:
    """Grid spacing of a run [cm]: dlm's h; for cfddem the cube root of its cell volume
    (run.json grid_spacing_cm, per axis)."""
    case = run.case
    if run.simulator == "cfddem":
        h = run.info.get("grid_spacing_cm") or run.info.get("settings", {}).get("h_cm")
        if h is None:
            raise KeyError(f"{run.path}: run.json has no grid_spacing_cm (needed for a band in space)")
        return float(np.prod(h) ** (1 / 3))
    return float(case["dlm"]["h_cm"])


def contact_model(run) -> str:
    """dlm's collision model (thesis | hertz | none); cfddem: run.json contact_model ('liggghts':
    Hertz-Mindlin)."""
    if run.simulator == "cfddem":
        return str(run.info.get("contact_model", "liggghts"))
    return str(run.case.get("dlm", {}).get("collision", {}).get("model", "thesis"))


def band_two_levels(f_main, h_main, f_second, h_second, order) -> dict:
    """Richardson band of the main level from a second level (coarser or finer), assumed order."""
    if h_main == h_second:
        raise ValueError(f"second resolution has the same spacing as the main run ({h_main} cm)")
    r = max(h_main, h_second) / min(h_main, h_second)
    fine, coarse = (f_main, f_second) if h_main < h_second else (f_second, f_main)
    est = richardson(coarse, fine, r, order)
    err = est["abs_error_fine"] * (1.0 if h_main < h_second else r ** order)   # error of the main level
    return {"value": f_main, "spacing_cm": h_main, "second_value": f_second, "second_spacing_cm": h_second,
            "ratio": r, "order": order, "order_source": "assumed", "safety": SAFETY_ASSUMED,
            "extrapolated": est["extrapolated"], "band": SAFETY_ASSUMED * err}


def fig_overlay(test, ref, path, bands=None):
    """bands: {"test": DataFrame, "ref": DataFrame} of trajectory bands (analysis.levels), shaded
    value +- band about each run where given."""
    bands = bands or {}
    fig, axes = plt.subplots(3, 2, figsize=(10, 7.2), sharex=True)
    for k, (col, lab) in enumerate(OVERLAY_COLUMNS):
        ax = axes[k % 3, k // 3]
        for role, run, style in (("test", test, "-"), ("ref", ref, "--")):
            line, = ax.plot(run.slug["t_s"], run.slug[col], style, lw=1.4, label=run.simulator)
            b = bands.get(role)
            if b is not None and f"{col}_band" in b:
                ok = np.isfinite(b[f"{col}_band"].to_numpy())
                ax.fill_between(b["t_s"][ok], (b[col] - b[f"{col}_band"])[ok], (b[col] + b[f"{col}_band"])[ok],
                                color=line.get_color(), alpha=0.2, lw=0,
                                label=f"{run.simulator} band" if k == 0 else None)
        for te in test.event_times:
            ax.axvline(te, color="k", ls=":", lw=0.8)
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    shaded = " (shaded: numerical band, convergence levels)" if bands else ""
    fig.suptitle(f"case {test.name}: {test.simulator} (solid) vs {ref.simulator} (dashed){shaded}", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def fig_snapshots_side_by_side(test, ref, path):
    """fig_snapshots of each run at the test run's snapshot times, one above the other."""
    times = snapshot_times(test)
    images = []
    for run in (test, ref):
        buf = io.BytesIO()
        fig_snapshots(run, buf, times=times)
        buf.seek(0)
        images.append(plt.imread(buf, format="png"))
    h = sum(im.shape[0] for im in images) / DPI
    fig, axes = plt.subplots(2, 1, figsize=(images[0].shape[1] / DPI, h))
    for ax, im in zip(axes, images):
        ax.imshow(im)
        ax.axis("off")
    fig.subplots_adjust(0, 0, 1, 1, 0, 0)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def convergence_band(bands, run):
    """The combined band of run's steady slug speed from bands.csv (with its space and time parts), or
    None when bands.csv has no such row or its production value is not this run's within SAME_RUN_RTOL
    (bands of other runs never attach, as in analysis.levels.claim_band)."""
    axis = speed_rows(bands, run.simulator, run.name)
    comb = axis.get(COMBINED)
    if comb is None:
        return None
    value = run_metrics(run)["slug_speed_steady_cm_s"]
    if not math.isfinite(comb.band_abs) or not math.isclose(
            comb.value_production, value, rel_tol=SAME_RUN_RTOL, abs_tol=1e-12):
        return None
    part = lambda a: float(axis[a].band_production_abs) if a in axis else math.nan
    space = axis.get("space")
    return {"value": value, "band": float(comb.band_abs), "source": "convergence levels",
            "convergence": comb.convergence, "levels": comb.levels,
            "order": float(space.order_used) if space is not None else math.nan,
            "band_space": part("space"), "band_time": part("time"),
            **({"time": {"extrapolated": float(axis["time"].value_extrapolated)}} if "time" in axis else {})}


def comparison(test, ref, test2=None, ref2=None, orders=None, bands=None) -> dict:
    """orders: {"test": p, "ref": p}, the assumed orders of the methods in the grid spacing (needed with
    test2/ref2 for a run that bands, the convergence study's bands.csv as a DataFrame, does not cover)."""
    orders = orders or {}
    out = {"case": test.name, "test": test.simulator, "ref": ref.simulator, "scale": SCALE,
           "test_contact": contact_model(test), "ref_contact": contact_model(ref),
           "trajectories": trajectory_differences(test.slug, ref.slug, scale=SCALE),
           "slug": slug_comparison(test.slug, ref.slug, test.case), "bands": {}}
    for role, main, second in (("test", test, test2), ("ref", ref, ref2)):
        conv = convergence_band(bands, main)
        if conv is not None:
            out["bands"][main.simulator] = conv
            continue
        if second is None:
            continue
        order = orders.get(role)
        if order is None:
            raise KeyError(f"assumed order of the {role} run ({main.simulator}): missing")
        out["bands"][main.simulator] = band_two_levels(
            run_metrics(main)["slug_speed_steady_cm_s"], spacing_cm(main),
            run_metrics(second)["slug_speed_steady_cm_s"], spacing_cm(second), float(order))
    b = out["bands"]
    if test.simulator in b and ref.simulator in b:
        out["agreement"] = agree_within_bands(b[test.simulator]["value"], b[test.simulator]["band"],
                                              b[ref.simulator]["value"], b[ref.simulator]["band"])
    return out


def summary_row(c: dict) -> dict:
    s, tr = c["slug"], c["trajectories"]
    ph = s["phases"][0]
    row = {"case": c["case"], "test": c["test"], "ref": c["ref"],
           "contact": f"{c.get('test_contact', '?')} vs {c.get('ref_contact', '?')}",
           f"steady_speed_{c['test']}_cm_s": ph["steady_speed_test_cm_s"],
           f"steady_speed_{c['ref']}_cm_s": ph["steady_speed_ref_cm_s"],
           "steady_speed_ratio": s["steady_speed_ratio"],
           "time_to_90pct_diff_s": s["time_to_90pct_diff_s"],
           "com_up_final_change_diff_cm": s["com_up_final_change_diff_cm"],
           "com_x_rms_rel": tr["com_x_cm"]["rms_rel"], "vel_z_rms_rel": tr["vel_z_cm_s"]["rms_rel"],
           "vel_z_max_rel": tr["vel_z_cm_s"]["max_rel"]}
    for sim in (c["test"], c["ref"]):
        bd = c["bands"].get(sim)
        row[f"band_{sim}_cm_s"] = bd["band"] if bd else math.nan
        row[f"order_{sim}"] = bd["order"] if bd else math.nan
    bd = c["bands"].get(c["test"]) or {}
    row[f"band_{c['test']}_time_cm_s"] = bd.get("band_time", math.nan)
    # the test run's steady speed extrapolated to dt -> 0 (Richardson in time, its assumed order)
    row[f"steady_speed_{c['test']}_dt0_cm_s"] = (bd.get("time") or {}).get("extrapolated", math.nan)
    a = c.get("agreement")
    row["combined_band_cm_s"] = a["combined_band"] if a else math.nan
    row["agree_within_band"] = ("yes" if a["agree"] else "no") if a else "n/a"
    return row


def write_comparison(test, ref, outdir, test2=None, ref2=None, orders=None, bands=None,
                     trajectory_bands=None) -> dict:
    """bands: the convergence study's bands.csv (DataFrame) or None; trajectory_bands: {"test": CSV path
    or None, "ref": ...} shaded in overlay.png."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    c = comparison(test, ref, test2, ref2, orders, bands)
    bands = {role: pd.read_csv(p) for role, p in (trajectory_bands or {}).items() if p and Path(p).exists()}
    c["trajectory_bands"] = {role: str(p) for role, p in (trajectory_bands or {}).items() if p and role in bands}
    fig_overlay(test, ref, outdir / "overlay.png", bands)
    fig_snapshots_side_by_side(test, ref, outdir / "snapshots.png")
    atomic_write_text(outdir / "compare.json", json.dumps(c, indent=1, default=float) + "\n")
    atomic_write_text(outdir / "compare.csv", pd.DataFrame([summary_row(c)]).to_csv(index=False))
    return c
