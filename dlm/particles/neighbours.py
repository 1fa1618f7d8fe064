"""Neighbour search shared by the contact models (Numba): cell lists, pair lists, periodic images,
the Verlet skin.

A linked cell list (``build_cell_list``) is turned into a pair list (``build_pairs``) of the pairs
with some image closer than R_i + R_j + margin, in the traversal order.  The sub-step loops keep
such a list as a Verlet list with margin range + skin and rebuild it once a particle has moved
more than skin/2 (``moved_beyond``).  ``minimum_image`` and ``image_shifts`` are the periodic
images of a pair, used by every pair loop.

Conventions: positions are unwrapped; along a periodic axis a the period is box[a] and the
separation of a pair is taken over its images; along a wall axis the walls are the planes 0 and
box[a].  CGS units.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

MAX_SKIN_R = 0.5       # largest Verlet skin, in units of the largest radius


@njit(cache=True)
def verlet_skin(rmax, vmax, dt):
    """Skin of a Verlet list kept over one fluid step dt: about twice the distance the fastest
    particle (speed bound vmax) covers in dt, within [0.1, MAX_SKIN_R] rmax.  Any skin is safe
    (the list is rebuilt once a particle has moved skin/2); this one keeps the builds to about one
    per step."""
    return min(MAX_SKIN_R * rmax, max(0.1 * rmax, 2.0 * vmax * dt))


@njit(cache=True)
def minimum_image(X, i, j, box, periodic):
    """X_i - X_j with the minimum-image separation along the periodic axes."""
    return (_separation(X[i, 0] - X[j, 0], box[0], periodic[0]),
            _separation(X[i, 1] - X[j, 1], box[1], periodic[1]),
            _separation(X[i, 2] - X[j, 2], box[2], periodic[2]))


@njit(cache=True)
def _separation(d, length, periodic):
    if periodic:
        return d - length * math.floor(d / length + 0.5)
    return d


@njit(cache=True)
def image_shifts(box, periodic, ncell, cutoff):
    """Offsets (M, 3) to add to a pair's minimum-image separation, one row per image to visit:
    along a periodic axis with fewer than 3 cells, |dx0 + m L| < cutoff needs |m| <= mmax =
    int(cutoff / L) + 1; elsewhere the minimum image (m = 0) is the only one.  Rows in the order
    m0 outermost, m2 innermost."""
    mmax = np.zeros(3, np.int64)
    for a in range(3):
        if periodic[a] and ncell[a] < 3:
            mmax[a] = int(cutoff / box[a]) + 1
    shifts = np.empty(((2 * mmax[0] + 1) * (2 * mmax[1] + 1) * (2 * mmax[2] + 1), 3))
    k = 0
    for m0 in range(-mmax[0], mmax[0] + 1):
        for m1 in range(-mmax[1], mmax[1] + 1):
            for m2 in range(-mmax[2], mmax[2] + 1):
                shifts[k, 0] = m0 * box[0]
                shifts[k, 1] = m1 * box[1]
                shifts[k, 2] = m2 * box[2]
                k += 1
    return shifts


@njit(cache=True)
def build_cell_list(X, box, periodic, ncell, cutoff):
    """Linked cell list: cell (N, 3) of every particle, head (per cell) / nxt (per particle) of
    the lists, and the image shifts of the cutoff (``image_shifts``)."""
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
    return cell, head, nxt, image_shifts(box, periodic, ncell, cutoff)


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
def build_pairs(X, R, box, periodic, ncell, margin):
    """Pair list: every pair (i < j) with some image closer than R_i + R_j + margin, found with a
    cell list of cutoff 2 max(R) + margin (ncell cells at least that wide), in the order of the
    cell-list traversal.  margin = force range (the force kernels) or range + a Verlet skin (the
    sub-step loops).  Returns the pairs (P, 2)."""
    n = X.shape[0]
    rmax = 0.0
    for i in range(n):
        rmax = max(rmax, R[i])
    cutoff = 2.0 * rmax + margin
    cell, head, nxt, shifts = build_cell_list(X, box, periodic, ncell, cutoff)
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
                        if j > i and _within(i, j, X, R, box, periodic, shifts, margin):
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
def _within(i, j, X, R, box, periodic, shifts, margin):
    """True if some image of the pair (i, j) has centre distance < R_i + R_j + margin."""
    b0, b1, b2 = minimum_image(X, i, j, box, periodic)
    reach = R[i] + R[j] + margin
    for s in range(shifts.shape[0]):
        dx, dy, dz = b0 + shifts[s, 0], b1 + shifts[s, 1], b2 + shifts[s, 2]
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


# ----------------------------------------------------------------------------------------------
# gaps
# ----------------------------------------------------------------------------------------------
@njit(cache=True)
def _pair_list_gap(X, R, box, periodic, shifts, pairs):
    gap = np.inf
    for p in range(pairs.shape[0]):
        i, j = pairs[p, 0], pairs[p, 1]
        b0, b1, b2 = minimum_image(X, i, j, box, periodic)
        for s in range(shifts.shape[0]):
            dx, dy, dz = b0 + shifts[s, 0], b1 + shifts[s, 1], b2 + shifts[s, 2]
            gap = min(gap, math.sqrt(dx * dx + dy * dy + dz * dz) - R[i] - R[j])
    return gap


@njit(cache=True)
def pair_gap_within(X, R, box, periodic, ncell, margin):
    """Smallest surface gap of the pairs with some image closer than R_i + R_j + margin (inf if
    none); ncell cells at least 2 max R + margin wide."""
    rmax = 0.0
    for i in range(X.shape[0]):
        rmax = max(rmax, R[i])
    pairs = build_pairs(X, R, box, periodic, ncell, margin)
    return _pair_list_gap(X, R, box, periodic, image_shifts(box, periodic, ncell, 2.0 * rmax + margin),
                          pairs)


@njit(cache=True)
def smallest_pair_gap(X, R, box, periodic, rng):
    """Exact smallest surface gap over all pairs and their images (all-pairs search; the images
    those of a cutoff 2 max R + rng with one cell)."""
    n = X.shape[0]
    if n < 2:
        return np.inf
    rmax = 0.0
    for i in range(n):
        rmax = max(rmax, R[i])
    one = np.ones(3, np.int64)
    # every pair's minimum image is closer than R_i + R_j + box[0] + box[1] + box[2]
    pairs = build_pairs(X, R, box, periodic, one, box[0] + box[1] + box[2])
    return _pair_list_gap(X, R, box, periodic, image_shifts(box, periodic, one, 2.0 * rmax + rng),
                          pairs)
