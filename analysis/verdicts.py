"""Verdicts of the thesis claims under numerical bands: three-valued tests on intervals.

A claim row's test (analysis.claims) compares its value -- a number or a list (layer speeds) -- with a
threshold.  With each element known only to within its band, value +- band is an interval, and the
test answers
  holds      for every value in the intervals,
  fails      for none of them,
  undecided  otherwise (a band straddles the threshold), or when a value or its band is missing.
With zero bands the tests reduce to the plain comparisons of the claims table ('holds' column).

Tests (tuples, JSON-able): ("lt", c), ("gt", c), ("between", lo, hi), ("abs_le", c),
("increasing",) for v0 < v1 < ..., ("first_lt_last",).

Agreement of two methods on one row: 'agree' when every element's intervals overlap (|difference| <=
sum of the two bands), 'disagree beyond combined band' when any element's intervals are disjoint,
'undecided' without both bands.  The sum (interval overlap), not the quadrature sum, so that a
disagreement is only claimed where no value inside both bands could be shared.
"""
from __future__ import annotations

import math

import pandas as pd

HOLDS, FAILS, UNDECIDED = "holds", "fails", "undecided"
AGREE, DISAGREE = "agree", "disagree beyond combined band"


def _num(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _intervals(value, band):
    vals = value if isinstance(value, (list, tuple)) else [value]
    bands = band if isinstance(band, (list, tuple)) else [band] * len(vals)
    if len(bands) != len(vals):
        raise ValueError(f"{len(vals)} values but {len(bands)} bands")
    out = []
    for v, b in zip(vals, bands):
        if not (_num(v) and _num(b)) or b < 0:
            return None
        out.append((v - b, v + b))
    return out


def _and(results):
    results = list(results)
    if any(r is False for r in results):
        return False
    if all(r is True for r in results):
        return True
    return None


def _lt(a, b):
    """Interval a < interval b: True / False / None (overlap)."""
    if a[1] < b[0]:
        return True
    if a[0] >= b[1]:
        return False
    return None


def evaluate(test, value, band=0.0):
    """True / False / None (undecided) of a claim test on value +- band."""
    iv = _intervals(value, band)
    if iv is None or test is None:
        return None
    op, *args = test
    if op in ("lt", "gt", "between", "abs_le") and len(iv) != 1:
        raise ValueError(f"test {op!r} needs one value, got {len(iv)}")
    if op == "lt":
        return _lt(iv[0], (args[0], args[0]))
    if op == "gt":
        return _lt((args[0], args[0]), iv[0])
    if op == "between":
        lo, hi = args
        (a, b), = iv
        if lo <= a and b <= hi:
            return True
        if b < lo or a > hi:
            return False
        return None
    if op == "abs_le":
        (a, b), = iv
        c = args[0]
        if max(abs(a), abs(b)) <= c:
            return True
        if (0.0 if a <= 0 <= b else min(abs(a), abs(b))) > c:
            return False
        return None
    if op == "increasing":
        return _and(_lt(x, y) for x, y in zip(iv, iv[1:]))
    if op == "first_lt_last":
        return _lt(iv[0], iv[-1])
    raise ValueError(f"unknown claim test {op!r}")


def verdict(test, value, band) -> str:
    r = evaluate(test, value, band)
    return UNDECIDED if r is None else (HOLDS if r else FAILS)


def agreement(value_a, band_a, value_b, band_b) -> str:
    ia, ib = _intervals(value_a, band_a), _intervals(value_b, band_b)
    if ia is None or ib is None or len(ia) != len(ib):
        return UNDECIDED
    if all(a[0] <= b[1] and b[0] <= a[1] for a, b in zip(ia, ib)):
        return AGREE
    return DISAGREE


def beyond(d, band) -> str:
    try:
        band = float(band)
    except (TypeError, ValueError):
        return "no band"
    if not math.isfinite(band):
        return "no band"
    return "yes" if abs(d) > band else "no"


def _short(metric: str) -> str:
    m = str(metric).split(" (")[0].split(":")[0]
    return m if len(m) <= 60 else m[:57] + "..."


def conclusion(claims: pd.DataFrame, bands: pd.DataFrame | None, source: str,
               contact_split: pd.DataFrame | None = None) -> str:
    """One paragraph: only what survives the numerical bands (verdict columns of claims.csv, the
    steady speeds of bands.csv, the contact/coupling split with its bands)."""
    if "verdict" not in claims.columns:
        return ("**Conclusion.** The claims table carries no verdicts under numerical bands (no convergence "
                "study): no claim is stated as surviving the bands.")
    sims = list(dict.fromkeys(claims["simulator"]))
    first = claims[claims["simulator"] == sims[0]]
    label = lambda r: f"claim {r['claim']} {r['cases']} ({_short(r['metric'])})"
    vcols = [f"verdict_{s}" for s in sims]
    both_hold = [label(r) for _, r in first.iterrows() if all(r.get(c) == "holds" for c in vcols)]
    both_fail = [label(r) for _, r in first.iterrows() if all(r.get(c) == "fails" for c in vcols)]
    split = [label(r) + ": " + ", ".join(f"{s} {r[f'verdict_{s}']}" for s in sims) for _, r in first.iterrows()
             if {r.get(c) for c in vcols} == {"holds", "fails"}]
    undecided = sum(1 for _, r in first.iterrows() if any(r.get(c) == "undecided" for c in vcols))
    lst = lambda xs: "; ".join(xs) if xs else "none"
    who = " and ".join(sims)
    text = [f"**Conclusion.** Numerical bands: {source or 'none'}. Of the {len(first)} claim checks, these hold for "
            f"{'both methods' if len(sims) > 1 else who} with every value inside the bands: {lst(both_hold)}. "
            f"These fail throughout the bands: {lst(both_fail)}."]
    if len(sims) > 1:
        text.append(f" The methods reach opposite verdicts, each beyond its band, on: {lst(split)}.")
    text.append(f" {undecided} checks are undecided for at least one method (a band straddles the threshold, "
                "or there is no band for that check): the thesis's statement is neither confirmed nor refuted there.")
    if "verdict_agreement" in first.columns:
        dis = [label(r) for _, r in first.iterrows() if r["verdict_agreement"] == "disagree beyond combined band"]
        agree = int((first["verdict_agreement"] == "agree").sum())
        text.append(f" {who} disagree beyond their combined band on {len(dis)} checks ({lst(dis)}); their "
                    f"intervals overlap on {agree}; the rest have no band for both.")
    if bands is not None and not bands.empty and len(sims) == 2:
        sp = bands[(bands["axis"] == "combined") & (bands["quantity"] == "slug_speed_steady_cm_s")]
        res = {}
        for case in dict.fromkeys(sp["case"]):
            v = {s: sp[(sp["simulator"] == s) & (sp["case"] == case)] for s in sims}
            if all(not x.empty for x in v.values()):
                a, b = (v[s].iloc[0] for s in sims)
                res.setdefault(agreement(a["value_production"], a["band_abs"], b["value_production"],
                                         b["band_abs"]), []).append(str(case))
        text.append(" Steady slug speeds: " + "; ".join(f"{k} in {', '.join(v)}" for k, v in res.items()) + ".")
    if contact_split is not None and not contact_split.empty and "coupling beyond band" in contact_split.columns:
        parts = []
        for col, what in (("coupling beyond band", "the fluid-coupling part (dlm hertz − cfddem)"),
                          ("contact beyond band", "the contact-law part (dlm thesis − dlm hertz)")):
            yes = list(contact_split.loc[contact_split[col] == "yes", "case"])
            parts.append(f"{what} exceeds its band in {', '.join(map(str, yes)) if yes else 'no case'}")
        text.append(" Of the dlm − cfddem speed difference, " + "; ".join(parts) + ".")
    return "".join(text)
