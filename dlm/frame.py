"""The axis order dlm computes in (docs/design.md, "Solver axes").

The fast solves' real transforms run along the wall axes, and pocketfft runs a transform along the
last, contiguous axis of a C-ordered array about twice as fast as along the first (bench/fft_layout.py:
bitwise the same result).  So dlm computes the case turned so that its wall axes come last: solver
axis i is the case's axis ``order[i]``.  The MAC scheme treats every axis alike, so the turned problem
is the same discrete problem (tests/dlm/test_frame.py: a channel computed both ways agrees to
round-off); the case goes in turned at the boundary (``case``), and what goes out (slug rows,
particle frames, fields) is turned back.
"""
from __future__ import annotations

import copy

import numpy as np

from slugflow.case import SCHEMA, particle_positions, wall_axes

IDENTITY = (0, 1, 2)


def _turned_keys(schema, prefix=""):
    """Dotted keys of the case's per-axis values (kinds vec3 and axes3)."""
    for key, spec in schema.items():
        if isinstance(spec, dict):
            yield from _turned_keys(spec, f"{prefix}{key}.")
        elif spec.kind in ("vec3", "axes3"):
            yield prefix + key


TURNED_KEYS = tuple(_turned_keys(SCHEMA))


class SolverFrame:
    """Solver axis i = case axis ``order[i]``; ``back`` undoes it (case axis a = solver axis back[a])."""

    def __init__(self, order=IDENTITY):
        if sorted(order) != [0, 1, 2]:
            raise ValueError(f"axis order {order}: expected a permutation of 0, 1, 2")
        self.order = tuple(int(a) for a in order)
        self.back = tuple(int(a) for a in np.argsort(self.order))

    @classmethod
    def walls_last(cls, case):
        """The periodic axes first, then the wall axes, each in the case's order."""
        walls = wall_axes(case)
        return cls(sorted(range(3), key=lambda a: (walls[a], a)))

    @property
    def identity(self):
        return self.order == IDENTITY

    def __repr__(self):
        return f"SolverFrame({self.order})"

    # -- into the solver's axes --------------------------------------------------------------------
    def _turn(self, v):
        return [v[a] for a in self.order]

    def case(self, case):
        """The case turned: every per-axis value (TURNED_KEYS, events included) in the solver's
        order, and the particles as the list of their centres (particle_positions in the case's
        axes, so jittered ensembles keep their draw and the spheres their numbering)."""
        if self.identity:
            return case
        out = copy.deepcopy(case)
        X = particle_positions(case)
        for key in TURNED_KEYS:
            section, *path = key.split(".")
            node = out[section]
            for part in path[:-1]:
                node = node[part]
            node[path[-1]] = self._turn(node[path[-1]])
        for ev in out["events"]:
            for key, v in ev["set"].items():
                if key in TURNED_KEYS:
                    ev["set"][key] = self._turn(v)
        out["particles"]["arrangement"] = {"type": "list", "positions_cm": self.vectors(X).tolist()}
        return out

    def vectors(self, A):
        """Case-axis vectors (..., 3) in the solver's axes."""
        return np.asarray(A)[..., list(self.order)]

    # -- back to the case's axes -------------------------------------------------------------------
    def vectors_back(self, A):
        return np.asarray(A)[..., list(self.back)]

    def field_back(self, f):
        """A scalar field (n0, n1, n2) of the solver's grid on the case's grid (a view)."""
        return np.transpose(f, self.back)

    def velocity_back(self, u):
        """A velocity field (3, n0, n1, n2): components and axes in the case's order (a copy unless
        the frame is the identity)."""
        if self.identity:
            return u
        return np.stack([np.transpose(u[b], self.back) for b in self.back])

    def grid_back(self, grid):
        return type(grid)(tuple(grid.n[b] for b in self.back), grid.h,
                          tuple(grid.walls[b] for b in self.back))
