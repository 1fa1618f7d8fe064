"""The advection operator against the analytic (u.grad)u of Taylor-Green fields (periodic box),
in each of the three planes so that every component and offset is exercised: second order."""
import numpy as np
import pytest

from dlm.fluid.grid import Grid
from dlm.fluid.operators import advect_update_planes
from reference_kernels import advect_and_update, pad_velocity, padded_shape, wall_velocity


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


def _pad_reference(u, walls):
    """The ghost layers of the module docstring, one axis after the other, in numpy."""
    P = np.zeros((3,) + tuple(n + 2 for n in u.shape[1:]))
    P[:, 1:-1, 1:-1, 1:-1] = u
    for a in range(3):
        n = u.shape[1 + a]
        for c in range(3):
            Pc = np.moveaxis(P[c], a, 0)
            if not walls[a]:
                Pc[0], Pc[n + 1] = Pc[n], Pc[1]
            elif c == a:
                Pc[0], Pc[n + 1] = -Pc[2], 0.0
            else:
                Pc[0], Pc[n + 1] = -Pc[1], -Pc[n]
    return P


@pytest.mark.parametrize("walls", [(False, False, False), (True, False, False), (False, True, True),
                                   (True, True, True)])
def test_pad_velocity_matches_reference(walls):
    grid = Grid((5, 6, 7), 0.1, walls)
    u = np.random.default_rng(1).standard_normal((3,) + grid.n)
    P = np.full(padded_shape(grid), np.nan)
    pad_velocity(u, np.array(walls), P)
    assert np.array_equal(P, _pad_reference(u, walls))


def _advection_reference(P, walls, h):
    """The conservative centred fluxes of advect_and_update, array-wise from the padded field."""
    def s(c, di, dj, dk):
        n0, n1, n2 = (m - 2 for m in P.shape[1:])
        return P[c, 1 + di:1 + di + n0, 1 + dj:1 + dj + n1, 1 + dk:1 + dk + n2]
    q = 0.25 / h
    N = np.empty((3,) + tuple(m - 2 for m in P.shape[1:]))
    for a in range(3):
        e = [0, 0, 0]
        e[a] = 1
        acc = 0.0
        for b in range(3):
            f = [0, 0, 0]
            f[b] = 1
            ma = [-x for x in e]
            # flux of u_a through the high and low b-faces of the point of component a
            hi = (s(b, *f) + s(b, *[f[i] - e[i] for i in range(3)])) * (s(a, 0, 0, 0) + s(a, *f))
            lo = (s(b, 0, 0, 0) + s(b, *ma)) * (s(a, *[-x for x in f]) + s(a, 0, 0, 0))
            acc = acc + (hi - lo)
        N[a] = acc * q
        if walls[a]:
            np.moveaxis(N[a], a, 0)[0] = 0.0
    return N


@pytest.mark.parametrize("walls", [(False, False, False), (True, False, False), (True, True, True)])
def test_advection_matches_array_reference(walls):
    grid = Grid((6, 5, 7), 0.1, walls)
    rng = np.random.default_rng(2)
    u = wall_velocity(rng, grid.n, walls)
    P = np.zeros(padded_shape(grid))
    pad_velocity(u, np.array(walls), P)
    N = np.zeros_like(u)
    advect_and_update(P, np.array(walls), grid.h, N, np.zeros_like(u), 1.0, 0.0, 0.0, np.zeros(3),
                      u.copy())
    assert np.allclose(N, _advection_reference(P, walls, grid.h), rtol=0, atol=1e-12)


@pytest.mark.parametrize("walls", [(False, False, False), (True, False, False), (False, True, True),
                                   (True, True, True)])
@pytest.mark.parametrize("chunks", [1, 3, 20])
def test_plane_ring_advection_is_bitwise_the_padded_one(walls, chunks):
    grid = Grid((9, 5, 6), 0.1, walls)
    rng = np.random.default_rng(5)
    u = wall_velocity(rng, grid.n, walls)
    N_old = rng.standard_normal(u.shape)
    f, w = np.array([1.0, -2.0, 3.0]), np.array(walls)
    P = np.zeros(padded_shape(grid))
    pad_velocity(u, w, P)
    N1, u1 = np.zeros_like(u), u.copy()
    advect_and_update(P, w, grid.h, N1, N_old, 1.5, -0.5, 0.01, f, u1)
    N2, u2 = np.zeros_like(u), np.full_like(u, np.nan)
    advect_update_planes(u, w, grid.h, N2, N_old, 1.5, -0.5, 0.01, f, u2, chunks)
    assert np.array_equal(N1, N2) and np.array_equal(u1, u2)
