"""Accuracy of the DLM/FD time step against independent truths (docs/scheme.md has the numbers):
a steady state that must not depend on dt, and Galilean invariance (a sphere array moved at a
prescribed velocity must feel the drag of the fixed array)."""
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))

from accuracy_probe import array_K, wall_flux  # noqa: E402


@pytest.mark.slow
def test_incremental_projection_steady_state_does_not_depend_on_dt():
    """A fixed sphere between two walls, driven by G: the steady flux solves the discrete steady
    equations, which do not contain dt.  The incremental pressure correction reaches that state
    (phi = 0 at a steady state); the non-incremental projection of the thesis does not, its
    viscous step and projection not commuting at the walls (0.67 % apart at nu dt/h^2 = 0.5 and 8)."""
    N, h = 16, 1.0 / 16
    q = {(s, c): wall_flux(N, c * h * h, extra=[f"dlm.time_scheme={s}"])[0]
         for s in ("incremental", "thesis") for c in (0.5, 8.0)}
    assert abs(q["incremental", 8.0] / q["incremental", 0.5] - 1) < 1e-4, q
    # the old scheme's splitting error is what the test removes: it must be visible here
    assert abs(q["thesis", 8.0] / q["thesis", 0.5] - 1) > 3e-3, q
