"""Regularised footprint: Lagrangian surface markers and a smoothed delta kernel (an experiment;
docs/scheme.md, section 6; bench/marker_probe.py uses it).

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
spreading is the transpose of the interpolation.  Periodic axes only (walls: not yet).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit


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


@njit(cache=True)
def kernel_weights(X, h, n, idx, w):
    """For each marker l at X[l] and component c: the 27 grid points of its support, as flat
    indices into a (3, n0, n1, n2) velocity array (periodic wrap), and their weights
    phi phi phi (summing to one)."""
    for l in range(X.shape[0]):
        for c in range(3):
            o0 = 0.0 if c == 0 else 0.5
            o1 = 0.0 if c == 1 else 0.5
            o2 = 0.0 if c == 2 else 0.5
            s0, s1, s2 = X[l, 0] / h - o0, X[l, 1] / h - o1, X[l, 2] / h - o2
            b0 = int(math.floor(s0 + 0.5)) - 1
            b1 = int(math.floor(s1 + 0.5)) - 1
            b2 = int(math.floor(s2 + 0.5)) - 1
            e = 0
            for di in range(3):
                i = b0 + di
                wi = roma(s0 - i)
                for dj in range(3):
                    j = b1 + dj
                    wj = wi * roma(s1 - j)
                    for dk in range(3):
                        k = b2 + dk
                        idx[l, c, e] = ((c * n[0] + i % n[0]) * n[1] + j % n[1]) * n[2] + k % n[2]
                        w[l, c, e] = wj * roma(s2 - k)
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


class Markers:
    """The markers of one sphere at a centre, with their kernel weights on a grid."""

    def __init__(self, grid, offsets):
        if any(grid.walls):
            raise ValueError("markers: periodic axes only (walls are not supported yet)")
        self.grid = grid
        self.offsets = np.ascontiguousarray(offsets, dtype=float)
        self.n = np.array(grid.n, dtype=np.int64)
        m = len(self.offsets)
        self.idx = np.zeros((m, 3, 27), dtype=np.int64)
        self.w = np.zeros((m, 3, 27))

    def place(self, centre):
        """Kernel weights for the markers about this centre (wrapped into the box)."""
        X = np.ascontiguousarray((np.asarray(centre, dtype=float)[None, :] + self.offsets)
                                 % self.grid.size)
        kernel_weights(X, self.grid.h, self.n, self.idx, self.w)

    def interpolate(self, u):
        return interpolate(u.reshape(-1), self.idx, self.w, np.empty((len(self.offsets), 3)))

    def spread(self, F, out):
        spread(np.ascontiguousarray(F), self.idx, self.w, out.reshape(-1))
        return out
