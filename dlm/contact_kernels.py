"""Numba kernel of the matched (Hertz) contact model of ``dlm/contact_hertz.py``.

``hertz_kernel``: the overlapping pairs from the neighbour search of ``dlm/collision_kernels.py``
(``build_pairs``; same conventions: unwrapped positions, periodic axes by images, walls at the
planes 0 and box[a]), then for every overlapping pair and every particle overlapping a wall the
Hertz normal force with restitution damping and a regularised
Coulomb tangential force, with the torques they exert.  Forces are added once per pair with opposite
signs (Newton's third law exact, so momentum is conserved to round-off).

``predict_hertz_kernel`` runs the whole sub-step loop of ``contact_hertz.predict_hertz`` in one
call: the same pair and wall forces, with the pairs from a Verlet list (``build_pairs`` with margin skin, rebuilt only when a particle has moved more than skin/2) instead of a cell list
rebuilt at each of the 2K force evaluations.

Units CGS: X, R, box in cm; U in cm/s; W in 1/s; m in g; Yeff in dyn/cm^2; F in dyn; T in dyn cm.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from dlm.collision_kernels import _separation, build_pairs, image_counts, moved_beyond


@njit(cache=True)
def hertz_kernel(X, U, W, R, m, box, periodic, ncell, yeff, damping, mu, v_reg, limit_force, F, T):
    """Fill F, T (N, 3) with the contact forces and torques; return the smallest surface gap of
    the pairs in contact (inf if none).  ``damping`` is the factor c of the normal dashpot
    gamma_n = c sqrt(S_n m*) (LIGGGHTS: c = -2 sqrt(5/6) beta, see contact_hertz.py).  ncell: cells
    at least 2 max R wide."""
    n = X.shape[0]
    F[:, :] = 0.0
    T[:, :] = 0.0
    if n == 0:
        return np.inf
    rmax = 0.0
    for i in range(n):
        rmax = max(rmax, R[i])
    pairs = build_pairs(X, R, box, periodic, ncell, 0.0)        # the overlapping pairs
    mmax = image_counts(box, periodic, ncell, 2.0 * rmax)
    return _pair_forces(X, U, W, R, m, box, periodic, mmax, pairs, yeff, damping, mu, v_reg,
                        limit_force, F, T, np.zeros(3))


@njit(cache=True)
def _walls(X, U, W, R, m, box, periodic, yeff, damping, mu, v_reg, limit_force, F, T, nrm):
    """Add the particle-wall contacts: a plane of the same material, R* = R_i, m* = m_i (as
    LIGGGHTS's wall/gran); nrm is a (3,) work array."""
    n = X.shape[0]
    for i in range(n):
        for a in range(3):
            if periodic[a]:
                continue
            for side in range(2):
                dist = X[i, a] if side == 0 else box[a] - X[i, a]
                delta = R[i] - dist
                if delta <= 0.0:
                    continue
                nrm[:] = 0.0
                nrm[a] = 1.0 if side == 0 else -1.0          # from the wall into the particle
                # contact point X_i - R_i n moves at U_i - R_i (W_i x n); the wall is at rest
                vx = U[i, 0] - R[i] * (W[i, 1] * nrm[2] - W[i, 2] * nrm[1])
                vy = U[i, 1] - R[i] * (W[i, 2] * nrm[0] - W[i, 0] * nrm[2])
                vz = U[i, 2] - R[i] * (W[i, 0] * nrm[1] - W[i, 1] * nrm[0])
                _contact(i, -1, nrm[0], nrm[1], nrm[2], delta, R[i], m[i], R[i], 0.0,
                         vx, vy, vz, yeff, damping, mu, v_reg, limit_force, F, T)


@njit(cache=True)
def _pair(i, j, X, U, W, R, m, box, periodic, mmax, yeff, damping, mu, v_reg, limit_force, F, T,
          best_gap):
    """Contacts of the pair (i, j) over its images; returns the updated smallest gap."""
    b0 = _separation(X[i, 0] - X[j, 0], box[0], periodic[0])
    b1 = _separation(X[i, 1] - X[j, 1], box[1], periodic[1])
    b2 = _separation(X[i, 2] - X[j, 2], box[2], periodic[2])
    rsum = R[i] + R[j]
    for m0 in range(-mmax[0], mmax[0] + 1):
        dx = b0 + m0 * box[0]
        for m1 in range(-mmax[1], mmax[1] + 1):
            dy = b1 + m1 * box[1]
            for m2 in range(-mmax[2], mmax[2] + 1):
                dz = b2 + m2 * box[2]
                dist = math.sqrt(dx * dx + dy * dy + dz * dz)
                best_gap = min(best_gap, dist - rsum)
                if dist >= rsum or dist == 0.0:
                    continue
                nx, ny, nz = dx / dist, dy / dist, dz / dist          # from j to i
                # contact-point velocities: i at X_i - R_i n, j at X_j + R_j n
                vx = (U[i, 0] - U[j, 0]) - (R[i] * (W[i, 1] * nz - W[i, 2] * ny)
                                            + R[j] * (W[j, 1] * nz - W[j, 2] * ny))
                vy = (U[i, 1] - U[j, 1]) - (R[i] * (W[i, 2] * nx - W[i, 0] * nz)
                                            + R[j] * (W[j, 2] * nx - W[j, 0] * nz))
                vz = (U[i, 2] - U[j, 2]) - (R[i] * (W[i, 0] * ny - W[i, 1] * nx)
                                            + R[j] * (W[j, 0] * ny - W[j, 1] * nx))
                reff = R[i] * R[j] / rsum
                meff = m[i] * m[j] / (m[i] + m[j])
                _contact(i, j, nx, ny, nz, rsum - dist, reff, meff, R[i], R[j],
                         vx, vy, vz, yeff, damping, mu, v_reg, limit_force, F, T)
    return best_gap


@njit(cache=True)
def _contact(i, j, nx, ny, nz, delta, reff, meff, ri, rj, vx, vy, vz, yeff, damping, mu, v_reg,
             limit_force, F, T):
    """Add one contact: n from j (or the wall, j = -1) to i, overlap delta > 0, relative
    contact-point velocity v = v_i - v_j.

    Normal (Hertz, Johnson 1985 eq. 4.22; damping as LIGGGHTS gran model hertz):
        S_n = 2 Y* sqrt(R* delta),  k_n = (2/3) S_n,  F_n = k_n delta - gamma_n v_n,
        gamma_n = c sqrt(S_n m*),   v_n = v . n (< 0 approaching)
    Tangential (regularised Coulomb, no history): F_t = -mu max(F_n, 0) v_t / sqrt(|v_t|^2 + v_reg^2).
    """
    sq = math.sqrt(reff * delta)
    sn = 2.0 * yeff * sq
    vn = vx * nx + vy * ny + vz * nz
    fn = (2.0 / 3.0) * sn * delta - damping * math.sqrt(sn * meff) * vn
    if limit_force and fn < 0.0:
        fn = 0.0
    tx, ty, tz = vx - vn * nx, vy - vn * ny, vz - vn * nz
    ft = 0.0
    if mu > 0.0 and fn > 0.0:
        ft = -mu * fn / math.sqrt(tx * tx + ty * ty + tz * tz + v_reg * v_reg)
    fx, fy, fz = fn * nx + ft * tx, fn * ny + ft * ty, fn * nz + ft * tz
    # torque of the tangential part about each centre: r_c x F_t with r_c = -R_i n (i), +R_j n (j)
    cx = ny * (ft * tz) - nz * (ft * ty)
    cy = nz * (ft * tx) - nx * (ft * tz)
    cz = nx * (ft * ty) - ny * (ft * tx)
    F[i, 0] += fx
    F[i, 1] += fy
    F[i, 2] += fz
    T[i, 0] -= ri * cx
    T[i, 1] -= ri * cy
    T[i, 2] -= ri * cz
    if j >= 0:
        F[j, 0] -= fx
        F[j, 1] -= fy
        F[j, 2] -= fz
        T[j, 0] -= rj * cx
        T[j, 1] -= rj * cy
        T[j, 2] -= rj * cz


# ----------------------------------------------------------------------------------------------
# sub-stepped predictor (contact_hertz.predict_hertz) in one compiled loop, with a pair list
# ----------------------------------------------------------------------------------------------


@njit(cache=True)
def _pair_forces(X, U, W, R, m, box, periodic, mmax, pairs, yeff, damping, mu, v_reg,
                 limit_force, F, T, nrm):
    """Contact forces and torques over a pair list (each pair once) plus the walls; returns the
    smallest surface gap of the listed pairs."""
    F[:, :] = 0.0
    T[:, :] = 0.0
    gap = np.inf
    for p in range(pairs.shape[0]):
        gap = _pair(pairs[p, 0], pairs[p, 1], X, U, W, R, m, box, periodic, mmax, yeff, damping,
                    mu, v_reg, limit_force, F, T, gap)
    _walls(X, U, W, R, m, box, periodic, yeff, damping, mu, v_reg, limit_force, F, T, nrm)
    return gap


@njit(cache=True)
def predict_hertz_kernel(X, U, W, R, m, gf, inv_m, inv_i, move, tau, K, box, periodic, ncell,
                         ncell_list, skin, yeff, damping, mu, v_reg, limit_force,
                         X_out, U_out, W_out):
    """The K Heun sub-steps of ``contact_hertz.predict_hertz`` (same arithmetic, its docstring
    gives the scheme); gf, inv_m, inv_i, move (= tau/2) are zero for non-free particles.

    Pairs come from a Verlet list (``_build_pairs``, skin > 0) rebuilt before a force evaluation
    whenever some particle has moved more than skin/2 since the last build: a pair left out had
    a centre distance >= R_i + R_j + skin, and both its particles together moved at most skin, so it
    cannot touch.  ncell is the contact layout (cutoff 2 max R, gives the images as hertz_kernel),
    ncell_list the list layout (cutoff 2 max R + skin).  Returns the number of list builds."""
    n = X.shape[0]
    rmax = 0.0
    for i in range(n):
        rmax = max(rmax, R[i])
    mmax = image_counts(box, periodic, ncell, 2.0 * rmax)     # contact images
    F = np.empty((n, 3))
    T = np.empty((n, 3))
    Fs = np.empty((n, 3))
    Ts = np.empty((n, 3))
    A = np.empty((n, 3))
    AL = np.empty((n, 3))
    Xs = np.empty((n, 3))
    Us = np.empty((n, 3))
    Ws = np.empty((n, 3))
    nrm = np.zeros(3)
    for i in range(n):
        for a in range(3):
            X_out[i, a] = X[i, a]
            U_out[i, a] = U[i, a]
            W_out[i, a] = W[i, a]
    Xref = X_out.copy()
    pairs = build_pairs(Xref, R, box, periodic, ncell_list, skin)
    builds = 1
    half2 = 0.25 * skin * skin
    _pair_forces(X_out, U_out, W_out, R, m, box, periodic, mmax, pairs, yeff, damping, mu, v_reg,
                 limit_force, F, T, nrm)
    for k in range(K):
        # predictor (X*, U*, W*) from the forces at (X, U, W)
        for i in range(n):
            for a in range(3):
                A[i, a] = F[i, a] * inv_m[i]
                AL[i, a] = T[i, a] * inv_i[i]
                Us[i, a] = U_out[i, a] + (gf[i, a] + A[i, a]) * tau
                Ws[i, a] = W_out[i, a] + AL[i, a] * tau
                Xs[i, a] = X_out[i, a] + (U_out[i, a] + Us[i, a]) * move[i]
        if moved_beyond(Xs, Xref, half2):
            Xref[:, :] = Xs
            pairs = build_pairs(Xref, R, box, periodic, ncell_list, skin)
            builds += 1
        _pair_forces(Xs, Us, Ws, R, m, box, periodic, mmax, pairs, yeff, damping, mu, v_reg,
                     limit_force, Fs, Ts, nrm)
        # corrector: average of the forces at (X, U, W) and (X*, U*, W*)
        for i in range(n):
            for a in range(3):
                u_new = U_out[i, a] + (gf[i, a] + 0.5 * (A[i, a] + Fs[i, a] * inv_m[i])) * tau
                W_out[i, a] = W_out[i, a] + 0.5 * (AL[i, a] + Ts[i, a] * inv_i[i]) * tau
                X_out[i, a] = X_out[i, a] + (U_out[i, a] + u_new) * move[i]
                U_out[i, a] = u_new
        if k < K - 1:
            if moved_beyond(X_out, Xref, half2):
                Xref[:, :] = X_out
                pairs = build_pairs(Xref, R, box, periodic, ncell_list, skin)
                builds += 1
            _pair_forces(X_out, U_out, W_out, R, m, box, periodic, mmax, pairs, yeff, damping, mu,
                         v_reg, limit_force, F, T, nrm)
    return builds
