"""Implicit fluid-particle coupling (case key ``dlm.coupling_iterations``; docs/scheme.md, section 5).

The closed-form constraint (constraint.py) corrects the velocity in the footprints *after* the
viscous step and the projection, so the fluid outside a particle learns of the correction only in
the next step, through the stored multipliers.  When those lag (a moving body, a changing drag)
the lag is a first-order splitting error whose size grows with nu dt / h^2.  This module removes
it: before the closed form, it finds the extra forcing g on the footprint points whose response
through the viscous step and the projection, P H g, leaves no correction for the closed form to
make, i.e. solves the linear system

    R(u + P H g, g) = 0,   R(v, g) = phi (U(v, g) + W(v, g) x r - v)   on the footprint points,

where (U, W) is the closed form's rigid motion (RigidBodyConstraint.rigid_motion) for the fluid
velocity v and the multipliers charged to the particle (the stored ones plus g / dt).  R is affine
in (v, g); GMRES (Saad & Schultz 1986) on it needs one product per iteration, and each product is
one Helmholtz solve per component and one Poisson solve (P H g), i.e. the solves of one step.
The fluid then gets u += P H g, the pressure p += rho phi_g / dt (the rotational scheme's
- mu div term of this correction is left out), and the stored multipliers g / dt; the closed form that follows is unchanged (and its correction, with a converged g, zero).
For fixed particles the system is  chi P H chi^T g = R0, symmetric positive semi-definite on a
periodic grid; a free particle's rigid response makes it non-symmetric, hence GMRES.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .constraint import _point_ok, _row
from .fluid import operators as ops
from .geometry import index_range, smoothed_indicator
from .timescheme import implicit_solve


@njit(cache=True, parallel=True)
def footprint_points(X, R, w, h, n, walls, part, comp, unwrapped, phi, J, count):
    """The velocity points of every footprint (phi > 0), component after component: particle,
    component, unwrapped index, weight phi and the row J = [e_c, r x e_c] (r = x - X).  Particle p
    writes from entry p * S on (S = len(phi) // N, its box's room for three components) and
    count[p] entries; compact() closes the gaps."""
    S = phi.shape[0] // X.shape[0]
    for p in prange(X.shape[0]):
        e = p * S
        for c in range(3):
            reach = R[p, c]
            o = (0.0 if c == 0 else 0.5, 0.0 if c == 1 else 0.5, 0.0 if c == 2 else 0.5)
            lo0, hi0 = index_range(X[p, 0], reach, h, o[0])
            lo1, hi1 = index_range(X[p, 1], reach, h, o[1])
            lo2, hi2 = index_range(X[p, 2], reach, h, o[2])
            for i in range(lo0, hi0 + 1):
                rx = (i + o[0]) * h - X[p, 0]
                for j in range(lo1, hi1 + 1):
                    ry = (j + o[1]) * h - X[p, 1]
                    for k in range(lo2, hi2 + 1):
                        if not _point_ok(i, j, k, c, n, walls):
                            continue
                        rz = (k + o[2]) * h - X[p, 2]
                        f = smoothed_indicator(reach - math.sqrt(rx * rx + ry * ry + rz * rz), w)
                        if f == 0.0:
                            continue
                        part[e], comp[e], phi[e] = p, c, f
                        unwrapped[e, 0], unwrapped[e, 1], unwrapped[e, 2] = i, j, k
                        _row(c, rx, ry, rz, J[e])
                        e += 1
        count[p] = e - p * S


@njit(cache=True)
def compact(count, n, part, comp, unwrapped, phi, J, ijk):
    """Moves the entries footprint_points left in slabs to the front, particle after particle, and
    sets ijk to the wrapped indices.  Returns their number."""
    S = phi.shape[0] // count.shape[0]
    m = 0
    for p in range(count.shape[0]):
        for e in range(p * S, p * S + count[p]):
            part[m], comp[m], phi[m] = part[e], comp[e], phi[e]
            for q in range(3):
                unwrapped[m, q] = unwrapped[e, q]
                ijk[m, q] = unwrapped[e, q] % n[q]
            for q in range(6):
                J[m, q] = J[e, q]
            m += 1
    return m


@njit(cache=True)
def scatter(g, comp, ijk, out):
    """out = 0, then out[comp, ijk] += g (points of overlapping footprints may coincide)."""
    out[...] = 0.0
    for e in range(g.shape[0]):
        out[comp[e], ijk[e, 0], ijk[e, 1], ijk[e, 2]] += g[e]


@njit(cache=True)
def gather(v, comp, ijk, out):
    for e in range(out.shape[0]):
        out[e] = v[comp[e], ijk[e, 0], ijk[e, 1], ijk[e, 2]]
    return out


@njit(cache=True)
def moments(part, J, a, out):
    """out[p] = sum over the points e of particle p of J[e] a[e] (shape (N, 6))."""
    out[...] = 0.0
    for e in range(a.shape[0]):
        for q in range(6):
            out[part[e], q] += J[e, q] * a[e]
    return out


@njit(cache=True)
def rigid(part, J, x, out):
    """out[e] = J[e] . x[part[e]]: the rigid velocity (U + W x r)_c at every point."""
    for e in range(out.shape[0]):
        s = 0.0
        for q in range(6):
            s += J[e, q] * x[part[e], q]
        out[e] = s
    return out


@njit(cache=True, parallel=True)
def add_scaled(a, b, s):
    """a += s b (C-contiguous arrays of one shape), in parallel over rows."""
    m = a.shape[-1]
    A = a.reshape(a.size // m, m)
    B = b.reshape(b.size // m, m)
    for i in prange(A.shape[0]):
        for j in range(A.shape[1]):
            A[i, j] += s * B[i, j]


@njit(cache=True)
def dot(a, b):
    """a . b of two flat float arrays, serial: BLAS would wake its threads for the GMRES vectors
    (tens of thousands of entries) and, beside Numba's, spend milliseconds doing so."""
    s = 0.0
    for i in range(a.size):
        s += a[i] * b[i]
    return s


def gmres(product, b, k_max, tol):
    """GMRES (Saad & Schultz 1986) from x = 0 on A x = b, A given by ``product(v, k)`` = A v for the
    k-th Krylov vector v (k lets the caller keep what it computed on the way, e.g. the fluid's
    response).  At most k_max products; stops once the residual has fallen by tol.  Returns
    (x, y, iterations, reduction): x = sum_k y_k v_k, and the residual's fall |b - A x| / |b|."""
    beta = math.sqrt(dot(b, b))
    V = [b / beta]
    Hm = np.zeros((k_max + 1, k_max))
    for k in range(k_max):
        w = product(V[k], k)
        for i in range(k + 1):                             # modified Gram-Schmidt
            Hm[i, k] = dot(w, V[i])
            w = w - Hm[i, k] * V[i]
        Hm[k + 1, k] = math.sqrt(dot(w, w))
        e1 = np.zeros(k + 2)
        e1[0] = beta
        y, *_ = np.linalg.lstsq(Hm[:k + 2, :k + 1], e1, rcond=None)
        reduction = float(np.linalg.norm(Hm[:k + 2, :k + 1] @ y - e1)) / beta
        if reduction <= tol or Hm[k + 1, k] == 0.0:
            break
        V.append(w / Hm[k + 1, k])
    x = sum(yi * v for yi, v in zip(y, V))
    return x, y, k + 1, reduction


class Responses:
    """The fluid's responses P H f to a forcing f, one slot per GMRES iteration (coupling.py and
    markers.py): the caller spreads the forcing into ``fields[k]``, solve(k, nu, dt) turns it in
    place into P H f (3 Helmholtz solves with nu the viscous step's implicit share, timescheme.py,
    and 1 Poisson solve) and keeps the projection potential in
    ``phis[k]``; add() puts sum_k y_k P H f_k into u and rho / dt sum_k y_k phi_k into p."""

    def __init__(self, grid, helmholtz, poisson, slots):
        self.grid, self.helmholtz, self.poisson = grid, helmholtz, poisson
        self.walls = np.array(grid.walls)
        self.fields = [grid.zeros_velocity() for _ in range(slots)]
        self.phis = [grid.zeros() for _ in range(slots)]
        self._div = grid.zeros()

    def solve(self, k, nu, dt):
        f, phi = self.fields[k], self.phis[k]
        implicit_solve(self.helmholtz, f, nu * dt)
        ops.divergence(f, self.walls, self.grid.h, self._div)
        phi[...] = self.poisson.solve_destroying(self._div)
        ops.subtract_gradient(f, phi, self.walls, self.grid.h, 1.0)
        return f

    def add(self, u, p, y, rho, dt):
        for yk, f, phi in zip(y, self.fields, self.phis):
            add_scaled(u, f, yk)
            add_scaled(p, phi, (rho / dt) * yk)


class ImplicitCoupling:
    """GMRES on the footprint forcing before the closed-form constraint (module docstring).
    ``iterations``: the most GMRES iterations (products P H g) per step; ``tolerance``: stop
    earlier once the residual has fallen by this factor."""

    def __init__(self, grid, helmholtz, poisson, constraint, iterations, tolerance):
        self.grid, self.con = grid, constraint
        self.iterations = int(iterations)
        self.tolerance = float(tolerance)
        self.n = np.array(grid.n, dtype=np.int64)
        self.walls = np.array(grid.walls)
        self.responses = Responses(grid, helmholtz, poisson, self.iterations)
        self.last_iterations = 0
        self.last_reduction = 1.0
        cap = constraint.Lam.shape[0] * 3 * constraint.Lam.shape[2] ** 3
        self._part = np.zeros(cap, dtype=np.int64)
        self._comp = np.zeros(cap, dtype=np.int64)
        self._unwrapped = np.zeros((cap, 3), dtype=np.int64)
        self._phi = np.zeros(cap)
        self._J = np.zeros((cap, 6))
        self._ijk = np.zeros((cap, 3), dtype=np.int64)
        self._count = np.zeros(constraint.Lam.shape[0], dtype=np.int64)

    # -- the pieces of the product ---------------------------------------------------------------
    def _gather(self, v):
        return gather(v, self.comp, self.ijk, np.empty(len(self.comp)))

    def _linear(self, ve, g):
        """The linear part of R: phi (J x - ve), x the rigid response to fluid ve and charge g/dt."""
        rhs = moments(self.part, self.J, self.rho_l * self.h3 * (self.phi * ve - g), self._rhs)
        x = np.einsum("pqs,ps->pq", self.M_inv, rhs)          # zero rows for held particles
        return self.phi * (rigid(self.part, self.J, x, np.empty(len(ve))) - ve)

    # -- the step ----------------------------------------------------------------------------------
    def correct(self, u, p, X, U_pred, W_pred, rho_p, rho_l, free, U_set, dt, nu):
        """Adds P H g to u, rho phi_g / dt to p and g / dt to the stored multipliers."""
        con = self.con
        X = np.ascontiguousarray(X)
        # the closed form's rigid motion for the present fluid and memory (and its footprints)
        _, _, x0 = con.rigid_motion(u, X, U_pred, W_pred, rho_p, rho_l, free, U_set, dt)
        footprint_points(X, con.Rc, con.w, self.grid.h, self.n, self.walls, self._part,
                         self._comp, self._unwrapped, self._phi, self._J, self._count)
        m = compact(self._count, self.n, self._part, self._comp, self._unwrapped, self._phi,
                    self._J, self._ijk)
        self.last_iterations, self.last_reduction = 0, 1.0
        if m == 0:                                  # no footprint point on the grid: nothing to couple
            return
        self.part, self.comp, self.unwrapped = self._part[:m], self._comp[:m], self._unwrapped[:m]
        self.phi, self.J, self.ijk = self._phi[:m], self._J[:m], self._ijk[:m]
        self.rho_l, self.h3 = rho_l, self.grid.h ** 3
        self._rhs = np.empty((len(X), 6))
        # the free particles' rigid response: the closed form's matrix, inverted once per step
        m_e, I_e = con.excess(rho_p, rho_l)
        M = con.A.copy()
        diag = np.arange(6)
        M[:, diag, diag] += np.column_stack([m_e, m_e, m_e, I_e, I_e, I_e])
        free = np.asarray(free)
        self.M_inv = np.zeros_like(M)
        if free.any():
            self.M_inv[free] = np.linalg.inv(M[free])
        r0 = self.phi * (rigid(self.part, self.J, x0, np.empty(m)) - self._gather(u))
        if not np.any(r0):
            return

        def product(v, k):                       # -L v, the response P H v kept in slot k
            scatter(v, self.comp, self.ijk, self.responses.fields[k])
            return -self._linear(self._gather(self.responses.solve(k, nu, dt)), v)

        g, y, self.last_iterations, self.last_reduction = gmres(product, r0, self.iterations,
                                                                self.tolerance)
        self.responses.add(u, p, y, rho_l, dt)
        con.add_memory(self.part, self.comp, self.unwrapped, g / dt)
