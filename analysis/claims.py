"""Thesis chapter 6 conclusions (and the case comparisons of ch. 5 behind them) as computed checks.

Each check reads the metrics of one or two cases (analysis.metrics.run_metrics) and returns a row:
claim, cases, metric, expected, value, holds ('yes', 'no' or 'n/a' when a case is missing).
Thresholds that the thesis leaves qualitative are stated in the 'expected' column.
"""
from __future__ import annotations

import math

from . import verdicts

R_CM = 0.1   # particle radius of the thesis cases
STEADY_DRIFT_MAX = 0.05   # |drift| of the slug speed across a steady window above this: not steady

CLAIMS = {
    1: "Three layers of particles were formed, and while the top layer of the slug moved fast, "
       "the bottom layer experienced little to no lift.",
    2: "When the packing density was increased, a higher pressure gradient was required to cause flow.",
    3: "When the strength of the gravitational field was reduced, the particle velocity in the flow "
       "direction increased and the particles experienced a greater lift.",
    4: "When the pressure gradient was reduced after the flow in the channel was fully developed, while "
       "simultaneously increasing the particle density, the velocity of the slug in the direction of flow "
       "decreased quickly.",
    5: "When the viscosity of the fluid was increased and the pressure gradient is held fixed, the fluid "
       "velocity decreases and particles settle under gravity.",
    6: "(thesis 5.7) The magnitude of slug velocity in the z-direction is nearly the double as for case (E) "
       "[gradient doubled at 5 P].",
}


def _row(claim, cases, metric, expected, value, test):
    """test: the comparison behind 'expected' (analysis.verdicts), so that the same test decides
    'holds' here and the verdicts under numerical bands."""
    holds = None if value is None else verdicts.evaluate(test, value)
    return {"claim": claim, "claim_text": CLAIMS[claim], "cases": cases, "metric": metric,
            "expected": expected, "value": value, "test": test,
            "holds": "n/a" if holds is None else ("yes" if holds else "no")}


def _get(m, case, *keys):
    if case not in m:
        return None
    v = m[case]
    for k in keys:
        if isinstance(v, dict):
            v = v.get(k)
        elif isinstance(v, list) and isinstance(k, int) and -len(v) <= k < len(v):
            v = v[k]
        else:
            return None
        if v is None:
            return None
    return v


def _ratio(a, b):
    if a is None or b is None or b == 0:
        return None
    return a / b


def _steadiness_note(m, cases: str) -> str:
    bad = []
    for c in cases.split(" vs "):
        for k, ph in enumerate(_get(m, c, "phases") or []):
            d = ph.get("steady_drift")
            if d is not None and not (abs(d) <= STEADY_DRIFT_MAX):
                bad.append(f"{c} phase {k}: drift {d:.2g}")
    return ("not steady (" + "; ".join(bad) + ")") if bad else ""


def evaluate(m: dict) -> list[dict]:
    """m: case name -> metrics dict (one simulator).  Each row's 'note' names the cases whose speed
    was still drifting in its steady window, where the comparison is only of the latest speeds."""
    rows = _evaluate(m)
    for r in rows:
        r["note"] = _steadiness_note(m, r["cases"])
    return rows


def _evaluate(m: dict) -> list[dict]:
    rows = []
    # 1. three layers: top fast, bottom slow; bottom hardly lifted
    for c in ("A", "B"):
        v = _get(m, c, "layer_speed_initial_cm_s")
        rows.append(_row(1, c, "steady speed along the flow of bottom / middle / top layer (cm/s), "
                         "layers by initial height",
                         "bottom < middle < top",
                         None if v is None else [round(x, 4) for x in v], ("increasing",)))
        r = _get(m, c, "layer_up_change_cm")
        rows.append(_row(1, c, "rise in x of the bottom layer by the end of the first phase (cm)",
                         f"|rise| <= R/2 = {R_CM / 2} cm (little to no lift)",
                         None if r is None else round(r[0], 4), ("abs_le", R_CM / 2)))
        # thesis 5.2: the top particles 'have a greater tendency to lift up'
        rows.append(_row(1, c, "rise in x of bottom / top layer by the end of the first phase (cm) "
                         "(thesis 5.2: top particles 'have a greater tendency to lift up')", "bottom < top",
                         None if r is None else [round(r[0], 4), round(r[-1], 4)], ("first_lt_last",)))
    # 2. compact packing (B, gradient 200) vs A (100): speed per unit gradient lower
    ua, ub = _get(m, "A", "slug_speed_steady_cm_s"), _get(m, "B", "slug_speed_steady_cm_s")
    ga, gb = _get(m, "A", "gradient_dyn_cm3"), _get(m, "B", "gradient_dyn_cm3")
    per = None if None in (ua, ub, ga, gb) or ua == 0 else (ub / gb) / (ua / ga)
    rows.append(_row(2, "B vs A", "(U_B / G_B) / (U_A / G_A): steady slug speed per unit gradient, "
                     "compact (B) over loose (A)", "< 1", per, ("lt", 1.0)))
    rab = _ratio(ub, ua)
    rows.append(_row(2, "B vs A", "U_B / U_A (thesis 5.3: 'nearly the same as for case (A)' at doubled "
                     "gradient)", "0.8 .. 1.25", rab, ("between", 0.8, 1.25)))
    ta, tb = _get(m, "A", "lift_onset_s"), _get(m, "B", "lift_onset_s")
    rows.append(_row(2, "B vs A", "onset of lift, first upward crossing of the mean x velocity (s), B and A "
                     "(thesis 5.3: 0.183 s and 0.343 s)", "B earlier than A",
                     None if ta is None or tb is None else [tb, ta], ("first_lt_last",)))
    # 3. reduced gravity (C, after the event): faster and lifted
    pre, post = _get(m, "C", "phases", 0), _get(m, "C", "phases", 1)
    if pre is not None and post is not None:
        r = post["slug_speed_steady_cm_s"] / pre["slug_speed_steady_cm_s"] \
            if pre["slug_speed_steady_cm_s"] else None
        rows.append(_row(3, "C", "steady slug speed after / before the gravity cut", "> 1", r, ("gt", 1.0)))
        # lift: COM rise after the cut against the COM change over the same length before it
        rows.append(_row(3, "C", "rise of the centre of mass in x after the gravity cut (cm)", "> 0",
                         post["com_up_change_cm"], ("gt", 0.0)))
    else:
        rows.append(_row(3, "C", "steady slug speed after / before the gravity cut", "> 1", None, ("gt", 1.0)))
        rows.append(_row(3, "C", "rise of the centre of mass in x after the gravity cut (cm)", "> 0", None,
                         ("gt", 0.0)))
    # 4. gradient cut (D): slower, quickly
    pre, post = _get(m, "D", "phases", 0), _get(m, "D", "phases", 1)
    if pre is not None and post is not None:
        r = post["slug_speed_steady_cm_s"] / pre["slug_speed_steady_cm_s"] \
            if pre["slug_speed_steady_cm_s"] else None
        rows.append(_row(4, "D", "steady slug speed after / before the gradient cut", "< 0.5", r, ("lt", 0.5)))
        quick = _ratio(post["time_to_90pct_s"], pre["time_to_90pct_s"])
        rows.append(_row(4, "D", "time to 90 % of the slow-down after the cut / time to 90 % of the "
                         "spin-up from rest", "< 1 (slows faster than it started)", quick, ("lt", 1.0)))
    else:
        rows.append(_row(4, "D", "steady slug speed after / before the gradient cut", "< 0.5", None, ("lt", 0.5)))
        rows.append(_row(4, "D", "time to 90 % of the slow-down after the cut / time to 90 % of the "
                         "spin-up from rest", "< 1 (slows faster than it started)", None, ("lt", 1.0)))
    # 5. higher viscosity at a fixed gradient: slower and settling
    for lo, hi in (("A", "E"), ("F", "G")):
        u = _ratio(_get(m, hi, "slug_speed_steady_cm_s"), _get(m, lo, "slug_speed_steady_cm_s"))
        rows.append(_row(5, f"{hi} vs {lo}", f"U_{hi} / U_{lo}: steady slug speed, higher over lower "
                         "viscosity", "< 1", u, ("lt", 1.0)))
        dlo, dhi = _get(m, lo, "com_up_change_cm"), _get(m, hi, "com_up_change_cm")
        d = None if dlo is None or dhi is None else dhi - dlo
        rows.append(_row(5, f"{hi} vs {lo}", f"x change of the centre of mass over the run, {hi} minus "
                         f"{lo} (cm)", "< 0 (settles more / rises less)", d, ("lt", 0.0)))
    # 6. doubling the gradient at 5 P about doubles the slug speed
    r = _ratio(_get(m, "F", "slug_speed_steady_cm_s"), _get(m, "E", "slug_speed_steady_cm_s"))
    rows.append(_row(6, "F vs E", "U_F / U_E (gradient 200 vs 100 at 5 P)", "2 within 20 % (1.6 .. 2.4)",
                     r, ("between", 1.6, 2.4)))
    return rows
