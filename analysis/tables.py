"""Summary, claims and side-wall tables: CSV plus markdown."""
from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from slugflow.case import load_case, reynolds_particle, reynolds_thesis

from . import claims, verdicts
from .levels import claim_band

# Reynolds numbers printed in thesis ch. 5 and the gradient each was computed with
THESIS_PRINTED_RE = {"A": (4.05, 100.0), "B": (4.05, 100.0), "C": (16.2, 400.0), "D": (16.2, 400.0),
                     "E": (0.162, 100.0), "F": (0.324, 200.0), "G": (0.081, 200.0)}


def _md_table(df: pd.DataFrame) -> str:
    def cell(v):
        if isinstance(v, float):
            return f"{v:.4g}"
        if isinstance(v, list):
            return ", ".join(cell(x) for x in v)
        return str(v).replace("|", "\\|")
    lines = ["| " + " | ".join(df.columns) + " |", "|" + "---|" * len(df.columns)]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join(lines) + "\n"


def load_metrics(paths) -> list[dict]:
    return [json.loads(Path(p).read_text()) for p in paths]


def summary_frame(metrics: list[dict], cases_dir="cases") -> pd.DataFrame:
    """One row per (simulator, case): physical parameters, both Reynolds numbers, slug metrics, cost."""
    rows = []
    for m in metrics:
        case = load_case(Path(cases_dir) / f"{m['case']}.yaml")
        printed, g_printed = THESIS_PRINTED_RE.get(m["case"], (None, None))
        info = m.get("run_info") or {}
        row = {
            "simulator": m["simulator"], "case": m["case"],
            "gradient_dyn_cm3": m["gradient_dyn_cm3"], "viscosity_P": m["viscosity_P"],
            "particle_density_g_cm3": m["particle_density_g_cm3"],
            "events_s": ", ".join(f"{t:g}" for t in m["event_times_s"]) or "-",
            "Re_thesis_formula": reynolds_thesis(case),
            "Re_thesis_printed": printed if printed is not None else float("nan"),
            "Re_printed_gradient_dyn_cm3": g_printed if g_printed is not None else float("nan"),
            "Re_particle_ours": reynolds_particle(case),
            "t_end_s": m["t_end_s"],
            "slug_speed_steady_cm_s": m["slug_speed_steady_cm_s"],
            "steady_drift": m.get("steady_drift", float("nan")),
            "time_to_90pct_s": m["time_to_90pct_s"],
            "slug_speed_final_cm_s": m["slug_speed_final_cm_s"],
            "lift_onset_s": m.get("lift_onset_s", float("nan")),
            "com_x_change_cm": m["com_up_change_cm"],
            "com_x_max_rise_cm": m["com_up_max_rise_cm"],
        }
        for k, lab in enumerate(("bottom", "middle", "top")):
            v = m.get("layer_speed_initial_cm_s")
            row[f"speed_{lab}_layer_cm_s"] = v[k] if v else float("nan")
        row["steps"] = info.get("steps")
        row["wall_time_s"] = info.get("wall_time_s")
        row["ms_per_step"] = info.get("ms_per_step")
        row["git_revision"] = info.get("git_revision")
        row["synthetic"] = bool(info.get("synthetic", False))
        rows.append(row)
    return pd.DataFrame(rows)


def write_summary(metrics, csv_path, md_path, profile, cases_dir="cases"):
    df = summary_frame(metrics, cases_dir)
    df.to_csv(csv_path, index=False, float_format="%.6g")
    md = [f"# Slug summary (profile `{profile}`)\n",
          "Reynolds numbers: `Re_thesis_formula` = R h² / (8 μ²) · dp/dx (thesis ch. 5) with the simulated "
          "gradient; `Re_thesis_printed` is the value printed in the thesis (computed with "
          "`Re_printed_gradient_dyn_cm3`; for B the thesis prints 4.05 from 100 dyn/cm³ although its text "
          "doubles the gradient to 200, which we simulate, giving 8.1); `Re_particle_ours` = ρ U_max 2R / μ "
          "with U_max = G h²/(8 μ) the clear-channel centreline velocity.\n",
          "Slug speed: mean particle velocity along the flow (-z), steady value = mean over the last quarter "
          "of the run (of the first phase, before any event); `time_to_90pct_s`: first time 90 % of it is "
          "reached; `steady_drift`: change of the speed across that window over its mean (|drift| above a few per "
          "cent: not yet steady, the values are then only the latest speed); `slug_speed_final_cm_s`: the same over the last phase (after the event for C, D).\n"]
    if df["synthetic"].any():
        md.append("**Warning: some runs are synthetic stand-ins (analysis.synthetic), not simulations.**\n")
    md.append(_md_table(df.drop(columns=["synthetic"])))
    Path(md_path).write_text("\n".join(md))
    return df


def write_claims(metrics, csv_path, md_path, profile, bands=None, bands_source=""):
    """The claims table; with `bands` (analysis.levels.load_bands: bands.csv) each row also gets its
    numerical band and verdict (analysis.verdicts), and every claim row the verdicts of each simulator
    (verdict_<simulator>) and, with two simulators, verdict_agreement."""
    by_sim = {}
    for m in metrics:
        by_sim.setdefault(m["simulator"], {})[m["case"]] = m
    rows = []
    for sim, ms in sorted(by_sim.items()):
        for j, r in enumerate(claims.evaluate(ms)):
            band = claim_band(bands, sim, j, r["claim"], r["cases"], r["value"])
            rows.append({"simulator": sim, "row": j, **r, "band": band,
                         "verdict": verdicts.verdict(r["test"], r["value"], band) if band is not None
                         else verdicts.UNDECIDED})
    sims = sorted(by_sim)
    for r in rows:
        same = {x["simulator"]: x for x in rows if x["row"] == r["row"]}
        for s in sims:
            r[f"verdict_{s}"] = same[s]["verdict"]
        if len(sims) == 2:
            a, b = (same[s] for s in sims)
            r["verdict_agreement"] = verdicts.agreement(a["value"], a["band"], b["value"], b["band"])
    columns = ["simulator", "claim", "claim_text", "cases", "metric", "expected", "value", "holds", "note",
               "band", "verdict"] + [f"verdict_{s}" for s in sims] + (["verdict_agreement"] if len(sims) == 2 else [])
    df = pd.DataFrame(rows, columns=columns)
    df.to_csv(csv_path, index=False)
    md = [f"# Thesis claims (chapter 6) as computed checks (profile `{profile}`)\n"]
    for k, text in claims.CLAIMS.items():
        md.append(f"{k}. {text}")
    md.append("")
    md.append(VERDICT_NOTE + (f" Bands: {bands_source}." if bands_source else
                              " No convergence bands were given: every verdict is undecided.") + "\n")
    shown = df.drop(columns=["claim_text"])
    shown["band"] = shown["band"].map(lambda b: "" if b is None else b)
    md.append(_md_table(shown))
    Path(md_path).write_text("\n".join(md) + "\n")
    return df


VERDICT_NOTE = ("`holds`: the claim's test on the production value alone. `verdict`: the same test on value ± band "
                "(the combined numerical band of that value, bands.csv): *holds* / *fails* for every value "
                "inside the band, *undecided* where the band straddles the threshold or no band exists. "
                "`verdict_agreement`: *agree* where the two methods' intervals overlap, *disagree beyond "
                "combined band* where they do not.")


def write_walls(plane: dict, duct: dict, csv_path, md_path):
    """Side-wall effect: A-duct against A (same simulator)."""
    keys = ["slug_speed_steady_cm_s", "time_to_90pct_s", "com_up_change_cm", "com_up_max_rise_cm"]
    rows = []
    for k in keys:
        a, d = plane[k], duct[k]
        rows.append({"metric": k, plane["case"]: a, duct["case"]: d, "difference": d - a,
                     "ratio": d / a if a else float("nan")})
    df = pd.DataFrame(rows)
    df.to_csv(csv_path, index=False, float_format="%.6g")
    Path(md_path).write_text(f"# Side walls: {duct['case']} against {plane['case']} ({plane['simulator']})\n\n"
                             + _md_table(df))
    return df
