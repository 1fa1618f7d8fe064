"""The regularised footprint of dlm/markers.py (an experiment; docs/scheme.md, section 6): the
kernel has the properties Roma et al. (1999) built it from, spreading is the transpose of
interpolation, and a sphere of markers has a drag that does not depend on where it sits on the
grid, where the sharp footprint's varies by 4 %."""
import sys
from pathlib import Path

import numpy as np
import pytest

from dlm.fluid.grid import Grid
from dlm.markers import Markers, roma, surface_markers

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))


def periodic_grid(n=(12, 10, 14), h=0.1):
    return Grid(n=n, h=h, walls=(False, False, False))


@pytest.mark.parametrize("r", np.random.default_rng(3).random(7))
def test_roma_kernel_conditions(r):
    """Sum over the grid 1, first moment 0, sum of squares 1/2, for every sub-cell position
    (Roma, Peskin & Berger 1999, eqs 23-25)."""
    j = np.arange(-3, 4)
    phi = np.array([roma(r - k) for k in j])
    assert abs(phi.sum() - 1.0) < 1e-14
    assert abs(((r - j) * phi).sum()) < 1e-14
    assert abs((phi ** 2).sum() - 0.5) < 1e-14


def test_interpolation_is_exact_for_a_linear_field():
    g = periodic_grid()
    rng = np.random.default_rng(0)
    X = 0.5 * g.size + 0.1 * (rng.random((20, 3)) - 0.5)       # far from the periodic seam
    mk = Markers(g, X - 0.5 * g.size)
    mk.place(0.5 * g.size)
    u = g.zeros_velocity()
    grad = np.array([[0.3, -1.2, 2.0], [1.0, 0.5, -0.7], [-0.4, 0.9, 1.1]])
    for c in range(3):
        o = [0.0 if a == c else 0.5 for a in range(3)]
        x = [(np.arange(g.n[a]) + o[a]) * g.h for a in range(3)]
        xx = np.meshgrid(*x, indexing="ij")
        u[c] = 0.7 + sum(grad[c, a] * xx[a] for a in range(3))
    exact = 0.7 + X @ grad.T
    assert np.max(np.abs(mk.interpolate(u) - exact)) < 1e-12


def test_spreading_is_the_transpose_of_interpolation():
    """<I u, F> = <u, S F> for any field and marker values (both weighted by h^3): the force a
    marker puts on the fluid is the one it feels, so momentum is exchanged without loss."""
    g = periodic_grid()
    rng = np.random.default_rng(1)
    mk = Markers(g, surface_markers(0.25, g.h))
    mk.place(np.array([0.05, 0.97, 0.7]))                      # across the periodic seams
    u = rng.standard_normal((3, *g.n))
    F = rng.standard_normal((len(mk.offsets), 3))
    lhs = float(np.sum(mk.interpolate(u) * F))
    rhs = float(np.sum(u * mk.spread(F, g.zeros_velocity())))
    assert abs(lhs - rhs) < 1e-12 * abs(lhs)
    assert abs(mk.spread(F, g.zeros_velocity()).sum(axis=(1, 2, 3)) - F.sum(axis=0)).max() < 1e-12


def test_surface_markers_are_spaced_about_one_cell():
    h, R = 0.05, 0.4
    X = surface_markers(R, h)
    assert len(X) == round(np.pi / 3 * (12 * (R / h) ** 2 + 1))
    assert np.allclose(np.linalg.norm(X, axis=1), R)
    d = np.linalg.norm(X[:, None, :] - X[None, :, :], axis=2)
    np.fill_diagonal(d, np.inf)
    nearest = d.min(axis=1)
    assert 0.8 * h < nearest.mean() < 1.2 * h, nearest.mean()


def wall_grid():
    return Grid(n=(12, 10, 14), h=0.1, walls=(True, True, False))


def test_spreading_is_the_transpose_of_interpolation_at_walls():
    """Markers within the kernel's reach of two walls and their corner (folded supports)."""
    g = wall_grid()
    rng = np.random.default_rng(2)
    mk = Markers(g, surface_markers(0.25, g.h))
    mk.place(np.array([0.27, 0.3, 0.7]))                       # 0.02 cm from both walls
    u = rng.standard_normal((3, *g.n))
    u[0, 0], u[1, :, 0] = 0.0, 0.0                             # the wall faces hold zero
    F = rng.standard_normal((len(mk.offsets), 3))
    S = mk.spread(F, g.zeros_velocity())
    assert abs(np.sum(mk.interpolate(u) * F) - np.sum(u * S)) < 1e-12 * np.sum(np.abs(u * S))
    assert not S[0, 0].any() and not S[1, :, 0].any()          # nothing is spread onto a wall face


def test_interpolation_near_walls_is_exact_for_a_no_slip_field():
    """u_c = b_c x y with walls at x = 0 and y = 0: every component vanishes on both walls and is
    odd about them, as the no-slip ghosts are, and the kernel reproduces bilinear fields (tensor
    product of 1-D kernels exact for linear ones), so the interpolation must be exact up to
    markers 0.05 h from the walls and in their corner."""
    g = wall_grid()
    rng = np.random.default_rng(4)
    X = np.column_stack([rng.uniform(0.005, 0.3, 30), rng.uniform(0.005, 0.3, 30), rng.uniform(0.3, 1.1, 30)])
    mk = Markers(g, X)
    mk.place(np.zeros(3))
    u = g.zeros_velocity()
    coef = np.array([1.7, -0.6, 0.9])
    for c in range(3):
        o = [0.0 if a == c else 0.5 for a in range(3)]
        x = np.meshgrid(*[(np.arange(g.n[a]) + o[a]) * g.h for a in range(3)], indexing="ij")
        u[c] = coef[c] * x[0] * x[1]
    exact = coef[None, :] * (X[:, 0] * X[:, 1])[:, None]
    assert np.max(np.abs(mk.interpolate(u) - exact)) < 1e-12


def test_marker_sphere_drag_does_not_depend_on_its_grid_position():
    """Simple cubic array c = 0.064, d/h = 8, fixed sphere at the cell corner, a face centre, an
    edge centre and the cell centre: with the markers K varies by 0.5 % (measured 3.0465, 3.0391,
    3.0316, 3.0379); the sharp footprint's by 4.3 % over the same four (2.6965, 2.7595, 2.8157,
    2.7716; bench/accuracy_probe.py).  Tolerance: the issue's 1 %."""
    from marker_probe import marker_K

    N = 16
    h = 1.0 / N
    K = [marker_K(0.064, N, 10 * h * h, centre=tuple(0.5 + np.array(o) * h), retraction=0.3)[0]
         for o in ((0, 0, 0), (0.5, 0.5, 0), (0.5, 0, 0), (0.5, 0.5, 0.5))]
    assert np.ptp(K) / np.mean(K) < 0.01, K


def test_marker_coupling_conserves_momentum_and_a_settling_sphere_converges_in_dt():
    """The free settling sphere of accuracy_probe (N = 16 here, t = 0.05 s): the total momentum of
    fluid and excess mass equals the gravity impulse m_e g t to round-off (1e-10), and U_z changes
    by less than 0.5 % when dt is halved (measured at N = 32, t = 0.1 s: -1.598978 / -1.601206 /
    -1.602515 cm/s for dt 2e-3 / 1e-3 / 5e-4, changes 0.14 and 0.08 %)."""
    from marker_probe import marker_settle

    v1, _, err1 = marker_settle(2e-3, 0.05, N=16)
    v2, _, err2 = marker_settle(1e-3, 0.05, N=16)
    assert err1 < 1e-10 and err2 < 1e-10, (err1, err2)
    assert v1 < -0.5 and abs(v2 / v1 - 1) < 5e-3, (v1, v2)


def test_marker_footprint_resumes_bit_identically(tmp_path):
    """dlm.footprint: markers in Simulation: the markers' memory is the checkpointed state (their
    positions follow from the centres), so a run restored mid-way continues bit for bit; two free
    spheres between walls."""
    from accuracy_probe import make_case
    from dlm.io.checkpoint import load_checkpoint, save_checkpoint
    from dlm.simulation import Simulation

    case = make_case(["dlm.coupling_iterations=2", "dlm.footprint=markers"], domain__size_cm=[1.0, 1.0, 1.0],
                     domain__boundaries=["wall", "periodic", "periodic"], particles__radius_cm=0.15,
                     particles__density_g_cm3=2.0,
                     particles__arrangement={"type": "list", "positions_cm": [[0.3, 0.5, 0.5], [0.7, 0.4, 0.6]]},
                     forcing__mean_pressure_gradient_dyn_cm3=[0, 0, -20.0], forcing__gravity_cm_s2=[-100.0, 0, 0],
                     dlm__h_cm=1.0 / 16)
    a = Simulation(case, threads=1)
    for _ in range(8):
        a.step(2e-3)
    save_checkpoint(tmp_path / "c.npz", {"sim": a.state()})
    assert np.any(a.constraint.Lam != 0) and np.max(np.abs(a.U)) > 0.05
    b = Simulation(case, threads=1)
    b.restore(load_checkpoint(tmp_path / "c.npz")["sim"])
    for _ in range(8):
        a.step(2e-3)
        b.step(2e-3)
    assert np.array_equal(a.u, b.u) and np.array_equal(a.X, b.X) and np.array_equal(a.U, b.U)


def test_marker_preconditioner_inverts_its_matrix():
    """The Woodbury form of _precondition is the inverse of M = c I + R D R^T (R: rigid velocities
    at the markers, D: the spheres' response per unit forcing; a held sphere has D = 0): M^-1 M z = z
    to round-off for a random z, two free spheres and a held one."""
    from dlm.markers import MarkerCoupling

    g = periodic_grid(n=(16, 16, 16), h=1.0 / 16)
    mc = MarkerCoupling(g, [0.2, 0.15, 0.2], 0.367, None, None, 2)
    mc.place(np.array([[0.3, 0.3, 0.3], [0.7, 0.6, 0.5], [0.4, 0.7, 0.7]]))
    free = np.array([True, True, False])
    mass = np.zeros((3, 6))
    mass[free] = np.array([[0.4] * 3 + [30.0] * 3, [2.0] * 3 + [90.0] * 3])
    z = np.random.default_rng(5).standard_normal((mc.M, 3))
    c = 0.07
    Mz = c * z + mc._rigid(mass * mc._sums(z))
    assert np.abs(mc._precondition(Mz, mass, free, c) - z).max() < 1e-10 * np.abs(z).max()


def test_marker_coupling_converges_in_two_iterations_at_density_ratio_one():
    """A free sphere of rho_p / rho_f = 1.01 (case E's ratio) settling from rest (accuracy_probe's
    settle, N = 16, t = 0.05 s, dt 2e-3): its response through the excess mass alone dwarfs the
    fluid's, which the preconditioner takes out exactly.  With 2 GMRES iterations U_z is within
    0.5 % of the converged coupling (16 iterations, residual 1e-10).  Measured: +0.24 %; 1 / 4
    iterations +0.49 / +0.04 % (before the interior share +0.28 % with 2; without the
    preconditioner +1.84 %)."""
    from accuracy_probe import settle_run

    opts = ["dlm.footprint=markers", "dlm.coupling_tolerance=1e-10", "particles.density_g_cm3=1.01"]
    v2 = settle_run(2e-3, 0.05, N=16, extra=opts + ["dlm.coupling_iterations=2"])[0]
    v16 = settle_run(2e-3, 0.05, N=16, extra=opts + ["dlm.coupling_iterations=16"])[0]
    assert v16 < -0.005 and abs(v2 / v16 - 1) < 5e-3, (v2, v16)


def test_marker_sphere_near_neutral_buoyancy_follows_unsteady_stokes_from_rest():
    """A free sphere of rho_p / rho_f = 1.01 (A's and E's ratio; R 0.15, mu 0.1, gravity 100, in a
    2 cm periodic box at d/h 9.6) released from rest: U_z at t = 0.05 s against the Maxey-Riley
    equation with added mass and Basset history (accuracy_probe.unsteady_stokes_settling, with the
    box's mean acceleration).  Here the inertia is nearly all the fluid's, inside the sphere and
    around it.  Measured at dt 5e-4 for d/h 4.8 / 9.6 / 14.4: -7.8 / -1.0 / -0.18 % (without the
    predictor's change shared with the fluid inside, markers.py share_with_interior: -15.0 / -3.2
    / -1.25 %); here dt 1e-3, 4 iterations: -1.08 % (without: -3.27 %).  Tolerance 1.5 %: the space
    error measured at this d/h, 1 %, and a margin."""
    from accuracy_probe import settle_run, unsteady_stokes_settling

    opts = ["dlm.footprint=markers", "dlm.coupling_iterations=4", "particles.density_g_cm3=1.01"]
    v = settle_run(1e-3, 0.05, N=64, extra=opts, box_cm=2.0)[0]
    exact = unsteady_stokes_settling(0.05, 1.01, box_cm=2.0)
    assert abs(-v / exact - 1) < 0.015, (v, exact)
