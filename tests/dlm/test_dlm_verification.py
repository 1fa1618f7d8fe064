"""Verification of the DLM/FD solver against independent truths: the analytic duct-flow series,
conservation laws, Zick & Homsy's (1982) drag on simple cubic arrays, the thesis's wall force."""
import sys
from pathlib import Path

import numpy as np
import pytest

from dlm.simulation import Simulation
from dlm.geometry import sphere_volume

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
from accuracy_probe import PROBE_SCHEME, make_case  # noqa: E402
from slugflow.case import SCHEMA  # noqa: E402


# ------------------------------------------------------------------------------------------------
# Clear rectangular duct: walls in x (height H) and y (width W), flow along z
# ------------------------------------------------------------------------------------------------
def duct_series(x, y, H, W, G, mu, t=np.inf, nu=1.0, terms=401):
    """u_z(x, y, t) from rest (docs/design.md, "Reference solutions"): sum over odd m, n of
    A_mn sin(m pi y / W) sin(n pi x / H) (1 - exp(-nu k_mn t)), A_mn = 16 G / (mu pi^2 m n k_mn)."""
    X, Y = np.meshgrid(x, y, indexing="ij")
    u = np.zeros_like(X)
    for m in range(1, terms, 2):
        sy = np.sin(m * np.pi * Y / W)
        for n in range(1, terms, 2):
            k = np.pi ** 2 * (m ** 2 / W ** 2 + n ** 2 / H ** 2)
            a = 16 * G / (mu * np.pi ** 2 * m * n * k)
            if a * (1 if np.isinf(t) else 1) < 1e-14 * G:
                break
            u += a * sy * np.sin(n * np.pi * X / H) * (1 - (0 if np.isinf(t) else np.exp(-nu * k * t)))
    return u


def run_duct(ncells_x, t_end=None, dt=None):
    H, W, G, mu = 0.5, 1.0, 2.0, 0.5
    h = H / ncells_x
    case = make_case(domain__size_cm=[H, W, 4 * h], domain__boundaries=["wall", "wall", "periodic"],
                     fluid__viscosity_P=mu, forcing__mean_pressure_gradient_dyn_cm3=[0, 0, -G],
                     forcing__gravity_cm_s2=[0, 0, 0], dlm__h_cm=h, dlm__cfl=1e6, dlm__dt_max_s=1e6)
    sim = Simulation(case, threads=1)
    if t_end is None:
        for _ in range(3):                 # backward Euler with dt -> inf: the discrete steady state
            sim.step(1e6)
    else:
        while sim.t < t_end - 1e-12:
            sim.step(min(dt, t_end - sim.t))
    g, u, _, _ = sim.fields()                     # in the case's axes (dlm/frame.py)
    exact = duct_series(g.centres(0), g.centres(1), H, W, G, mu,
                        t=np.inf if t_end is None else t_end, nu=mu)
    num = u[2].mean(axis=2)
    return np.sqrt(np.mean((num - exact) ** 2) / np.mean(exact ** 2)), sim


def test_duct_steady_second_order():
    errs = [run_duct(n)[0] for n in (8, 16, 32)]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    # the MAC no-slip ghost treatment is second order: the observed order must be >= 1.8
    assert np.all(orders >= 1.8), (errs, orders)
    assert errs[-1] < 2e-3, errs


def test_duct_transient_from_rest():
    """Started from rest, at t = 0.05 s (about a quarter of the slowest mode's time constant):
    backward Euler is first order in time, so the error falls with dt to the grid's own error
    (1.5e-3 at this grid in the steady test)."""
    errs = {dt: run_duct(32, t_end=0.05, dt=dt)[0] for dt in (1e-3, 4e-4, 1e-4)}
    assert errs[1e-3] > errs[4e-4] > errs[1e-4]
    assert errs[1e-4] < 2e-3, errs
    # first order: 1e-3 -> 4e-4 removes most of the time error (ratio 2.5 expected, >= 2 required)
    assert (errs[1e-3] - errs[1e-4]) / (errs[4e-4] - errs[1e-4]) > 2.0, errs


# ------------------------------------------------------------------------------------------------
# Conservation
# ------------------------------------------------------------------------------------------------
def test_neutrally_buoyant_sphere_stays_at_rest():
    case = make_case(domain__size_cm=[0.8, 0.8, 0.8], domain__boundaries=["wall", "periodic", "periodic"],
                     particles__radius_cm=0.15, particles__density_g_cm3=1.0,
                     particles__arrangement={"type": "list", "positions_cm": [[0.4, 0.4, 0.4]]},
                     dlm__h_cm=0.05, forcing__gravity_cm_s2=[-981.0, 0, 0])
    sim = Simulation(case, threads=1)
    for _ in range(50):
        sim.step(1e-3)
    # gravity acts on the excess mass only, which is zero: nothing may move (to round-off)
    assert np.max(np.abs(sim.U)) < 1e-12
    assert np.max(np.abs(sim.u)) < 1e-12
    assert np.max(np.abs(sim.X - [[0.4, 0.4, 0.4]])) < 1e-14


def total_momentum(sim):
    fluid = sim.rho_l * sim.u.reshape(3, -1).sum(axis=1) * sim.grid.h ** 3
    rho_p, _ = sim.particle_masses()
    m_e = (rho_p - sim.rho_l) * sphere_volume(sim.R)
    return fluid + (m_e[:, None] * sim.U).sum(axis=0), m_e


# make_case's base is the grid scheme (accuracy_probe.PROBE_SCHEME); DEFAULT_SCHEME: dlm's defaults of those keys
DEFAULT_SCHEME = [f"dlm.{k}={SCHEMA['dlm'][k].default}" for k in PROBE_SCHEME]
BOTH_SCHEMES = pytest.mark.parametrize("scheme", [[], DEFAULT_SCHEME], ids=["grid", "markers"])


@BOTH_SCHEMES
def test_periodic_box_conserves_momentum(scheme):
    """Fully periodic: total momentum (fluid + particles' excess) changes only by the impulse of
    the body forces, -grad(p) tau dt + sum m_e g dt, to round-off, while particles move, collide
    and spin."""
    pos = [[0.3, 0.3, 0.3], [0.62, 0.35, 0.5], [0.45, 0.8, 0.8]]
    case = make_case(scheme, domain__size_cm=[1.0, 1.0, 1.0], domain__boundaries=["periodic"] * 3,
                     particles__radius_cm=0.12, particles__density_g_cm3=1.5,
                     particles__arrangement={"type": "list", "positions_cm": pos},
                     forcing__mean_pressure_gradient_dyn_cm3=[0, 30.0, -50.0],
                     forcing__gravity_cm_s2=[-981.0, 0, 0], dlm__h_cm=1 / 32,
                     dlm__collision={"model": "thesis"})
    sim = Simulation(case, threads=1)
    tau = 1.0
    P0, m_e = total_momentum(sim)
    impulse = np.zeros(3)
    for _ in range(40):
        dt, _ = sim.time_step_limit()
        sim.step(dt)
        impulse += (-np.array([0, 30.0, -50.0]) * tau + m_e.sum() * np.array([-981.0, 0, 0])) * dt
    P1, _ = total_momentum(sim)
    assert np.max(np.abs(sim.U)) > 1.0            # the particles did move
    scale = np.max(np.abs(impulse))
    assert np.max(np.abs(P1 - P0 - impulse)) < 1e-11 * scale, (P1 - P0, impulse)


# ------------------------------------------------------------------------------------------------
# Stokes drag on simple cubic arrays (Zick & Homsy 1982)
# ------------------------------------------------------------------------------------------------
ZICK_HOMSY = {0.027: 2.008, 0.064: 2.810, 0.125: 4.292}


def drag_coefficient(c, N, dt, steps=300, scheme=()):
    a = (3 * c / (4 * np.pi)) ** (1 / 3)            # box of side 1
    G, mu = 1.0, 1.0
    case = make_case(scheme, domain__size_cm=[1.0, 1.0, 1.0], domain__boundaries=["periodic"] * 3,
                     fluid__viscosity_P=mu, forcing__mean_pressure_gradient_dyn_cm3=[0, 0, -G],
                     forcing__gravity_cm_s2=[0, 0, 0], particles__radius_cm=float(a),
                     particles__motion="fixed",
                     particles__arrangement={"type": "list", "positions_cm": [[0.5, 0.5, 0.5]]},
                     dlm__h_cm=1.0 / N, dlm__dt_max_s=dt, dlm__cfl=100.0)
    sim = Simulation(case, threads=2)
    hist = []
    for _ in range(steps):
        sim.step(dt)
        hist.append(sim.u[2].mean())
    Us = hist[-1]
    assert abs(hist[-1] - hist[-21]) < 1e-3 * abs(Us)     # steady (to far below the 3 % tolerance)
    return G * 1.0 / (6 * np.pi * mu * a * Us), 2 * a * N


@pytest.mark.slow
@pytest.mark.parametrize("c,N,dt", [(0.064, 34, 4e-3), (0.064, 34, 1e-3), (0.125, 32, 4e-3),
                                    (0.064, 48, 4e-3)])
def test_zick_homsy_drag(c, N, dt):
    """K = G tau / (6 pi mu a U_s) within 3 % of Zick & Homsy at d/h >= 16, for two time steps
    (the multiplier memory removes the splitting error: K must not depend on dt)."""
    K, d_over_h = drag_coefficient(c, N, dt, steps=300 if dt >= 4e-3 else 800)
    assert d_over_h >= 16
    assert abs(K / ZICK_HOMSY[c] - 1) < 0.03, (K, ZICK_HOMSY[c])


@pytest.mark.slow
@pytest.mark.parametrize("c,N,dt", [(0.064, 34, 4e-3), (0.064, 34, 1e-3), (0.125, 32, 4e-3)])
def test_zick_homsy_drag_with_the_default_markers(c, N, dt):
    """dlm's default scheme (markers, 2 coupling iterations): K within 1 % of Zick & Homsy at
    d/h >= 16, for two time steps (issue 9).  Measured -0.47 / -0.25 % (c = 0.064, dt 4e-3 / 1e-3)
    and -0.70 % (c = 0.125, d/h 19.9)."""
    K, d_over_h = drag_coefficient(c, N, dt, steps=300 if dt >= 4e-3 else 800, scheme=DEFAULT_SCHEME)
    assert d_over_h >= 16
    assert abs(K / ZICK_HOMSY[c] - 1) < 0.01, (K, ZICK_HOMSY[c])


# ------------------------------------------------------------------------------------------------
# Collisions with the fluid
# ------------------------------------------------------------------------------------------------
@BOTH_SCHEMES
def test_sphere_settles_on_wall_at_the_thesis_equilibrium_gap(scheme):
    """A sphere (rho 1.1) settles onto the x = 0 wall: it never touches it, and at rest the wall
    force of eq. 13 balances the buoyant weight (closed-form root)."""
    R, h = 0.1, 0.025
    rho_p, g, mu = 1.1, 981.0, 0.05
    case = make_case(scheme, domain__size_cm=[0.6, 0.4, 0.4], domain__boundaries=["wall", "periodic", "periodic"],
                     fluid__viscosity_P=mu, particles__radius_cm=R, particles__density_g_cm3=rho_p,
                     particles__arrangement={"type": "list", "positions_cm": [[0.2, 0.2, 0.2]]},
                     forcing__gravity_cm_s2=[-g, 0, 0], dlm__h_cm=h, dlm__dt_max_s=5e-4,
                     dlm__collision={"model": "thesis"})
    sim = Simulation(case, threads=2)
    gaps = []
    while sim.t < 0.4:
        sim.step(5e-4)
        gaps.append(sim.min_gap())
    assert min(gaps) > 0.0
    # eq. 13 with d = 2x (image particle): (1/eps_w) d (2R + rho - d)^2 = (rho_p - rho_L) V g
    rng, eps_w = 1.5 * h, 1e-5
    W = (rho_p - 1.0) * sphere_volume(R) * g
    roots = np.roots([1.0, -2 * (2 * R + rng), (2 * R + rng) ** 2, -W * eps_w])
    d = min(r.real for r in roots if abs(r.imag) < 1e-12 and 0 < r.real < 2 * R + rng and r.real > 2 * R - rng)
    gap_eq = d / 2 - R
    # at rest (settling speed was 1 cm/s), the fluid too
    assert abs(sim.particles()[1][0, 0]) < 5e-3 and np.max(np.abs(sim.u)) < 1e-2
    assert abs(gaps[-1] - gap_eq) < 0.03 * (rng / 2), (gaps[-1], gap_eq)


@BOTH_SCHEMES
def test_approaching_spheres_never_touch_and_conserve_momentum(scheme):
    R = 0.1
    case = make_case(scheme, domain__size_cm=[0.6, 0.6, 1.2], domain__boundaries=["periodic"] * 3,
                     particles__radius_cm=R, particles__density_g_cm3=1.01,
                     particles__arrangement={"type": "list", "positions_cm": [[0.3, 0.3, 0.47], [0.3, 0.3, 0.73]]},
                     fluid__viscosity_P=0.01, forcing__gravity_cm_s2=[0, 0, 0], dlm__h_cm=0.025,
                     dlm__collision={"model": "thesis"})
    sim = Simulation(case, threads=2)
    sim.U[:] = [[0, 0, 20.0], [0, 0, -20.0]]
    P0, _ = total_momentum(sim)
    gaps = []
    for _ in range(150):
        dt, _ = sim.time_step_limit()
        sim.step(dt)
        gaps.append(sim.min_gap())
    P1, _ = total_momentum(sim)
    assert min(gaps) > 0.0
    assert min(gaps) < 1.5 * 0.025                     # they did come within the force range
    assert np.max(np.abs(P1 - P0)) < 1e-12 * 20 * 1.01 * sphere_volume(R)
    # symmetric repulsion: mirror-symmetric motion (the grid footprint; the markers' Fibonacci shell
    # is not mirror-symmetric, so there the symmetry holds only to the discretisation error)
    if not scheme:
        assert abs(sim.U[0, 2] + sim.U[1, 2]) < 1e-9 * max(1.0, abs(sim.U[0, 2]))
