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
def subtract_gradient(u, phi, walls, h, scale, p=None, p_scale=1.0):
    """u -= scale * grad(phi) on the faces; wall faces (index 0 of a wall axis) stay zero.
    Given ``p`` (not phi), also p = p_scale * phi in the same pass (the pressure).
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
                f = phi[i, j, k]
                if p is not None:
                    p[i, j, k] = p_scale * f
                if gx:
                    u[0, i, j, k] -= c * (f - phi[im, j, k])
                if gy:
                    u[1, i, j, k] -= c * (f - phi[i, jm, k])
                if (not walls[2]) or k > 0:
                    u[2, i, j, k] -= c * (f - phi[i, j, km])
                v = max(abs(u[0, i, j, k]), abs(u[1, i, j, k]), abs(u[2, i, j, k]))
                m = max(m, v)
                bad += 0 if v < np.inf else 1
    return np.inf if bad > 0 else m


@njit(cache=True, inline="always")
def _ghost_src(a, c, n, wall):
    """(lo_src, hi_src, slo, shi): the ghost layers of component c along axis a are
    P[lo ghost] = slo * P[lo_src] and P[hi ghost] = shi * P[hi_src] (padded indices)."""
    if not wall:
        return n, 1, 1.0, 1.0                          # periodic images
    if c == a:
        # normal component: ghost high = face n (wall, 0); ghost low = face -1 = -face 1
        return 2, 1, -1.0, 0.0
    return 1, n, -1.0, -1.0                            # no-slip ghosts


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
            zlo, zhi, szlo, szhi = _ghost_src(2, c, n2, walls[2])
            ylo, yhi, sylo, syhi = _ghost_src(1, c, n1, walls[1])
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
            xlo, xhi, sxlo, sxhi = _ghost_src(0, c, n0, walls[0])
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


@njit(cache=True, inline="always")
def _pad_plane(u, walls, i, S):
    """S (3, ny+2, nz+2) = plane i + 1 of pad_velocity's P, i = -1..nx (the x ghosts: sign x plane)."""
    n0, n1, n2 = u.shape[1], u.shape[2], u.shape[3]
    for c in range(3):
        src, sx = i, 1.0
        if i < 0 or i >= n0:
            xlo, xhi, sxlo, sxhi = _ghost_src(0, c, n0, walls[0])
            src, sx = (xlo - 1, sxlo) if i < 0 else (xhi - 1, sxhi)
        zlo, zhi, szlo, szhi = _ghost_src(2, c, n2, walls[2])
        ylo, yhi, sylo, syhi = _ghost_src(1, c, n1, walls[1])
        for j in range(n1):
            J = j + 1
            for k in range(n2):
                S[c, J, k + 1] = sx * u[c, src, j, k]
            S[c, J, 0] = szlo * S[c, J, zlo]
            S[c, J, n2 + 1] = szhi * S[c, J, zhi]
        for k in range(n2 + 2):
            S[c, 0, k] = sylo * S[c, ylo, k]
            S[c, n1 + 1, k] = syhi * S[c, yhi, k]


@njit(cache=True, parallel=True)
def advect_update_planes(u, walls, h, N, N_old, a_new, a_old, dt, force, out, chunks):
    """advect_and_update without the padded copy P of the whole field (one full-array pass less,
    same numbers bit for bit): each of ``chunks`` slabs of x-planes pads the three planes i-1, i,
    i+1 it needs into a small ring (pad_velocity's values, cache-resident, with its padded strides)
    and writes u's update to ``out`` (u itself is read by the neighbouring slabs)."""
    n0, n1, n2 = N.shape[1], N.shape[2], N.shape[3]
    q = 0.25 / h
    f0, f1, f2 = dt * force[0], dt * force[1], dt * force[2]
    nch = max(1, min(n0, chunks))
    for t in prange(nch):
        i0, i1 = t * n0 // nch, (t + 1) * n0 // nch
        S = np.empty((3, 3, n1 + 2, n2 + 2))          # ring of padded planes, slot i % 3
        _pad_plane(u, walls, i0 - 1, S[(i0 - 1) % 3])
        _pad_plane(u, walls, i0, S[i0 % 3])
        for i in range(i0, i1):
            _pad_plane(u, walls, i + 1, S[(i + 1) % 3])
            Pm, P0, Pp = S[(i - 1) % 3], S[i % 3], S[(i + 1) % 3]
            skip0 = walls[0] and i == 0
            for j in range(n1):
                J = j + 1
                skip1 = walls[1] and j == 0
                # fluxes through the low z-face of the row's first point, then carried along k
                fz0 = (P0[2, J, 1] + Pm[2, J, 1]) * (P0[0, J, 0] + P0[0, J, 1])
                fz1 = (P0[2, J, 1] + P0[2, J - 1, 1]) * (P0[1, J, 0] + P0[1, J, 1])
                fz2 = (P0[2, J, 0] + P0[2, J, 1]) ** 2
                for k in range(n2):
                    K = k + 1
                    uc = P0[0, J, K]
                    gz0 = (P0[2, J, K + 1] + Pm[2, J, K + 1]) * (uc + P0[0, J, K + 1])
                    if skip0:
                        N[0, i, j, k] = 0.0
                        out[0, i, j, k] = uc
                    else:
                        acc = (uc + Pp[0, J, K]) ** 2 - (Pm[0, J, K] + uc) ** 2
                        acc += (P0[1, J + 1, K] + Pm[1, J + 1, K]) * (uc + P0[0, J + 1, K]) \
                            - (P0[1, J, K] + Pm[1, J, K]) * (P0[0, J - 1, K] + uc)
                        acc += gz0 - fz0
                        n_new = acc * q
                        N[0, i, j, k] = n_new
                        out[0, i, j, k] = uc + f0 - dt * (a_new * n_new + a_old * N_old[0, i, j, k])
                    fz0 = gz0
                    uc = P0[1, J, K]
                    gz1 = (P0[2, J, K + 1] + P0[2, J - 1, K + 1]) * (uc + P0[1, J, K + 1])
                    if skip1:
                        N[1, i, j, k] = 0.0
                        out[1, i, j, k] = uc
                    else:
                        acc = (uc + P0[1, J + 1, K]) ** 2 - (P0[1, J - 1, K] + uc) ** 2
                        acc += (Pp[0, J, K] + Pp[0, J - 1, K]) * (uc + Pp[1, J, K]) \
                            - (P0[0, J, K] + P0[0, J - 1, K]) * (Pm[1, J, K] + uc)
                        acc += gz1 - fz1
                        n_new = acc * q
                        N[1, i, j, k] = n_new
                        out[1, i, j, k] = uc + f1 - dt * (a_new * n_new + a_old * N_old[1, i, j, k])
                    fz1 = gz1
                    uc = P0[2, J, K]
                    gz2 = (uc + P0[2, J, K + 1]) ** 2
                    if walls[2] and k == 0:
                        N[2, i, j, k] = 0.0
                        out[2, i, j, k] = uc
                    else:
                        acc = gz2 - fz2
                        acc += (Pp[0, J, K] + Pp[0, J, K - 1]) * (uc + Pp[2, J, K]) \
                            - (P0[0, J, K] + P0[0, J, K - 1]) * (Pm[2, J, K] + uc)
                        acc += (P0[1, J + 1, K] + P0[1, J + 1, K - 1]) * (uc + P0[2, J + 1, K]) \
                            - (P0[1, J, K] + P0[1, J, K - 1]) * (P0[2, J - 1, K] + uc)
                        n_new = acc * q
                        N[2, i, j, k] = n_new
                        out[2, i, j, k] = uc + f2 - dt * (a_new * n_new + a_old * N_old[2, i, j, k])
                    fz2 = gz2
    return out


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

