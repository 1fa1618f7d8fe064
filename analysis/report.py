"""The single report of a profile (rule ``report``): ``report.md`` with relative links to the PNGs and an
HTML twin ``report.html`` (same content, images linked, tables as HTML).

Sections (headings are fixed: tests look for them): Cross-validation (dlm vs cfddem per case, with the
Richardson bands), Thesis claims for both methods, Summary, Verification (quoted from README.md, not
recomputed), Settings and versions, Wall time of each run, Figures.  The first lines say which git
revision(s) produced the runs (and, for the smoke profile, that its numbers are not physical); the contents
line links to the sections.  Wide tables are transposed or split (``md_table``); the HTML is rendered by
markdown-it-py.  The bands figure is drawn by ``analysis.cli bands`` (rule ``bands``), not here.
"""
from __future__ import annotations

import html
import json
import math
import os
import re
from pathlib import Path

import pandas as pd

from slugflow.runio import atomic_write_text

from .figures import FIGURES
from .levels import bands_section, speed_band
from .verdicts import beyond, conclusion

SECTIONS = ["Cross-validation: dlm vs cfddem", "Thesis claims for both methods", "Summary", "Verification",
            "Settings and versions", "Wall time of each run", "Figures"]
CAPTIONS = dict(FIGURES, overlay="dlm vs cfddem: centre of mass and mean velocity vs time",
                snapshots="dlm (top) and cfddem (bottom) particles at the same times",
                walls="Side walls: periodic vs walls in y")
# <results>/compare/bands.png (steady speeds with bands) is drawn by analysis/bands.py (rule bands)


SIGNIFICANT = 4          # significant digits of the numbers in the report's tables
MAX_COLUMNS = 9          # wider tables are transposed (few rows) or split into column groups


def _cell(v):
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, float):
        return "" if math.isnan(v) else f"{v:.{SIGNIFICANT}g}"
    if isinstance(v, str):
        # numbers written as text (e.g. lists of layer speeds) are rounded too
        v = re.sub(r"-?\d+\.\d{3,}(?:e[-+]?\d+)?", lambda m: f"{float(m.group()):.{SIGNIFICANT}g}", v)
    return str(v).replace("|", "\\|").replace("\n", " ")


def _plain_table(df):
    lines = ["| " + " | ".join(_cell(c) for c in df.columns) + " |", "|" + "---|" * len(df.columns)]
    lines += ["| " + " | ".join(_cell(v) for v in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join(lines)


def md_table(df: pd.DataFrame, max_columns=MAX_COLUMNS) -> str:
    """A markdown table of at most ``max_columns`` columns: a wider one with few rows is transposed
    (its first column becomes the header), one with many rows is split into groups of columns, each
    repeating the first column."""
    if len(df.columns) <= max_columns:
        return _plain_table(df)
    key = df.columns[0]
    if len(df) < max_columns:
        t = df.set_index(key).T.reset_index().rename(columns={"index": key})
        t.columns = [str(c) for c in t.columns]
        return _plain_table(t)
    rest = list(df.columns[1:])
    step = max_columns - 1
    return "\n\n".join(_plain_table(df[[key] + rest[i:i + step]]) for i in range(0, len(rest), step))


def slug(heading: str) -> str:
    """The anchor GitHub (and report.html) give a heading."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def revision_line(runs: pd.DataFrame) -> str:
    revs = sorted(set(runs["git revision"].astype(str))) if not runs.empty else []
    unclean = runs["git revision"].astype(str).map(lambda r: r.endswith("-dirty") or r in ("unknown", "None"))
    if len(revs) == 1 and not unclean.any():
        return f"All {len(runs)} runs come from one clean git revision, `{revs[0]}`."
    return (f"**Not from one clean revision:** the {len(runs)} runs come from {len(revs)} git revisions "
            f"({', '.join(f'`{r}`' for r in revs)})"
            + (f"; {int(unclean.sum())} runs from a revision with uncommitted changes" if unclean.any() else "")
            + ". Rerun the profile from a clean checkout before publishing.")


def claims_pivot(claims: pd.DataFrame, notes=False) -> pd.DataFrame:
    """claim / metric -> value and holds of each simulator side by side (with ``notes``: one column
    collecting each simulator's note, e.g. "not steady")."""
    keys = ["claim", "cases", "metric", "expected"]
    sims = list(dict.fromkeys(claims["simulator"]))
    extra = [c for c in ("band", "verdict") if c in claims.columns]
    out = None
    for s in sims:
        part = claims[claims["simulator"] == s][keys + ["value", "holds"] + extra].rename(
            columns={"value": f"{s} value", "holds": f"{s} holds", "band": f"{s} band", "verdict": f"{s} verdict"})
        out = part if out is None else out.merge(part, on=keys, how="outer", sort=False)
    if "verdict_agreement" in claims.columns:
        agree = claims[claims["simulator"] == sims[0]][keys + ["verdict_agreement"]]
        out = out.merge(agree, on=keys, how="left", sort=False)
    if notes and "note" in claims.columns:
        col = {}
        for s in sims:
            part = claims[claims["simulator"] == s]
            for _, r in part.iterrows():
                if str(r["note"]).strip():
                    col.setdefault(tuple(r[k] for k in keys), []).append(f"{s}: {r['note']}")
        out["notes"] = ["; ".join(col.get(tuple(r[k] for k in keys), [])) for _, r in out.iterrows()]
    return out


def readme_verification(readme) -> list[str]:
    """Every section of README.md whose heading names verification, quoted as it stands."""
    lines = Path(readme).read_text().splitlines() if readme and Path(readme).exists() else []
    out, level = [], None
    for ln in lines:
        if ln.startswith("#"):
            n = len(ln) - len(ln.lstrip("#"))
            if level is not None and n <= level:
                level = None
            if level is None and "verification" in ln.lower():
                level = n
                out.append(f"**README.md: {ln.lstrip('#').strip()}**\n")
                continue
        if level is not None:
            out.append(ln)
    return out


def run_rows(results: Path) -> pd.DataFrame:
    rows = []
    for info_path in sorted(results.glob("*/*/run.json")):
        info = json.loads(info_path.read_text())
        case = info.get("case", {})
        grid = info.get("grid") or info.get("settings") or {}
        rows.append({"run": f"{info_path.parent.parent.name}/{info_path.parent.name}",
                     "simulator": info.get("simulator"), "git revision": info.get("git_revision"),
                     "grid n": grid.get("n"), "h (cm)": grid.get("h_cm", case.get("dlm", {}).get("h_cm")),
                     "end time (s)": case.get("run", {}).get("end_time_s"), "steps": info.get("steps"),
                     "ms/step": info.get("ms_per_step"), "wall time (s)": info.get("wall_time_s"),
                     "synthetic": bool(info.get("synthetic")),
                     "versions": ", ".join(f"{k} {v}" for k, v in (info.get("versions") or {}).items()
                                           if not str(v).startswith("/"))})
    return pd.DataFrame(rows)


def compare_table(compare_csvs) -> pd.DataFrame:
    frames = [pd.read_csv(p, keep_default_na=False, na_values=[""]) for p in compare_csvs]
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()


def _is_hertz(p) -> bool:
    return Path(p).parent.parent.name == "compare-hertz"


def contact_decomposition(main: pd.DataFrame, hertz: pd.DataFrame, bands: pd.DataFrame | None = None) -> pd.DataFrame:
    """Per case run with both contact laws in dlm: the dlm - cfddem difference of the steady slug speed
    split into the contact-model part (dlm thesis repulsion - dlm matched Hertz: same fluid method,
    different contact law) and the fluid-coupling part (dlm matched Hertz - cfddem: same contact law,
    different fluid methods); both in cm/s and in % of the cfddem speed."""
    rows = []
    for _, h in hertz.iterrows():
        m = main[main["case"] == h["case"]]
        if m.empty:
            continue
        m = m.iloc[0]
        test, refsim = m["test"], m["ref"]            # dlm and cfddem (or their stand-ins)
        thesis, matched, ref = (m[f"steady_speed_{test}_cm_s"], h[f"steady_speed_{h['test']}_cm_s"],
                                m[f"steady_speed_{refsim}_cm_s"])
        pct = lambda d: 100.0 * d / abs(ref) if ref else math.nan
        rows.append({"case": h["case"], "dlm thesis (cm/s)": thesis, "dlm hertz (cm/s)": matched,
                     "cfddem (cm/s)": ref, "total dlm - cfddem": thesis - ref,
                     "contact: thesis - hertz": thesis - matched, "coupling: hertz - cfddem": matched - ref,
                     "contact (%)": pct(thesis - matched), "coupling (%)": pct(matched - ref),
                     "dlm band (cm/s)": m.get(f"band_{test}_cm_s", math.nan)})
        # bands of the two parts: the sum of the two runs' bands (each part is a difference of two runs);
        # the convergence study's combined bands where it has the run, else the comparison's two-level band
        b_thesis = speed_band(bands, test, h["case"], m.get(f"band_{test}_cm_s", math.nan))
        b_hertz = h.get(f"band_{h['test']}_cm_s", math.nan)
        b_ref = speed_band(bands, refsim, h["case"], m.get(f"band_{refsim}_cm_s", math.nan))
        r = rows[-1]
        r["dlm band (cm/s)"] = b_thesis
        r["contact band (cm/s)"] = b_thesis + b_hertz
        r["coupling band (cm/s)"] = b_hertz + b_ref
        r["contact beyond band"] = beyond(thesis - matched, b_thesis + b_hertz)
        r["coupling beyond band"] = beyond(matched - ref, b_hertz + b_ref)
    return pd.DataFrame(rows)


def band_assumptions(compare_csvs) -> list[str]:
    seen, levels = {}, {}
    for p in compare_csvs:
        j = Path(p).with_name("compare.json")
        if j.exists():
            c = json.loads(j.read_text())
            for sim, b in c["bands"].items():
                if b.get("source") == "convergence levels":
                    levels.setdefault(sim, set()).add(c["case"])
                    continue
                seen.setdefault(sim, (b["order"], b["ratio"], b["safety"]))
    lines = [f"- {sim}: assumed order {o:g} in the grid spacing, spacing ratio {r:.3g}, safety factor {s:g} "
             "(Roache, two levels)" for sim, (o, r, s) in seen.items()]
    if levels:
        lines.append("- from the convergence levels (bands.csv): " + ", ".join(
            f"{sim} {', '.join(sorted(cases))}" for sim, cases in levels.items()))
    return lines


def write_report(out, results, profile, readme, compare_csvs, claims_csv, figures, summary_csv=None,
                 bands_csv=None, bands_source=""):
    out, results = Path(out), Path(results)
    root = out.parent
    rel = lambda p: os.path.relpath(p, root)
    summary_csv = summary_csv or results / "summary.csv"
    bands = None
    if bands_csv and Path(bands_csv).exists():
        from .levels import load_bands
        bands = load_bands(bands_csv)
    claims = pd.read_csv(claims_csv, keep_default_na=False)
    main_csvs = [p for p in compare_csvs if not _is_hertz(p)]
    hertz_csvs = [p for p in compare_csvs if _is_hertz(p)]
    cmp, hz = compare_table(main_csvs), compare_table(hertz_csvs)
    split = contact_decomposition(cmp, hz, bands) if not (cmp.empty or hz.empty) else None
    runs = run_rows(results)
    md = []
    if profile == "smoke":
        md.append("**The numbers in this report are not physical**: the smoke profile runs a coarse grid for a "
                  "few hundredths of a second to check the pipeline, not the physics.\n")
    md += [f"# slugflow report, profile `{profile}`\n", revision_line(runs) + "\n",
           conclusion(claims, bands, bands_source, split) + "\n",
           "Contents: " + " · ".join(f"[{s}](#{slug(s)})" for s in SECTIONS) + "\n"]
    # cross-validation
    md.append(f"## {SECTIONS[0]}\n")
    if cmp.empty:
        md.append("Not run: the profile needs both simulators (config key `simulators`).\n")
    else:
        md.append("Per case: steady slug speed along the flow (first phase, mean over its last quarter) of each "
                  "method, their ratio dlm/cfddem, the difference in time to 90 % of the steady speed, the "
                  "difference in the final rise (+) or fall (−) of the centre of mass, RMS and maximum "
                  "differences of the trajectories divided by the range of the cfddem trajectory, and each "
                  "method's band on its steady speed: the combined band of the convergence levels (next "
                  "subsection) where bands.csv holds the run (its production value the run's within 0.1 %), with "
                  "dlm's part in time also shown alone, else a two-level Richardson band from a second "
                  "resolution, else empty; *agree* = |difference| ≤ sum of the two bands; "
                  "`steady_speed_dlm_dt0_cm_s` is dlm's speed extrapolated to dt → 0 by the time levels. dlm uses "
                  "the thesis's repulsion (eqs 12–13), cfddem LIGGGHTS's Hertz–Mindlin.\n")
        md.append(md_table(cmp.drop(columns=["test", "ref"])) + "\n")
        bands_png = Path(main_csvs[0]).parent.parent / "bands.png"
        md.append(f"![steady slug speeds with Richardson bands]({rel(bands_png)})\n")
        md += band_assumptions(main_csvs) + [""]
        md += bands_section(bands, bands_csv, bands_source, rel, md_table)
        md += [f"Per case: `{rel(Path(p).parent)}/compare.json` holds every number." for p in main_csvs[:1]]
        md.append("")
        md.append("### Matched contact: dlm with the Hertz law vs cfddem\n")
        if hz.empty:
            md.append("Not run (profile key `matched_contact`).\n")
        else:
            md.append("The same comparison with dlm run with the CFD-DEM reference's contact law "
                      "(`dlm.collision.model: hertz`: Hertz normal force with LIGGGHTS's restitution damping "
                      "and Coulomb friction, the `contact:` parameters of the case, dlm/particles/hertz.py), so "
                      "both methods share one contact law.\n")
            md.append(md_table(hz.drop(columns=["test", "ref"]).dropna(axis=1, how="all")) + "\n")
            md.append("Split of the dlm − cfddem difference in steady slug speed: *contact* = dlm with the "
                      "thesis's repulsion − dlm with the matched law (same fluid method), *coupling* = dlm with "
                      "the matched law − cfddem (same contact law: resolved vs unresolved fluid coupling).\n")
            md.append("Bands of the two parts: the sum of the two runs' bands (each part is a difference of two "
                      "runs); *beyond band* = the part is larger than its band.\n")
            md.append(md_table(split) + "\n")
            md += [f"Per case: `{rel(Path(p).parent)}/compare.json`." for p in hertz_csvs[:1]]
            md.append("")
    from .ensemble import report_section
    md += report_section(results, rel)       # initial-condition ensembles, where the profile ran them
    # claims
    md.append(f"## {SECTIONS[1]}\n")
    md.append(f"Full table with the claims' text: [{Path(claims_csv).name}]({rel(claims_csv)}).\n")
    md.append(md_table(claims_pivot(claims, notes=True)) + "\n")
    if Path(summary_csv).exists():
        md.append(f"## {SECTIONS[2]}\n")
        md.append(md_table(pd.read_csv(summary_csv)) + "\n")
    from .regime import report_section
    md.append(report_section(results, rel))
    md.append(f"## {SECTIONS[3]}\n")
    md.append("Quoted from README.md (the tests in `tests/` check these; not recomputed by this pipeline).\n")
    md += readme_verification(readme) or ["README.md has no verification section."]
    md.append("")
    md.append(f"## {SECTIONS[4]}\n")
    if not runs.empty:
        settings = runs.drop(columns=["wall time (s)"])
        if settings["git revision"].nunique() == 1:
            settings = settings.drop(columns=["git revision"])      # stated once at the top
        versions = settings.pop("versions")
        md.append(md_table(settings) + "\n")
        md.append("Versions: " + "; ".join(f"{r}: {v}" for r, v in
                                           zip(runs["run"], versions) if v) + "\n"
                  if versions.nunique() > 1 else f"Versions (every run): {versions.iloc[0]}\n")
    else:
        md.append("No runs.\n")
    md.append(f"## {SECTIONS[5]}\n")
    if not runs.empty:
        md.append(md_table(runs[["run", "steps", "ms/step", "wall time (s)"]]) + "\n")
        md.append(f"Total: {pd.to_numeric(runs['wall time (s)'], errors='coerce').sum():.0f} s.\n")
    md.append(f"## {SECTIONS[6]}\n")
    groups = {}
    for p in map(Path, figures):
        key = f"{p.parts[-4]} / case {p.parts[-3]}" if p.parent.name == "figures" else \
            f"{p.parts[-3]} / {p.parts[-2]}"
        groups.setdefault(key, []).append(p)
    for key in sorted(groups):
        md.append(f"### {key}\n")
        md += [f"![{CAPTIONS.get(p.stem, p.stem)}]({rel(p)})" for p in groups[key]]
        md.append("")
    text = "\n".join(md) + "\n"
    atomic_write_text(out, text)
    atomic_write_text(out.with_suffix(".html"), to_html(text, f"slugflow report, profile {profile}"))


def to_html(md_text: str, title: str) -> str:
    """The report's markdown as an HTML page (markdown-it-py, CommonMark + tables; raw HTML in the text
    is escaped); headings get the ids of ``slug`` so the contents line links work."""
    from markdown_it import MarkdownIt
    mdit = MarkdownIt("commonmark", {"html": False}).enable("table")
    tokens = mdit.parse(md_text)
    for k, tok in enumerate(tokens):
        if tok.type == "heading_open":
            tok.attrSet("id", slug(tokens[k + 1].content))
        elif tok.type == "table_open":
            tok.attrSet("class", "tbl")
    body = mdit.renderer.render(tokens, mdit.options, {})
    return ("<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>" + html.escape(title) + "</title>"
            "<style>body{font-family:sans-serif;margin:1.5em;max-width:1400px} img{max-width:48%;margin:4px;"
            "border:1px solid #ccc} .tbl{border-collapse:collapse;font-size:12px;margin-bottom:1em}"
            " .tbl td,.tbl th{border:1px solid #ccc;padding:2px 5px} code{background:#f4f4f4}"
            "</style></head><body>\n" + body + "\n</body></html>\n")
