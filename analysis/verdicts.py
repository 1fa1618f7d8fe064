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
