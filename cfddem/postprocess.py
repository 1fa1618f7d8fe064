"""cfddemFoam's series (SI, by particle id) -> the shared run-directory files (CGS).

slug.csv: SLUG_COLUMNS, one row per output time; particles.parquet: PARTICLE_COLUMNS (id is the
0-based row of slugflow.case.particle_positions, as in dlm; LIGGGHTS' atom id minus one).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from slugflow import runio

M_CM = 100.0
KGM3_GCM3 = 1e-3


def min_gap_cm(X, R, L, boundaries):
    """Smallest surface gap (cm): particle-particle (minimum image on periodic axes) or wall."""
    if len(X) == 0:
        return np.inf
    gaps = [np.inf]
    walls = [a for a in range(3) if boundaries[a] == "wall"]
    for a in walls:
        gaps.append(float(np.min(X[:, a] - R)))
        gaps.append(float(np.min(L[a] - X[:, a] - R)))
    if len(X) > 1:
        d = X[:, None, :] - X[None, :, :]
        for a in range(3):
            if boundaries[a] == "periodic":
                d[..., a] -= L[a] * np.round(d[..., a] / L[a])
        dist = np.sqrt((d ** 2).sum(-1))
        dist[np.diag_indices(len(X))] = np.inf
        Rsum = R[:, None] + R[None, :]
        gaps.append(float(np.min(dist - Rsum)))
    return min(gaps)


def convert(series_dir, out_dir, case, write_slug=True):
    """Write particles.parquet (and slug.csv unless write_slug is False) in out_dir; return the
    fluid series (DataFrame, SI) and the slug rows."""
    parts = pd.read_csv(f"{series_dir}/particles.csv")
    fluid = pd.read_csv(f"{series_dir}/fluid.csv")
    L = np.array(case["domain"]["size_cm"])
    bnd = case["domain"]["boundaries"]
    frames, rows = [], []
    # the two series print times with different precision: match on rounded times
    by_t = ({round(t, 9): g.sort_values("id") for t, g in parts.groupby("t_s", sort=True)}
            if len(parts) else {})
    for _, fr in fluid.iterrows():
        t = round(float(fr["t_s"]), 9)
        g = by_t.get(t)
        if g is None and len(parts):
            raise ValueError(f"particles.csv has no frame at t = {t} s (fluid.csv has)")
        if g is None:   # no particles in this case
            X = np.zeros((0, 3)); U = W = X; R = np.zeros(0); rho = np.zeros(0); ids = np.zeros(0, int)
        else:
            X = g[["x", "y", "z"]].to_numpy() * M_CM
            U = g[["vx", "vy", "vz"]].to_numpy() * M_CM
            W = g[["wx", "wy", "wz"]].to_numpy()
            R = g["radius"].to_numpy() * M_CM
            rho = g["density"].to_numpy() * KGM3_GCM3
            ids = g["id"].to_numpy() - 1
        com, vel, om = runio.slug_metrics(X, U, W)
        Xw = X.copy()
        for a in range(3):
            if bnd[a] == "periodic":
                Xw[:, a] %= L[a]
        rows.append([t, *com, *vel, *om, min_gap_cm(Xw, R, L, bnd),
                     fr["flux_m3_s"] * 1e6, fr["max_div_1_s"], fr["dt_s"]])
        if len(ids):
            frames.append({"t_s": np.full(len(ids), t), "id": ids,
                           "x_cm": X[:, 0], "y_cm": X[:, 1], "z_cm": X[:, 2],
                           "vx_cm_s": U[:, 0], "vy_cm_s": U[:, 1], "vz_cm_s": U[:, 2],
                           "wx_1_s": W[:, 0], "wy_1_s": W[:, 1], "wz_1_s": W[:, 2],
                           "radius_cm": R, "density_g_cm3": rho})
    runio.write_particles(f"{out_dir}/particles.parquet", frames)
    if write_slug:
        runio.write_slug_csv(f"{out_dir}/slug.csv", rows)
    return fluid, rows
