"""Rigid-body constraint step (thesis eqs 29-30) in closed form.

With the L2 inner product and the viscous fraction gamma of this step set to zero, eq. 30 is a
least-squares projection of the fluid velocity in each particle's footprint onto rigid motions,
weighted by the fluid mass there and by the particle's excess mass/inertia:

    minimise  sum_points rho_L phi h^3 |u - (U + w x r)|^2
              + m_e |U - U_pred|^2 + I_e |w - w_pred|^2 ,   m_e = (rho_p - rho_L) V,
                                                          I_e = (rho_p - rho_L)(8 pi/15) R^5

over (U, w): a 6 x 6 linear system per particle.  Its first three rows read
    (rho_L V_h + m_e) U + rho_L sum phi (w x r) h^3 = rho_L sum phi u h^3 + m_e U_pred
i.e. the particle's momentum is the fluid momentum in its footprint plus the excess mass times the
predicted velocity (docs/design.md, "Constraint"; with the discrete V_h).  The velocity is then
set to  u <- (1 - phi) u + phi (U + w x r).  Using the discrete sums makes the total momentum of
fluid + particles (rho_L sum u h^3 + sum m_e U) exactly conserved by the step, and angular
momentum as well (as long as footprints do not overlap).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .geometry import index_range, smoothed_indicator, sphere_inertia_per_density, sphere_volume


@njit(cache=True, inline="always")
def _row(c, rx, ry, rz, J):
    """J = [e_c, r x e_c]: (U + w x r)_c = J . (U, w)."""
    for q in range(6):
        J[q] = 0.0
    J[c] = 1.0
    if c == 0:
        J[4] = rz
        J[5] = -ry
    elif c == 1:
        J[3] = -rz
        J[5] = rx
    else:
        J[3] = ry
        J[4] = -rx


@njit(cache=True, inline="always")
def _wrap(i, n):
    """i % n, without the integer division for the usual 0 <= i < n."""
    if 0 <= i < n:
        return i
    return i % n


@njit(cache=True, inline="always")
def _k_window(q, R, x, h, o, lo, hi):
    """Indices k in [lo, hi] of a row at squared distance q from the centre that can lie inside
    the sphere (phi > 0 needs |r| < R); one cell of margin, so the skipped points are exactly those
    with phi = 0."""
    rz = math.sqrt(max(R * R - q, 0.0))
    return max(lo, int(math.floor((x - rz) / h - o)) - 1), min(hi, int(math.ceil((x + rz) / h - o)) + 1)


@njit(cache=True, inline="always")
def _charge(p, X, h, rho_l, ml_ijk, ml_val, ml_start, FT):
    """FT[p] = sum rho_L h^3 Lam_c J_c over the stored multipliers of particle p (J_c = [e_c, r x e_c],
    r about X[p]): the force and torque the multipliers exerted on the fluid."""
    h3 = h * h * h
    J = np.empty(6)
    for q in range(6):
        FT[p, q] = 0.0
    for c in range(3):
        o0 = 0.0 if c == 0 else 0.5
        o1 = 0.0 if c == 1 else 0.5
        o2 = 0.0 if c == 2 else 0.5
        for e in range(ml_start[c, p], ml_start[c, p + 1]):
            lam = ml_val[c, e]
            _row(c, (ml_ijk[c, e, 0] + o0) * h - X[p, 0], (ml_ijk[c, e, 1] + o1) * h - X[p, 1],
                 (ml_ijk[c, e, 2] + o2) * h - X[p, 2], J)
            for q in range(6):
                FT[p, q] += rho_l * h3 * lam * J[q]


@njit(cache=True, parallel=True)
def footprint_moments(u, X, R, w, h, n, walls, rho_l, A, b, Vh, memory, ml_ijk, ml_val, ml_start, FT):
    """Per particle: A = sum rho_L phi h^3 J J^T, b = sum rho_L phi h^3 u_c J, Vh[c] = sum phi h^3;
    with ``memory`` also FT, the charge of the stored multipliers (_charge), in the same pass.
    J_c = [e_c, r x e_c] has three nonzero entries (1, j1, j2) at (q0, q1, q2) (see _row): the
    3 x 3 block of A and the 3 entries of b they touch are summed in scalars, in point order."""
    h3 = h * h * h
    for p in prange(X.shape[0]):
        for q in range(6):
            b[p, q] = 0.0
            for s in range(6):
                A[p, q, s] = 0.0
        for c in range(3):
            reach = R[p, c]
            o0 = 0.0 if c == 0 else 0.5
            o1 = 0.0 if c == 1 else 0.5
            o2 = 0.0 if c == 2 else 0.5
            q0, q1, q2 = (0, 4, 5) if c == 0 else ((1, 3, 5) if c == 1 else (2, 3, 4))
            a00, a01, a02 = A[p, q0, q0], A[p, q0, q1], A[p, q0, q2]
            a10, a11, a12 = A[p, q1, q0], A[p, q1, q1], A[p, q1, q2]
            a20, a21, a22 = A[p, q2, q0], A[p, q2, q1], A[p, q2, q2]
            b0, b1, b2 = b[p, q0], b[p, q1], b[p, q2]
            vh = 0.0
            lo0, hi0 = index_range(X[p, 0], reach, h, o0)
            lo1, hi1 = index_range(X[p, 1], reach, h, o1)
            lo2, hi2 = index_range(X[p, 2], reach, h, o2)
            for i in range(lo0, hi0 + 1):
                if walls[0] and (i < 0 or i >= n[0] or (c == 0 and i == 0)):
                    continue
                rx = (i + o0) * h - X[p, 0]
                for j in range(lo1, hi1 + 1):
                    if walls[1] and (j < 0 or j >= n[1] or (c == 1 and j == 0)):
                        continue
                    ry = (j + o1) * h - X[p, 1]
                    r2 = rx * rx + ry * ry
                    if math.sqrt(r2) >= reach:         # the whole row is outside: phi = 0
                        continue
                    klo, khi = _k_window(r2, reach, X[p, 2], h, o2, lo2, hi2)
                    for k in range(klo, khi + 1):
                        if walls[2] and (k < 0 or k >= n[2] or (c == 2 and k == 0)):
                            continue
                        rz = (k + o2) * h - X[p, 2]
                        phi = smoothed_indicator(reach - math.sqrt(r2 + rz * rz), w)
                        if phi == 0.0:
                            continue
                        if c == 0:
                            j1, j2 = rz, -ry
                        elif c == 1:
                            j1, j2 = -rz, rx
                        else:
                            j1, j2 = ry, -rx
                        wt = rho_l * phi * h3
                        vh += phi * h3
                        uc = u[c, _wrap(i, n[0]), _wrap(j, n[1]), _wrap(k, n[2])]
                        # A[q, s] += (wt J_q) J_s, b[q] += (wt u_c) J_q
                        t1, t2 = wt * j1, wt * j2
                        a00 += wt
                        a01 += wt * j1
                        a02 += wt * j2
                        a10 += t1
                        a11 += t1 * j1
                        a12 += t1 * j2
                        a20 += t2
                        a21 += t2 * j1
                        a22 += t2 * j2
                        wu = wt * uc
                        b0 += wu
                        b1 += wu * j1
                        b2 += wu * j2
            A[p, q0, q0], A[p, q0, q1], A[p, q0, q2] = a00, a01, a02
            A[p, q1, q0], A[p, q1, q1], A[p, q1, q2] = a10, a11, a12
            A[p, q2, q0], A[p, q2, q1], A[p, q2, q2] = a20, a21, a22
            b[p, q0], b[p, q1], b[p, q2] = b0, b1, b2
            Vh[p, c] = vh
        if memory:
            _charge(p, X, h, rho_l, ml_ijk, ml_val, ml_start, FT)
    return A, b, Vh


@njit(cache=True, inline="always")
def rigid_component(c, U, W, p, rx, ry, rz):
    """Component c of U_p + W_p x r at the offset r = (rx, ry, rz) from particle p's centre."""
    if c == 0:
        return U[p, 0] + W[p, 1] * rz - W[p, 2] * ry
    if c == 1:
        return U[p, 1] + W[p, 2] * rx - W[p, 0] * rz
    return U[p, 2] + W[p, 0] * ry - W[p, 1] * rx


@njit(cache=True, inline="always")
def _point_ok(i, j, k, c, n, walls):
    """Grid point of component c exists (inside the walls, not a wall face)."""
    if walls[0] and (i < 0 or i >= n[0] or (c == 0 and i == 0)):
        return False
    if walls[1] and (j < 0 or j >= n[1] or (c == 1 and j == 0)):
        return False
    if walls[2] and (k < 0 or k >= n[2] or (c == 2 and k == 0)):
        return False
    return True


@njit(cache=True, parallel=True)
def apply_memory_force(u, ml_ijk, ml_val, ml_start, dt, n):
    """u += dt * Lam: each particle's multiplier of the previous step, held at fixed grid points
    (the nonzero entries of the multiplier boxes, listed per component in particle and box order).
    Parallel over the three components (each writes only its own array)."""
    for c in prange(3):
        for e in range(ml_start[c, ml_start.shape[1] - 1]):
            i, j, k = ml_ijk[c, e, 0], ml_ijk[c, e, 1], ml_ijk[c, e, 2]
            u[c, _wrap(i, n[0]), _wrap(j, n[1]), _wrap(k, n[2])] += dt * ml_val[c, e]
    return u


@njit(cache=True, parallel=True)
def list_memory(Lam, lo, n, walls, ml_ijk, ml_val, ml_start):
    """The list of nonzero multipliers (unwrapped point, value) that apply_memory_force and _charge
    read, rebuilt from the boxes Lam at lo (after a restart; impose_rigid_motion keeps it otherwise)."""
    B = Lam.shape[2]
    for c in prange(3):
        e = 0
        for p in range(Lam.shape[0]):
            ml_start[c, p] = e
            for bi in range(B):
                i = lo[p, c, 0] + bi
                for bj in range(B):
                    j = lo[p, c, 1] + bj
                    for bk in range(B):
                        k = lo[p, c, 2] + bk
                        lam = Lam[p, c, bi, bj, bk]
                        if lam != 0.0 and _point_ok(i, j, k, c, n, walls):
                            ml_ijk[c, e, 0], ml_ijk[c, e, 1], ml_ijk[c, e, 2] = i, j, k
                            ml_val[c, e] = lam
                            e += 1
        ml_start[c, Lam.shape[0]] = e


@njit(cache=True)
def add_to_boxes(part, comp, unwrapped, lam, lo, Lam, Inc, increment):
    """Lam[part, comp] (and Inc, with increment) += lam at the unwrapped points, if every box
    holds its points; returns whether it did (nothing is added otherwise)."""
    B = Lam.shape[2]
    for e in range(lam.shape[0]):
        for q in range(3):
            b = unwrapped[e, q] - lo[part[e], comp[e], q]
            if b < 0 or b >= B:
                return False
    for e in range(lam.shape[0]):
        p, c = part[e], comp[e]
        bi, bj, bk = (unwrapped[e, 0] - lo[p, c, 0], unwrapped[e, 1] - lo[p, c, 1],
                      unwrapped[e, 2] - lo[p, c, 2])
        Lam[p, c, bi, bj, bk] += lam[e]
        if increment:
            Inc[p, c, bi, bj, bk] += lam[e]
    return True


@njit(cache=True, parallel=True)
def volume_radii(X, R_target, h, out):
    """out[p, c]: the radius of a sharp footprint of component c's points around X[p] that holds
    as many points as a sphere of radius R_target[p] holds cells (round(4/3 pi R^3 / h^3)):
    halfway between the k-th and (k+1)-th nearest point.  The footprint's volume is then the same
    wherever the centre sits relative to the cells (docs/scheme.md)."""
    for p in prange(X.shape[0]):
        Rt = R_target[p]
        k = int(round(4.0 / 3.0 * math.pi * Rt ** 3 / h ** 3))
        m = int(math.ceil(Rt / h)) + 2
        for c in range(3):
            o0 = 0.0 if c == 0 else 0.5
            o1 = 0.0 if c == 1 else 0.5
            o2 = 0.0 if c == 2 else 0.5
            i0 = int(math.floor(X[p, 0] / h - o0))
            j0 = int(math.floor(X[p, 1] / h - o1))
            k0 = int(math.floor(X[p, 2] / h - o2))
            d = np.empty((2 * m + 2) ** 3)
            e = 0
            for i in range(i0 - m, i0 + m + 2):
                dx = (i + o0) * h - X[p, 0]
                for j in range(j0 - m, j0 + m + 2):
                    dy = (j + o1) * h - X[p, 1]
                    for kk in range(k0 - m, k0 + m + 2):
                        dz = (kk + o2) * h - X[p, 2]
                        d[e] = math.sqrt(dx * dx + dy * dy + dz * dz)
                        e += 1
            d = np.sort(d[:e])
            out[p, c] = 0.5 * (d[k - 1] + d[k]) if k >= 1 else 0.5 * d[0]
    return out


@njit(cache=True, parallel=True)
def shift_memory(Lam, D, tmp):
    """Moves each particle's multiplier box with the particle: box p, component c, becomes the
    trilinear interpolation of itself at the points shifted by -D[p] (D in cells), i.e. the
    multipliers keep their place relative to the particle's centre.  The integer parts of D shift
    the box origin lo (done by the caller), the fraction f interpolates: new[b] = sum_e w_e old[b - e], e in {0, 1}^3, w = f or 1 - f.
    Trilinear weights are non-negative and sum to one: the total (the force) is kept, up to the
    box's zero rim."""
    B = Lam.shape[2]
    for p in prange(Lam.shape[0]):
        m = np.empty(3, dtype=np.int64)
        f = np.empty(3)
        for a in range(3):
            m[a] = int(math.floor(D[p, a]))
            f[a] = D[p, a] - m[a]
        for c in range(3):
            if f[0] == 0.0 and f[1] == 0.0 and f[2] == 0.0:
                continue
            for bi in range(B):
                for bj in range(B):
                    for bk in range(B):
                        s = 0.0
                        for ei in range(2):
                            oi = bi - ei
                            if oi < 0:
                                continue
                            wi = f[0] if ei else 1.0 - f[0]
                            for ej in range(2):
                                oj = bj - ej
                                if oj < 0:
                                    continue
                                wj = wi * (f[1] if ej else 1.0 - f[1])
                                for ek in range(2):
                                    ok = bk - ek
                                    if ok < 0:
                                        continue
                                    s += wj * (f[2] if ek else 1.0 - f[2]) * Lam[p, c, oi, oj, ok]
                        tmp[p, bi, bj, bk] = s
            for bi in range(B):
                for bj in range(B):
                    for bk in range(B):
                        Lam[p, c, bi, bj, bk] = tmp[p, bi, bj, bk]


@njit(cache=True, parallel=True)
def clear_outside(Lam, lo, X, R, w, h, L, periodic):
    """Zeroes each particle's stored multipliers at the points outside its footprint about X
    (radius R[p, c], indicator width w); box points are placed relative to X modulo the period L
    of the periodic axes."""
    B = Lam.shape[2]
    for p in prange(Lam.shape[0]):
        for c in range(3):
            o = (0.0 if c == 0 else 0.5, 0.0 if c == 1 else 0.5, 0.0 if c == 2 else 0.5)
            for bi in range(B):
                rx = (lo[p, c, 0] + bi + o[0]) * h - X[p, 0]
                if periodic[0]:
                    rx -= L[0] * math.floor(rx / L[0] + 0.5)
                for bj in range(B):
                    ry = (lo[p, c, 1] + bj + o[1]) * h - X[p, 1]
                    if periodic[1]:
                        ry -= L[1] * math.floor(ry / L[1] + 0.5)
                    for bk in range(B):
                        rz = (lo[p, c, 2] + bk + o[2]) * h - X[p, 2]
                        if periodic[2]:
                            rz -= L[2] * math.floor(rz / L[2] + 0.5)
                        if smoothed_indicator(R[p, c] - math.sqrt(rx * rx + ry * ry + rz * rz), w) == 0.0:
                            Lam[p, c, bi, bj, bk] = 0.0


@njit(cache=True, parallel=True)
def impose_rigid_motion(u, X, R, U, W, w, h, n, walls, Lam, Inc, lo, dt, memory, ml_ijk, ml_val, ml_start):
    """u <- (1 - phi) u + phi (U + W x r) in every footprint (particles in turn, so overlapping
    footprints see each other's update).  With ``memory``, each particle's multiplier box is moved
    to its new footprint, cleared outside it, and incremented by this step's correction / dt; its
    nonzero entries are listed for the next step (list_memory's format).  Inc, the increment of
    the stored multipliers over this step (Inc <- Inc + correction / dt, Inc holding beta times
    the last increment on entry: RigidBodyConstraint.apply_memory), moves with Lam.
    Parallel over the three components (each writes only its own arrays)."""
    B = Lam.shape[2]
    for c in prange(3):
        buf = np.zeros((B, B, B))
        binc = np.zeros((B, B, B))
        e = 0
        for p in range(X.shape[0]):
            ml_start[c, p] = e
            reach = R[p, c]
            o0 = 0.0 if c == 0 else 0.5
            o1 = 0.0 if c == 1 else 0.5
            o2 = 0.0 if c == 2 else 0.5
            lo0, hi0 = index_range(X[p, 0], reach, h, o0)
            lo1, hi1 = index_range(X[p, 1], reach, h, o1)
            lo2, hi2 = index_range(X[p, 2], reach, h, o2)
            s0, s1, s2 = lo0 - lo[p, c, 0], lo1 - lo[p, c, 1], lo2 - lo[p, c, 2]
            buf[:] = 0.0
            binc[:] = 0.0
            for bi in range(min(B, hi0 - lo0 + 1)):
                i = lo0 + bi
                rx = (i + o0) * h - X[p, 0]
                for bj in range(min(B, hi1 - lo1 + 1)):
                    j = lo1 + bj
                    ry = (j + o1) * h - X[p, 1]
                    q2 = rx * rx + ry * ry
                    if math.sqrt(q2) >= reach:         # the whole row is outside: phi = 0
                        continue
                    klo, khi = _k_window(q2, reach, X[p, 2], h, o2, lo2, lo2 + min(B, hi2 - lo2 + 1) - 1)
                    for bk in range(klo - lo2, khi - lo2 + 1):
                        k = lo2 + bk
                        if not _point_ok(i, j, k, c, n, walls):
                            continue
                        rz = (k + o2) * h - X[p, 2]
                        phi = smoothed_indicator(reach - math.sqrt(q2 + rz * rz), w)
                        if phi == 0.0:
                            continue
                        rigid = rigid_component(c, U, W, p, rx, ry, rz)
                        ii, jj, kk = _wrap(i, n[0]), _wrap(j, n[1]), _wrap(k, n[2])
                        delta = phi * (rigid - u[c, ii, jj, kk])
                        u[c, ii, jj, kk] += delta
                        if memory:
                            old = 0.0
                            oldinc = 0.0
                            oi, oj, ok = bi + s0, bj + s1, bk + s2
                            if 0 <= oi < B and 0 <= oj < B and 0 <= ok < B:
                                old = Lam[p, c, oi, oj, ok]
                                oldinc = Inc[p, c, oi, oj, ok]
                            lam = old + delta / dt
                            buf[bi, bj, bk] = lam
                            binc[bi, bj, bk] = oldinc + delta / dt
                            if lam != 0.0:
                                ml_ijk[c, e, 0], ml_ijk[c, e, 1], ml_ijk[c, e, 2] = i, j, k
                                ml_val[c, e] = lam
                                e += 1
            if memory:
                Lam[p, c] = buf
                Inc[p, c] = binc
                lo[p, c, 0], lo[p, c, 1], lo[p, c, 2] = lo0, lo1, lo2
        ml_start[c, X.shape[0]] = e
    return u


@njit(cache=True)
def solve_rigid_velocities(A, b, FT, m_e, I_e, U_pred, W_pred, free, U_set, dt, memory, U, W, x):
    """Per particle: (A + diag(m_e, I_e)) x = b + (m_e U_pred, I_e W_pred) - dt FT  (free ones);
    non-free ones keep U = U_set, W = 0."""
    M = np.empty((6, 6))
    rhs = np.empty(6)
    for p in range(A.shape[0]):
        if not free[p]:
            for q in range(3):
                U[p, q] = U_set[p, q]
                W[p, q] = 0.0
                x[p, q] = U_set[p, q]
                x[p, q + 3] = 0.0
            continue
        for q in range(6):
            rhs[q] = b[p, q] - (dt * FT[p, q] if memory else 0.0)
            for r in range(6):
                M[q, r] = A[p, q, r]
        for q in range(3):
            M[q, q] += m_e[p]
            M[q + 3, q + 3] += I_e[p]
            rhs[q] += m_e[p] * U_pred[p, q]
            rhs[q + 3] += I_e[p] * W_pred[p, q]
        sol = np.linalg.solve(M, rhs)
        for q in range(3):
            U[p, q] = sol[q]
            W[p, q] = sol[q + 3]
        for q in range(6):
            x[p, q] = sol[q]


class RigidBodyConstraint:
    """Closed-form constraint step for all particles (see module docstring).

    ``memory`` (default on): each particle keeps the multiplier of its last constraint step
    (lambda / rho_L, an acceleration field on the grid points of its footprint) and the next step
    applies it to the fluid as a body force before the viscous and projection solves, charging
    the particle the opposite force (like the "alpha coupling" of DLM/FD codes).  Without it the
    fluid inside a fixed sphere is freed by every viscous step and the sphere leaks by about
    sqrt(nu dt): a splitting error that for nu dt ~ h^2 costs tens of per cent of the drag.  With it,
    a steady state satisfies the rigid constraint exactly, whatever dt.
    """

    def __init__(self, grid, radii, width_h, memory=True, offset_h=0.0, memory_frame="body",
                 extrapolate=True, footprint="radius", confine=False):
        self.grid = grid
        self.R = np.ascontiguousarray(radii, dtype=float)
        # footprint radius: the sphere's, moved out by offset_h cells (hydrodynamic radius)
        self.Rf = self.R + float(offset_h) * grid.h
        # per particle and component: the radius of the footprint the kernels use; 'volume': set
        # at each step so that the footprint holds the point count of a sphere of radius Rf
        if footprint not in ("radius", "volume"):
            raise ValueError(f"footprint = {footprint!r}: expected 'radius' or 'volume'")
        self.footprint = footprint
        self.Rc = np.repeat(self.Rf[:, None], 3, axis=1)
        self.w = float(width_h) * grid.h
        self.n = np.array(grid.n, dtype=np.int64)
        self.walls = np.array(grid.walls)
        self.memory = bool(memory)
        # 'body': the stored multipliers move with the particle (shift_memory) before they are
        # applied; 'grid': they stay at their grid points (frame-dependent, docs/scheme.md)
        if memory_frame not in ("body", "grid"):
            raise ValueError(f"memory_frame = {memory_frame!r}: expected 'body' or 'grid'")
        self.memory_frame = memory_frame
        self.confine = bool(confine)
        # extrapolate (per particle, or one flag for all): apply Lam + (Lam - Lam_prev), the
        # multipliers extrapolated linearly in time (docs/scheme.md: removes the lag of a steadily
        # changing multiplier; stable for prescribed motion, unstable for a light free sphere
        # bouncing on a wall)
        self.beta = np.broadcast_to(np.asarray(extrapolate, dtype=float), (len(self.R),)).copy()
        self._beta5 = self.beta[:, None, None, None, None]
        N = len(self.R)
        self.A = np.zeros((N, 6, 6))
        self.b = np.zeros((N, 6))
        self.FT = np.zeros((N, 6))
        self.Vh = np.zeros((N, 3))
        self.V = sphere_volume(self.R)
        self.I_per_rho = sphere_inertia_per_density(self.R)
        reach = self.Rf.max() if N else 0.0
        if footprint == "volume":
            reach += grid.h               # the count-matched radius differs from Rf by < h
        B = int(math.ceil(2 * reach / grid.h)) + 3
        self.Lam = np.zeros((N, 3, B, B, B))
        self.lo = np.zeros((N, 3, 3), dtype=np.int64)
        self.Inc = np.zeros((N, 3, B, B, B))        # increment of Lam over the last step
        # the nonzero entries of Lam per component: unwrapped point, value, first entry per particle
        self._ml_ijk = np.zeros((3, N * B ** 3, 3), dtype=np.int64)
        self._ml_val = np.zeros((3, N * B ** 3))
        self._ml_start = np.zeros((3, N + 1), dtype=np.int64)
        self._shift_tmp = np.zeros((N, B, B, B)) if memory_frame == "body" else np.zeros((N, 1, 1, 1))

    def set_memory(self, Lam, lo, Inc=None):
        """Restore the multipliers (checkpoint) and rebuild their list."""
        self.Lam[...] = Lam
        self.lo[...] = lo
        self.Inc[...] = 0.0 if Inc is None else Inc
        if len(self.R):
            list_memory(self.Lam, self.lo, self.n, self.walls, self._ml_ijk, self._ml_val, self._ml_start)

    def apply_memory(self, u, dt, U=None, X_next=None):
        """Body force of the stored multipliers (step 1 of the next cycle).  With the 'body'
        frame and the particles' velocities U, the multipliers are first carried along by the
        displacement dt U expected before the next constraint step (exact for prescribed motion).
        With ``confine``, they are then cleared outside the footprints about X_next, the centres
        expected at the next constraint step."""
        if self.memory and len(self.R):
            changed = False
            if self.memory_frame == "body" and U is not None:
                D = np.ascontiguousarray(U, dtype=float) * (dt / self.grid.h)
                if np.any(D != 0.0):
                    shift_memory(self.Lam, D, self._shift_tmp)
                    if self.beta.any():
                        shift_memory(self.Inc, D, self._shift_tmp)
                    self.lo += np.floor(D).astype(np.int64)[:, None, :]
                    changed = True
            if self.beta.any():
                # applied: Lam + beta Inc; impose_rigid_motion adds this step's correction to both
                self.Inc *= self._beta5
                self.Lam += self.Inc
                changed = True
            if self.confine:
                X_next = np.ascontiguousarray(X_next, dtype=float)
                for box in (self.Lam, self.Inc) if self.beta.any() else (self.Lam,):
                    clear_outside(box, self.lo, X_next, self.Rc, self.w, self.grid.h,
                                  self.grid.size.astype(float), ~self.walls)
                changed = True
            if changed:
                list_memory(self.Lam, self.lo, self.n, self.walls, self._ml_ijk, self._ml_val,
                            self._ml_start)
            apply_memory_force(u, self._ml_ijk, self._ml_val, self._ml_start, dt, self.n)

    def share_with_interior(self, u, X, dU, dW, rho_p, rho_l, free):
        """Nothing to do: the closed form moves the fluid inside a particle with it (markers.py)."""

    def rigid_motion(self, u, X, U_pred, W_pred, rho_p, rho_l, free, U_set, dt):
        """(U, W, x = [U, W]) of the closed form for the fluid u and the stored multipliers, without
        touching u.  Leaves the footprint radii Rc, the matrix A and the memory's charge FT of this
        step in place (the implicit coupling reads them: coupling.py)."""
        N = len(self.R)
        X = np.ascontiguousarray(X)
        # footprint sums and (memory) what the stored multipliers gave the fluid this step, FT,
        # charged to the particles
        if self.footprint == "volume":
            volume_radii(X, self.Rf, self.grid.h, self.Rc)
        footprint_moments(u, X, self.Rc, self.w, self.grid.h, self.n, self.walls, rho_l,
                          self.A, self.b, self.Vh, self.memory, self._ml_ijk, self._ml_val,
                          self._ml_start, self.FT)
        U = np.empty((N, 3))
        W = np.empty((N, 3))
        x = np.empty((N, 6))
        solve_rigid_velocities(self.A, self.b, self.FT, *self.excess(rho_p, rho_l), np.ascontiguousarray(U_pred),
                               np.ascontiguousarray(W_pred), np.asarray(free), np.ascontiguousarray(U_set, dtype=float),
                               dt, self.memory, U, W, x)
        return U, W, x

    def excess(self, rho_p, rho_l):
        """Excess mass and moment of inertia of each particle, (m_e, I_e)."""
        return (rho_p - rho_l) * self.V, (rho_p - rho_l) * self.I_per_rho

    def add_memory(self, part, comp, unwrapped, lam):
        """Adds lam to the stored multipliers of particle part[e], component comp[e], at the
        unwrapped grid point unwrapped[e] (the points come particle after particle, component after
        component), and lists them for the charge and the next step.  A box that does not hold its
        points (before the first constraint step has placed it) is moved onto them first."""
        increment = bool(self.beta.any())
        if not add_to_boxes(part, comp, unwrapped, lam, self.lo, self.Lam, self.Inc, increment):
            self._move_boxes(part, comp, unwrapped)
            held = add_to_boxes(part, comp, unwrapped, lam, self.lo, self.Lam, self.Inc, increment)
            assert held, "a footprint is larger than its multiplier box"
        list_memory(self.Lam, self.lo, self.n, self.walls, self._ml_ijk, self._ml_val, self._ml_start)

    def _move_boxes(self, part, comp, unwrapped):
        """Moves each box that does not hold its points onto them, keeping the overlap."""
        B = self.Lam.shape[2]
        key = 3 * part + comp
        start = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
        b = unwrapped - self.lo[part, comp]
        low, high = np.minimum.reduceat(b, start), np.maximum.reduceat(b, start)
        for s in np.flatnonzero(np.any(low < 0, axis=1) | np.any(high >= B, axis=1)):
            p, c, move = int(part[start[s]]), int(comp[start[s]]), low[s]
            for box in (self.Lam, self.Inc):
                old = box[p, c].copy()
                box[p, c] = 0.0
                if np.all(np.abs(move) < B):           # the overlap of the old and new box is kept
                    src = tuple(slice(max(0, m), B + min(0, m)) for m in move)
                    dst = tuple(slice(max(0, -m), B - max(0, m)) for m in move)
                    box[p, c][dst] = old[src]
            self.lo[p, c] += move

    def apply(self, u, X, U_pred, W_pred, rho_p, rho_l, free, U_set, dt):
        """Returns (U, W, impulse): new particle velocities and the impulse (N, 3) the fluid gave
        each particle in this step (for fixed/prescribed ones: minus the momentum they removed).
        ``free`` marks particles that move freely; the others move with ``U_set`` and W = 0."""
        N = len(self.R)
        if N == 0:
            return U_pred.copy(), W_pred.copy(), np.zeros((0, 3))
        X = np.ascontiguousarray(X)
        U, W, x = self.rigid_motion(u, X, U_pred, W_pred, rho_p, rho_l, free, U_set, dt)
        # momentum the fluid in the footprint loses to the particle = (b - A x)[:3], minus what the
        # stored multipliers took from the particle
        impulse = self.b[:, :3] - np.einsum("pqs,ps->pq", self.A[:, :3, :], x)
        if self.memory:
            impulse -= dt * self.FT[:, :3]
        impose_rigid_motion(u, X, self.Rc, U, W, self.w, self.grid.h, self.n, self.walls,
                            self.Lam, self.Inc, self.lo, dt, self.memory, self._ml_ijk, self._ml_val,
                            self._ml_start)
        return U, W, impulse
