"""Figure index page: every PNG of a profile's results, with the summary and claims tables."""
from __future__ import annotations

import html
import os
from pathlib import Path

import pandas as pd

from .figures import FIGURES

CAPTIONS = dict(FIGURES, overlay="dlm vs cfddem: centre of mass and mean velocity vs time",
                snapshots="dlm (top) and cfddem (bottom) particles at the same times",
                bands="steady slug speeds with Richardson bands", walls="Side walls: periodic vs walls in y")


def _table_html(csv_path):
    df = pd.read_csv(csv_path)
    return df.to_html(index=False, float_format=lambda v: f"{v:.4g}", na_rep="", border=0,
                      classes="tbl", escape=True)


def write_index(path, figure_paths, summary_csv=None, claims_csv=None, walls_csv=None, title="slugflow"):
    path = Path(path)
    root = path.parent
    groups = {}
    for p in map(Path, figure_paths):
        # results/<sim>/<case>/figures/<name>.png, results/compare*/<case>/<name>.png, results/<dir>/<name>.png
        if p.parent.name == "figures":
            key = f"{p.parts[-4]} / case {p.parts[-3]}"
        elif p.parent.parent.name.startswith("compare"):
            key = f"{p.parent.parent.name} / case {p.parent.name}"
        else:
            key = p.parent.name
        groups.setdefault(key, []).append(p)
    out = ["<!DOCTYPE html>", "<html><head><meta charset='utf-8'>", f"<title>{html.escape(title)}</title>",
           "<style>body{font-family:sans-serif;margin:1.5em} img{max-width:48%;margin:4px;border:1px solid #ccc}"
           " .tbl{border-collapse:collapse;font-size:12px} .tbl td,.tbl th{border:1px solid #ccc;padding:2px 5px}"
           "</style></head><body>", f"<h1>{html.escape(title)}</h1>"]
    for lab, csv in (("Summary", summary_csv), ("Thesis claims", claims_csv), ("Side walls", walls_csv)):
        if csv and Path(csv).exists():
            out.append(f"<h2>{lab}</h2>")
            out.append(f"<p><a href='{html.escape(os.path.relpath(csv, root))}'>{html.escape(Path(csv).name)}</a></p>")
            out.append(_table_html(csv))
    out.append("<h2>Figures</h2>")
    for key in sorted(groups):
        out.append(f"<h3>{html.escape(key)}</h3>")
        for p in sorted(groups[key]):
            rel = html.escape(os.path.relpath(p, root))
            cap = html.escape(CAPTIONS.get(p.stem, p.stem))
            out.append(f"<a href='{rel}'><img src='{rel}' alt='{cap}' title='{cap}'></a>")
    out.append("</body></html>")
    path.write_text("\n".join(out) + "\n")
    # a markdown twin for viewing on a forge
    md = [f"# {title}\n"]
    for key in sorted(groups):
        md.append(f"## {key}\n")
        md += [f"![{CAPTIONS.get(p.stem, p.stem)}]({os.path.relpath(p, root)})" for p in sorted(groups[key])]
        md.append("")
    path.with_suffix(".md").write_text("\n".join(md) + "\n")
