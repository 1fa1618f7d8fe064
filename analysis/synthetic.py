"""Synthetic run directories with known answers, in the shared run-directory format.

Not physics: every particle of initial layer k (bottom 0 .. top 2) moves with the flow at speed
    u_k(t) = U_k (1 - exp(-t/tau))            (so the slug's 90 % time is tau ln 10)
and rises by  a_k (1 - exp(-t/tau)).  After the (single) event the target speeds are multiplied by
``event_factor`` and approached with time constant ``tau_event``.  Used by the analysis tests and,
through ``python -m analysis.synthetic run CASE --out DIR [--set k=v ...]`` (the dlm CLI contract),
to exercise the Snakemake pipeline before a simulator is available.  Its run.json says
"synthetic": true.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from slugflow.case import CaseError, load_case, particle_positions
from slugflow.runio import (PARTICLE_COLUMNS, SLUG_COLUMNS, git_revision, package_versions,
                            write_particles, write_run_json, write_slug_csv)

from .metrics import flow_direction, up_axis


def _layers(h, n=3):
    order = np.lexsort((np.arange(len(h)), np.round(h, 9)))
    layer = np.empty(len(h), int)
    layer[order] = np.arange(len(h)) * n // len(h)
    return layer


def trajectories(case, times, layer_speeds, layer_rises, tau, event_factor=1.0, tau_event=None,
                 substeps=20):
    """Positions X (nt, N, 3) and velocities U (nt, N, 3) at `times`."""
    X0 = particle_positions(case)
    e = flow_direction(case)
    a = up_axis(case)
    layer = _layers(X0[:, a])
    U = np.asarray(layer_speeds, float)[layer]
    rise = np.asarray(layer_rises, float)[layer]
    tau_event = tau_event or tau
    ev = sorted(ev["time_s"] for ev in case.get("events", []))

    if len(ev) > 1:
        raise ValueError("synthetic trajectories support at most one event")

    def speed(t):
        s = U * (1 - np.exp(-t / tau))
        if ev and t > ev[0]:
            te = ev[0]
            s_te = U * (1 - np.exp(-te / tau))
            s = s_te + (event_factor * U - s_te) * (1 - np.exp(-(t - te) / tau_event))
        return s

    fine = np.linspace(0.0, times[-1], (len(times) - 1) * substeps + 1)
    sp = np.array([speed(t) for t in fine])                       # (nf, N)
    dist = np.concatenate([np.zeros((1, len(X0))),
                           np.cumsum(0.5 * (sp[1:] + sp[:-1]) * np.diff(fine)[:, None], axis=0)])
    Xs, Us = [], []
    for t in times:
        k = int(np.argmin(np.abs(fine - t)))
        X = X0 + dist[k][:, None] * e[None, :]
        X[:, a] += rise * (1 - np.exp(-t / tau))
        V = sp[k][:, None] * e[None, :]
        V[:, a] += rise / tau * np.exp(-t / tau)
        Xs.append(X)
        Us.append(V)
    return np.array(Xs), np.array(Us)


def write_run(out, case, layer_speeds=(1.0, 2.0, 3.0), layer_rises=(0.0, 0.05, 0.2), tau=0.05,
              event_factor=1.0, tau_event=None, simulator="synthetic"):
    """Write slug.csv, particles.parquet and run.json for `case` into directory `out`."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t_end, dt = case["run"]["end_time_s"], case["run"]["output_interval_s"]
    n = int(round(t_end / dt))
    times = np.linspace(0.0, n * dt, n + 1)
    X, U = trajectories(case, times, layer_speeds, layer_rises, tau, event_factor, tau_event)
    R = case["particles"]["radius_cm"]
    rows, frames = [], []
    for k, t in enumerate(times):
        com, vel = X[k].mean(0), U[k].mean(0)
        rows.append([t, *com, *vel, 0.0, 0.0, 0.0, 0.05, 0.0, 0.0, dt])
        N = len(X[k])
        frames.append({"t_s": np.full(N, t), "id": np.arange(N),
                       "x_cm": X[k][:, 0], "y_cm": X[k][:, 1], "z_cm": X[k][:, 2],
                       "vx_cm_s": U[k][:, 0], "vy_cm_s": U[k][:, 1], "vz_cm_s": U[k][:, 2],
                       "wx_1_s": np.zeros(N), "wy_1_s": np.zeros(N), "wz_1_s": np.zeros(N),
                       "radius_cm": np.full(N, R),
                       "density_g_cm3": np.full(N, case["particles"]["density_g_cm3"])})
    assert len(rows[0]) == len(SLUG_COLUMNS) and set(frames[0]) == set(PARTICLE_COLUMNS)
    write_slug_csv(out / "slug.csv", rows)
    write_particles(out / "particles.parquet", frames)
    write_run_json(out / "run.json", {
        "case": case, "simulator": simulator, "synthetic": True, "git_revision": git_revision(),
        "versions": package_versions(), "wall_time_s": 0.0, "steps": len(times) - 1,
        "ms_per_step": 0.0,
        # the time-step limit the case asks for (the trajectories do not depend on it)
        "dt_s": {"mean": float(case.get("dlm", {}).get("dt_max_s", dt))}})
    return times


def main(argv=None):
    """Stand-in for the dlm CLI contract: ``run CASE --out DIR [--set k=v ...]``, ``check CASE``."""
    ap = argparse.ArgumentParser(prog="python -m analysis.synthetic", description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("case")
    r.add_argument("--out", required=True)
    r.add_argument("--set", action="append", default=[], dest="overrides")
    r.add_argument("--resume", action="store_true")
    c = sub.add_parser("check")
    c.add_argument("case")
    c.add_argument("--set", action="append", default=[], dest="overrides")
    args = ap.parse_args(argv)
    try:
        case = load_case(args.case, args.overrides)
    except CaseError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if args.cmd == "check":
        print(f"{args.case}: ok")
        return 0
    # plausible magnitudes only: speeds scale with the clear-channel centreline velocity
    G = np.linalg.norm(case["forcing"]["mean_pressure_gradient_dyn_cm3"])
    umax = G * 1.8 ** 2 / (8 * case["fluid"]["viscosity_P"])
    write_run(args.out, case, layer_speeds=(0.02 * umax, 0.1 * umax, 0.2 * umax),
              layer_rises=(0.0, 0.02, 0.08), tau=0.1 * case["run"]["end_time_s"], event_factor=0.5,
              tau_event=0.05 * case["run"]["end_time_s"])
    print(f"synthetic run written to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
