"""The implicit coupling (dlm/coupling.py): its linear model of the closed-form constraint is exact
(a converged forcing leaves the closed form nothing to correct), it conserves momentum, and it
takes the time-step dependence out of the moving-array drag (Galilean invariance; docs/scheme.md,
section 5 has the numbers)."""
import sys
from pathlib import Path

import numpy as np
import pytest

from dlm.constraint import RigidBodyConstraint
from dlm.coupling import ImplicitCoupling
from dlm.fluid import operators as ops
from dlm.fluid.fastsolve import HelmholtzSolver, PoissonSolver
from dlm.fluid.grid import Grid
from reference_kernels import wall_velocity

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))

from accuracy_probe import array_K  # noqa: E402

RHO_L, RHO_P, DT, NU = 1.0, 1.4, 2e-3, 1.0


def projected(grid, u):
    div = grid.zeros()
    ops.divergence(u, np.array(grid.walls), grid.h, div)
    phi = PoissonSolver(grid).solve(div)
    ops.subtract_gradient(u, phi, np.array(grid.walls), grid.h, 1.0)
    return u


@pytest.mark.parametrize("walls", [(False, False, False), (True, False, False)])
def test_converged_forcing_leaves_the_closed_form_nothing_to_correct(walls):
    """Free and held spheres, a random divergence-free field and stored multipliers: after the
    coupling has converged, the closed-form constraint (the independent code path that imposes the
    rigid motion) changes the field by round-off only, and a held sphere keeps its velocity."""
    grid = Grid((16, 12, 20), 0.05, walls)
    rng = np.random.default_rng(2)
    X = np.array([[0.25, 0.3, 0.3], [0.55, 0.3, 0.62], [0.4, 0.35, 0.9]])
    con = RigidBodyConstraint(grid, np.full(3, 0.1), 0.0, memory=True, offset_h=0.25, extrapolate=False)
    free = np.array([True, False, True])
    U_set = np.tile([0.0, 0.0, 0.7], (3, 1))
    args = (RHO_P, RHO_L, free, U_set, DT)
    u = projected(grid, wall_velocity(rng, grid.n, walls))
    con.apply(u, X, rng.standard_normal((3, 3)), rng.standard_normal((3, 3)), *args)   # some memory
    u = projected(grid, wall_velocity(rng, grid.n, walls))
    U_pred, W_pred = rng.standard_normal((3, 3)), rng.standard_normal((3, 3))
    before = u.copy()
    cpl = ImplicitCoupling(grid, [HelmholtzSolver(grid, c) for c in range(3)], PoissonSolver(grid), con,
                           iterations=200, tolerance=1e-11)
    cpl.correct(u, grid.zeros(), X, U_pred, W_pred, *args, NU)
    assert cpl.last_reduction < 1e-9, cpl.last_reduction
    changed = np.max(np.abs(u - before))
    after_coupling = u.copy()
    U, W, _ = con.apply(u, X, U_pred, W_pred, *args)
    assert np.max(np.abs(u - after_coupling)) < 1e-8 * changed
    assert np.array_equal(U[1], U_set[1]) and np.all(W[1] == 0.0)


@pytest.mark.parametrize("footprint", ["radius", "markers"])
def test_coupling_keeps_the_total_momentum(footprint):
    """Fully periodic box with free spheres: the coupling's forcing is charged to the particles,
    so fluid + particle momentum still changes only by the body forces' impulse (to round-off),
    with the grid footprint and with the surface markers (dlm/markers.py)."""
    from accuracy_probe import make_case
    from dlm.geometry import sphere_volume
    from dlm.simulation import Simulation

    pos = [[0.3, 0.3, 0.3], [0.62, 0.35, 0.5]]
    case = make_case(["dlm.coupling_iterations=3", f"dlm.footprint={footprint}"], domain__size_cm=[1.0, 1.0, 1.0],
                     domain__boundaries=["periodic"] * 3, particles__radius_cm=0.12,
                     particles__density_g_cm3=1.5, particles__arrangement={"type": "list", "positions_cm": pos},
                     forcing__mean_pressure_gradient_dyn_cm3=[0, 30.0, -50.0],
                     forcing__gravity_cm_s2=[-981.0, 0, 0], dlm__h_cm=1 / 16)
    sim = Simulation(case, threads=1)

    def total():
        m_e = (sim.forcing.particle_density - sim.rho_l) * sphere_volume(sim.R)
        return sim.rho_l * sim.u.reshape(3, -1).sum(axis=1) * sim.grid.h ** 3 + (m_e[:, None] * sim.U).sum(0), m_e

    P0, m_e = total()
    impulse = np.zeros(3)
    for _ in range(15):
        dt, _ = sim.time_step_limit()
        sim.step(dt)
        impulse += (-np.array([0, 30.0, -50.0]) + m_e.sum() * np.array([-981.0, 0, 0])) * dt
    assert sim.coupling.last_iterations > 0 and np.max(np.abs(sim.U)) > 0.5
    assert np.max(np.abs(total()[0] - P0 - impulse)) < 1e-11 * np.max(np.abs(impulse))


def test_coupled_moving_array_drag_does_not_depend_on_the_time_step():
    """A simple cubic array (c = 0.064, d/h = 8) moved at V dt/h = 0.05: with the coupling
    converged, K of the moving array is the same at nu dt/h^2 = 1 and 10 (measured 2.6805 and
    2.6777, -0.10 %), while without it K falls by 3.2 % between the two (2.6680 and 2.5831).  Tolerance: a tenth of the uncoupled change."""
    N = 16
    h = 1.0 / N
    K = {}
    for it in (0, 16):
        for nudt in (1.0, 10.0):
            dt = nudt * h * h
            extra = [f"dlm.coupling_iterations={it}", "dlm.coupling_tolerance=1e-6"]
            K[it, nudt] = array_K(0.064, N, dt, V=-0.05 * h / dt, extra=extra)[0]
    coupled = abs(K[16, 10.0] / K[16, 1.0] - 1)
    uncoupled = abs(K[0, 10.0] / K[0, 1.0] - 1)
    assert uncoupled > 0.02, K
    assert coupled < 0.1 * uncoupled, K


def test_coupled_moving_array_has_the_drag_of_the_fixed_array_along_its_path():
    """Galilean invariance with the coupling converged (d/h = 8, nu dt/h^2 = 10): the array moved
    at V dt/h = 0.05 and 0.15 has the K of the fixed array averaged over 16 centre positions
    along its path (z offsets k h / 16; the fixed K varies by 4 % over them, and the 4- and
    8-point means differ from the 16-point one by +0.8 and +0.16 %, so the quadrature is good to
    about 0.05 %).  Measured +0.03 and +0.05 % against 2.6768.  Tolerance: the issue's 0.3 %."""
    N = 16
    h = 1.0 / N
    dt = 10.0 * h * h
    extra = ["dlm.coupling_iterations=16", "dlm.coupling_tolerance=1e-6"]
    path = np.mean([array_K(0.064, N, dt, centre=(0.5, 0.5, 0.5 + k * h / 16), extra=extra)[0]
                    for k in range(16)])
    for cfl in (0.05, 0.15):
        K = array_K(0.064, N, dt, V=-cfl * h / dt, extra=extra)[0]
        assert abs(K / path - 1) < 3e-3, (cfl, K, path)


@pytest.mark.parametrize("overrides, key", [
    (["dlm.coupling_iterations=2", "dlm.multiplier_memory=false"], "dlm.coupling_iterations"),
    (["dlm.coupling_tolerance=1.5"], "dlm.coupling_tolerance"),
    (["dlm.footprint=markers", "dlm.coupling_iterations=0"], "dlm.footprint"),
    (["particles.density_g_cm3=1.0"], "particles.density_g_cm3"),      # markers: m_e = 0
    (["events=[{time_s: 0.1, set: {particles.density_g_cm3: 0.9}}]"], "particles.density_g_cm3"),
    (["dlm.footprint=markers", "dlm.coupling_iterations=2", "dlm.marker_retraction_h=4"],
     "dlm.marker_retraction_h"),
    (["dlm.coupling_iterations=-1"], "dlm.coupling_iterations"),
])
def test_bad_coupling_keys_are_refused_with_one_line(overrides, key):
    from slugflow.case import CaseError, load_case

    case_a = Path(__file__).resolve().parents[2] / "cases" / "A.yaml"
    with pytest.raises(CaseError) as err:
        load_case(case_a, overrides)
    msg = str(err.value)
    assert key in msg and "\n" not in msg, msg
