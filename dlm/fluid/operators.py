"""Discrete MAC operators: divergence, gradient, advection (Numba kernels).

Boundary conditions of the advection enter through ghost-padded x-planes of the velocity
(``ghost_source``): one ghost layer per side holding the periodic image, the no-slip ghost (minus
the interior value) of a tangential component, or the zero wall face of a normal component.  The
stencil then uses plain +-1 offsets with no branches.  The whole-field padded forms the tests
compare against are in tests/reference_kernels.py.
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
def ghost_source(a, c, n, wall):
    """(lo_src, hi_src, slo, shi): the ghost layers of component c along axis a are
    P[lo ghost] = slo * P[lo_src] and P[hi ghost] = shi * P[hi_src] (padded indices)."""
    if not wall:
        return n, 1, 1.0, 1.0                          # periodic images
    if c == a:
        # normal component: ghost high = face n (wall, 0); ghost low = face -1 = -face 1
        return 2, 1, -1.0, 0.0
    return 1, n, -1.0, -1.0                            # no-slip ghosts


@njit(cache=True, inline="always")
def _pad_plane(u, walls, i, S):
    """S (3, ny+2, nz+2) = plane i + 1 of the ghost-padded velocity, i = -1..nx (the x ghosts:
    sign x plane)."""
    n0, n1, n2 = u.shape[1], u.shape[2], u.shape[3]
    for c in range(3):
        src, sx = i, 1.0
        if i < 0 or i >= n0:
            xlo, xhi, sxlo, sxhi = ghost_source(0, c, n0, walls[0])
            src, sx = (xlo - 1, sxlo) if i < 0 else (xhi - 1, sxhi)
        zlo, zhi, szlo, szhi = ghost_source(2, c, n2, walls[2])
        ylo, yhi, sylo, syhi = ghost_source(1, c, n1, walls[1])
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
    """Conservative centred advection N_a = sum_b d(u_b u_a)/dx_b at the points of each component
    (second order on the uniform MAC grid; fluxes from arithmetic averages of neighbours), stored
    in N, and in the same pass the explicit update
        out = u - dt (a_new N + a_old N_old) + dt force
    (Adams-Bashforth 2 with variable step; a body force per component).  Wall faces of the normal
    component get N = 0 and stay 0.  Each of ``chunks`` slabs of x-planes pads the three planes
    i-1, i, i+1 it needs into a small ring (cache-resident); u itself is read by the neighbouring
    slabs, so the update goes to ``out``.  Bit for bit the whole-field padded form
    (tests/reference_kernels.py ``advect_and_update``)."""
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

