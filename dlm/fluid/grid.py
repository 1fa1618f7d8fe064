"""Uniform staggered (MAC) grid of cubic cells.

Layout (all arrays have shape ``(nx, ny, nz)``, C order, float64):
  * cell (i, j, k) has its centre at ((i+1/2)h, (j+1/2)h, (k+1/2)h); pressure lives there.
  * velocity component a lives on the faces normal to axis a: ``u[a][i, j, k]`` sits at the centre
    of cell (i, j, k) shifted by -h/2 along a (its "low" face).
  * along a ``wall`` axis a, the faces index 0 and n_a are walls: ``u[a][0, ...] == 0`` always and the
    face n_a is not stored (also zero).  Tangential components obey no-slip through a ghost value
    equal to minus the interior one.  Along a ``periodic`` axis face n_a is face 0.
Velocity is stored as one array ``u`` of shape ``(3, nx, ny, nz)``.
Inside Simulation the axes are the solver's (dlm/frame.py): the case's turned so that its wall axes
come last.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from slugflow.case import wall_axes


@dataclass(frozen=True)
class Grid:
    n: tuple          # cells per axis (nx, ny, nz)
    h: float          # cell size, cm
    walls: tuple      # per axis: True = no-slip walls at 0 and L, False = periodic

    @classmethod
    def from_case(cls, case, h=None):
        h = float(h if h is not None else case["dlm"]["h_cm"])
        L = case["domain"]["size_cm"]
        n = []
        for a, La in enumerate(L):
            m = La / h
            if abs(m - round(m)) > 1e-9 * max(1.0, m) or round(m) < 4:
                raise ValueError(f"key 'dlm.h_cm' = {h} cm: does not divide domain.size_cm[{a}] = "
                                 f"{La} cm into a whole number (>= 4) of cells")
            n.append(int(round(m)))
        return cls(tuple(n), h, wall_axes(case))

    @property
    def shape(self):
        return self.n

    @property
    def size(self):
        return np.array(self.n) * self.h

    @property
    def ncells(self):
        return int(np.prod(self.n))

    def centres(self, axis):
        """1-D coordinates of cell centres along an axis."""
        return (np.arange(self.n[axis]) + 0.5) * self.h

    def faces(self, axis):
        """1-D coordinates of the stored low faces along an axis."""
        return np.arange(self.n[axis]) * self.h

    def component_coords(self, comp):
        """Three 1-D coordinate arrays of the points where velocity component ``comp`` lives."""
        return tuple(self.faces(a) if a == comp else self.centres(a) for a in range(3))

    def zeros(self):
        return np.zeros(self.n)

    def zeros_velocity(self):
        return np.zeros((3,) + tuple(self.n))
