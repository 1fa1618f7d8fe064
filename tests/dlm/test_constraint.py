"""The rigid-body constraint step (dlm/constraint.py) on its own: total momentum of fluid + particles
conserved to round-off on a random field; a field already in rigid motion with the particles is left
as it is (Galilean consistency); held particles keep their set velocity."""
import numpy as np
import pytest

from dlm.constraint import RigidBodyConstraint
from dlm.fluid.grid import Grid
from dlm.geometry import sphere_volume
from reference_kernels import wall_velocity

RHO_L, RHO_P, DT = 1.0, 1.4, 1e-3


def setup(walls=(False, False, False), memory=True, width_h=0.0, seed=0):
    grid = Grid((16, 12, 20), 0.05, walls)
    rng = np.random.default_rng(seed)
    X = np.array([[0.25, 0.3, 0.3], [0.55, 0.3, 0.62], [0.4, 0.35, 0.9]])
    R = np.full(3, 0.1)
    c = RigidBodyConstraint(grid, R, width_h, memory=memory, offset_h=0.25)
    u = wall_velocity(rng, grid.n, walls)
    return grid, c, X, R, u, rng


def momentum(grid, u, U, R):
    m_e = (RHO_P - RHO_L) * sphere_volume(R)
    return RHO_L * u.reshape(3, -1).sum(axis=1) * grid.h ** 3 + (m_e[:, None] * U).sum(axis=0)


@pytest.mark.parametrize("memory", [False, True])
@pytest.mark.parametrize("width_h", [0.0, 1.5])
def test_momentum_conserved_to_round_off(memory, width_h):
    grid, c, X, R, u, rng = setup(memory=memory, width_h=width_h)
    U_pred, W_pred = rng.standard_normal((3, 3)), rng.standard_normal((3, 3))
    before = momentum(grid, u, U_pred, R)
    U, W, impulse = c.apply(u, X, U_pred, W_pred, RHO_P, RHO_L, np.ones(3, bool), np.zeros((3, 3)), DT)
    after = momentum(grid, u, U, R)
    scale = RHO_L * np.abs(u).sum() * grid.h ** 3
    assert np.max(np.abs(after - before)) < 1e-13 * scale
    # the impulse the fluid gave the particles is what the fluid lost
    m_e = (RHO_P - RHO_L) * sphere_volume(R)
    assert np.allclose(impulse, m_e[:, None] * (U - U_pred), rtol=1e-10, atol=1e-13 * scale)


def test_rigid_motion_is_left_unchanged():
    """u = V everywhere and particles predicted at V without rotation: nothing to correct."""
    grid, c, X, R, _, _ = setup()
    V = np.array([0.3, -1.2, 2.5])
    u = np.broadcast_to(V[:, None, None, None], (3,) + grid.n).copy()
    U, W, _ = c.apply(u, X, np.tile(V, (3, 1)), np.zeros((3, 3)), RHO_P, RHO_L, np.ones(3, bool),
                      np.zeros((3, 3)), DT)
    assert np.max(np.abs(U - V)) < 1e-12 and np.max(np.abs(W)) < 1e-12
    assert np.max(np.abs(u - V[:, None, None, None])) < 1e-12


def test_held_particles_keep_their_velocity_and_the_fluid_follows():
    grid, c, X, R, u, rng = setup(walls=(True, False, False))
    U_set = np.tile([0.0, 0.0, 1.5], (3, 1))
    free = np.array([True, False, False])
    U, W, _ = c.apply(u, X, rng.standard_normal((3, 3)), np.zeros((3, 3)), RHO_P, RHO_L, free,
                      U_set, DT)
    assert np.array_equal(U[1:], U_set[1:]) and np.all(W[1:] == 0.0)
    # the fluid at the grid point nearest the held sphere's centre (well inside) moves with it
    h = grid.h
    i, j, k = (np.round(X[1] / h)).astype(int)        # z-face (i+1/2, j+1/2, k) h: inside R
    assert u[2, i, j, k] == pytest.approx(1.5, abs=1e-12)
