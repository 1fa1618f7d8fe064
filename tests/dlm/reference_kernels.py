"""Whole-field reference forms of dlm's fluid kernels, for the tests only: the ghost-padded copy of
the velocity (``pad_velocity``), the explicit MAC Laplacian on it and the padded advection that
dlm/fluid/operators.py ``advect_update_planes`` reproduces plane by plane."""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from dlm.fluid.operators import ghost_source


@njit(cache=True, parallel=True)
def pad_velocity(u, walls, P):
    """Fill P (3, nx+2, ny+2, nz+2) with u and its ghosts (see module docstring).  Two passes:
    per x-plane the interior rows with their z ghosts, then the y ghost rows (so the y-z edges hold
    the product of both signs); then the x ghost planes, copied whole from their source planes.
    Every ghost value is (product of +-1 or 0 signs) x an interior value."""
    n0, n1, n2 = u.shape[1], u.shape[2], u.shape[3]
    for i in prange(n0):
        I = i + 1
        for c in range(3):
            zlo, zhi, szlo, szhi = ghost_source(2, c, n2, walls[2])
            ylo, yhi, sylo, syhi = ghost_source(1, c, n1, walls[1])
            for j in range(n1):
                J = j + 1
                for k in range(n2):
                    P[c, I, J, k + 1] = u[c, i, j, k]
                P[c, I, J, 0] = szlo * P[c, I, J, zlo]
                P[c, I, J, n2 + 1] = szhi * P[c, I, J, zhi]
            for k in range(n2 + 2):
                P[c, I, 0, k] = sylo * P[c, I, ylo, k]
                P[c, I, n1 + 1, k] = syhi * P[c, I, yhi, k]
    for j in prange(n1 + 2):
        for c in range(3):
            xlo, xhi, sxlo, sxhi = ghost_source(0, c, n0, walls[0])
            for k in range(n2 + 2):
                P[c, 0, j, k] = sxlo * P[c, xlo, j, k]
                P[c, n0 + 1, j, k] = sxhi * P[c, xhi, j, k]
    return P


def padded_shape(grid):
    return (3,) + tuple(n + 2 for n in grid.n)


@njit(cache=True, parallel=True)
def laplacian_padded(P, walls, h, out):
    """MAC Laplacian of each velocity component with its boundary conditions (explicit form,
    for tests and diagnostics; the solver inverts it with fastsolve).  Wall faces get 0."""
    n0, n1, n2 = out.shape[1], out.shape[2], out.shape[3]
    inv = 1.0 / (h * h)
    for c in range(3):
        for i in prange(n0):
            for j in range(n1):
                for k in range(n2):
                    if (c == 0 and walls[0] and i == 0) or (c == 1 and walls[1] and j == 0) \
                            or (c == 2 and walls[2] and k == 0):
                        out[c, i, j, k] = 0.0
                        continue
                    I, J, K = i + 1, j + 1, k + 1
                    out[c, i, j, k] = (P[c, I - 1, J, K] + P[c, I + 1, J, K] + P[c, I, J - 1, K]
                                       + P[c, I, J + 1, K] + P[c, I, J, K - 1] + P[c, I, J, K + 1]
                                       - 6.0 * P[c, I, J, K]) * inv
    return out


@njit(cache=True, parallel=True)
def advect_and_update(P, walls, h, N, N_old, a_new, a_old, dt, force, u):
    """Conservative centred advection N_a = sum_b d(u_b u_a)/dx_b at the points of each component
    (second order on the uniform MAC grid; fluxes from arithmetic averages of neighbours, read from
    the ghost-padded copy P of u), stored in N, and in the same pass the explicit update
        u <- u - dt (a_new N + a_old N_old) + dt force
    (Adams-Bashforth 2 with variable step; a body force per component).  Wall faces of the
    normal component get N = 0 and stay 0 in u.  The three components are written out so that
    the inner loop over k has no branches; the flux through the low z-face of each point is
    the high one of the point before, carried along k (the same products, bit for bit)."""
    n0, n1, n2 = N.shape[1], N.shape[2], N.shape[3]
    q = 0.25 / h
    f0, f1, f2 = dt * force[0], dt * force[1], dt * force[2]
    for i in prange(n0):
        I = i + 1
        skip0 = walls[0] and i == 0
        for j in range(n1):
            J = j + 1
            skip1 = walls[1] and j == 0
            # fluxes through the low z-face of the row's first point, then carried along k
            fz0 = (P[2, I, J, 1] + P[2, I - 1, J, 1]) * (P[0, I, J, 0] + P[0, I, J, 1])
            fz1 = (P[2, I, J, 1] + P[2, I, J - 1, 1]) * (P[1, I, J, 0] + P[1, I, J, 1])
            fz2 = (P[2, I, J, 0] + P[2, I, J, 1]) ** 2
            for k in range(n2):
                K = k + 1
                uc = P[0, I, J, K]
                gz0 = (P[2, I, J, K + 1] + P[2, I - 1, J, K + 1]) * (uc + P[0, I, J, K + 1])
                if skip0:
                    N[0, i, j, k] = 0.0
                else:
                    acc = (uc + P[0, I + 1, J, K]) ** 2 - (P[0, I - 1, J, K] + uc) ** 2
                    acc += (P[1, I, J + 1, K] + P[1, I - 1, J + 1, K]) * (uc + P[0, I, J + 1, K]) \
                        - (P[1, I, J, K] + P[1, I - 1, J, K]) * (P[0, I, J - 1, K] + uc)
                    acc += gz0 - fz0
                    n_new = acc * q
                    N[0, i, j, k] = n_new
                    u[0, i, j, k] = uc + f0 - dt * (a_new * n_new + a_old * N_old[0, i, j, k])
                fz0 = gz0
                uc = P[1, I, J, K]
                gz1 = (P[2, I, J, K + 1] + P[2, I, J - 1, K + 1]) * (uc + P[1, I, J, K + 1])
                if skip1:
                    N[1, i, j, k] = 0.0
                else:
                    acc = (uc + P[1, I, J + 1, K]) ** 2 - (P[1, I, J - 1, K] + uc) ** 2
                    acc += (P[0, I + 1, J, K] + P[0, I + 1, J - 1, K]) * (uc + P[1, I + 1, J, K]) \
                        - (P[0, I, J, K] + P[0, I, J - 1, K]) * (P[1, I - 1, J, K] + uc)
                    acc += gz1 - fz1
                    n_new = acc * q
                    N[1, i, j, k] = n_new
                    u[1, i, j, k] = uc + f1 - dt * (a_new * n_new + a_old * N_old[1, i, j, k])
                fz1 = gz1
                uc = P[2, I, J, K]
                gz2 = (uc + P[2, I, J, K + 1]) ** 2
                if walls[2] and k == 0:
                    N[2, i, j, k] = 0.0
                else:
                    acc = gz2 - fz2
                    acc += (P[0, I + 1, J, K] + P[0, I + 1, J, K - 1]) * (uc + P[2, I + 1, J, K]) \
                        - (P[0, I, J, K] + P[0, I, J, K - 1]) * (P[2, I - 1, J, K] + uc)
                    acc += (P[1, I, J + 1, K] + P[1, I, J + 1, K - 1]) * (uc + P[2, I, J + 1, K]) \
                        - (P[1, I, J, K] + P[1, I, J, K - 1]) * (P[2, I, J - 1, K] + uc)
                    n_new = acc * q
                    N[2, i, j, k] = n_new
                    u[2, i, j, k] = uc + f2 - dt * (a_new * n_new + a_old * N_old[2, i, j, k])
                fz2 = gz2
    return u


def wall_velocity(rng, n, walls):
    """A random velocity (3, *n) from ``rng`` with each wall-normal component zero on its first face
    (the wall), as the MAC grid stores it."""
    u = rng.standard_normal((3,) + tuple(n))
    for a in range(3):
        if walls[a]:
            np.moveaxis(u[a], a, 0)[0] = 0.0
    return u
