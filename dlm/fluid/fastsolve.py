"""Direct solves of the second-order MAC Laplacian with fast transforms (docs/design.md, "Fast solves").

Along each axis the 1-D operator is diagonalised by a transform chosen by the axis type and by where
the unknown sits:
  periodic                       FFT      lambda h^2 = -4 sin^2(pi k / n),        k = 0..n-1
  wall, cell centres, Neumann    DCT-II   lambda h^2 = -4 sin^2(pi k / (2n)),     k = 0..n-1  (pressure)
  wall, cell centres, no-slip    DST-II   lambda h^2 = -4 sin^2(pi (k+1) / (2n)), k = 0..n-1  (tangential u)
  wall, faces, Dirichlet         DST-I    lambda h^2 = -4 sin^2(pi k / (2n)),     k = 1..n-1  (normal u)
A 3-D solve = real transforms along wall axes, rfft over the periodic axes, a division by the
eigenvalue sum, and the inverse transforms.  Orthonormal transforms (norm='ortho') are their own
adjoints, so the inverse of DST-I is DST-I, of DST-II is DST-III, of DCT-II is DCT-III.
"""
from __future__ import annotations

import numpy as np
import scipy.fft as sfft
from numba import njit, prange

# kinds of 1-D operator
PERIODIC, NEUMANN_CENTRE, DIRICHLET_CENTRE, DIRICHLET_FACE = range(4)


def axis_kind(grid, axis, comp):
    """Operator kind along ``axis`` for velocity component ``comp`` (None = pressure)."""
    if not grid.walls[axis]:
        return PERIODIC
    if comp is None:
        return NEUMANN_CENTRE
    return DIRICHLET_FACE if comp == axis else DIRICHLET_CENTRE


def eigenvalues(kind, n, h):
    """Eigenvalues of the 1-D discrete Laplacian, in the order the transforms return the modes."""
    if kind == PERIODIC:
        k = np.arange(n)
        return -4.0 * np.sin(np.pi * k / n) ** 2 / h ** 2
    if kind == NEUMANN_CENTRE:
        k = np.arange(n)
        return -4.0 * np.sin(np.pi * k / (2 * n)) ** 2 / h ** 2
    if kind == DIRICHLET_CENTRE:
        k = np.arange(n)
        return -4.0 * np.sin(np.pi * (k + 1) / (2 * n)) ** 2 / h ** 2
    k = np.arange(1, n)                       # DIRICHLET_FACE: n-1 interior faces
    return -4.0 * np.sin(np.pi * k / (2 * n)) ** 2 / h ** 2


class LaplaceTransform:
    """Forward/inverse transform that diagonalises the MAC Laplacian of one unknown."""

    def __init__(self, grid, comp=None, workers=1):
        self.grid = grid
        self.comp = comp
        self.workers = workers
        self.kinds = [axis_kind(grid, a, comp) for a in range(3)]
        self.real_axes = [a for a in range(3) if self.kinds[a] != PERIODIC]
        self.fft_axes = [a for a in range(3) if self.kinds[a] == PERIODIC]
        # the face-Dirichlet axis (normal velocity on a wall axis) solves on faces 1..n-1 only
        self.face_axis = comp if (comp is not None and grid.walls[comp]) else None
        lam = []
        for a in range(3):
            ev = eigenvalues(self.kinds[a], grid.n[a], grid.h)
            if self.fft_axes and a == self.fft_axes[-1]:
                ev = ev[: grid.n[a] // 2 + 1]       # rfft keeps the non-negative frequencies
            shape = [1, 1, 1]
            shape[a] = ev.size
            lam.append(ev.reshape(shape))
        self.lam = lam[0] + lam[1] + lam[2]         # eigenvalue sum, broadcast to the modes

    def _interior(self, f):
        if self.face_axis is None:
            return f
        sl = [slice(None)] * 3
        sl[self.face_axis] = slice(1, None)
        return f[tuple(sl)]

    def forward(self, f, overwrite=False):
        """Transform of f; with ``overwrite`` f may be destroyed (the first real transform then
        works in place).  Every later transform works in place on this method's own arrays, so
        fewer large temporaries are allocated (each costs page faults)."""
        g = self._interior(f)
        own = overwrite
        for a in self.real_axes:
            kind = self.kinds[a]
            if kind == NEUMANN_CENTRE:
                g = sfft.dct(g, type=2, axis=a, norm="ortho", workers=self.workers, overwrite_x=own)
            elif kind == DIRICHLET_CENTRE:
                g = sfft.dst(g, type=2, axis=a, norm="ortho", workers=self.workers, overwrite_x=own)
            else:
                g = sfft.dst(g, type=1, axis=a, norm="ortho", workers=self.workers, overwrite_x=own)
            own = True
        if self.fft_axes:
            g = sfft.rfftn(g, axes=self.fft_axes, workers=self.workers, overwrite_x=own)
        return g

    def inverse(self, g, out):
        """Inverse transform of the modes g (destroyed) into out; out=None (no face axis only):
        returned in an array of this method's own, without the copy."""
        if self.fft_axes:
            n = [self.grid.n[a] for a in self.fft_axes]
            g = sfft.irfftn(g, s=n, axes=self.fft_axes, workers=self.workers, overwrite_x=True)
        for a in self.real_axes:
            kind = self.kinds[a]
            if kind == NEUMANN_CENTRE:
                g = sfft.idct(g, type=2, axis=a, norm="ortho", workers=self.workers, overwrite_x=True)
            elif kind == DIRICHLET_CENTRE:
                g = sfft.idst(g, type=2, axis=a, norm="ortho", workers=self.workers, overwrite_x=True)
            else:
                g = sfft.idst(g, type=1, axis=a, norm="ortho", workers=self.workers, overwrite_x=True)
        if self.face_axis is None:
            if out is None:
                return g
            out[...] = g
        else:
            sl = [slice(None)] * 3
            sl[self.face_axis] = 0
            out[tuple(sl)] = 0.0                    # wall face
            self._interior(out)[...] = g
        return out


def _same_array(f, out):
    """out is None or the very array f (possibly another view object of it): f may be destroyed."""
    if out is None:
        return True
    return (out.__array_interface__["data"][0] == f.__array_interface__["data"][0]
            and out.shape == f.shape and out.strides == f.strides)


@njit(cache=True, parallel=True)
def _divide_modes(g, lam, c):
    """g /= (1 - c lam) in place (one pass; dt, hence c, changes every step)."""
    gf = g.reshape(-1)
    lf = lam.reshape(-1)
    for i in prange(gf.size):
        gf[i] = gf[i] / (1.0 - c * lf[i])


class HelmholtzSolver:
    """Solves (I - c L) u = f for one velocity component (implicit viscous step, thesis eq. 27/28
    with the viscous operator treated by backward Euler), c = nu * dt."""

    def __init__(self, grid, comp, workers=1):
        self.tr = LaplaceTransform(grid, comp, workers)
        self.tr.lam = np.ascontiguousarray(np.broadcast_to(self.tr.lam, self.tr.lam.shape))

    def solve(self, f, c, out=None):
        g = self.tr.forward(f, overwrite=_same_array(f, out))
        if not g.flags.c_contiguous:
            g = np.ascontiguousarray(g)
        _divide_modes(g, self.tr.lam, float(c))
        return self.tr.inverse(g, f if out is None else out)


class PoissonSolver:
    """Solves L phi = f for a cell-centred unknown with Neumann (wall) / periodic conditions.
    The constant mode is set to zero (phi has zero mean); f's mean must vanish (it does for a
    divergence)."""

    def __init__(self, grid, workers=1):
        self.tr = LaplaceTransform(grid, None, workers)
        lam = self.tr.lam.copy()
        lam.flat[0] = 1.0
        self._inv = 1.0 / lam
        self._inv.flat[0] = 0.0

    def solve(self, f, out=None):
        g = self.tr.forward(f, overwrite=out is not None and _same_array(f, out))
        g *= self._inv
        return self.tr.inverse(g, np.empty_like(f) if out is None else out)

    def solve_destroying(self, f):
        """phi in an array of the solver's own choosing, f destroyed: solve(f, out=f) less the
        final copy, for a caller that only reads phi once (the projection's gradient pass)."""
        g = self.tr.forward(f, overwrite=True)
        g *= self._inv
        return self.tr.inverse(g, None)
