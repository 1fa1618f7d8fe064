"""The advection operator against the analytic (u.grad)u of Taylor-Green fields (periodic box),
in each of the three planes so that every component and offset is exercised: second order."""
import numpy as np
import pytest

from dlm.grid import Grid
from dlm.operators import advect_and_update, pad_velocity, padded_shape


def taylor_green(grid, plane):
    """u_a = sin x_a cos x_b, u_b = -cos x_a sin x_b on the MAC points; exact
    (u.grad)u: N_a = sin(2 x_a)/2, N_b = sin(2 x_b)/2 (divergence-free, so the conservative form
    the solver uses equals it)."""
    a, b = plane
    u = grid.zeros_velocity()
    exact = grid.zeros_velocity()
    for comp in (a, b):
        X = np.meshgrid(*grid.component_coords(comp), indexing="ij")
        if comp == a:
            u[comp] = np.sin(X[a]) * np.cos(X[b])
            exact[comp] = 0.5 * np.sin(2 * X[a])
        else:
            u[comp] = -np.cos(X[a]) * np.sin(X[b])
            exact[comp] = 0.5 * np.sin(2 * X[b])
    return u, exact


@pytest.mark.parametrize("plane", [(0, 1), (1, 2), (2, 0)])
def test_advection_second_order(plane):
    errs = []
    for n in (16, 32, 64):
        grid = Grid((n, n, n), 2 * np.pi / n, (False, False, False))
        u, exact = taylor_green(grid, plane)
        P = np.zeros(padded_shape(grid))
        pad_velocity(u, np.array(grid.walls), P)
        N = np.zeros_like(u)
        # dt = 0: u is left as it is, N holds the advection term
        advect_and_update(P, np.array(grid.walls), grid.h, N, np.zeros_like(u), 1.0, 0.0, 0.0,
                          np.zeros(3), u.copy())
        errs.append(np.max(np.abs(N - exact)))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders > 1.9), (errs, orders)
    assert errs[-1] < 3e-3          # h^2 = 9.6e-3 at n = 64; the leading coefficient is about 0.2


def test_explicit_update_and_wall_faces():
    grid = Grid((8, 6, 5), 0.1, (True, False, True))
    rng = np.random.default_rng(0)
    u = rng.standard_normal((3,) + grid.n)
    u[0, 0] = 0.0
    u[2, :, :, 0] = 0.0
    P = np.zeros(padded_shape(grid))
    pad_velocity(u, np.array(grid.walls), P)
    N, N_old = np.zeros_like(u), rng.standard_normal(u.shape)
    out = u.copy()
    f, dt = np.array([1.0, -2.0, 3.0]), 0.01
    advect_and_update(P, np.array(grid.walls), grid.h, N, N_old, 1.5, -0.5, dt, f, out)
    interior = [np.s_[0, 1:], np.s_[1, :], np.s_[2, :, :, 1:]]
    for c, sl in enumerate(interior):
        ref = u[sl] + dt * f[c] - dt * (1.5 * N[sl] - 0.5 * N_old[sl])
        assert np.allclose(out[sl], ref, rtol=0, atol=1e-14)
    assert np.all(out[0, 0] == 0) and np.all(out[2, :, :, 0] == 0)
    assert np.all(N[0, 0] == 0) and np.all(N[2, :, :, 0] == 0)
