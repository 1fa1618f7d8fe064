"""The single report of a profile (rule ``report``): ``report.md`` with relative links to the PNGs and an
HTML twin ``report.html`` (same content, images linked, tables as HTML).

Sections (headings are fixed: tests look for them): Cross-validation (dlm vs cfddem per case, with the
Richardson bands), Thesis claims for both methods, Summary, Verification (quoted from README.md, not
recomputed), Settings and versions, Wall time of each run, Figures.
"""
from __future__ import annotations

import html
import json
import math
import os
from pathlib import Path

import pandas as pd

from slugflow.runio import atomic_write_text

from .figures import FIGURES

SECTIONS = ["Cross-validation: dlm vs cfddem", "Thesis claims for both methods", "Summary", "Verification",
            "Settings and versions", "Wall time of each run", "Figures"]
CAPTIONS = dict(FIGURES, overlay="dlm vs cfddem: centre of mass and mean velocity vs time",
                snapshots="dlm (top) and cfddem (bottom) particles at the same times",
                walls="Side walls: periodic vs walls in y")
# the report also writes <results>/compare/bands.png (steady speeds with bands) when it has comparisons


def _cell(v):
    if isinstance(v, float):
        return "" if math.isnan(v) else f"{v:.4g}"
    return str(v).replace("|", "\\|").replace("\n", " ")


def md_table(df: pd.DataFrame) -> str:
    lines = ["| " + " | ".join(map(str, df.columns)) + " |", "|" + "---|" * len(df.columns)]
    lines += ["| " + " | ".join(_cell(v) for v in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join(lines)


def claims_pivot(claims: pd.DataFrame) -> pd.DataFrame:
    """claim / metric -> value and holds of each simulator side by side."""
    keys = ["claim", "cases", "metric", "expected"]
    sims = list(dict.fromkeys(claims["simulator"]))
    out = None
    for s in sims:
        part = claims[claims["simulator"] == s][keys + ["value", "holds"]].rename(
            columns={"value": f"{s} value", "holds": f"{s} holds"})
        out = part if out is None else out.merge(part, on=keys, how="outer", sort=False)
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


def contact_decomposition(main: pd.DataFrame, hertz: pd.DataFrame) -> pd.DataFrame:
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
    return pd.DataFrame(rows)


def band_assumptions(compare_csvs) -> list[str]:
    seen, in_time = {}, {}
    for p in compare_csvs:
        j = Path(p).with_name("compare.json")
        if j.exists():
            for sim, b in json.loads(j.read_text())["bands"].items():
                if "spacing_cm" in b:
                    seen.setdefault(sim, (b["order"], b["ratio"], b["safety"]))
                if "time" in b:
                    t = b["time"]
                    in_time.setdefault(sim, (t["order"], t["ratio"], t["safety"]))
    lines = [f"- {sim}: assumed order {o:g} in the grid spacing, spacing ratio {r:.3g}, safety factor {s:g} "
             "(Roache, two levels)" for sim, (o, r, s) in seen.items()]
    lines += [f"- {sim}, band in time: assumed order {o:g} in dt, time-step ratio {r:.3g}, safety factor {s:g}; "
              "added to the band in space" for sim, (o, r, s) in in_time.items()]
    return lines


def write_report(out, results, profile, readme, compare_csvs, claims_csv, figures, summary_csv=None):
    out, results = Path(out), Path(results)
    root = out.parent
    rel = lambda p: os.path.relpath(p, root)
    summary_csv = summary_csv or results / "summary.csv"
    md = [f"# slugflow report, profile `{profile}`\n",
          "Contents: " + " · ".join(SECTIONS) + "\n"]
    # cross-validation
    md.append(f"## {SECTIONS[0]}\n")
    main_csvs = [p for p in compare_csvs if not _is_hertz(p)]
    hertz_csvs = [p for p in compare_csvs if _is_hertz(p)]
    cmp = compare_table(main_csvs)
    if cmp.empty:
        md.append("Not run: the profile needs both simulators (config key `simulators`).\n")
    else:
        md.append("Per case: steady slug speed along the flow (first phase, mean over its last quarter) of each "
                  "method, their ratio dlm/cfddem, the difference in time to 90 % of the steady speed, the "
                  "difference in the final rise (+) or fall (−) of the centre of mass, RMS and maximum "
                  "differences of the trajectories divided by the range of the cfddem trajectory, and each "
                  "method's Richardson band on its steady speed (from its second resolution, plus for dlm the "
                  "band in time from its second time-step limit where run, also shown alone; empty where none "
                  "was run); *agree* = |difference| ≤ sum of the two bands; `steady_speed_dlm_dt0_cm_s` is dlm's speed "
                  "extrapolated to dt → 0 from its two time steps (first order). dlm uses the thesis's repulsion "
                  "(eqs 12–13), cfddem LIGGGHTS's Hertz–Mindlin.\n")
        md.append(md_table(cmp.drop(columns=["test", "ref"])) + "\n")
        bands_png = Path(main_csvs[0]).parent.parent / "bands.png"
        from .crossval import fig_bands
        fig_bands([Path(p).with_name("compare.json") for p in main_csvs], bands_png,
                  hertz_jsons=[Path(p).with_name("compare.json") for p in hertz_csvs])
        md.append(f"![steady slug speeds with Richardson bands]({rel(bands_png)})\n")
        md += band_assumptions(main_csvs) + [""]
        md += [f"Per case: `{rel(Path(p).parent)}/compare.json` holds every number." for p in main_csvs[:1]]
        md.append("")
        md.append("### Matched contact: dlm with the Hertz law vs cfddem\n")
        hz = compare_table(hertz_csvs)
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
            md.append(md_table(contact_decomposition(cmp, hz)) + "\n")
            md += [f"Per case: `{rel(Path(p).parent)}/compare.json`." for p in hertz_csvs[:1]]
            md.append("")
    # claims
    md.append(f"## {SECTIONS[1]}\n")
    claims = pd.read_csv(claims_csv, keep_default_na=False)
    md.append(f"Full table with the claims' text: [{Path(claims_csv).name}]({rel(claims_csv)}).\n")
    md.append(md_table(claims_pivot(claims)) + "\n")
    if Path(summary_csv).exists():
        md.append(f"## {SECTIONS[2]}\n")
        md.append(md_table(pd.read_csv(summary_csv)) + "\n")
    md.append(f"## {SECTIONS[3]}\n")
    md.append("Quoted from README.md (the tests in `tests/` check these; not recomputed by this pipeline).\n")
    md += readme_verification(readme) or ["README.md has no verification section."]
    md.append("")
    runs = run_rows(results)
    md.append(f"## {SECTIONS[4]}\n")
    md.append(md_table(runs.drop(columns=["wall time (s)"])) + "\n" if not runs.empty else "No runs.\n")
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
    """Minimal renderer of the markdown written above: headings, tables, images, paragraphs."""
    import re
    body, table = [], []

    def flush():
        if table:
            rows = [r for r in table if not re.fullmatch(r"\|(---\|)+", r)]
            cells = [[c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", r)[1:-1]] for r in rows]
            body.append("<table class='tbl'><tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in cells[0])
                        + "</tr>" + "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>"
                                            for r in cells[1:]) + "</table>")
            table.clear()

    for ln in md_text.splitlines():
        if ln.startswith("|"):
            table.append(ln)
            continue
        flush()
        m = re.fullmatch(r"(#+) (.*)", ln)
        img = re.fullmatch(r"!\[(.*)\]\((.*)\)", ln)
        if m:
            n = len(m.group(1))
            body.append(f"<h{n}>{html.escape(m.group(2))}</h{n}>")
        elif img:
            a, src = html.escape(img.group(1)), html.escape(img.group(2))
            body.append(f"<a href='{src}'><img src='{src}' alt='{a}' title='{a}'></a>")
        elif ln.strip():
            body.append(f"<p>{html.escape(ln)}</p>")
    flush()
    return ("<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>" + html.escape(title) + "</title>"
            "<style>body{font-family:sans-serif;margin:1.5em} img{max-width:48%;margin:4px;border:1px solid #ccc}"
            " .tbl{border-collapse:collapse;font-size:12px} .tbl td,.tbl th{border:1px solid #ccc;padding:2px 5px}"
            "</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n")
