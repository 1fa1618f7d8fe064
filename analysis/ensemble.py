"""Initial-condition ensembles (issue 14): statistics over runs from jittered lattices.

Each member is an ordinary run directory (``<results>/<sim>-ens/<case>/s<seed>/``) of the case with
``particles.arrangement.jitter_cm`` and ``seed`` set (slugflow.case.particle_positions); the
*lattice* run is the unperturbed case at the ensemble's own settings (a run the profile makes anyway
when one has those settings, e.g. dlm-res2, else ``<sim>-ens/<case>/lattice/``).  Definitions (docs/ensembles.md):

* per metric (METRICS: those of analysis.claims and analysis.compare): members n, mean, std (n - 1),
  95 % confidence interval of the mean, mean +- t_{0.975, n-1} std / sqrt(n) (Student t); the claims
  across cases on member k of every case together (claims_over_members);
* *inside_ensemble*: the lattice value lies in the 95 % prediction interval of one more member,
  mean +- t_{0.975, n-1} std sqrt(1 + 1/n) (normal members).  [min, max] of n members would hold a
  new member only with probability (n - 1)/(n + 1) (67 % for n = 5), flagging a third of legitimate
  draws; mean +- t std ignores the error of the estimated mean;
* decorrelation time: first output time at which the RMS separation of the same particle in two
  members (over particles and member pairs, minimum image) reaches the particle radius R: from then
  on neighbours and contacts differ between members, so trajectories are compared in distribution;
* symmetry breaking: the slug's mean y velocity, held at round-off by the lattice's mirror symmetry
  across y in the lattice run (its largest |value| there is the floor: round-off for dlm, solver
  tolerances for cfddem); a member is broken from the first time it exceeds 10 x that floor (and
  1e-12 cm/s) (the first output time above it).  Beside it the spread over particles of their y velocities (square root of the
  variance), which the grid already makes non-zero in the lattice run: members' against lattice's;
* statistical band of a single trajectory's steady speed: t_{0.975, n-1} x std (95 % half-width of
  one draw), combined with the numerical band of compare.json (Richardson, space + time) by root
  sum of squares; dlm and cfddem means compared by Welch's two-sample t-test.
"""
from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from scipy import stats  # noqa: E402

from slugflow.runio import atomic_write_text  # noqa: E402

from .figures import DPI  # noqa: E402
from .metrics import run_metrics  # noqa: E402
from .runs import load_run  # noqa: E402

CSV_COLUMNS = ["simulator", "case", "metric", "members", "mean", "std", "ci95_low", "ci95_high",
               "thesis_lattice_value", "inside_ensemble"]
LAYERS = ("bottom", "middle", "top")
# metric name -> value in analysis.metrics.run_metrics (claims: speeds, layers, lift; compare: speed,
# time to 90 %, rise of the centre of mass)
METRICS = {
    "slug_speed_steady_cm_s": lambda m: m["slug_speed_steady_cm_s"],
    "time_to_90pct_s": lambda m: m["time_to_90pct_s"],
    "steady_drift": lambda m: m["steady_drift"],
    "lift_onset_s": lambda m: m["lift_onset_s"],
    "com_up_change_cm": lambda m: m["com_up_change_cm"],
    **{f"layer_speed_initial_cm_s[{lab}]": (lambda m, k=k: m["layer_speed_initial_cm_s"][k])
       for k, lab in enumerate(LAYERS)},
    **{f"layer_up_change_cm[{lab}]": (lambda m, k=k: m["layer_up_change_cm"][k])
       for k, lab in enumerate(LAYERS)},
}
CONFIDENCE = 0.95
SYMMETRY_FACTOR = 10.0        # broken when above this many times the lattice run's floor
SYMMETRY_ABS_CM_S = 1e-12     # ... and above this absolute level (a floor of exactly zero)
STEADY_SPEED = "slug_speed_steady_cm_s"


# ---------------------------------------------------------------------------------------------
# statistics of one sample
# ---------------------------------------------------------------------------------------------
def _t(n) -> float:
    return float(stats.t.ppf(0.5 + CONFIDENCE / 2, n - 1)) if n >= 2 else math.nan


def describe(values) -> dict:
    """n (finite values), mean, std (ddof 1), the Student-t CI of the mean, min, max and the
    half-width of the prediction interval of one more member."""
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], float)
    n = len(v)
    out = {"members": n, "mean": float(v.mean()) if n else math.nan,
           "std": float(v.std(ddof=1)) if n >= 2 else math.nan,
           "min": float(v.min()) if n else math.nan, "max": float(v.max()) if n else math.nan}
    t = _t(n)
    half = t * out["std"] / math.sqrt(n) if n >= 2 else math.nan
    out.update(ci95_low=out["mean"] - half, ci95_high=out["mean"] + half,
               prediction_half_width=t * out["std"] * math.sqrt(1 + 1 / n) if n >= 2 else math.nan,
               single_run_band=t * out["std"] if n >= 2 else math.nan)
    return out


def inside_ensemble(value, d: dict) -> str:
    """'yes' when value lies in the 95 % prediction interval of d (describe); 'n/a' without a value
    or with fewer than 2 members.  A spread of zero (identical members) asks for equality to round-off."""
    if value is None or not math.isfinite(value) or d["members"] < 2:
        return "n/a"
    tol = d["prediction_half_width"]
    if tol == 0:
        tol = 1e-12 * max(1.0, abs(d["mean"]))
    return "yes" if abs(value - d["mean"]) <= tol else "no"


def welch(a, b) -> dict:
    """Welch's two-sample t-test of the means of a and b, with the difference's 95 % interval."""
    a = np.asarray([x for x in a if math.isfinite(x)], float)
    b = np.asarray([x for x in b if math.isfinite(x)], float)
    out = {"n_a": len(a), "n_b": len(b), "difference": math.nan, "t": math.nan, "df": math.nan,
           "p_value": math.nan, "diff_ci95_low": math.nan, "diff_ci95_high": math.nan}
    if len(a) < 2 or len(b) < 2:
        return out
    va, vb = a.var(ddof=1) / len(a), b.var(ddof=1) / len(b)
    out["difference"] = float(a.mean() - b.mean())
    if va + vb == 0:
        return out
    res = stats.ttest_ind(a, b, equal_var=False)
    df = (va + vb) ** 2 / (va ** 2 / (len(a) - 1) + vb ** 2 / (len(b) - 1))
    half = float(stats.t.ppf(0.5 + CONFIDENCE / 2, df)) * math.sqrt(va + vb)
    out.update(t=float(res.statistic), df=float(df), p_value=float(res.pvalue),
               diff_ci95_low=out["difference"] - half, diff_ci95_high=out["difference"] + half)
    return out


def combine_bands(numerical, statistical) -> float:
    """Root sum of squares of the independent components that exist (nan ones are left out)."""
    parts = [x for x in (numerical, statistical) if x is not None and math.isfinite(x)]
    return math.sqrt(sum(x * x for x in parts)) if parts else math.nan


# ---------------------------------------------------------------------------------------------
# trajectories
# ---------------------------------------------------------------------------------------------
def positions_array(run, times) -> np.ndarray:
    """(T, N, 3) particle centres of run at the given output times (nearest stored time)."""
    p = run.particles
    stored = np.unique(p["t_s"].to_numpy())
    out = []
    for t in times:
        tn = stored[np.argmin(np.abs(stored - t))]
        fr = p[p["t_s"] == tn].sort_values("id")
        out.append(fr[["x_cm", "y_cm", "z_cm"]].to_numpy())
    return np.asarray(out)


def member_times(runs) -> np.ndarray:
    """Output times common to every run (to 1e-9 s)."""
    sets = [set(np.round(r.slug["t_s"].to_numpy(), 9)) for r in runs]
    return np.array(sorted(set.intersection(*sets)))


def separation(runs, times, box_cm, periodic) -> np.ndarray:
    """RMS over particles and member pairs of the distance between the same particle in two members
    (minimum image along periodic axes), at each time [cm]."""
    X = [positions_array(r, times) for r in runs]
    L = np.asarray(box_cm, float)
    acc, n = np.zeros(len(times)), 0
    for a, b in itertools.combinations(range(len(X)), 2):
        d = X[a] - X[b]
        for k in range(3):
            if periodic[k]:
                d[..., k] -= L[k] * np.round(d[..., k] / L[k])
        acc += (d ** 2).sum(-1).mean(-1)
        n += 1
    return np.sqrt(acc / n) if n else np.full(len(times), math.nan)


def first_time_above(t, y, threshold, interpolate=True) -> float:
    """First time y >= threshold (linear interpolation between samples, or the first output time at
    or above it); nan if never."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    k = np.nonzero(y >= threshold)[0]
    if len(k) == 0:
        return math.nan
    k = k[0]
    if k == 0 or not interpolate:
        return float(t[k])
    return float(t[k - 1] + (threshold - y[k - 1]) / (y[k] - y[k - 1]) * (t[k] - t[k - 1]))


def vy_spread(run) -> tuple[np.ndarray, np.ndarray]:
    """(times, standard deviation over particles of the y velocity [cm/s])."""
    p = run.particles
    g = p.groupby("t_s")["vy_cm_s"].std(ddof=0)
    return g.index.to_numpy(float), g.to_numpy(float)


def symmetry_breaking(members, lattice) -> dict:
    """When and how much the members leave the lattice's symmetry.  Order parameter: the slug's mean y
    velocity, which the lattice's mirror symmetry across y holds at round-off in the lattice run (its
    largest |value| there is the floor); a member is broken from the first time |mean v_y| exceeds
    SYMMETRY_FACTOR x floor (and SYMMETRY_ABS_CM_S).  Also the spread over particles of v_y (the square
    root of their variance), which the grid already makes non-zero in the lattice run: members' peak
    against the lattice's."""
    floor = float(np.abs(lattice.slug["vel_y_cm_s"].to_numpy(float)).max())
    threshold = max(SYMMETRY_FACTOR * floor, SYMMETRY_ABS_CM_S)
    _, lat_spread = vy_spread(lattice)
    lat_spread = float(np.nanmax(lat_spread)) if len(lat_spread) else 0.0
    t_break, peak, spread = [], [], []
    for m in members:
        t, v = m.slug["t_s"].to_numpy(float), np.abs(m.slug["vel_y_cm_s"].to_numpy(float))
        # the first output above: a jump from 0 at rest gives no meaningful time in between
        t_break.append(first_time_above(t, v, np.nextafter(threshold, math.inf), interpolate=False))
        peak.append(float(v.max()))
        spread.append(float(np.nanmax(vy_spread(m)[1])))
    tb = np.asarray(t_break, float)
    some = bool(np.isfinite(tb).any())
    return {"lattice_floor_cm_s": floor, "threshold_cm_s": threshold,
            "members_broken": int(np.isfinite(tb).sum()), "members": len(members),
            "t_break_median_s": float(np.nanmedian(tb)) if some else math.nan,
            "t_break_min_s": float(np.nanmin(tb)) if some else math.nan,
            "t_break_max_s": float(np.nanmax(tb)) if some else math.nan,
            "peak_mean_vy_cm_s": float(np.mean(peak)),
            "growth_over_floor": float(np.mean(peak) / floor) if floor > 0 else math.inf,
            "lattice_vy_spread_cm_s": lat_spread, "members_vy_spread_cm_s": float(np.mean(spread)),
            "vy_spread_ratio": float(np.mean(spread) / lat_spread) if lat_spread > 0 else math.inf}


# ---------------------------------------------------------------------------------------------
# one ensemble and all of them
# ---------------------------------------------------------------------------------------------
_RUN_METRICS = {}


def _run_metrics(run) -> dict:
    """analysis.metrics.run_metrics, once per run directory."""
    key = str(Path(run.path).resolve())
    if key not in _RUN_METRICS:
        _RUN_METRICS[key] = run_metrics(run)
    return _RUN_METRICS[key]


def _metrics(run) -> dict:
    m = _run_metrics(run)
    out = {}
    for name, get in METRICS.items():
        try:
            v = get(m)
        except (KeyError, IndexError, TypeError):
            v = None
        out[name] = float(v) if v is not None else math.nan
    return out


def analyse_ensemble(members, lattice, production=None) -> dict:
    """Statistics of one (simulator, case) ensemble: Run objects (analysis.runs)."""
    case = lattice.case
    per_member = [_metrics(r) for r in members]
    lat = _metrics(lattice)
    prod = _metrics(production) if production is not None else {}
    out = {"simulator": lattice.simulator, "case": lattice.name, "members": len(members),
           "member_dirs": [str(r.path) for r in members], "lattice_dir": str(lattice.path),
           "production_dir": str(production.path) if production is not None else None,
           "jitter_cm": members[0].case["particles"]["arrangement"].get("jitter_cm") if members else None,
           "seeds": [r.case["particles"]["arrangement"].get("seed") for r in members],
           "positions_sha256": [r.info.get("positions_sha256") for r in members],
           # what the ensemble adds: its members, and its twin when no run of the profile could serve
           "wall_time_s": float(sum(r.info.get("wall_time_s") or 0 for r in members)
                                + (lattice.info.get("wall_time_s") or 0 if lattice.path.parent.parent.name.endswith("-ens")
                                   else 0)),
           "values": {k: [m[k] for m in per_member] for k in METRICS}, "metrics": {}}
    for k in METRICS:
        d = describe(out["values"][k])
        d["thesis_lattice_value"] = lat[k]
        d["inside_ensemble"] = inside_ensemble(lat[k], d)
        d["production_value"] = prod.get(k, math.nan)
        out["metrics"][k] = d
    # decorrelation and symmetry breaking
    R = float(case["particles"]["radius_cm"])
    periodic = [b == "periodic" for b in case["domain"]["boundaries"]]
    t = member_times(members)
    D = separation(members, t, case["domain"]["size_cm"], periodic) if len(members) >= 2 else \
        np.full(len(t), math.nan)
    out["trajectories"] = {"t_s": t.tolist(), "separation_cm": D.tolist(), "threshold_cm": R,
                           "decorrelation_time_s": first_time_above(t, D, R),
                           "separation_end_cm": float(D[-1]) if len(D) else math.nan,
                           "separation_start_cm": float(D[0]) if len(D) else math.nan}
    out["symmetry"] = symmetry_breaking(members, lattice)
    return out


def band_table(ens: dict, compare_json=None) -> list[dict]:
    """Per simulator of one case: numerical band (compare.json), statistical band (single run, 95 %),
    their root sum of squares, and the dlm-cfddem agreement with and without the statistical part."""
    c = json.loads(Path(compare_json).read_text()) if compare_json and Path(compare_json).exists() else None
    rows = {}
    for sim, e in ens.items():
        s = e["metrics"][STEADY_SPEED]
        num = (c or {}).get("bands", {}).get(sim, {}).get("band", math.nan) if c else math.nan
        rows[sim] = {"case": e["case"], "simulator": sim, "steady_speed_production_cm_s": s["production_value"],
                     "band_numerical_cm_s": float(num), "band_statistical_cm_s": s["single_run_band"],
                     "band_total_cm_s": combine_bands(num, s["single_run_band"])}
    if c is not None and c.get("test") in rows and c.get("ref") in rows:
        ph = c["slug"]["phases"][0]
        diff = ph["steady_speed_test_cm_s"] - ph["steady_speed_ref_cm_s"]
        a, b = rows[c["test"]], rows[c["ref"]]
        for key, band in (("numerical", "band_numerical_cm_s"), ("total", "band_total_cm_s")):
            tot = a[band] + b[band]
            verdict = ("yes" if abs(diff) <= tot else "no") if math.isfinite(tot) else "n/a"
            for r in (a, b):
                r[f"agree_{key}"] = verdict
        for r in (a, b):
            r["difference_dlm_minus_cfddem_cm_s"] = diff
    return list(rows.values())


def claims_over_members(members: dict, lattice: dict) -> list[dict]:
    """The thesis claims across cases (analysis.claims: ratios and differences, e.g. U_B / U_A)
    evaluated on each member's metrics, member k of every case together (members of different cases are independent draws), and on the lattice runs: per claim row
    with numeric values, the statistics of its value over the members, the lattice's value, and in how
    many members the claim holds.  members: case -> [run_metrics dicts]; lattice: case -> run_metrics."""
    from .claims import evaluate
    n = min(len(v) for v in members.values())
    key = lambda r: (r["claim"], r["cases"], r["metric"])
    per_member = [{key(r): r for r in evaluate({c: ms[k] for c, ms in members.items()})} for k in range(n)]
    out = []
    for lr in evaluate(lattice):
        cases = lr["cases"].split(" vs ")
        # claims of one case are per-case metrics already (METRICS, unrounded: claims rounds some values)
        if len(cases) < 2 or not all(c in members for c in cases):
            continue
        rows = [pm[key(lr)] for pm in per_member if key(lr) in pm]
        vals = [r["value"] for r in rows]
        if not vals or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals):
            continue
        d = describe([float(v) for v in vals])
        lat = lr["value"] if isinstance(lr["value"], (int, float)) else math.nan
        d.update(claim=lr["claim"], cases=lr["cases"], metric=lr["metric"], expected=lr["expected"],
                 thesis_lattice_value=lat, inside_ensemble=inside_ensemble(lat, d), lattice_holds=lr["holds"],
                 members_hold=sum(r["holds"] == "yes" for r in rows), members_judged=sum(r["holds"] != "n/a" for r in rows))
        out.append(d)
    return out


def analyse(spec: dict) -> dict:
    """spec: {"cases": {case: {sim: {"members": [dirs], "lattice": dir, "production": dir|None},
    "compare": compare.json|None}}} (written by workflow/rules/ensemble.smk)."""
    out = {"cases": {}, "claims": {}}
    member_metrics, lattice_metrics = {}, {}
    for case, entry in spec["cases"].items():
        ens = {}
        for sim, d in entry.items():
            if sim == "compare" or not isinstance(d, dict):
                continue
            members = [load_run(p) for p in d["members"]]
            lattice = load_run(d["lattice"])
            prod = load_run(d["production"]) if d.get("production") else None
            ens[sim] = analyse_ensemble(members, lattice, prod)
            member_metrics.setdefault(sim, {})[case] = [_run_metrics(r) for r in members]
            lattice_metrics.setdefault(sim, {})[case] = _run_metrics(lattice)
        res = {"ensembles": ens, "bands": band_table(ens, entry.get("compare"))}
        if len(ens) == 2:
            (sa, a), (sb, b) = ens.items()
            # seed k of both methods must start from the same centres (slugflow.case.positions_digest)
            ha, hb = a["positions_sha256"], b["positions_sha256"]
            res["positions_match"] = (None if None in ha + hb or len(ha) != len(hb)
                                      else all(x == y for x, y in zip(ha, hb)))
            res["welch"] = dict(welch(a["values"][STEADY_SPEED], b["values"][STEADY_SPEED]),
                                a=sa, b=sb, metric=STEADY_SPEED)
        out["cases"][case] = res
    for sim, mm in member_metrics.items():
        out["claims"][sim] = claims_over_members(mm, lattice_metrics[sim])
    return out


def csv_rows(result: dict) -> pd.DataFrame:
    rows = []
    for case, res in result["cases"].items():
        for sim, e in res["ensembles"].items():
            for k, d in e["metrics"].items():
                rows.append({"simulator": sim, "case": case, "metric": k, **{c: d[c] for c in CSV_COLUMNS[3:]}})
    for sim, claims in result.get("claims", {}).items():
        for d in claims:
            rows.append({"simulator": sim, "case": d["cases"], "metric": f"claim {d['claim']}: {d['metric']}",
                         **{c: d[c] for c in CSV_COLUMNS[3:]}})
    return pd.DataFrame(rows, columns=CSV_COLUMNS)


# ---------------------------------------------------------------------------------------------
# figures
# ---------------------------------------------------------------------------------------------
ENVELOPE_COLUMNS = [("com_x_cm", "x of COM (cm)"), ("com_y_cm", "y of COM (cm)"), ("com_z_cm", "z of COM (cm)"),
                    ("vel_x_cm_s", "u (cm/s)"), ("vel_y_cm_s", "v (cm/s)"), ("vel_z_cm_s", "w (cm/s)")]
COLOURS = {"dlm": "tab:blue", "cfddem": "tab:red"}


def fig_envelope(groups: dict, path):
    """groups: sim -> (members, lattice).  Each method's ensemble envelope (min..max, shaded), its
    ensemble mean (dashed) and its lattice run (solid), centre of mass and mean velocity vs t."""
    fig, axes = plt.subplots(3, 2, figsize=(10, 7.2), sharex=True)
    for sim, (members, lattice) in groups.items():
        col = COLOURS.get(sim)
        t = member_times(members)
        for k, (c, lab) in enumerate(ENVELOPE_COLUMNS):
            ax = axes[k % 3, k // 3]
            Y = np.array([np.interp(t, m.slug["t_s"], m.slug[c]) for m in members])
            ax.fill_between(t, Y.min(0), Y.max(0), color=col, alpha=0.25, lw=0,
                            label=f"{sim}: {len(members)} members (min..max)")
            ax.plot(t, Y.mean(0), "--", color=col, lw=1.2, label=f"{sim}: ensemble mean")
            ax.plot(lattice.slug["t_s"], lattice.slug[c], "-", color=col, lw=0.9, label=f"{sim}: lattice")
            ax.set_ylabel(lab)
            ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    case = next(iter(groups.values()))[1].name
    fig.suptitle(f"case {case}: initial-condition ensembles, envelope of each method", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def fig_decorrelation(groups: dict, result_case: dict, path):
    """Member separation vs t (decorrelation at R), the slug's |mean y velocity| (symmetry breaking,
    threshold dashed) and the spread of the particles' y velocities, members (thin) and lattice (dotted)."""
    fig, (a1, a2, a3) = plt.subplots(1, 3, figsize=(13, 3.6))
    pos = lambda y: np.where(np.asarray(y, float) > 0, y, np.nan)     # log axes: leave exact zeros out
    for sim, (members, lattice) in groups.items():
        col = COLOURS.get(sim)
        tr = result_case["ensembles"][sim]["trajectories"]
        a1.semilogy(tr["t_s"], pos(tr["separation_cm"]), color=col, label=sim)
        for k, m in enumerate(members):
            lab = f"{sim} members" if k == 0 else None
            a2.semilogy(m.slug["t_s"], pos(np.abs(m.slug["vel_y_cm_s"])), color=col, lw=0.6, alpha=0.7, label=lab)
            a3.semilogy(*vy_spread(m)[:1], pos(vy_spread(m)[1]), color=col, lw=0.6, alpha=0.7, label=lab)
        a2.semilogy(lattice.slug["t_s"], pos(np.abs(lattice.slug["vel_y_cm_s"])), color=col, lw=1.8, ls=":",
                    label=f"{sim} lattice")
        a3.semilogy(vy_spread(lattice)[0], pos(vy_spread(lattice)[1]), color=col, lw=1.8, ls=":",
                    label=f"{sim} lattice")
        a2.axhline(result_case["ensembles"][sim]["symmetry"]["threshold_cm_s"], color=col, lw=0.8, ls="--")
    R = next(iter(result_case["ensembles"].values()))["trajectories"]["threshold_cm"]
    a1.axhline(R, color="k", ls="--", lw=0.8, label=f"R = {R:g} cm")
    a1.set_ylabel("RMS member separation of a particle (cm)")
    a2.set_ylabel("|mean y velocity of the slug| (cm/s)")
    a3.set_ylabel("std over particles of v_y (cm/s)")
    for ax in (a1, a2, a3):
        ax.set_xlabel("t (s)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


# ---------------------------------------------------------------------------------------------
# outputs
# ---------------------------------------------------------------------------------------------
def _clean(o):
    if isinstance(o, dict):
        return {k: _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    if isinstance(o, float) and not math.isfinite(o):
        return None
    return o


def write_ensemble(spec: dict, csv, json_path, figdir) -> dict:
    """ensemble.csv, ensemble.json and per case figdir/<case>/figures/{envelope,decorrelation}.png."""
    result = analyse(spec)
    figdir = Path(figdir)
    for case, entry in spec["cases"].items():
        groups = {sim: ([load_run(p) for p in d["members"]], load_run(d["lattice"]))
                  for sim, d in entry.items() if sim != "compare" and isinstance(d, dict)}
        out = figdir / case / "figures"
        out.mkdir(parents=True, exist_ok=True)
        fig_envelope(groups, out / "envelope.png")
        fig_decorrelation(groups, result["cases"][case], out / "decorrelation.png")
        result["cases"][case]["figures"] = [str(out / "envelope.png"), str(out / "decorrelation.png")]
    atomic_write_text(csv, csv_rows(result).to_csv(index=False))
    atomic_write_text(json_path, json.dumps(_clean(result), indent=1) + "\n")
    return result


def _f(v, fmt=".4g"):
    return "" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, fmt)


def report_section(results, rel) -> list[str]:
    """Markdown lines of the report's ensemble section (empty when the profile ran no ensemble).
    rel: path -> link relative to the report."""
    path = Path(results) / "ensemble" / "ensemble.json"
    if not path.exists():
        return []
    r = json.loads(path.read_text())
    md = ["## Initial-condition ensembles\n",
          "Each member starts from the case's lattice with every centre component displaced uniformly in "
          "[−jitter, jitter] (`particles.arrangement.jitter_cm`, `seed`; the same positions in both methods, "
          "their sha256 in run.json). Statistics over the members: mean, standard deviation, 95 % confidence "
          "interval of the mean (Student t); *inside* = the unperturbed lattice run at the ensemble's settings "
          "lies in the 95 % prediction interval of one more member, mean ± t·std·√(1 + 1/n). "
          f"Every metric: [ensemble.csv]({rel(Path(results) / 'ensemble.csv')}); definitions: docs/ensembles.md.\n"]
    rows = []
    for case, res in r["cases"].items():
        for sim, e in res["ensembles"].items():
            d = e["metrics"][STEADY_SPEED]
            rows.append(f"| {case} | {sim} | {e['members']} | {_f(e['jitter_cm'], 'g')} | {_f(d['mean'])} | "
                        f"{_f(d['std'])} | {_f(d['ci95_low'])} .. {_f(d['ci95_high'])} | {_f(d['min'])} .. "
                        f"{_f(d['max'])} | {_f(d['thesis_lattice_value'])} | {d['inside_ensemble']} | "
                        f"{_f(d['production_value'])} |")
    md += ["Steady slug speed (cm/s; first phase, mean over its last quarter). *production* = the profile's own "
           "lattice run, which may be at a finer level than the ensemble (its difference from *lattice* is the "
           "cost of running the ensemble coarser).\n",
           "| case | method | members | jitter (cm) | mean | std | 95 % CI of mean | min .. max | lattice | "
           "inside | production |", "|" + "---|" * 11] + rows + [""]
    rows = []
    for case, res in r["cases"].items():
        for sim, e in res["ensembles"].items():
            tr, sy = e["trajectories"], e["symmetry"]
            rows.append(f"| {case} | {sim} | {_f(tr['separation_start_cm'])} | {_f(tr['separation_end_cm'])} | "
                        f"{_f(tr['decorrelation_time_s']) or 'not reached'} | {_f(sy['lattice_floor_cm_s'])} | "
                        f"{sy['members_broken']}/{sy['members']} | "
                        + (f"{_f(sy['t_break_median_s'])} ({_f(sy['t_break_min_s'])} .. {_f(sy['t_break_max_s'])})"
                           if sy["members_broken"] else "never") + " | "
                        f"{_f(sy['peak_mean_vy_cm_s'])} | {_f(sy['growth_over_floor'])} | "
                        f"{_f(sy['lattice_vy_spread_cm_s'])} | {_f(sy['members_vy_spread_cm_s'])} |")
    md += ["Decorrelation: RMS distance of the same particle in two members (start, end of the run) and the "
           "first time it reaches R (from then on trajectories are compared in distribution, not curve by "
           "curve). Symmetry breaking: the slug's mean y velocity, which the lattice's mirror symmetry in y "
           "holds at round-off in the lattice run (*floor* = its largest |value| there); broken = above "
           "10 × floor (and 1e-12 cm/s): first output time above it (median, range over members), the members' mean peak |v_y| and "
           "its ratio to the floor; last two columns: the largest spread (standard deviation) over particles of "
           "their y velocities in the lattice run (non-zero: the grid is not aligned with the rows) and in the "
           "members (mean).\n",
           "| case | method | separation t=0 (cm) | separation end (cm) | decorrelation time (s) | floor (cm/s) | "
           "broken | time broken (s) | peak mean v_y (cm/s) | peak / floor | v_y spread lattice (cm/s) | "
           "v_y spread members (cm/s) |", "|" + "---|" * 12] + rows + [""]
    rows = []
    for case, res in r["cases"].items():
        w = res.get("welch")
        if w:
            rows.append(f"| {case} | {w['a']} − {w['b']} | {_f(w['difference'])} | {_f(w['diff_ci95_low'])} .. "
                        f"{_f(w['diff_ci95_high'])} | {_f(w['t'])} | {_f(w['df'])} | {_f(w['p_value'])} |")
    if rows:
        md += ["Ensemble steady speeds of the two methods compared in distribution (Welch's two-sample t-test, "
               "unequal variances):\n",
               "| case | methods | difference of means (cm/s) | its 95 % CI (cm/s) | t | df | p |",
               "|" + "---|" * 7] + rows + [""]
    rows = []
    for case, res in r["cases"].items():
        for b in res["bands"]:
            rows.append(f"| {case} | {b['simulator']} | {_f(b['steady_speed_production_cm_s'])} | "
                        f"{_f(b['band_numerical_cm_s'])} | {_f(b['band_statistical_cm_s'])} | "
                        f"{_f(b['band_total_cm_s'])} | {b.get('agree_numerical', 'n/a')} | {b.get('agree_total', 'n/a')} |")
    md += ["Bands on the steady slug speed (cm/s): *numerical* = the Richardson band of the cross-validation "
           "(space, plus time for dlm where run); *statistical* = t(0.975, n−1) × ensemble std, the 95 % "
           "half-width of one trajectory (estimated at the ensemble's level and assumed to carry over to the "
           "production level); *total* = √(numerical² + statistical²). *agree* = |dlm − cfddem| ≤ sum of the two "
           "methods' bands, with the numerical bands only and with the totals.\n",
           "| case | method | production speed | numerical | statistical | total | agree (numerical) | "
           "agree (total) |", "|" + "---|" * 8] + rows + [""]
    rows = []
    for sim, claims in (r.get("claims") or {}).items():
        for d in claims:
            rows.append(f"| {d['claim']} | {d['cases']} | {sim} | {d['metric']} | {d['expected']} | {_f(d['mean'])} | "
                        f"{_f(d['ci95_low'])} .. {_f(d['ci95_high'])} | {_f(d['thesis_lattice_value'])} | "
                        f"{d['inside_ensemble']} | {d['members_hold']}/{d['members_judged']} | {d['lattice_holds']} |")
    if rows:
        md += ["Thesis claims across cases over the ensembles (claims with a numeric value whose cases all ran as "
               "ensembles; member "
               "k of each case together): the value's mean and 95 % CI over the members, the lattice runs' value, "
               "and in how many members the claim holds against whether it holds for the lattice runs.\n",
               "| claim | cases | method | metric | expected | mean | 95 % CI | lattice | inside | holds in members | "
               "holds for lattice |", "|" + "---|" * 11] + rows + [""]
    same = {case: res.get("positions_match") for case, res in r["cases"].items() if "positions_match" in res}
    if same:
        md.append("Seed by seed, both methods started from the same centres (positions_sha256 of run.json): "
                  + ", ".join(f"{c} {'yes' if v else ('no' if v is False else 'n/a')}" for c, v in same.items())
                  + ".\n")
    wall = sum(e["wall_time_s"] for res in r["cases"].values() for e in res["ensembles"].values())
    md.append(f"Wall time the ensembles add (members, and lattice twins no run of the profile could serve): "
              f"{wall:.0f} s.\n")
    for case, res in r["cases"].items():
        md += [f"![case {case}: ensemble envelopes]({rel(Path(res['figures'][0]))})",
               f"![case {case}: decorrelation and symmetry breaking]({rel(Path(res['figures'][1]))})"]
    md.append("")
    return md


def main(argv=None):
    import argparse
    ap = argparse.ArgumentParser(prog="python -m analysis.ensemble")
    ap.add_argument("--spec", required=True, help="JSON (text or @file) naming each ensemble's run directories")
    ap.add_argument("--csv", required=True)
    ap.add_argument("--json", required=True)
    ap.add_argument("--figdir", required=True)
    a = ap.parse_args(argv)
    spec = json.loads(Path(a.spec[1:]).read_text() if a.spec.startswith("@") else a.spec)
    write_ensemble(spec, a.csv, a.json, a.figdir)
    return 0


if __name__ == "__main__":
    import sys
    from .cli import run_command
    sys.exit(run_command(main))
