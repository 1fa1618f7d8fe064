"""Regularised footprint: Lagrangian surface markers and a smoothed delta kernel (an option,
``dlm.footprint: markers``; docs/scheme.md, section 6; bench/marker_probe.py probes it).

A sphere carries M markers on a shell of radius R - r_d h (the retraction r_d), spread evenly
(Fibonacci lattice) with M from Uhlmann (2005, J. Comput. Phys. 209:448), so that their spacing
is about h; each stands for a volume h^3.  Grid and markers talk through the three-point kernel of
Roma, Peskin & Berger (1999, J. Comput. Phys. 153:509):

    interpolation  U_l = sum_i u_i d(x_i - X_l) h^3,      spreading  f_i = sum_l F_l d(x_i - X_l) h^3,
    d(x) = phi(x/h) phi(y/h) phi(z/h) / h^3,

on each velocity component's own (staggered) points.  The kernel sums to one over the grid for
every marker position (so a uniform field is interpolated exactly and a marker force is spread
without loss) and its first moment vanishes, which is what makes the footprint move smoothly
with its sphere instead of jumping from cell to cell.  With the weights h^3 on both sides the
spreading is the transpose of the interpolation.  At a no-slip wall the kernel's support is
folded onto the odd mirror images of the points beyond it (the ghost values of the grid), so a
field linear in the distance from the wall and zero on it is still interpolated exactly.

MarkerCoupling is the implicit coupling of coupling.py on the markers: GMRES finds the marker
forcing g (a velocity increment) with  I(u + P H S g) = U + W x r  at every marker, where a free
sphere's (U, W) answers the forcing through its momentum balance with the excess mass and inertia,

    m_e (U - U_pred) = -rho h^3 sum_l (dt Lam_l + g_l),   I_e (W - W_pred) = -rho h^3 sum_l r_l x (dt Lam_l + g_l),

(the fluid inside the shell moving rigidly; Uhlmann 2005, eq. 14 with the rigid-body
approximation), and a held or prescribed sphere moves as prescribed.  The forcing is kept per
marker as the memory Lam (cm/s^2) and spread as a body force before the next viscous step; the
markers move with their sphere, so the memory is in the body frame exactly.  The fluid gains
rho h^3 sum g (the kernel sums to one; the viscous step and the projection keep the mean), the
spheres lose it: momentum is conserved to round-off.

Through the excess mass, a sphere near neutral buoyancy answers a forcing strongly (rho h^3 / m_e
per marker; at case E's rho_p / rho_f = 1.01 the rigid part of the operator is about 60 times the
fluid's), six outlying eigenvalues per sphere that GMRES would need six iterations each to find.
A right preconditioner takes them out exactly: M = c I + R D R^T, the rigid part as it is and the
fluid's part as a scalar c, inverted per sphere by the Woodbury identity (a 6 x 6 solve).  c is
1/8 for the first Krylov vector (one marker alone) and then the Rayleigh quotient of the fluid part
measured on it, so the preconditioner changes once within a solve: flexible GMRES (Saad 1993),
whose solution is sum y_k M_k^-1 v_k.  Nothing carries over between steps (a resume stays bit for
bit).  Measured on E: docs/scheme.md, section 6.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .constraint import _k_window, _point_ok, _wrap, rigid_component
from .coupling import Responses, dot, gmres
from .geometry import index_range, sphere_inertia_per_density, sphere_volume


# The fluid part I P H S of the coupling's operator, seen by one marker alone with H = P = I:
# (sum_i phi_i^2)^3 = 1/8 (Roma's condition sum phi^2 = 1/2).  The preconditioner's first scale;
# from the second Krylov vector on, the Rayleigh quotient measured on the first.
FLUID_SCALE = 0.125


@njit(cache=True, inline="always")
def roma(r):
    """Roma et al.'s three-point kernel phi(r) (r in cells)."""
    r = abs(r)
    if r <= 0.5:
        return (1.0 + math.sqrt(1.0 - 3.0 * r * r)) / 3.0
    if r <= 1.5:
        return (5.0 - 3.0 * r - math.sqrt(max(0.0, 1.0 - 3.0 * (1.0 - r) ** 2))) / 6.0
    return 0.0


def surface_markers(radius, h):
    """Marker offsets (M, 3) from the centre on the sphere of the given radius: a Fibonacci
    lattice with M = round(pi/3 (12 (radius/h)^2 + 1)) points (Uhlmann 2005, spacing about h)."""
    m = int(round(math.pi / 3.0 * (12.0 * (radius / h) ** 2 + 1.0)))
    k = np.arange(m) + 0.5
    polar = np.arccos(1.0 - 2.0 * k / m)
    azimuth = math.pi * (1.0 + math.sqrt(5.0)) * k
    return radius * np.column_stack([np.sin(polar) * np.cos(azimuth),
                                     np.sin(polar) * np.sin(azimuth), np.cos(polar)])


@njit(cache=True, inline="always")
def _fold(i, n, wall, normal):
    """(stored index, sign, keep) of grid index i on an axis of n cells: periodic wrap, or at
    no-slip walls the odd mirror image (a ghost holds minus its mirror point; the normal
    component's wall faces 0 and n hold zero and are dropped)."""
    if not wall:
        return i % n, 1.0, True
    if normal:
        if i == 0 or i == n:
            return 0, 0.0, False
        if i < 0:
            return -i, -1.0, True
        if i > n:
            return 2 * n - i, -1.0, True
        return i, 1.0, True
    if i < 0:
        return -1 - i, -1.0, True
    if i >= n:
        return 2 * n - 1 - i, -1.0, True
    return i, 1.0, True


@njit(cache=True, inline="always")
def _axis_support(b, s, n, wall, normal):
    """The three stored indices b, b+1, b+2 along one axis (folded) and their signed kernel
    weights for a marker at s (in cells)."""
    p0, g0, k0 = _fold(b, n, wall, normal)
    p1, g1, k1 = _fold(b + 1, n, wall, normal)
    p2, g2, k2 = _fold(b + 2, n, wall, normal)
    return (p0, p1, p2,
            g0 * roma(s - b) if k0 else 0.0,
            g1 * roma(s - (b + 1)) if k1 else 0.0,
            g2 * roma(s - (b + 2)) if k2 else 0.0)


@njit(cache=True, parallel=True)
def kernel_weights(X, h, n, walls, idx, w):
    """For each marker l at X[l] and component c: the 27 grid points of its support, as flat
    indices into a (3, n0, n1, n2) velocity array, and their weights phi phi phi (summing to one
    away from walls).  Periodic axes wrap; at walls the support is folded onto the odd mirror
    images (no-slip), with negative weights, so interpolation and spreading stay transposes."""
    for l in prange(X.shape[0]):
        for c in range(3):
            o0 = 0.0 if c == 0 else 0.5
            o1 = 0.0 if c == 1 else 0.5
            o2 = 0.0 if c == 2 else 0.5
            s0, s1, s2 = X[l, 0] / h - o0, X[l, 1] / h - o1, X[l, 2] / h - o2
            b0 = int(math.floor(s0 + 0.5)) - 1
            b1 = int(math.floor(s1 + 0.5)) - 1
            b2 = int(math.floor(s2 + 0.5)) - 1
            i0, i1, i2, wi0, wi1, wi2 = _axis_support(b0, s0, n[0], walls[0], c == 0)
            j0, j1, j2, wj0, wj1, wj2 = _axis_support(b1, s1, n[1], walls[1], c == 1)
            k0, k1, k2, wk0, wk1, wk2 = _axis_support(b2, s2, n[2], walls[2], c == 2)
            pi, pj, pk = (i0, i1, i2), (j0, j1, j2), (k0, k1, k2)
            wi, wj, wk = (wi0, wi1, wi2), (wj0, wj1, wj2), (wk0, wk1, wk2)
            e = 0
            for di in range(3):
                for dj in range(3):
                    row = (c * n[0] + pi[di]) * n[1] + pj[dj]
                    wij = wi[di] * wj[dj]
                    for dk in range(3):
                        idx[l, c, e] = row * n[2] + pk[dk]
                        w[l, c, e] = wij * wk[dk]
                        e += 1


@njit(cache=True)
def interpolate(u_flat, idx, w, out):
    """out[l, c] = the velocity component c at marker l (u_flat: the raveled (3, n0, n1, n2) field)."""
    for l in range(idx.shape[0]):
        for c in range(3):
            s = 0.0
            for e in range(27):
                s += w[l, c, e] * u_flat[idx[l, c, e]]
            out[l, c] = s
    return out


@njit(cache=True)
def spread(F, idx, w, out_flat):
    """out = the marker values F (M, 3) spread onto the grid (out_flat raveled, zeroed first)."""
    out_flat[:] = 0.0
    for l in range(idx.shape[0]):
        for c in range(3):
            for e in range(27):
                out_flat[idx[l, c, e]] += w[l, c, e] * F[l, c]
    return out_flat


@njit(cache=True)
def sphere_sums(part, r, a, out):
    """out[p] += (a_l, r_l x a_l) over the markers l of sphere p."""
    for l in range(a.shape[0]):
        p = part[l]
        out[p, 0] += a[l, 0]
        out[p, 1] += a[l, 1]
        out[p, 2] += a[l, 2]
        out[p, 3] += r[l, 1] * a[l, 2] - r[l, 2] * a[l, 1]
        out[p, 4] += r[l, 2] * a[l, 0] - r[l, 0] * a[l, 2]
        out[p, 5] += r[l, 0] * a[l, 1] - r[l, 1] * a[l, 0]
    return out


@njit(cache=True, parallel=True)
def add_interior_motion(u, X, R, dU, dW, h, n, walls, sums):
    """u += dU + dW x r at the velocity points inside each sphere |r| < R (sharp), and
    sums[c, p] = (sum_in v, sum_in r x v) h^3 of what sphere p added through component c.
    Parallel over the three components (each writes only its own arrays)."""
    h3 = h ** 3
    for c in prange(3):
        o0 = 0.0 if c == 0 else 0.5
        o1 = 0.0 if c == 1 else 0.5
        o2 = 0.0 if c == 2 else 0.5
        for p in range(X.shape[0]):
            lo0, hi0 = index_range(X[p, 0], R[p], h, o0)
            lo1, hi1 = index_range(X[p, 1], R[p], h, o1)
            lo2, hi2 = index_range(X[p, 2], R[p], h, o2)
            for i in range(lo0, hi0 + 1):
                rx = (i + o0) * h - X[p, 0]
                for j in range(lo1, hi1 + 1):
                    ry = (j + o1) * h - X[p, 1]
                    q2 = rx * rx + ry * ry
                    if q2 >= R[p] * R[p]:                  # the whole row is outside
                        continue
                    klo, khi = _k_window(q2, R[p], X[p, 2], h, o2, lo2, hi2)
                    for k in range(klo, khi + 1):
                        rz = (k + o2) * h - X[p, 2]
                        if q2 + rz * rz >= R[p] * R[p] or not _point_ok(i, j, k, c, n, walls):
                            continue
                        v = rigid_component(c, dU, dW, p, rx, ry, rz)
                        u[c, _wrap(i, n[0]), _wrap(j, n[1]), _wrap(k, n[2])] += v
                        r = (rx, ry, rz)
                        sums[c, p, c] += v * h3
                        sums[c, p, 3 + (c + 1) % 3] += r[(c + 2) % 3] * v * h3
                        sums[c, p, 3 + (c + 2) % 3] -= r[(c + 1) % 3] * v * h3
    return sums


class Markers:
    """The markers of one sphere at a centre, with their kernel weights on a grid."""

    def __init__(self, grid, offsets):
        self.grid = grid
        self.walls = np.array(grid.walls)
        self.offsets = np.ascontiguousarray(offsets, dtype=float)
        self.n = np.array(grid.n, dtype=np.int64)
        m = len(self.offsets)
        self.idx = np.zeros((m, 3, 27), dtype=np.int64)
        self.w = np.zeros((m, 3, 27))

    def place(self, centre):
        """Kernel weights for the markers about this centre, or about one centre per marker
        (shape (M, 3)); wrapped into the box along periodic axes."""
        X = np.asarray(centre, dtype=float) + self.offsets
        L = self.grid.size
        X = np.ascontiguousarray(np.where(self.walls, X, X % L))
        kernel_weights(X, self.grid.h, self.n, self.walls, self.idx, self.w)

    def interpolate(self, u):
        return interpolate(u.reshape(-1), self.idx, self.w, np.empty((len(self.offsets), 3)))

    def spread(self, F, out):
        spread(np.ascontiguousarray(F), self.idx, self.w, out.reshape(-1))
        return out


class MarkerCoupling:
    """Surface markers on N spheres (radii R, shells at R - retraction h) and their implicit
    coupling; ``iterations``, ``tolerance`` as for coupling.ImplicitCoupling.

    In Simulation (``dlm.footprint: markers``) it plays the parts of both the closed-form
    constraint and the coupling of the grid footprint: apply_memory (sub-step 1), correct
    (sub-step 5: the coupling, which also yields the spheres' velocities) and apply (sub-step 6:
    returns them), and its memory goes to the checkpoint as Lam (set_memory).  ``axes``: the
    case's axis of each grid axis (dlm/frame.py), so that the Fibonacci shells lie about the case's
    z axis in whatever axis order the solver computes."""

    def __init__(self, grid, radii, retraction, helmholtz, poisson, iterations, tolerance=1e-8,
                 axes=(0, 1, 2)):
        self.R = np.ascontiguousarray(radii, dtype=float)
        self.Rf, self.w = self.R, 0.0                       # the output indicator: the spheres
        self.V = sphere_volume(self.R)
        self.I_per_rho = sphere_inertia_per_density(self.R)
        shells = [surface_markers(R - retraction * grid.h, grid.h)[:, list(axes)] for R in self.R]
        self.part = np.repeat(np.arange(len(shells)), [len(o) for o in shells])   # sphere of each marker
        self.markers = Markers(grid, np.vstack([np.zeros((0, 3)), *shells]))
        self.r = self.markers.offsets                      # marker offsets from the centres
        self.N, self.M = len(shells), len(self.part)
        self.grid = grid
        self.iterations, self.tolerance = int(iterations), float(tolerance)
        self.memory = np.zeros((self.M, 3))
        self._given = np.zeros((self.N, 6))
        self._force = grid.zeros_velocity()
        self.responses = Responses(grid, helmholtz, poisson, self.iterations)
        self.last_iterations, self.last_reduction = 0, 1.0
        # R^T R per sphere (6 x 6), from the rigid motions of the 6 unit vectors
        self._gram = np.zeros((self.N, 6, 6))
        for j in range(6):
            e = np.zeros((self.N, 6))
            e[:, j] = 1.0
            self._gram[:, :, j] = self._sums(self._rigid(e))

    def place(self, X):
        """Kernel weights for the markers about the centres X (N, 3)."""
        self.markers.place(np.asarray(X, dtype=float)[self.part])

    def apply_memory(self, u, dt, U=None, X_next=None):
        """u += dt S Lam with the markers about X_next, the centres expected at the coupling
        (U, the velocities, is not needed: the memory moves with the markers)."""
        if self.M:
            self.place(X_next)
            u += dt * self.markers.spread(self.memory, self._force)

    # -- Simulation's sub-steps 5 and 6, and the checkpoint -----------------------------------------
    def correct(self, u, p, X, U_pred, W_pred, rho_p, rho_l, free, U_set, dt, nu):
        """Sub-step 5: the coupling; keeps the spheres' (U, W, impulse) for apply()."""
        m_e, I_e = (rho_p - rho_l) * self.V, (rho_p - rho_l) * self.I_per_rho
        self._result = self.couple(u, p, X, U_pred, W_pred, m_e, I_e, free, U_set, rho_l, nu, dt)

    def apply(self, u, X, U_pred, W_pred, rho_p, rho_l, free, U_set, dt):
        """Sub-step 6: nothing is left to constrain; the velocities the coupling found."""
        return self._result

    @property
    def Lam(self):
        return self.memory

    lo = Inc = np.zeros(0)

    def set_memory(self, Lam, lo=None, Inc=None):
        self.memory[...] = Lam

    def _sums(self, a):
        """Per sphere: sum of a (M, 3) and of r x a, shape (N, 6)."""
        return sphere_sums(self.part, self.r, np.ascontiguousarray(a), np.zeros((self.N, 6)))

    def _rigid(self, x):
        """U + W x r at the markers for the spheres' 6-vectors x (N, 6)."""
        return x[self.part, :3] + np.cross(x[self.part, 3:], self.r)

    def _precondition(self, z, mass, free, c):
        """M^-1 z with M = c I + R D R^T: the operator's rigid part exactly (R: rigid velocities at
        the markers, R^T: the sums, D: the spheres' response per unit forcing) and the fluid's part
        as c I, inverted per sphere by the Woodbury identity M^-1 = (I - R (c D^-1 + R^T R)^-1 R^T) / c."""
        z = z.reshape(self.M, 3)
        x = np.zeros((self.N, 6))
        if np.any(free):
            A = self._gram[free] + (c / mass[free])[:, :, None] * np.eye(6)
            x[free] = np.linalg.solve(A, self._sums(z)[free][:, :, None])[:, :, 0]
        return (z - self._rigid(x)) / c

    def share_with_interior(self, u, X, dU, dW, rho_p, rho_l, free):
        """Sub-step 1, for a predictor run first: the predictor's change (dU, dW) of a free sphere,
        which its excess mass alone would take, is shared with the fluid inside the sphere at X as
        with one rigid body of mass m_e + rho V: u += v = the rigid share m_e / (m_e + rho V) of
        the change at the velocity points inside, before the viscous step and the projection, and
        the spheres give up the momentum that cost (kept for couple).  The coupling then starts from
        the rigid body's own answer, not from a kick (m_e + rho V) / m_e = 101 times too large at
        A's and E's density ratio (docs/scheme.md, section 9)."""
        m_e = (rho_p - rho_l) * self.V
        share = np.where(free, m_e / (m_e + rho_l * self.V), 0.0)[:, None]
        self._given = np.zeros((self.N, 6))
        if self.N and np.any(share * np.hstack([dU, dW])):
            g = self.grid
            self._given = add_interior_motion(
                u, np.ascontiguousarray(X, dtype=float), self.R, np.ascontiguousarray(share * dU),
                np.ascontiguousarray(share * dW), g.h, np.array(g.n, dtype=np.int64),
                self.markers.walls, np.zeros((3, self.N, 6))).sum(0)

    def couple(self, u, p, X, U_pred, W_pred, m_e, I_e, free, U_set, rho, nu, dt):
        """The coupling at the centres X: adds P H S g to u and rho phi_g / dt to p, g / dt to the
        memory.  Returns (U, W, impulse): the spheres' velocities and the impulse the fluid gave
        each (for held ones: minus the momentum they took from it)."""
        self.place(X)
        h3 = self.grid.h ** 3
        free = np.asarray(free, bool)
        mass = np.zeros((self.N, 6))                         # response per unit forcing; 0 if held
        mass[free, :3] = (rho * h3 / np.asarray(m_e, float)[free])[:, None]
        mass[free, 3:] = (rho * h3 / np.asarray(I_e, float)[free])[:, None]

        def response(g):                                    # the spheres' (U, W) change for g
            return -mass * self._sums(g)

        given, self._given = self._given, np.zeros((self.N, 6))    # share_with_interior's momenta
        x0 = np.where(free[:, None], np.hstack([U_pred, W_pred]) - mass * given / h3
                      + dt * response(self.memory), np.hstack([U_set, np.zeros_like(U_set)]))
        r0 = (self._rigid(x0) - self.markers.interpolate(u)).reshape(-1)
        g = np.zeros((self.M, 3))
        self.last_iterations, self.last_reduction = 0, 0.0
        if np.any(r0):
            basis, scale = [], [FLUID_SCALE]

            def product(z, k):                               # (I P H S - J x_lin) M_k^-1 z
                v = self._precondition(z, mass, free, scale[0])
                basis.append(v)
                self.markers.spread(v, self.responses.fields[k])
                f = self.responses.solve(k, nu, dt)
                w = self.markers.interpolate(f)
                if k == 0:                                   # the fluid part's Rayleigh quotient
                    vf = v.reshape(-1)
                    scale[0] = max(dot(vf, w.reshape(-1)) / dot(vf, vf), 1e-12)
                return (w - self._rigid(response(v))).reshape(-1)

            _, y, self.last_iterations, self.last_reduction = gmres(product, r0, self.iterations,
                                                                    self.tolerance)
            g = sum(yk * v for yk, v in zip(y, basis))        # flexible GMRES: x = sum y_k M_k^-1 v_k
            self.responses.add(u, p, y, rho, dt)
        self.memory += g / dt
        x = x0 + response(g)
        impulse = -rho * h3 * dt * self._sums(self.memory)[:, :3]
        return x[:, :3], x[:, 3:], impulse
