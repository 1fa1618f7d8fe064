"""Comparison of two runs (e.g. DLM/FD against CFD-DEM) and Richardson-type uncertainty bands.

Trajectories: both slug time series (columns ``slugflow.runio.SLUG_COLUMNS``) are linearly
interpolated onto a common grid over the overlap of their time spans, with the coarser of the two
median output intervals (or a given step).  For each trajectory the difference d(t) = test - ref
gives an RMS and a maximum |d|, each also divided by a stated scale of the *reference*:
  * ``"range"`` (default): max - min of the reference over the common window,
  * ``"steady"``: |steady value| of the reference (mean over the last STEADY_FRACTION of the window),
  * ``"absmax"``: max |reference| over the common window.
A scale of zero gives nan for the normalised values (never a silent 0 or inf).

Slug metrics reuse ``analysis.metrics``: flow-direction speed, phases between events, steady value
(window mean), time to 90 % of the change, centre-of-mass rise along the up axis.

Richardson (Roache 1994, J. Fluids Eng. 116; Celik et al. 2008, J. Fluids Eng. 130:078001):
for a quantity f_h at spacings h, r h, r^2 h (fine, medium, coarse) the observed order is
p = ln((f_c - f_m)/(f_m - f_f)) / ln r; with an order p (observed or assumed) two levels give the
extrapolated value f_ext = f_f + (f_f - f_m)/(r^p - 1) and the fine level's error estimate
|f_ext - f_f|; the band is that estimate times a safety factor (1.25 with an observed order from
three levels, 3 with an assumed order, Roache's values).
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from analysis.metrics import (AXES, STEADY_FRACTION, flow_speed, phases, time_to_reach, up_axis,
                              value_at, window_mean)

TRAJECTORIES = ["com_x_cm", "com_y_cm", "com_z_cm", "vel_x_cm_s", "vel_y_cm_s", "vel_z_cm_s"]
SCALES = ("range", "steady", "absmax")
SAFETY_OBSERVED = 1.25     # Roache: three levels, observed order
SAFETY_ASSUMED = 3.0       # Roache: two levels, assumed order


# ---------------------------------------------------------------------------------------------
# common time grid
# ---------------------------------------------------------------------------------------------
def _times(df, name):
    if "t_s" not in df:
        raise ValueError(f"{name}: no column 't_s'")
    t = df["t_s"].to_numpy(float)
    if len(t) < 2 or not np.all(np.diff(t) > 0):
        raise ValueError(f"{name}: 't_s' must hold at least 2 strictly increasing times (s)")
    return t


def common_grid(test: pd.DataFrame, ref: pd.DataFrame, dt=None) -> np.ndarray:
    """Times [s] over the overlap of both spans, step dt (default: the coarser median interval)."""
    ta, tb = _times(test, "test"), _times(ref, "ref")
    t0, t1 = max(ta[0], tb[0]), min(ta[-1], tb[-1])
    if not t1 > t0:
        raise ValueError(f"the runs do not overlap in time: test [{ta[0]}, {ta[-1]}] s, "
                         f"ref [{tb[0]}, {tb[-1]}] s")
    if dt is None:
        dt = max(np.median(np.diff(ta)), np.median(np.diff(tb)))
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt = {dt!r} s: must be positive")
    n = int(math.floor((t1 - t0) / dt * (1 + 1e-12))) + 1
    return t0 + dt * np.arange(n)


def resample(df: pd.DataFrame, t, columns) -> pd.DataFrame:
    """Columns of df linearly interpolated at times t (inside df's span)."""
    src = _times(df, "run")
    out = {"t_s": np.asarray(t, float)}
    for c in columns:
        if c not in df:
            raise ValueError(f"column {c!r} missing from the slug time series")
        out[c] = np.interp(out["t_s"], src, df[c].to_numpy(float))
    return pd.DataFrame(out)


def reference_scale(t, y, kind="range") -> float:
    """Normalising scale of a reference trajectory y(t) (see the module docstring)."""
    y = np.asarray(y, float)
    if kind == "range":
        return float(y.max() - y.min())
    if kind == "steady":
        return abs(window_mean(t, y, t[0], t[-1], STEADY_FRACTION))
    if kind == "absmax":
        return float(np.abs(y).max())
    raise ValueError(f"scale = {kind!r}: expected one of {SCALES}")


def _ratio(a, b):
    return float(a / b) if b != 0 else float("nan")


def trajectory_differences(test, ref, columns=TRAJECTORIES, dt=None, scale="range") -> dict:
    """{column: {rms, max, scale, scale_kind, rms_rel, max_rel}} of test - ref on the common grid;
    rms and max in the column's unit, *_rel divided by the reference's scale."""
    t = common_grid(test, ref, dt)
    a, b = resample(test, t, columns), resample(ref, t, columns)
    out = {}
    for c in columns:
        d = a[c].to_numpy() - b[c].to_numpy()
        s = reference_scale(t, b[c].to_numpy(), scale)
        rms, mx = float(np.sqrt(np.mean(d ** 2))), float(np.abs(d).max())
        out[c] = {"rms": rms, "max": mx, "scale": s, "scale_kind": scale,
                  "rms_rel": _ratio(rms, s), "max_rel": _ratio(mx, s)}
    return out


def time_lag(test, ref, column, max_lag_s, dt=None) -> float:
    """Delay tau [s] (|tau| <= max_lag_s) minimising the RMS of test(t) - ref(t - tau) over the
    common window: positive when test lags behind ref.  Grid search at the common step refined by a
    parabola through the best three lags."""
    t = common_grid(test, ref, dt)
    step = t[1] - t[0] if len(t) > 1 else max_lag_s
    ya = np.interp(t, _times(test, "test"), test[column].to_numpy(float))
    tb, yb = _times(ref, "ref"), ref[column].to_numpy(float)
    inner = (t >= t[0] + max_lag_s) & (t <= t[-1] - max_lag_s)
    if inner.sum() < 3:
        raise ValueError(f"max_lag_s = {max_lag_s} s leaves fewer than 3 common samples")
    lags = np.arange(-max_lag_s, max_lag_s + 0.5 * step, step)
    cost = np.array([np.mean((ya[inner] - np.interp(t[inner] - L, tb, yb)) ** 2) for L in lags])
    k = int(np.argmin(cost))
    if 0 < k < len(lags) - 1:
        c0, c1, c2 = cost[k - 1], cost[k], cost[k + 1]
        den = c0 - 2 * c1 + c2
        if den > 0:
            return float(lags[k] + 0.5 * step * (c0 - c2) / den)
    return float(lags[k])


# ---------------------------------------------------------------------------------------------
# slug metrics side by side
# ---------------------------------------------------------------------------------------------
def slug_comparison(test, ref, case) -> dict:
    """Per phase of the case (analysis.metrics.phases over the common span): steady flow speeds and
    their ratio test/ref, times to 90 % of the change and their difference test - ref, and the
    rise (+) or fall (-) of the centre of mass along the up axis over the phase and its difference.
    Top-level keys repeat the first phase, and ``com_up_final_change_*`` covers the whole run."""
    t = common_grid(test, ref)
    t_end = float(t[-1])
    up = f"com_{AXES[up_axis(case)]}_cm"
    series = {}
    for name, df in (("test", test), ("ref", ref)):
        tt = _times(df, name)
        series[name] = (tt, flow_speed(df, case), df[up].to_numpy(float))
    out = {"t_end_s": t_end, "phases": []}
    for t0, t1 in phases(case, t_end):
        ph = {"t_start_s": t0, "t_end_s": t1}
        for name, (tt, s, h) in series.items():
            steady = window_mean(tt, s, t0, t1)
            ph[f"steady_speed_{name}_cm_s"] = steady
            ph[f"time_to_90pct_{name}_s"] = time_to_reach(tt, s, t0, t1, steady)
            ph[f"com_up_change_{name}_cm"] = value_at(tt, h, t1) - value_at(tt, h, t0)
        ph["steady_speed_ratio"] = _ratio(ph["steady_speed_test_cm_s"], ph["steady_speed_ref_cm_s"])
        ph["time_to_90pct_diff_s"] = ph["time_to_90pct_test_s"] - ph["time_to_90pct_ref_s"]
        ph["com_up_change_diff_cm"] = ph["com_up_change_test_cm"] - ph["com_up_change_ref_cm"]
        out["phases"].append(ph)
    first = out["phases"][0]
    for k in ("steady_speed_ratio", "time_to_90pct_diff_s", "com_up_change_diff_cm"):
        out[k] = first[k]
    for name, (tt, _, h) in series.items():
        out[f"com_up_final_change_{name}_cm"] = value_at(tt, h, t_end) - value_at(tt, h, t[0])
    out["com_up_final_change_diff_cm"] = (out["com_up_final_change_test_cm"]
                                          - out["com_up_final_change_ref_cm"])
    return out


# ---------------------------------------------------------------------------------------------
# Richardson-type discretisation error
# ---------------------------------------------------------------------------------------------
def _check_ratio(r):
    if not (math.isfinite(r) and r > 1):
        raise ValueError(f"refinement ratio r = {r!r}: must be > 1")


def observed_order(f_coarse, f_medium, f_fine, r) -> float:
    """Observed order p from three levels with constant ratio r; nan unless the convergence is
    monotone (successive changes of the same sign and shrinking), where p is not defined."""
    _check_ratio(r)
    d_cm, d_mf = f_coarse - f_medium, f_medium - f_fine
    if d_mf == 0 or d_cm == 0 or d_cm / d_mf <= 1:
        return float("nan")
    return math.log(d_cm / d_mf) / math.log(r)


def richardson(f_coarse, f_fine, r, order) -> dict:
    """Two levels with an order: extrapolated value, the fine level's error estimate (signed:
    f_ext - f_fine) and its magnitude."""
    _check_ratio(r)
    if not (math.isfinite(order) and order > 0):
        raise ValueError(f"order = {order!r}: must be positive")
    corr = (f_fine - f_coarse) / (r ** order - 1.0)
    return {"extrapolated": f_fine + corr, "error_fine": corr, "abs_error_fine": abs(corr)}


def uncertainty(values, r, assumed_order) -> dict:
    """Band of the finest of 2 or 3 levels (values ordered coarse -> fine, ratio r between levels).

    Three levels with monotone convergence use the observed order and safety 1.25; otherwise (two
    levels, or three that are not monotone) the assumed order and safety 3.  Returns value (finest),
    order, order_source ('observed' | 'assumed'), extrapolated, band (= safety x |error|), safety."""
    v = [float(x) for x in values]
    if len(v) not in (2, 3):
        raise ValueError(f"uncertainty: {len(v)} levels given, need 2 or 3")
    p, source, fs = assumed_order, "assumed", SAFETY_ASSUMED
    if len(v) == 3:
        po = observed_order(v[0], v[1], v[2], r)
        if math.isfinite(po):
            p, source, fs = po, "observed", SAFETY_OBSERVED
    est = richardson(v[-2], v[-1], r, p)
    return {"value": v[-1], "order": p, "order_source": source, "safety": fs,
            "extrapolated": est["extrapolated"], "band": fs * est["abs_error_fine"]}


def agree_within_bands(a, band_a, b, band_b, combine="sum") -> dict:
    """Do a +- band_a and b +- band_b agree?  Combined band: band_a + band_b ("sum", default: the
    bands are error bounds, not standard deviations) or sqrt(band_a^2 + band_b^2) ("quadrature")."""
    if band_a < 0 or band_b < 0:
        raise ValueError(f"bands must be non-negative, got {band_a}, {band_b}")
    if combine == "sum":
        band = band_a + band_b
    elif combine == "quadrature":
        band = math.hypot(band_a, band_b)
    else:
        raise ValueError(f"combine = {combine!r}: expected 'sum' or 'quadrature'")
    diff = a - b
    return {"difference": diff, "combined_band": band, "agree": bool(abs(diff) <= band)}
