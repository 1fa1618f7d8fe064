"""The thesis's short-range repulsion (thesis §4.2 eqs 12-13) and its compiled eq.-29 sub-steps.

    eq. 12  F_ij = (1/eps_p) (X_i - X_j) (R_i + R_j + rho - d_ij)^2   for d_ij < R_i + R_j + rho
    eq. 13  F_iw = (1/eps_w) (X_i - X_i') (2 R_i + rho - d_i)^2       for d_i  < 2 R_i + rho

with X_i' the image of particle i mirrored across the wall (d_i = 2 x distance to the wall).  The
vectors X_i - X_j are not normalised (as written in the thesis); CGS, so 1/eps in dyn/cm^3.  Along
periodic axes the separation is taken over the periodic images.  Forces are summed once per pair
(Newton's third law, so the total is exactly antisymmetric).
"""
from __future__ import annotations

import math
import numbers

import numpy as np
from numba import njit

from .base import ContactModel, PeriodicBox, as_state, check_mass, check_step, register
from .neighbours import MAX_SKIN_R, build_pairs, image_shifts, minimum_image, moved_beyond, verlet_skin


@register("thesis")
class ThesisRepulsion(ContactModel):
    """Eqs 12-13 with force range rho = range_cm and stiffnesses 1/eps_p, 1/eps_w."""

    def __init__(self, box_cm, walls, range_cm, eps_p, eps_w):
        self.geometry = PeriodicBox(box_cm, walls)
        for key, v in (("range_cm", range_cm), ("eps_p", eps_p), ("eps_w", eps_w)):
            ok = isinstance(v, numbers.Real) and not isinstance(v, bool)
            if not (ok and math.isfinite(v) and v > 0):
                unit = "cm" if key == "range_cm" else "cm^3/dyn"
                raise ValueError(f"ThesisRepulsion: {key} = {v!r} {unit}: must be a positive number")
        self.range_cm = float(range_cm)
        self.eps_p = float(eps_p)
        self.eps_w = float(eps_w)
        self._layout_key = None
        self._layout = None
        self.list_builds = 0

    @classmethod
    def from_parameters(cls, box_cm, walls, grid_h, params):
        """params: the case's ``dlm.collision`` section; rho = range_h * h (thesis: 1.5 h)."""
        return cls(box_cm, walls, params["range_h"] * grid_h, params["eps_p"], params["eps_w"])

    def elastic_forces(self, X, R):
        return self._forces_and_gap(X, R)[0]

    def forces_and_gap(self, X, R):
        """Forces, and the smallest pair gap if it is below the force range (else inf)."""
        return self._forces_and_gap(*as_state(X, R))

    def _forces_and_gap(self, X, R):
        F = np.empty_like(X)
        if len(R) == 0:
            return F, math.inf
        geo = self.geometry
        g = repulsion_kernel(X, R, geo.box, geo.periodic, self._cell_layouts(R)[0],
                             self.range_cm, 1.0 / self.eps_p, 1.0 / self.eps_w, F)
        return F, (g if g <= self.range_cm else math.inf)

    def _cell_layouts(self, R):
        """Cell counts of the force search (cutoff 2 max R + rho) and of the pair list (cutoff
        2 max R + rho + the largest skin); they depend on max R and N only."""
        key = (float(R.max()), len(R))
        if key != self._layout_key:
            geo, rng = self.geometry, self.range_cm
            self._layout = (geo.cell_counts(2.0 * key[0] + rng, key[1]),
                            geo.cell_counts((2.0 + MAX_SKIN_R) * key[0] + rng, key[1]))
            self._layout_key = key
        return self._layout

    def min_gap(self, X, R):
        return self.geometry.min_gap(X, R, self.range_cm)

    def predict(self, X, U, W, R, g, m_excess, dt, K, free):
        """``ContactModel.predict`` (eq. 29) as one Numba kernel, same arithmetic, the pairs from a
        Verlet list; W is unchanged.  Returns (U_half, X_half, W)."""
        # the kernel checks the masses (few Python calls: they are slow next to the threaded solves)
        X, U, R, m, free, K = check_step(X, U, R, m_excess, dt, K, free, check_masses=False)
        g = np.ascontiguousarray(g, dtype=np.float64).reshape(3)
        if not len(R):
            return super().predict(X, U, W, R, g, m, dt, K, free)
        ncell, ncell_list = self._cell_layouts(R)
        geo = self.geometry
        X_out, U_out = np.empty_like(X), np.empty_like(X)
        builds = predict_kernel(X, np.ascontiguousarray(U), R, g, m, free, dt, K, geo.box,
                                geo.periodic, ncell, ncell_list, self.range_cm, 1.0 / self.eps_p,
                                1.0 / self.eps_w, X_out, U_out)
        if builds < 0:
            check_mass(m, free)                      # raises
        self.list_builds = builds                    # pair-list builds (tests)
        return U_out, X_out, W


# ----------------------------------------------------------------------------------------------
# kernels
# ----------------------------------------------------------------------------------------------
@njit(cache=True)
def repulsion_kernel(X, R, box, periodic, ncell, rng, inv_eps_p, inv_eps_w, F):
    """Fill F (N, 3) with eqs 12 + 13; return the smallest surface gap of the pairs within range
    (inf if none).

    ncell[a] cells of size box[a]/ncell[a] >= cutoff = 2 max(R) + rng along axis a.  Along a
    periodic axis with ncell >= 3 the minimum image is the only image within the cutoff
    (box >= 3 cutoff); with fewer cells every cell is a neighbour and every image within the
    cutoff is summed.  ncell = (1, 1, 1) is the exact all-pairs search.
    """
    n = X.shape[0]
    F[:, :] = 0.0
    if n == 0:
        return np.inf
    rmax = 0.0
    for i in range(n):
        rmax = max(rmax, R[i])
    pairs = build_pairs(X, R, box, periodic, ncell, rng)
    shifts = image_shifts(box, periodic, ncell, 2.0 * rmax + rng)
    return _pair_list_forces(X, R, box, periodic, shifts, pairs, rng, inv_eps_p, inv_eps_w, F)


@njit(cache=True)
def _walls(X, R, box, periodic, rng, inv_eps_w, F):
    """Add eq. 13: image particle mirrored across the wall plane, d = 2 x distance to the wall."""
    for i in range(X.shape[0]):
        reach = 2.0 * R[i] + rng
        for a in range(3):
            if periodic[a]:
                continue
            lo = 2.0 * X[i, a]                    # X_i - X_image for the wall at 0
            if abs(lo) < reach:
                F[i, a] += inv_eps_w * lo * (reach - abs(lo)) ** 2
            hi = 2.0 * (X[i, a] - box[a])         # X_i - X_image for the wall at box[a]
            if abs(hi) < reach:
                F[i, a] += inv_eps_w * hi * (reach - abs(hi)) ** 2


@njit(cache=True)
def _pair(i, j, X, R, box, periodic, shifts, rng, inv_eps_p, F, best_gap):
    """Eq. 12 for the pair (i, j) over all its images within range; returns the updated min gap."""
    b0, b1, b2 = minimum_image(X, i, j, box, periodic)
    reach = R[i] + R[j] + rng
    for k in range(shifts.shape[0]):
        dx, dy, dz = b0 + shifts[k, 0], b1 + shifts[k, 1], b2 + shifts[k, 2]
        dist = math.sqrt(dx * dx + dy * dy + dz * dz)
        best_gap = min(best_gap, dist - R[i] - R[j])
        if dist < reach:
            # eq. 12: (X_i - X_j) is deliberately NOT normalised, as in the thesis
            s = inv_eps_p * (reach - dist) ** 2
            F[i, 0] += s * dx
            F[i, 1] += s * dy
            F[i, 2] += s * dz
            F[j, 0] -= s * dx
            F[j, 1] -= s * dy
            F[j, 2] -= s * dz
    return best_gap


@njit(cache=True)
def _pair_list_forces(X, R, box, periodic, shifts, pairs, rng, inv_eps_p, inv_eps_w, F):
    """Fill F with eqs 12 + 13 over a pair list (each pair once: Newton's third law exact);
    returns the smallest surface gap of the listed pairs."""
    F[:, :] = 0.0
    gap = np.inf
    for p in range(pairs.shape[0]):
        gap = _pair(pairs[p, 0], pairs[p, 1], X, R, box, periodic, shifts, rng, inv_eps_p, F, gap)
    _walls(X, R, box, periodic, rng, inv_eps_w, F)
    return gap


@njit(cache=True)
def predict_kernel(X, U, R, g, m, free, dt, K, box, periodic, ncell, ncell_list, rng,
                   inv_eps_p, inv_eps_w, X_out, U_out):
    """Eq. 29 sub-steps (tau = dt/K) with the repulsion of eqs 12-13 (the scheme and arithmetic of
    ``ContactModel.predict``); non-free particles get g, 1/m and the X step set to 0.
    Returns -1 (nothing done) if a free particle has m <= 0, else the number of list builds.

    Pairs come from a Verlet list (``build_pairs`` with margin rng + skin), rebuilt before a force
    evaluation whenever a particle has moved more than skin/2 since the last build, so no pair
    within the range is ever missed.  ncell is the force layout (cutoff 2 max R + rng: the images,
    as repulsion_kernel), ncell_list the list layout (cutoff 2 max R + rng + the largest skin)."""
    n = X.shape[0]
    rmax = 0.0
    umax = 0.0
    for i in range(n):
        if free[i] and not m[i] > 0.0:
            return -1
        rmax = max(rmax, R[i])
        for a in range(3):
            umax = max(umax, abs(U[i, a]))
    # speed bound: |U| <= sqrt(3) max component, plus what gravity adds in dt
    vmax = umax * math.sqrt(3.0) + math.sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]) * dt
    skin = verlet_skin(rmax, vmax, dt)
    tau = dt / K
    shifts = image_shifts(box, periodic, ncell, 2.0 * rmax + rng)     # force images
    gf = np.zeros((n, 3))
    inv_m = np.zeros(n)
    move = np.zeros(n)
    for i in range(n):
        if free[i]:
            inv_m[i] = 1.0 / m[i]
            move[i] = 0.5 * tau
            for a in range(3):
                gf[i, a] = g[a]
    F = np.empty((n, 3))
    A = np.empty((n, 3))
    Xs = np.empty((n, 3))
    for i in range(n):
        for a in range(3):
            X_out[i, a] = X[i, a]
            U_out[i, a] = U[i, a]
    Xref = X_out.copy()
    pairs = build_pairs(Xref, R, box, periodic, ncell_list, rng + skin)
    builds = 1
    half2 = 0.25 * skin * skin
    _pair_list_forces(X_out, R, box, periodic, shifts, pairs, rng, inv_eps_p, inv_eps_w, F)
    for k in range(K):
        for i in range(n):
            for a in range(3):
                A[i, a] = F[i, a] * inv_m[i]
                us = U_out[i, a] + (gf[i, a] + A[i, a]) * tau
                Xs[i, a] = X_out[i, a] + (U_out[i, a] + us) * move[i]
        if moved_beyond(Xs, Xref, half2):
            Xref[:, :] = Xs
            pairs = build_pairs(Xref, R, box, periodic, ncell_list, rng + skin)
            builds += 1
        _pair_list_forces(Xs, R, box, periodic, shifts, pairs, rng, inv_eps_p, inv_eps_w, F)
        for i in range(n):
            for a in range(3):
                u_new = U_out[i, a] + (gf[i, a] + 0.5 * (A[i, a] + F[i, a] * inv_m[i])) * tau
                X_out[i, a] = X_out[i, a] + (U_out[i, a] + u_new) * move[i]
                U_out[i, a] = u_new
        if k < K - 1:
            if moved_beyond(X_out, Xref, half2):
                Xref[:, :] = X_out
                pairs = build_pairs(Xref, R, box, periodic, ncell_list, rng + skin)
                builds += 1
            _pair_list_forces(X_out, R, box, periodic, shifts, pairs, rng, inv_eps_p, inv_eps_w, F)
    return builds
