"""Discrete MAC operators: divergence, gradient, Laplacian, advection (Numba kernels).

Boundary conditions enter through a ghost-padded copy of the velocity (``pad_velocity``): one
ghost layer per side holding the periodic image, the no-slip ghost (minus the interior value) of a
tangential component, or the zero wall face of a normal component.  The stencil kernels then use
plain +-1 offsets with no branches.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange


@njit(cache=True, parallel=True)
def divergence(u, walls, h, out):
    """Cell-centred divergence; the face beyond the last cell is face 0 (periodic) or a wall (0)."""
    nx, ny, nz = out.shape
    inv = 1.0 / h
    for i in prange(nx):
        ip = i + 1
        fx = 1.0
        if ip == nx:
            ip = 0
            fx = 0.0 if walls[0] else 1.0
        for j in range(ny):
            jp = j + 1
            fy = 1.0
            if jp == ny:
                jp = 0
                fy = 0.0 if walls[1] else 1.0
            for k in range(nz):
                kp = k + 1
                fz = 1.0
                if kp == nz:
                    kp = 0
                    fz = 0.0 if walls[2] else 1.0
                out[i, j, k] = (fx * u[0, ip, j, k] - u[0, i, j, k]
                                + fy * u[1, i, jp, k] - u[1, i, j, k]
                                + fz * u[2, i, j, kp] - u[2, i, j, k]) * inv
    return out


@njit(cache=True, parallel=True)
def subtract_gradient(u, phi, walls, h, scale):
    """u -= scale * grad(phi) on the faces; wall faces (index 0 of a wall axis) stay zero.
    Returns max |u| of the result (the CFL limit needs it; NaN/inf give inf)."""
    nx, ny, nz = phi.shape
    c = scale / h
    m = 0.0
    bad = 0
    for i in prange(nx):
        im = i - 1 if i > 0 else nx - 1
        gx = not (walls[0] and i == 0)
        for j in range(ny):
            jm = j - 1 if j > 0 else ny - 1
            gy = not (walls[1] and j == 0)
            for k in range(nz):
                km = k - 1 if k > 0 else nz - 1
                p = phi[i, j, k]
                if gx:
                    u[0, i, j, k] -= c * (p - phi[im, j, k])
                if gy:
                    u[1, i, j, k] -= c * (p - phi[i, jm, k])
                if (not walls[2]) or k > 0:
                    u[2, i, j, k] -= c * (p - phi[i, j, km])
                v = max(abs(u[0, i, j, k]), abs(u[1, i, j, k]), abs(u[2, i, j, k]))
                m = max(m, v)
                bad += 0 if v < np.inf else 1
    return np.inf if bad > 0 else m


@njit(cache=True, parallel=True)
def pad_velocity(u, walls, P):
    """Fill P (3, nx+2, ny+2, nz+2) with u and its ghosts (see module docstring)."""
    n0, n1, n2 = u.shape[1], u.shape[2], u.shape[3]
    for c in range(3):
        for i in prange(n0):
            for j in range(n1):
                for k in range(n2):
                    P[c, i + 1, j + 1, k + 1] = u[c, i, j, k]
    n = (n0, n1, n2)
    # ghost layers, one axis after the other so that edges and corners get consistent values
    for a in range(3):
        for c in range(3):
            if not walls[a]:
                lo_src, hi_src, slo, shi = n[a], 1, 1.0, 1.0      # periodic images
            elif c == a:
                # normal component: ghost high = face n (wall, 0); ghost low = face -1 = -face 1
                lo_src, hi_src, slo, shi = 2, 1, -1.0, 0.0
            else:
                lo_src, hi_src, slo, shi = 1, n[a], -1.0, -1.0    # no-slip ghosts
            if a == 0:
                for j in range(n1 + 2):
                    for k in range(n2 + 2):
                        P[c, 0, j, k] = slo * P[c, lo_src, j, k]
                        P[c, n0 + 1, j, k] = shi * P[c, hi_src, j, k]
            elif a == 1:
                for i in range(n0 + 2):
                    for k in range(n2 + 2):
                        P[c, i, 0, k] = slo * P[c, i, lo_src, k]
                        P[c, i, n1 + 1, k] = shi * P[c, i, hi_src, k]
            else:
                for i in range(n0 + 2):
                    for j in range(n1 + 2):
                        P[c, i, j, 0] = slo * P[c, i, j, lo_src]
                        P[c, i, j, n2 + 1] = shi * P[c, i, j, hi_src]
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
    the inner loop over k has no branches."""
    n0, n1, n2 = N.shape[1], N.shape[2], N.shape[3]
    q = 0.25 / h
    f0, f1, f2 = dt * force[0], dt * force[1], dt * force[2]
    for i in prange(n0):
        I = i + 1
        skip0 = walls[0] and i == 0
        for j in range(n1):
            J = j + 1
            skip1 = walls[1] and j == 0
            for k in range(n2):
                K = k + 1
                # component x at the low x-face of cell (i, j, k)
                uc = P[0, I, J, K]
                if skip0:
                    N[0, i, j, k] = 0.0
                else:
                    acc = (uc + P[0, I + 1, J, K]) ** 2 - (P[0, I - 1, J, K] + uc) ** 2
                    acc += (P[1, I, J + 1, K] + P[1, I - 1, J + 1, K]) * (uc + P[0, I, J + 1, K]) \
                        - (P[1, I, J, K] + P[1, I - 1, J, K]) * (P[0, I, J - 1, K] + uc)
                    acc += (P[2, I, J, K + 1] + P[2, I - 1, J, K + 1]) * (uc + P[0, I, J, K + 1]) \
                        - (P[2, I, J, K] + P[2, I - 1, J, K]) * (P[0, I, J, K - 1] + uc)
                    n_new = acc * q
                    N[0, i, j, k] = n_new
                    u[0, i, j, k] = uc + f0 - dt * (a_new * n_new + a_old * N_old[0, i, j, k])
                # component y
                uc = P[1, I, J, K]
                if skip1:
                    N[1, i, j, k] = 0.0
                else:
                    acc = (uc + P[1, I, J + 1, K]) ** 2 - (P[1, I, J - 1, K] + uc) ** 2
                    acc += (P[0, I + 1, J, K] + P[0, I + 1, J - 1, K]) * (uc + P[1, I + 1, J, K]) \
                        - (P[0, I, J, K] + P[0, I, J - 1, K]) * (P[1, I - 1, J, K] + uc)
                    acc += (P[2, I, J, K + 1] + P[2, I, J - 1, K + 1]) * (uc + P[1, I, J, K + 1]) \
                        - (P[2, I, J, K] + P[2, I, J - 1, K]) * (P[1, I, J, K - 1] + uc)
                    n_new = acc * q
                    N[1, i, j, k] = n_new
                    u[1, i, j, k] = uc + f1 - dt * (a_new * n_new + a_old * N_old[1, i, j, k])
                # component z
                uc = P[2, I, J, K]
                if walls[2] and k == 0:
                    N[2, i, j, k] = 0.0
                else:
                    acc = (uc + P[2, I, J, K + 1]) ** 2 - (P[2, I, J, K - 1] + uc) ** 2
                    acc += (P[0, I + 1, J, K] + P[0, I + 1, J, K - 1]) * (uc + P[2, I + 1, J, K]) \
                        - (P[0, I, J, K] + P[0, I, J, K - 1]) * (P[2, I - 1, J, K] + uc)
                    acc += (P[1, I, J + 1, K] + P[1, I, J + 1, K - 1]) * (uc + P[2, I, J + 1, K]) \
                        - (P[1, I, J, K] + P[1, I, J, K - 1]) * (P[2, I, J - 1, K] + uc)
                    n_new = acc * q
                    N[2, i, j, k] = n_new
                    u[2, i, j, k] = uc + f2 - dt * (a_new * n_new + a_old * N_old[2, i, j, k])
    return u


@njit(cache=True, parallel=True)
def max_abs(f):
    """max |f|; returns inf if any entry is NaN or infinite (so a blown-up field is noticed)."""
    g = f.ravel()
    m = 0.0
    bad = 0
    for i in prange(g.size):
        v = abs(g[i])
        m = max(m, v)
        bad += 0 if v < np.inf else 1        # NaN fails the comparison too
    return np.inf if bad > 0 else m
