"""Particle footprint on the MAC grid: a regularised indicator of a sphere.

phi(s), with s = R - |x - X| the distance inside the sphere's surface, rises smoothly from 0 at the
surface to 1 at depth w (w = ``indicator_width_h`` x h, default 1.5 h):
    phi = 0                                  s <= 0
    phi = s/w - sin(2 pi s / w) / (2 pi)     0 < s < w
    phi = 1                                  s >= w
The band lies inside the sphere, so the footprint's support is the sphere itself.  Defaults
(slugflow/case.py): w = 0 (sharp) and a footprint radius R + 0.25 h (``dlm.footprint_offset_h``);
why, with the measurements: docs/design.md, "Footprint and its 0.25 h offset".
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange


@njit(cache=True, inline="always")
def smoothed_indicator(s, w):
    if s <= 0.0:
        return 0.0
    if s >= w:
        return 1.0
    return s / w - math.sin(2.0 * math.pi * s / w) / (2.0 * math.pi)


@njit(cache=True, inline="always")
def index_range(x, reach, h, offset):
    """Indices i whose point (i + offset) h lies within x +- reach (unwrapped)."""
    lo = int(math.floor((x - reach) / h - offset))
    hi = int(math.ceil((x + reach) / h - offset))
    return lo, hi


@njit(cache=True, parallel=True)
def indicator_field(X, R, w, h, n, walls, out):
    """Cell-centred indicator (sum over particles, clipped to 1) for output."""
    out[:] = 0.0
    for p in range(X.shape[0]):
        reach = R[p]
        lo0, hi0 = index_range(X[p, 0], reach, h, 0.5)
        lo1, hi1 = index_range(X[p, 1], reach, h, 0.5)
        lo2, hi2 = index_range(X[p, 2], reach, h, 0.5)
        for i in prange(lo0, hi0 + 1):
            if walls[0] and (i < 0 or i >= n[0]):
                continue
            ii = i % n[0]
            dx = (i + 0.5) * h - X[p, 0]
            for j in range(lo1, hi1 + 1):
                if walls[1] and (j < 0 or j >= n[1]):
                    continue
                jj = j % n[1]
                dy = (j + 0.5) * h - X[p, 1]
                for k in range(lo2, hi2 + 1):
                    if walls[2] and (k < 0 or k >= n[2]):
                        continue
                    kk = k % n[2]
                    dz = (k + 0.5) * h - X[p, 2]
                    phi = smoothed_indicator(R[p] - math.sqrt(dx * dx + dy * dy + dz * dz), w)
                    out[ii, jj, kk] = min(1.0, out[ii, jj, kk] + phi)
    return out


def sphere_volume(R):
    return 4.0 / 3.0 * np.pi * np.asarray(R) ** 3


def sphere_inertia_per_density(R):
    """Moment of inertia of a sphere divided by its density: (8 pi / 15) R^5."""
    return 8.0 * np.pi / 15.0 * np.asarray(R) ** 5
