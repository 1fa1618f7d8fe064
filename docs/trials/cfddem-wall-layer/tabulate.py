"""Steady slug speeds of cfddem's mesh levels with the wall layer resolved by the mesh (docs/results)
and with cfddem.wall_layer: brinkman (this folder), and the band each gives with the study's own
estimator (analysis.convergence.estimate; cfddem's space axis: formal order 1, capped, as in
config/config.yaml).  python docs/trials/cfddem-wall-layer/tabulate.py > docs/trials/cfddem-wall-layer/speeds.md"""
import json
import os
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
RUNS = Path(os.environ.get("TRIAL_RUNS", HERE))     # where the brinkman runs are (default: this folder)
ROOT = HERE.parents[2]
sys.path.insert(0, str(ROOT))
from analysis.convergence import estimate  # noqa: E402
from analysis.metrics import run_metrics  # noqa: E402
from analysis.runs import load_run  # noqa: E402

CASES = ["A", "A-duct", "B", "C", "D", "E", "F", "G"]
LEVELS = ("res2", "c020", "c014", "c010", "c007")     # cells 0.3, 0.2 (production), 0.14, 0.1, 0.07 cm
# (0.07 cm: case A only, both settings, in this folder; the tables use the study's four meshes)
PUBLISHED = {"res2": "cfddem-res2", "c020": "cfddem", "c014": "cfddem-c014", "c010": "cfddem-c010"}


def speeds(m):
    """{quantity: steady speed}: the whole run, or each phase of a run with events."""
    ph = m.get("phases") or []
    if len(ph) > 1:
        return {f"phase{i}": p["slug_speed_steady_cm_s"] for i, p in enumerate(ph)}
    return {"steady": m["slug_speed_steady_cm_s"]}


def spacing(run_dir):
    """The study's cfddem spacing: the cube root of the cell volume (analysis.crossval.spacing_cm)."""
    return float(np.prod(json.loads((run_dir / "run.json").read_text())["grid_spacing_cm"]) ** (1 / 3))


def levels(layer, case, names=LEVELS[:4]):
    """{spacing: speeds} of the runs of one wall layer: brinkman and resolved c007 from this folder, the
    other resolved levels from docs/results (their metrics computed here from slug.csv)."""
    out = {}
    for name in names:
        d = (RUNS / layer / name / case if layer == "brinkman" or name == "c007"
             else ROOT / "docs/results" / PUBLISHED.get(name, "-") / case)
        if not (d / "slug.csv").is_file():
            continue
        out[spacing(d)] = speeds(run_metrics(load_run(d)))
    return out


def row(case, quantity, layer, lv):
    hs = sorted(lv, reverse=True)
    vals = [lv[h][quantity] for h in hs]
    e = estimate(hs, vals, assumed_order=1.0, order_max=1.0)
    order = f"{e.observed_order:.2f}" if e.observed_order == e.observed_order else "-"
    prod = min(hs, key=lambda h: abs(h - 0.2))
    return (f"| {case}{'' if quantity == 'steady' else ' ' + quantity} | {layer} | "
            + " / ".join(f"{v:.3f}" for v in vals)
            + f" | {e.convergence}, {order} | {e.extrapolated:.3f} | {100 * e.band / abs(e.values[0]):.1f} % "
              f"| {100 * e.band_at(prod) / abs(lv[prod][quantity]):.1f} % |")


print("| case | wall layer | steady speed (cm/s), cells 0.3 / 0.2 / 0.14 / 0.1 cm "
      "| convergence, observed order (finest three) | extrapolated | band at the finest | band at 0.2 cm |")
print("|---|---|---|---|---|---|---|")
for case in CASES:
    bri = levels("brinkman", case)
    if len(bri) < 3:
        continue
    res = levels("resolved", case)
    for q in next(iter(res.values())):
        print(row(case, q, "resolved", res))
        print(row(case, q, "brinkman", bri))

# What the comparison would say: dlm's published steady speed and combined band (docs/results/bands.csv)
# against cfddem's production mesh (0.2 cm) with its band in space there (its time and coupling bands are
# <= 0.02 %: this folder's dt2 runs and docs/results), by the study's own rule (analysis.verdicts.agreement:
# the intervals value +- band overlap).
import csv  # noqa: E402

from analysis.verdicts import agreement  # noqa: E402

DLM = {(r["case"], r["quantity"]): (float(r["value_production"]), float(r["band_production_abs"]))
       for r in csv.DictReader((ROOT / "docs/results/bands.csv").open())
       if r["simulator"] == "dlm" and r["axis"] == "combined" and r["value_production"]}
print("\n| case | dlm (d/h 8), band | cfddem 0.2 cm resolved, band | cfddem 0.2 cm brinkman, band "
      "| dlm − cfddem brinkman | verdict resolved / brinkman |")
print("|---|---|---|---|---|---|")
for case in CASES:
    bri, res = levels("brinkman", case), levels("resolved", case)
    if len(bri) < 3:
        continue
    for q in next(iter(res.values())):
        key = "slug_speed_steady_cm_s" if q == "steady" else f"{q}.slug_speed_steady_cm_s"
        d, db = DLM[(case, key)]
        out = []
        for lv in (res, bri):
            hs = sorted(lv, reverse=True)
            e = estimate(hs, [lv[h][q] for h in hs], assumed_order=1.0, order_max=1.0)
            prod = min(hs, key=lambda h: abs(h - 0.2))
            out.append((lv[prod][q], e.band_at(prod)))
        (vr, br), (vb, bb) = out
        print(f"| {case}{'' if q == 'steady' else ' ' + q} | {d:.3f} ± {db:.3f} | {vr:.3f} ± {br:.3f} "
              f"| {vb:.3f} ± {bb:.3f} | {100 * (d / vb - 1):+.1f} % "
              f"| {agreement(d, db, vr, br)} / {agreement(d, db, vb, bb)} |")

print("\nCase A with a fifth mesh, 0.07 cm (both settings in this folder):\n")
for layer in ("resolved", "brinkman"):
    lv = levels(layer, "A", LEVELS)
    if len(lv) == 5:
        print(row("A", "steady", layer, lv))
