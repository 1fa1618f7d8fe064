"""Accuracy of the DLM/FD time step against independent truths (docs/scheme.md has the numbers):
a steady state that must not depend on dt, and Galilean invariance (a sphere array moved at a
prescribed velocity must feel the drag of the fixed array)."""
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))

from accuracy_probe import array_K, make_case, wall_flux  # noqa: E402
from dlm.simulation import Simulation  # noqa: E402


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


def test_moving_array_feels_the_fixed_array_drag():
    """Galilean invariance: a simple cubic array (c = 0.064, d/h = 8) moved at V along the driving
    gradient must have the fixed array's K (from the relative superficial velocity).  Measured with
    the multipliers carried with the body and extrapolated in time (defaults) and the constraint
    at the time-centred position: -1.00 / -1.96 % at nu dt/h^2 = 1 and -4.15 / -7.15 % at
    nu dt/h^2 = 10 for V dt/h = 0.05 / 0.15 (at X^n, before: -0.67 / -1.66 and -3.9 / -6.9 %);
    with the multipliers held on the grid (the former scheme) -3.9 / -7.1 and -17.6 / -31.3 %.
    Without the coupling the issue's target (0.3 %) is not reached; the tolerances guard the
    measured level (test_coupling.py has the coupled scheme's)."""
    N = 16
    h = 1.0 / N
    for nudt, tol in ((1.0, 0.025), (10.0, 0.08)):
        dt = nudt * h * h
        K0 = array_K(0.064, N, dt)[0]
        for cfl in (0.05, 0.15):
            K1 = array_K(0.064, N, dt, V=-cfl * h / dt)[0]
            assert abs(K1 / K0 - 1) < tol, (nudt, cfl, K0, K1)


def test_resume_with_extrapolated_multipliers_is_bit_identical(tmp_path):
    """The increment of the multipliers is part of the state: a run restored from a checkpoint
    written mid-way (moving sphere, extrapolation active) continues bit for bit."""
    from dlm.io.checkpoint import load_checkpoint, save_checkpoint

    case = make_case(domain__size_cm=[1.0, 1.0, 1.0], domain__boundaries=["wall", "periodic", "periodic"],
                     forcing__mean_pressure_gradient_dyn_cm3=[0, 0, -1.0], forcing__gravity_cm_s2=[0, 0, 0],
                     particles__radius_cm=0.2, particles__motion="prescribed",
                     particles__prescribed_velocity_cm_s=[0.0, 0.3, -0.5],
                     particles__arrangement={"type": "list", "positions_cm": [[0.5, 0.5, 0.5]]},
                     dlm__h_cm=1.0 / 16, dlm__cfl=100.0)
    a = Simulation(case, threads=1)
    for _ in range(10):
        a.step(4e-3)
    save_checkpoint(tmp_path / "c.npz", {"sim": a.state()})
    assert np.any(a.constraint.Inc != 0)
    b = Simulation(case, threads=1)
    b.restore(load_checkpoint(tmp_path / "c.npz")["sim"])
    for _ in range(10):
        a.step(4e-3)
        b.step(4e-3)
    assert np.array_equal(a.u, b.u) and np.array_equal(a.X, b.X) and np.array_equal(a.p, b.p)


def test_settling_sphere_transient_converges_in_dt():
    """A free sphere (rho_p 2, R 0.15, mu 0.1 P, g 100) settling from rest in a periodic box,
    N = 32, velocity at t = 0.1 s for dt = 2e-3, 1e-3, 5e-4 (nu dt/h^2 = 0.2 ... 0.05).
    Measured: -1.637142, -1.626139, -1.622959 cm/s, observed order 1.79, Richardson -1.62167;
    error at dt = 1e-3: 0.27 %.  Required: order >= 1.6 and the dt = 1e-3 error <= 0.5 %."""
    from accuracy_probe import settle_run

    v = [settle_run(dt, 0.1, N=32)[0] for dt in (2e-3, 1e-3, 5e-4)]
    order = np.log2((v[0] - v[1]) / (v[1] - v[2]))
    v0 = v[2] + (v[2] - v[1]) / (2 ** order - 1)
    assert order >= 1.6, (v, order)
    assert abs(v[1] / v0 - 1) <= 5e-3, (v, v0)


def test_volume_footprint_holds_the_sphere_volume_wherever_it_sits():
    """dlm.footprint: volume: for any centre, each component's footprint holds
    round(4/3 pi R^3 / h^3) points (direct count of the points inside the returned radius)."""
    from dlm.constraint import volume_radii

    h, R = 1.0 / 32, 0.2
    rng = np.random.default_rng(3)
    X = 0.5 + rng.random((6, 3)) * h
    Rc = volume_radii(X, np.full(6, R), h, np.zeros((6, 3)))
    want = round(4 / 3 * np.pi * R ** 3 / h ** 3)
    for p in range(6):
        for c in range(3):
            pts = [(np.arange(32) + (0.0 if a == c else 0.5)) * h for a in range(3)]
            G = np.meshgrid(*pts, indexing="ij")
            d = np.sqrt(sum((G[a] - X[p, a]) ** 2 for a in range(3)))
            assert (d < Rc[p, c]).sum() == want, (p, c)


@pytest.mark.parametrize("scheme, order", [("backward_euler", 1.0), ("crank_nicolson", 2.0)])
def test_viscous_scheme_has_its_order_on_a_decaying_shear_wave(scheme, order):
    """u_x = sin(pi z / L) between no-slip walls at z = 0, L (periodic in x, y): a parallel flow,
    so the advection vanishes and the viscous step alone acts.  Truth: the exact decay of the
    spatially discrete problem, exp(nu lambda_h t), lambda_h = -4 sin^2(pi / (2 N)) / h^2 (the
    mode is an eigenvector of the MAC Laplacian with the no-slip ghosts).  Observed order over
    dt, dt/2, dt/4 (nu dt/h^2 = 1 ... 0.25) within 0.1 of the scheme's formal order."""
    N, nu, t_end = 16, 0.25, 0.128
    h = 1.0 / N
    z = (np.arange(N) + 0.5) * h
    lam = -4 * np.sin(np.pi / (2 * N)) ** 2 / h ** 2
    errs = []
    for dt in (1.6e-2, 8e-3, 4e-3):
        sim = Simulation(make_case([f"dlm.viscous_scheme={scheme}"], domain__size_cm=[1.0, 1.0, 1.0],
                                   domain__boundaries=["periodic", "periodic", "wall"],
                                   forcing__mean_pressure_gradient_dyn_cm3=[0, 0, 0],
                                   forcing__gravity_cm_s2=[0, 0, 0],
                                   fluid__viscosity_P=nu, dlm__h_cm=h, dlm__dt_max_s=dt, dlm__cfl=100.0),
                         threads=1)
        sim.u[0] = np.sin(np.pi * z)[None, None, :]
        for _ in range(int(round(t_end / dt))):
            sim.step(dt)
        exact = np.exp(nu * lam * t_end) * np.sin(np.pi * z)
        errs.append(np.abs(sim.u[0] - exact[None, None, :]).max())
    observed = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(np.abs(observed - order) < 0.1), (errs, observed)


def near_wall_sphere_speed(dt, extra):
    """One free sphere of case E (R 0.1, rho_p 1.01, mu 5 P, G 100, h 0.025) 0.04 cm from a wall
    (E's bottom gap), markers, no contact force: U_z at t = 0.3 s (steady within 0.1 %)."""
    kw = dict(domain__size_cm=[0.6, 0.6, 0.6], domain__boundaries=["wall", "periodic", "periodic"],
              fluid__viscosity_P=5.0, forcing__gravity_cm_s2=[0, 0, 0.0],
              forcing__mean_pressure_gradient_dyn_cm3=[0, 0, 100.0],
              particles__radius_cm=0.1, particles__density_g_cm3=1.01,
              particles__arrangement={"type": "list", "positions_cm": [[0.14, 0.3, 0.3]]},
              dlm__h_cm=0.025, dlm__dt_max_s=dt, dlm__cfl=100.0)
    sim = Simulation(make_case(["dlm.footprint=markers", "dlm.coupling_iterations=4",
                                "dlm.collision.model=none"] + extra, **kw), threads=1)
    for _ in range(int(round(0.3 / dt))):
        sim.step(dt)
    return float(sim.particles()[1][0, 2])


def test_rotational_correction_removes_the_time_error_of_a_sphere_near_a_wall():
    """Stokes flow (Re 0.01): a sphere sliding along a wall feels no wall-normal force, so its
    steady speed must not depend on dt.  The incremental correction's artificial Neumann
    condition on the pressure (Guermond, Minev & Shen 2006) lets it drift off the wall at a
    dt-dependent rate.  Measured here (4 iterations), U_z from dt 2e-3 to 1e-3: incremental
    -0.5472 -> -0.5428 (0.81 %), rotational -0.5418 -> -0.5412 (0.10 %; converged coupling: 0.81 and
    0.065 %).  Required: <= 0.2 % with the rotational form, and at least 3x less than incremental."""
    rot = [near_wall_sphere_speed(dt, ["dlm.time_scheme=rotational"]) for dt in (2e-3, 1e-3)]
    inc = [near_wall_sphere_speed(dt, ["dlm.time_scheme=incremental"]) for dt in (2e-3, 1e-3)]
    d_rot, d_inc = abs(rot[1] / rot[0] - 1), abs(inc[1] / inc[0] - 1)
    assert rot[0] < -0.5 and d_rot <= 2e-3 and d_rot * 3 <= d_inc, (rot, inc)
