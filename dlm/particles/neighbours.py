"""Numba kernels of the thesis's short-range repulsion (thesis §4.2, eqs 12-13).

Neighbour search (shared with ``dlm/contact_kernels.py``): a linked cell list (``build_cell_list``)
turned into a pair list (``build_pairs``) of the pairs within a margin, in the traversal order.
``repulsion_kernel`` sums the particle-particle forces of eq. 12 over the pairs within range once
per pair (Newton's third law, so the total is exactly antisymmetric), adds the particle-wall forces
of eq. 13 and returns the smallest surface gap among those pairs.  ``predict_kernel`` runs
the eq.-29 sub-steps of ``collisions.predict`` with the same forces, the pairs from a Verlet list
(``build_pairs``) rebuilt only when a particle has moved more than skin/2.
Orchestration (cell counts, the all-pairs fallback, self images, the skin) lives in
``dlm/collisions.py``.

Conventions: positions are unwrapped; along a periodic axis a the period is box[a] and the
separation of a pair is taken over its images; along a wall axis the walls are the planes 0 and
box[a].  CGS units: X, R, box, rng in cm, inv_eps in dyn/cm^3, F in dyn.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def build_cell_list(X, box, periodic, ncell, cutoff):
    """Linked cell list: cell (N, 3) of every particle, head (per cell) / nxt (per particle) of
    the lists, and mmax (3,): along a periodic axis with fewer than 3 cells, |dx0 + m L| < cutoff
    needs |m| <= mmax (images to sum)."""
    n = X.shape[0]
    cell = np.empty((n, 3), np.int64)
    size = np.empty(3)
    for a in range(3):
        size[a] = box[a] / ncell[a]
    for i in range(n):
        for a in range(3):
            x = X[i, a]
            if periodic[a]:
                x = x - box[a] * math.floor(x / box[a])
            c = int(x / size[a])
            cell[i, a] = min(max(c, 0), ncell[a] - 1)
    head = -np.ones(ncell[0] * ncell[1] * ncell[2], np.int64)
    nxt = np.empty(n, np.int64)
    for i in range(n):
        c = (cell[i, 0] * ncell[1] + cell[i, 1]) * ncell[2] + cell[i, 2]
        nxt[i] = head[c]
        head[c] = i
    return cell, head, nxt, image_counts(box, periodic, ncell, cutoff)


@njit(cache=True)
def image_counts(box, periodic, ncell, cutoff):
    """mmax (3,): along a periodic axis with fewer than 3 cells, |dx0 + m L| < cutoff needs
    |m| <= mmax (images to sum); 0 elsewhere (the minimum image is the only one)."""
    mmax = np.zeros(3, np.int64)
    for a in range(3):
        if periodic[a] and ncell[a] < 3:
            mmax[a] = int(cutoff / box[a]) + 1
    return mmax


@njit(cache=True)
def neighbour_cells(cell_i, ncell, periodic, nb, nnb):
    """Neighbour cells of a particle's cell along each axis, without duplicates: nb[a, :nnb[a]]."""
    for a in range(3):
        c = cell_i[a]
        m = ncell[a]
        k = 0
        if periodic[a] and m >= 3:
            nb[a, 0] = (c - 1) % m
            nb[a, 1] = c
            nb[a, 2] = (c + 1) % m
            k = 3
        elif periodic[a]:                 # 1 or 2 cells: all of them
            for q in range(m):
                nb[a, k] = q
                k += 1
        else:
            for q in range(max(c - 1, 0), min(c + 1, m - 1) + 1):
                nb[a, k] = q
                k += 1
        nnb[a] = k


@njit(cache=True)
def build_pairs(X, R, box, periodic, ncell, skin):
    """Pair list: every pair (i < j) with some image closer than R_i + R_j + skin, found with a
    cell list of cutoff 2 max(R) + skin (ncell cells at least that wide), in the order of the
    cell-list traversal.  skin = force range (the force kernels) or range + a Verlet skin (the
    sub-step loops).  Returns the pairs (P, 2)."""
    n = X.shape[0]
    rmax = 0.0
    for i in range(n):
        rmax = max(rmax, R[i])
    cutoff = 2.0 * rmax + skin
    cell, head, nxt, mmax = build_cell_list(X, box, periodic, ncell, cutoff)
    nb = np.empty((3, 3), np.int64)
    nnb = np.empty(3, np.int64)
    pairs = np.empty((8 * n + 16, 2), np.int64)
    npair = 0
    for i in range(n):
        neighbour_cells(cell[i], ncell, periodic, nb, nnb)
        for p0 in range(nnb[0]):
            for p1 in range(nnb[1]):
                for p2 in range(nnb[2]):
                    c = (nb[0, p0] * ncell[1] + nb[1, p1]) * ncell[2] + nb[2, p2]
                    j = head[c]
                    while j >= 0:
                        if j > i and _within(i, j, X, R, box, periodic, mmax, skin):
                            if npair == pairs.shape[0]:
                                grown = np.empty((2 * npair, 2), np.int64)
                                grown[:npair] = pairs
                                pairs = grown
                            pairs[npair, 0] = i
                            pairs[npair, 1] = j
                            npair += 1
                        j = nxt[j]
    return pairs[:npair]


@njit(cache=True)
def _within(i, j, X, R, box, periodic, mmax, skin):
    """True if some image of the pair (i, j) has centre distance < R_i + R_j + skin."""
    b0 = _separation(X[i, 0] - X[j, 0], box[0], periodic[0])
    b1 = _separation(X[i, 1] - X[j, 1], box[1], periodic[1])
    b2 = _separation(X[i, 2] - X[j, 2], box[2], periodic[2])
    reach = R[i] + R[j] + skin
    for m0 in range(-mmax[0], mmax[0] + 1):
        dx = b0 + m0 * box[0]
        for m1 in range(-mmax[1], mmax[1] + 1):
            dy = b1 + m1 * box[1]
            for m2 in range(-mmax[2], mmax[2] + 1):
                dz = b2 + m2 * box[2]
                if dx * dx + dy * dy + dz * dz < reach * reach:
                    return True
    return False


@njit(cache=True)
def moved_beyond(X, Xref, half2):
    """True if some particle is farther than sqrt(half2) (= skin/2) from its position at the
    last list build."""
    for i in range(X.shape[0]):
        d0 = X[i, 0] - Xref[i, 0]
        d1 = X[i, 1] - Xref[i, 1]
        d2 = X[i, 2] - Xref[i, 2]
        if d0 * d0 + d1 * d1 + d2 * d2 > half2:
            return True
    return False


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
    mmax = image_counts(box, periodic, ncell, 2.0 * rmax + rng)
    return _pair_list_forces(X, R, box, periodic, mmax, pairs, rng, inv_eps_p, inv_eps_w, F)


@njit(cache=True)
def smallest_pair_gap(X, R, box, periodic, rng):
    """Exact smallest surface gap over all pairs and their images (all-pairs search; the images
    those of a cutoff 2 max R + rng, as repulsion_kernel with one cell)."""
    n = X.shape[0]
    if n < 2:
        return np.inf
    rmax = 0.0
    for i in range(n):
        rmax = max(rmax, R[i])
    one = np.ones(3, np.int64)
    # every pair's minimum image is closer than R_i + R_j + box[0] + box[1] + box[2]
    pairs = build_pairs(X, R, box, periodic, one, box[0] + box[1] + box[2])
    mmax = image_counts(box, periodic, one, 2.0 * rmax + rng)
    F = np.zeros((n, 3))
    gap = np.inf
    for p in range(pairs.shape[0]):
        gap = _pair(pairs[p, 0], pairs[p, 1], X, R, box, periodic, mmax, rng, 0.0, F, gap)
    return gap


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
def _pair(i, j, X, R, box, periodic, mmax, rng, inv_eps_p, F, best_gap):
    """Eq. 12 for the pair (i, j) over all its images within range; returns the updated min gap."""
    b0 = _separation(X[i, 0] - X[j, 0], box[0], periodic[0])
    b1 = _separation(X[i, 1] - X[j, 1], box[1], periodic[1])
    b2 = _separation(X[i, 2] - X[j, 2], box[2], periodic[2])
    reach = R[i] + R[j] + rng
    for m0 in range(-mmax[0], mmax[0] + 1):
        dx = b0 + m0 * box[0]
        for m1 in range(-mmax[1], mmax[1] + 1):
            dy = b1 + m1 * box[1]
            for m2 in range(-mmax[2], mmax[2] + 1):
                dz = b2 + m2 * box[2]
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
def _separation(d, length, periodic):
    """Minimum-image separation along a periodic axis; unchanged along a wall axis."""
    if periodic:
        return d - length * math.floor(d / length + 0.5)
    return d


# ----------------------------------------------------------------------------------------------
# eq. 29 sub-steps in one compiled loop, with a Verlet pair list (as contact_kernels's Hertz one)
# ----------------------------------------------------------------------------------------------
@njit(cache=True)
def _pair_list_forces(X, R, box, periodic, mmax, pairs, rng, inv_eps_p, inv_eps_w, F):
    """Fill F with eqs 12 + 13 over a pair list (each pair once: Newton's third law exact);
    returns the smallest surface gap of the listed pairs."""
    F[:, :] = 0.0
    gap = np.inf
    for p in range(pairs.shape[0]):
        gap = _pair(pairs[p, 0], pairs[p, 1], X, R, box, periodic, mmax, rng, inv_eps_p, F, gap)
    _walls(X, R, box, periodic, rng, inv_eps_w, F)
    return gap


@njit(cache=True)
def predict_kernel(X, U, R, g, m, free, dt, K, box, periodic, ncell, ncell_list, rng,
                   inv_eps_p, inv_eps_w, X_out, U_out):
    """Thesis eq. 29 sub-steps (tau = dt/K) for the repulsion of eqs 12-13 (the scheme and
    arithmetic of ``collisions.predict``); non-free particles get g, 1/m and the X step set to 0.
    Returns -1 (nothing done) if a free particle has m <= 0.

    Pairs come from a Verlet list (``build_pairs`` with margin rng + skin: some image
    closer than R_i + R_j + rng + skin), rebuilt before a force evaluation whenever a particle has
    moved more than skin/2 since the last build, so no pair within the range is ever missed.
    ncell is the force layout (cutoff 2 max R + rng: the images, as repulsion_kernel), ncell_list
    the list layout (cutoff 2 max R + rng + 0.5 max R, the largest skin).  Skin: about twice the
    distance the fastest particle covers in dt, within [0.1, 0.5] max R (any skin is safe; this one
    keeps the builds to about one per call).  Returns the number of list builds."""
    n = X.shape[0]
    rmax = 0.0
    umax = 0.0
    for i in range(n):
        if free[i] and not m[i] > 0.0:
            return -1
        rmax = max(rmax, R[i])
        for a in range(3):
            umax = max(umax, abs(U[i, a]))
    vmax = umax * math.sqrt(3.0) + math.sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]) * dt
    skin = min(0.5 * rmax, max(0.1 * rmax, 2.0 * vmax * dt))
    tau = dt / K
    mmax = image_counts(box, periodic, ncell, 2.0 * rmax + rng)     # force images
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
    _pair_list_forces(X_out, R, box, periodic, mmax, pairs, rng, inv_eps_p, inv_eps_w, F)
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
        _pair_list_forces(Xs, R, box, periodic, mmax, pairs, rng, inv_eps_p, inv_eps_w, F)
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
            _pair_list_forces(X_out, R, box, periodic, mmax, pairs, rng, inv_eps_p, inv_eps_w, F)
    return builds
