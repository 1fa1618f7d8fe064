"""Helpers of the cfddem tests: build cases in memory and run them."""
from __future__ import annotations

import pandas as pd

from cfddem import runner
from slugflow.case import validate


def make_case(**sections):
    """A validated case from section dicts (CGS, as in a case file)."""
    raw = {"name": "test", "run": {"end_time_s": 0.1}}
    for k, v in sections.items():
        raw[k] = v
    return validate(raw, "test-case")


def run_case(case, out, inflow=None, drag=None):
    """Run in out; drag may name a law outside the case schema (e.g. 'ergun', verification only)."""
    if drag is not None:
        case = dict(case, cfddem=dict(case["cfddem"], drag=drag))
    runner.run(case, out, quiet=True, inflow=inflow)
    series = out / "case" / "series"
    return {"slug": pd.read_csv(out / "slug.csv"),
            "fluid": pd.read_csv(series / "fluid.csv"),
            "particles": pd.read_csv(series / "particles.csv")}
