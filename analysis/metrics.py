"""Slug metrics (thesis ch. 5): steady slug velocity along the flow, time to reach it, rise or fall
of the centre of mass in x (against gravity), mean velocity per layer of particles binned by height.

``steady_drift`` (change across that window over its mean) says whether the phase was steady at all:
at |drift| above a few per cent the "steady" value is only the latest speed (e.g. in smoke runs).
A run is split into *phases* at its event times (cases C, D); each phase gets its own steady value,
taken as the mean over the last ``STEADY_FRACTION`` of the phase.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

STEADY_FRACTION = 0.25     # steady value = mean over the last quarter of a phase
REACH_FRACTION = 0.9       # "time to reach steady" = first time 90 % of the change is reached
N_LAYERS = 3               # thesis 5.2: bottom (static), middle (rolling), top (fast) layers

AXES = "xyz"


def flow_direction(case) -> np.ndarray:
    """Unit vector of the driven flow: the body force is -grad p (slugflow.case conventions)."""
    g = np.asarray(case["forcing"]["mean_pressure_gradient_dyn_cm3"], float)
    n = np.linalg.norm(g)
    if n == 0:
        raise ValueError("case has no mean pressure gradient: no flow direction")
    return -g / n


def up_axis(case) -> int:
    """Axis against which gravity acts (x in the thesis cases)."""
    return int(np.argmax(np.abs(case["forcing"]["gravity_cm_s2"])))


def flow_speed(slug: pd.DataFrame, case) -> np.ndarray:
    """Mean particle velocity projected on the flow direction (positive = with the flow)."""
    e = flow_direction(case)
    v = slug[["vel_x_cm_s", "vel_y_cm_s", "vel_z_cm_s"]].to_numpy()
    return v @ e


def phases(case, t_end) -> list[tuple[float, float]]:
    """[start, end) intervals between event times."""
    cuts = [0.0] + sorted(e["time_s"] for e in case.get("events", []) if 0 < e["time_s"] < t_end)
    return list(zip(cuts, cuts[1:] + [float(t_end)]))


def window_mean(t, y, t0, t1, fraction=STEADY_FRACTION) -> float:
    """Mean of y over the last `fraction` of [t0, t1] (samples inside, both ends included)."""
    t, y = np.asarray(t), np.asarray(y)
    lo = t1 - fraction * (t1 - t0)
    m = (t >= lo - 1e-12) & (t <= t1 + 1e-12)
    if not m.any():
        raise ValueError(f"no samples in [{lo}, {t1}] s")
    return float(np.mean(y[m]))


def window_drift(t, y, t0, t1, fraction=STEADY_FRACTION) -> float:
    """Change of y across the steady window relative to its mean: a steady phase has |drift| << 1."""
    t, y = np.asarray(t), np.asarray(y)
    lo = t1 - fraction * (t1 - t0)
    mean = window_mean(t, y, t0, t1, fraction)
    change = value_at(t, y, t1) - value_at(t, y, lo)
    return float(change / abs(mean)) if mean != 0 else float("nan")


def value_at(t, y, t0) -> float:
    return float(np.interp(t0, t, y))


def time_to_reach(t, y, t0, t1, target, fraction=REACH_FRACTION) -> float:
    """Time after t0 at which y first covers `fraction` of the change from y(t0) to `target`
    (linear interpolation between samples); nan if never within [t0, t1]."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    m = (t >= t0 - 1e-12) & (t <= t1 + 1e-12)
    tt, yy = t[m], y[m]
    if len(tt) < 2:
        return float("nan")
    y0 = value_at(t, y, t0)
    change = target - y0
    if change == 0:
        return 0.0
    progress = (yy - y0) / change
    hit = np.nonzero(progress >= fraction)[0]
    if len(hit) == 0:
        return float("nan")
    k = hit[0]
    if k == 0:
        return float(tt[0] - t0)
    # interpolate between samples k-1 and k
    p0, p1 = progress[k - 1], progress[k]
    tk = tt[k - 1] + (fraction - p0) / (p1 - p0) * (tt[k] - tt[k - 1])
    return float(tk - t0)


def first_upward_crossing(t, v) -> float:
    """First time v goes from <= 0 to > 0 (linear interpolation); nan if it never does.
    Applied to the slug's mean x velocity it dates the onset of lift (thesis 5.3: the x velocity
    increases at t = 0.183 s in case B against 0.343 s in case A)."""
    t, v = np.asarray(t, float), np.asarray(v, float)
    k = np.nonzero((v[:-1] <= 0) & (v[1:] > 0))[0]
    if len(k) == 0:
        return float("nan")
    k = k[0]
    return float(t[k] + (0 - v[k]) / (v[k + 1] - v[k]) * (t[k + 1] - t[k]))


def layer_ids(particles: pd.DataFrame, case, n_layers=N_LAYERS) -> dict[int, int]:
    """Layer (0 = bottom) of each particle id by its initial height: equal-count bins of the
    initial heights sorted (ties by id), so a lattice with n_layers rows gives exactly its rows."""
    a = up_axis(case)
    first = particles[particles["t_s"] == particles["t_s"].min()]
    h = first[f"{AXES[a]}_cm"].to_numpy()
    ids = first["id"].to_numpy()
    order = np.lexsort((ids, np.round(h, 9)))
    layers = np.empty(len(ids), int)
    layers[order] = np.arange(len(ids)) * n_layers // len(ids)
    return dict(zip(ids.tolist(), layers.tolist()))


def layer_velocities(particles: pd.DataFrame, case, t0, t1, by="initial", n_layers=N_LAYERS):
    """Mean flow-direction velocity per layer (bottom..top) over output times in [t0, t1].
    by='initial': layers fixed by initial height; by='current': particles re-binned at each time
    by their current height (equal-count bins)."""
    e = flow_direction(case)
    a = up_axis(case)
    p = particles[(particles["t_s"] >= t0 - 1e-12) & (particles["t_s"] <= t1 + 1e-12)]
    if p.empty:
        raise ValueError(f"no particle output in [{t0}, {t1}] s")
    speed = p[["vx_cm_s", "vy_cm_s", "vz_cm_s"]].to_numpy() @ e
    if by == "initial":
        lid = layer_ids(particles, case, n_layers)
        layer = p["id"].map(lid).to_numpy()
    elif by == "current":
        h = p[f"{AXES[a]}_cm"].to_numpy()
        layer = np.empty(len(p), int)
        for t, idx in p.groupby("t_s").indices.items():
            order = np.lexsort((p["id"].to_numpy()[idx], h[idx]))
            layer[idx[order]] = np.arange(len(idx)) * n_layers // len(idx)
    else:
        raise ValueError(f"by={by!r}: expected 'initial' or 'current'")
    return [float(speed[layer == k].mean()) for k in range(n_layers)]


def layer_rise(particles: pd.DataFrame, case, t1, n_layers=N_LAYERS):
    """Change of each initial layer's mean height from t = 0 to the output time nearest t1."""
    a = f"{AXES[up_axis(case)]}_cm"
    lid = layer_ids(particles, case, n_layers)
    times = np.unique(particles["t_s"].to_numpy())
    t_last = times[np.argmin(np.abs(times - t1))]
    out = []
    p0 = particles[particles["t_s"] == times[0]]
    p1 = particles[particles["t_s"] == t_last]
    h0 = p0.groupby(p0["id"].map(lid))[a].mean()
    h1 = p1.groupby(p1["id"].map(lid))[a].mean()
    for k in range(n_layers):
        out.append(float(h1.get(k, np.nan) - h0.get(k, np.nan)))
    return out


def run_metrics(run) -> dict:
    """All metrics of one run, JSON-ready (CGS units in the key names)."""
    case, slug = run.case, run.slug
    t = slug["t_s"].to_numpy()
    s = flow_speed(slug, case)
    a = up_axis(case)
    com_up = slug[f"com_{AXES[a]}_cm"].to_numpy()
    v_up = slug[f"vel_{AXES[a]}_cm_s"].to_numpy()
    t_end = float(t[-1])
    out = {
        "case": run.name, "simulator": run.simulator,
        "t_end_s": t_end, "n_outputs": int(len(t)),
        "gradient_dyn_cm3": float(np.linalg.norm(case["forcing"]["mean_pressure_gradient_dyn_cm3"])),
        "viscosity_P": case["fluid"]["viscosity_P"],
        "particle_density_g_cm3": case["particles"]["density_g_cm3"],
        "event_times_s": run.event_times,
        "phases": [],
        "run_info": {k: run.info.get(k) for k in ("steps", "wall_time_s", "ms_per_step", "git_revision",
                                                  "synthetic")},
    }
    for t0, t1 in phases(case, t_end):
        u_steady = window_mean(t, s, t0, t1)
        ph = {
            "t_start_s": t0, "t_end_s": t1,
            "slug_speed_start_cm_s": value_at(t, s, t0),
            "slug_speed_steady_cm_s": u_steady,
            "time_to_90pct_s": time_to_reach(t, s, t0, t1, u_steady),
            "steady_drift": window_drift(t, s, t0, t1),
            "com_up_start_cm": value_at(t, com_up, t0),
            "com_up_end_cm": value_at(t, com_up, t1),
            "com_up_change_cm": value_at(t, com_up, t1) - value_at(t, com_up, t0),
            "vel_up_steady_cm_s": window_mean(t, v_up, t0, t1),
        }
        out["phases"].append(ph)
    last = out["phases"][-1]
    first = out["phases"][0]
    out["slug_speed_steady_cm_s"] = first["slug_speed_steady_cm_s"]
    out["time_to_90pct_s"] = first["time_to_90pct_s"]
    out["steady_drift"] = first["steady_drift"]
    out["slug_speed_final_cm_s"] = last["slug_speed_steady_cm_s"]
    out["lift_onset_s"] = first_upward_crossing(t, v_up)
    out["com_up_change_cm"] = float(com_up[-1] - com_up[0])
    out["com_up_max_rise_cm"] = float(com_up.max() - com_up[0])
    try:
        p = run.particles
    except Exception:          # a run without particle output still gets its slug metrics
        p = None
    if p is not None and not p.empty:
        t0, t1 = phases(case, t_end)[0]
        lo = t1 - STEADY_FRACTION * (t1 - t0)
        out["layer_speed_initial_cm_s"] = layer_velocities(p, case, lo, t1, by="initial")
        out["layer_speed_current_cm_s"] = layer_velocities(p, case, lo, t1, by="current")
        out["layer_up_change_cm"] = layer_rise(p, case, t1)
    return out
