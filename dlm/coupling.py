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
from numba import njit

from .constraint import _point_ok, _row
from .fluid import operators as ops
from .geometry import index_range, smoothed_indicator


@njit(cache=True)
def footprint_points(X, R, w, h, n, walls, part, comp, unwrapped, phi, J):
    """The velocity points of every footprint (phi > 0), particle after particle, component after
    component: particle, component, unwrapped index, weight phi and the row J = [e_c, r x e_c]
    (r = x - X).  Returns their number."""
    e = 0
    for p in range(X.shape[0]):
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
    return e


class ImplicitCoupling:
    """GMRES on the footprint forcing before the closed-form constraint (module docstring).
    ``iterations``: the most GMRES iterations (products P H g) per step; ``tolerance``: stop
    earlier once the residual has fallen by this factor."""

    def __init__(self, grid, helmholtz, poisson, constraint, iterations, tolerance):
        self.grid, self.helmholtz, self.poisson, self.con = grid, helmholtz, poisson, constraint
        self.iterations = int(iterations)
        self.tolerance = float(tolerance)
        self.n = np.array(grid.n, dtype=np.int64)
        self.walls = np.array(grid.walls)
        self._div = grid.zeros()
        self.last_iterations = 0
        self.last_reduction = 1.0
        cap = constraint.Lam.shape[0] * 3 * constraint.Lam.shape[2] ** 3
        self._part = np.zeros(cap, dtype=np.int64)
        self._comp = np.zeros(cap, dtype=np.int64)
        self._unwrapped = np.zeros((cap, 3), dtype=np.int64)
        self._phi = np.zeros(cap)
        self._J = np.zeros((cap, 6))

    # -- the pieces of the product ---------------------------------------------------------------
    def _response(self, g, nu, dt):
        """P H g for g on the footprint points: the velocity field and the projection potential."""
        f = self.grid.zeros_velocity()
        np.add.at(f, (self.comp, self.ijk[:, 0], self.ijk[:, 1], self.ijk[:, 2]), g)
        for c in range(3):
            self.helmholtz[c].solve(f[c], nu * dt, out=f[c])
        ops.divergence(f, self.walls, self.grid.h, self._div)
        phi = self.poisson.solve_destroying(self._div).copy()
        ops.subtract_gradient(f, phi, self.walls, self.grid.h, 1.0)
        return f, phi

    def _gather(self, v):
        return v[self.comp, self.ijk[:, 0], self.ijk[:, 1], self.ijk[:, 2]]

    def _moments(self, a):
        """Per particle sum of J^T a over its points (J = [e_c, r x e_c]), shape (N, 6)."""
        return np.stack([np.bincount(self.part, weights=self.J[:, q] * a, minlength=self.N)
                         for q in range(6)], axis=1)

    def _rigid(self, x):
        """(U + W x r)_c at every point for the particles' 6-vectors x."""
        return np.einsum("eq,eq->e", self.J, x[self.part])

    def _linear(self, ve, g):
        """The linear part of R: phi (J x - ve), x the rigid response to fluid ve and charge g/dt."""
        rhs = self._moments(self.rho_l * self.h3 * (self.phi * ve - g))
        x = np.einsum("pqs,ps->pq", self.M_inv, rhs)          # zero rows for held particles
        return self.phi * (self._rigid(x) - ve)

    # -- the step ----------------------------------------------------------------------------------
    def correct(self, u, p, X, U_pred, W_pred, rho_p, rho_l, free, U_set, dt, nu):
        """Adds P H g to u, rho phi_g / dt to p and g / dt to the stored multipliers."""
        con = self.con
        X = np.ascontiguousarray(X)
        # the closed form's rigid motion for the present fluid and memory (and its footprints)
        _, _, x0 = con.rigid_motion(u, X, U_pred, W_pred, rho_p, rho_l, free, U_set, dt)
        m = footprint_points(X, con.Rc, con.w, self.grid.h, self.n, self.walls, self._part,
                             self._comp, self._unwrapped, self._phi, self._J)
        self.last_iterations, self.last_reduction = 0, 1.0
        if m == 0:                                  # no footprint point on the grid: nothing to couple
            return
        self.part, self.comp, self.unwrapped = self._part[:m], self._comp[:m], self._unwrapped[:m]
        self.phi, self.J = self._phi[:m], self._J[:m]
        self.ijk = self.unwrapped % self.n
        self.N, self.rho_l, self.h3 = len(X), rho_l, self.grid.h ** 3
        # the free particles' rigid response: the closed form's matrix, inverted once per step
        m_e, I_e = con.excess(rho_p, rho_l)
        M = con.A.copy()
        diag = np.arange(6)
        M[:, diag, diag] += np.column_stack([m_e, m_e, m_e, I_e, I_e, I_e])
        free = np.asarray(free)
        self.M_inv = np.zeros_like(M)
        if free.any():
            self.M_inv[free] = np.linalg.inv(M[free])
        r0 = self.phi * (self._rigid(x0) - self._gather(u))
        g, fields, phis, y = self._gmres(r0, nu, dt)
        if g is None:
            return
        for yi, f, ph in zip(y, fields, phis):
            f *= yi
            u += f
            ph *= (rho_l / dt) * yi
            p += ph
        con.add_memory(self.part, self.comp, self.unwrapped, g / dt)

    def _gmres(self, r0, nu, dt):
        """GMRES from g = 0 on  -L g = r0  (L = self._linear o P H); returns g, the Krylov vectors'
        responses P H v and potentials, and the coefficients y (P H g = sum y_i P H v_i)."""
        beta = float(np.linalg.norm(r0))
        if beta == 0.0:
            return None, [], [], []
        k_max = self.iterations
        V = [r0 / beta]
        Hm = np.zeros((k_max + 1, k_max))
        fields, phis = [], []
        for k in range(k_max):
            f, ph = self._response(V[k], nu, dt)
            fields.append(f)
            phis.append(ph)
            w = -self._linear(self._gather(f), V[k])
            for i in range(k + 1):                         # modified Gram-Schmidt
                Hm[i, k] = float(w @ V[i])
                w = w - Hm[i, k] * V[i]
            Hm[k + 1, k] = float(np.linalg.norm(w))
            e1 = np.zeros(k + 2)
            e1[0] = beta
            y, *_ = np.linalg.lstsq(Hm[:k + 2, :k + 1], e1, rcond=None)
            res = float(np.linalg.norm(Hm[:k + 2, :k + 1] @ y - e1))
            self.last_iterations, self.last_reduction = k + 1, res / beta
            if res <= self.tolerance * beta or Hm[k + 1, k] == 0.0:
                break
            V.append(w / Hm[k + 1, k])
        g = sum(yi * v for yi, v in zip(y, V))
        return g, fields, phis, y
