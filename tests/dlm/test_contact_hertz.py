"""Matched-contact model (dlm/particles/hertz.py): Hertz + restitution damping + Coulomb friction.

Truths: the set coefficient of restitution (the model's damping is built to give it); momentum
conservation (Newton's third law); Hertz's elastic contact duration (Johnson 1985, ch. 11);
Coulomb sliding (deceleration mu g, then rolling at 5/7 of the initial speed from conservation of
angular momentum about the contact point); optionally LIGGGHTS's own run of the same collision.
Each collision is integrated here with a small velocity-Verlet loop at dt = t_c/2000 (the
velocity-dependent forces use the half-step velocity: O(dt/t_c) ~ 1e-3 error).
"""
from __future__ import annotations

import ctypes
import itertools
import math
import re
import shutil
import subprocess

import numpy as np
import pytest

from dlm.particles import HertzContact, ThesisRepulsion
from dlm.particles.hertz import damping_factor


def predict_hertz(model, X, U, W, R, g, m, dt, K, free):
    return model.predict(X, U, W, R, g, m, dt, K, free)

E_YOUNG = 5.0e7          # dyn/cm^2 (case-file default)
NU = 0.3
R0 = 0.1                 # cm
RHO = 2.5                # g/cm^3
M0 = RHO * 4.0 / 3.0 * math.pi * R0 ** 3
G = 981.0
BOX = [2.0, 2.0, 2.0]


def model(e=0.9, mu=0.0, walls=(True, False, False), **kw):
    return HertzContact(BOX, list(walls), E_YOUNG, NU, e, mu, **kw)


def integrate(mdl, X, U, R, m, dt, n_steps, g=(0.0, 0.0, 0.0), W=None, record=None):
    """Velocity Verlet with forces from the half-step velocities; returns X, U, W and the
    per-step records of record(X, U, W)."""
    X, U = X.copy(), U.copy()
    W = np.zeros_like(X) if W is None else W.copy()
    inv_m = (1.0 / m)[:, None]
    inv_i = (1.0 / (0.4 * m * R ** 2))[:, None]      # solid sphere, I = 2/5 m R^2
    g = np.asarray(g, float)
    F, T = mdl.forces_with_velocities(X, U, R, m, W)
    rec = []
    for _ in range(n_steps):
        U = U + 0.5 * dt * (F * inv_m + g)
        W = W + 0.5 * dt * T * inv_i
        X = X + dt * U
        F, T = mdl.forces_with_velocities(X, U, R, m, W)
        U = U + 0.5 * dt * (F * inv_m + g)
        W = W + 0.5 * dt * T * inv_i
        if record is not None:
            rec.append(record(X, U, W))
    return X, U, W, np.array(rec)


def wall_bounce(mdl, v_in, g=0.0, steps_per_tc=2000):
    """Sphere touching the wall x = 0 moving at -v_in; returns (separation speed, contact time)."""
    tc = mdl.contact_time(R0, M0, v_in)
    dt = tc / steps_per_tc
    X = np.array([[R0, 1.0, 1.0]])
    U = np.array([[-v_in, 0.0, 0.0]])
    n = int(1.3 * steps_per_tc)
    _, _, _, rec = integrate(mdl, X, U, np.array([R0]), np.array([M0]), dt, n, g=(-g, 0, 0),
                             record=lambda X, U, W: (X[0, 0], U[0, 0]))
    out = np.nonzero(rec[:, 0] >= R0)[0]
    assert len(out), "sphere never left the wall"
    k = out[0]
    # interpolate the separation instant between the steps k-1 and k
    frac = (R0 - rec[k - 1, 0]) / (rec[k, 0] - rec[k - 1, 0])
    t_sep = dt * (k + frac)
    v_sep = rec[k - 1, 1] + frac * (rec[k, 1] - rec[k - 1, 1])
    return v_sep, t_sep


# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("e", [0.5, 0.9])
def test_drop_on_wall_rebounds_with_restitution(e):
    """Dropped from 5 cm in vacuum: rebound height / drop height = e^2 (gravity acts during the
    ~0.3 ms contact too: its impulse g t_c is 0.3 % of the impact speed)."""
    h = 5.0
    v_in = math.sqrt(2 * G * h)
    v_sep, _ = wall_bounce(model(e), v_in, g=G)
    h_rebound = v_sep ** 2 / (2 * G)
    e_measured = math.sqrt(h_rebound / h)
    assert e_measured == pytest.approx(e, rel=0.02)


def test_restitution_independent_of_impact_speed():
    """The delta^{1/4} dashpot makes e velocity-independent (no gravity: exact truth e)."""
    for v in (1.0, 100.0):
        v_sep, _ = wall_bounce(model(0.7), v)
        assert v_sep / v == pytest.approx(0.7, rel=0.005)


def test_contact_duration_matches_hertz_theory():
    """Elastic (e = 1) wall impact at 10 cm/s: duration 2.868 (m^2/(R E*^2 v))^{1/5} (Johnson)."""
    mdl = model(1.0)
    v = 10.0
    v_sep, t_c = wall_bounce(mdl, v)
    yeff = E_YOUNG / (2 * (1 - NU ** 2))
    theory = 2.868 * (M0 ** 2 / (R0 * yeff ** 2 * v)) ** 0.2
    assert t_c == pytest.approx(theory, rel=0.01)
    assert v_sep == pytest.approx(v, rel=1e-3)          # no loss when e = 1


def test_head_on_pair_conserves_momentum_and_rebounds():
    """Unequal spheres colliding obliquely-free along a line across the periodic boundary of y."""
    mdl = model(0.8, walls=(True, False, False))
    R = np.array([0.1, 0.15])
    m = RHO * 4 / 3 * math.pi * R ** 3
    n = np.array([0.0, 0.6, 0.8])                        # line of centres (unit)
    # sphere 0 just across the y-period from sphere 1 (images must be used)
    X1 = np.array([1.0, 0.05, 1.0])
    X0 = X1 + n * (R.sum() + 1e-6)
    X0[1] -= BOX[1]
    X = np.array([X0, X1])
    U = np.array([-30.0 * n, 10.0 * n])                  # approaching at 40 cm/s
    p0 = (m[:, None] * U).sum(0)
    tc = mdl.contact_time(R.prod() / R.sum(), m.prod() / m.sum(), 40.0)
    dt = tc / 2000
    _, U1, _, P = integrate(mdl, X, U, R, m, dt, 2600,
                            record=lambda X, U, W: (m[:, None] * U).sum(0))
    scale = np.abs(m[:, None] * U).sum()
    assert np.abs(P - p0).max() <= 1e-13 * scale       # round-off only
    v_rel_in = (U[0] - U[1]) @ n
    v_rel_out = (U1[0] - U1[1]) @ n
    assert -v_rel_out / v_rel_in == pytest.approx(0.8, rel=0.02)
    # still moving along the line of centres only (no spurious tangential force)
    assert np.linalg.norm(U1[0] - (U1[0] @ n) * n) < 1e-9 * 30


def test_sliding_sphere_decelerates_at_mu_g_then_rolls_at_five_sevenths():
    mu = 0.3
    mdl = model(0.9, mu=mu, v_reg_cm_s=1e-2)
    yeff = mdl.yeff
    delta0 = (3 * M0 * G / (4 * yeff * math.sqrt(R0))) ** (2 / 3)     # static Hertz overlap
    v0 = 20.0
    X = np.array([[R0 - delta0, 1.0, 1.0]])
    U = np.array([[0.0, 0.0, v0]])
    t_slide = 2 * v0 / (7 * mu * G)                    # slip ends (Coulomb + rigid-body rolling)
    dt = 2e-6
    n = int(1.5 * t_slide / dt)
    _, U1, W1, rec = integrate(mdl, X, U, np.array([R0]), np.array([M0]), dt, n, g=(-G, 0, 0),
                               record=lambda X, U, W: U[0, 2])
    t = dt * np.arange(1, n + 1)
    sel = (t > 0.1 * t_slide) & (t < 0.8 * t_slide)
    decel = -np.polyfit(t[sel], rec[sel], 1)[0]
    assert decel == pytest.approx(mu * G, rel=0.02)
    assert U1[0, 2] == pytest.approx(5 / 7 * v0, rel=0.01)
    # rolling without slip: the contact point X - R e_x moves at U + R w_y e_z = 0
    assert -W1[0, 1] * R0 == pytest.approx(U1[0, 2], rel=0.01)


def test_substepped_predictor_resolves_a_bounce_inside_one_fluid_step():
    """predict_hertz (eq. 29 sub-steps): one step dt = 3 t_c with K = 600 takes a sphere through
    a whole wall impact (no gravity): it leaves at e v_in and is back at the wall's contact
    distance plus the flight after separation; a fixed particle stays put."""
    e, v = 0.6, 10.0
    mdl = model(e)
    tc = mdl.contact_time(R0, M0, v)
    X = np.array([[R0, 1.0, 1.0], [1.5, 1.0, 1.0]])
    U = np.array([[-v, 0, 0], [0.0, 0, 0]])
    R = np.full(2, R0)
    m = np.array([M0, -1.0])                            # fixed particle: mass not used
    free = np.array([True, False])
    U1, X1, W1 = predict_hertz(mdl, X, U, np.zeros((2, 3)), R, [0, 0, 0], m, 3 * tc, 600, free)
    assert U1[0, 0] == pytest.approx(e * v, rel=0.01)
    assert U1[0, 1:] == pytest.approx([0, 0], abs=1e-12) and np.all(W1 == 0)
    assert X1[1] == pytest.approx(X[1], abs=0) and U1[1] == pytest.approx(U[1], abs=0)
    _, t_c = wall_bounce(mdl, v)
    assert X1[0, 0] == pytest.approx(R0 + e * v * (3 * tc - t_c), rel=0.01)

    # and with friction: the sub-stepped predictor also carries the torques (5/7 rolling speed)
    mdl = model(0.9, mu=0.3)
    delta0 = (3 * M0 * G / (4 * mdl.yeff * math.sqrt(R0))) ** (2 / 3)
    X = np.array([[R0 - delta0, 1.0, 1.0]])
    U = np.array([[0.0, 0.0, 20.0]])
    t_slide = 2 * 20.0 / (7 * 0.3 * G)
    U1, _, W1 = predict_hertz(mdl, X, U, np.zeros((1, 3)), np.array([R0]), [-G, 0, 0],
                              np.array([M0]), 1.5 * t_slide, 15000, np.array([True]))
    assert U1[0, 2] == pytest.approx(5 / 7 * 20.0, rel=0.01)
    assert -W1[0, 1] * R0 == pytest.approx(U1[0, 2], rel=0.01)


def test_in_a_liquid_the_contact_stops_the_rigid_mass():
    """rho_p = 1.01 in a liquid of 1 g/cm^3, wall impact at v inside one step (no fluid): the excess
    momentum handed to the constraint is that of the rigid sphere rebounding at e v,
    m_e (U_half - U) = m_p (1 + e) v, not the excess mass's m_e (1 + e) v (eq. 29 as printed, 100x
    smaller); gravity still enters as U_half = U + g dt; the sphere's path X_half is the rigid one."""
    e, v, rho_p, rho_f = 0.6, 10.0, 1.01, 1.0
    V = 4.0 / 3.0 * math.pi * R0 ** 3
    m_p, m_e = rho_p * V, (rho_p - rho_f) * V
    liquid, vacuum = model(e, fluid_density_g_cm3=rho_f), model(e)
    tc = liquid.contact_time(R0, m_p, v)
    X = np.array([[R0, 1.0, 1.0]])
    U = np.array([[-v, 0.0, 0.0]])
    R, free = np.array([R0]), np.array([True])
    U1, X1, _ = predict_hertz(liquid, X, U, np.zeros((1, 3)), R, [0, 0, 0], np.array([m_e]), 3 * tc, 600, free)
    assert m_e * (U1[0, 0] - U[0, 0]) == pytest.approx(m_p * (1 + e) * v, rel=0.01)
    # the same rigid sphere in vacuum (mass m_p, eq. 29 exact) follows the same path
    U2, X2, _ = predict_hertz(vacuum, X, U, np.zeros((1, 3)), R, [0, 0, 0], np.array([m_p]), 3 * tc, 600, free)
    assert X1 == pytest.approx(X2, abs=1e-12) and U2[0, 0] == pytest.approx(e * v, rel=0.01)
    # free flight under gravity: U_half = U + g dt, as eq. 29
    Xf = np.array([[1.0, 1.0, 1.0]])
    U3, _, _ = predict_hertz(liquid, Xf, U, np.zeros((1, 3)), R, [-G, 0, 0], np.array([m_e]), 1e-3, 10, free)
    assert U3[0] == pytest.approx(U[0] + np.array([-G * 1e-3, 0, 0]), abs=1e-9)
    # rho_p = rho_f leaves no excess momentum to carry the impulse: refused (check_step)
    with pytest.raises(ValueError, match="m_excess"):
        predict_hertz(liquid, X, U, np.zeros((1, 3)), R, [0, 0, 0], np.array([0.0]), 3 * tc, 60, free)


def _predict_reference(mdl, X, U, W, R, g, m, dt, K, free):
    """predict_hertz's Heun sub-steps written out in numpy, with forces_with_velocities (a cell
    list per evaluation) for the forces."""
    tau = dt / K
    gf = np.where(free[:, None], np.asarray(g, float)[None, :], 0.0)
    inv_m = np.where(free, 1.0 / m, 0.0)[:, None]
    inv_i = np.where(free, 1.0 / (0.4 * m * R ** 2), 0.0)[:, None]
    move = 0.5 * tau * free[:, None]
    X, U, W = X.copy(), U.copy(), W.copy()
    for _ in range(K):
        F, T = mdl.forces_with_velocities(X, U, R, m, W)
        a, al = F * inv_m, T * inv_i
        U_star = U + (gf + a) * tau
        W_star = W + al * tau
        X_star = X + (U + U_star) * move
        F_star, T_star = mdl.forces_with_velocities(X_star, U_star, R, m, W_star)
        U_new = U + (gf + 0.5 * (a + F_star * inv_m)) * tau
        W = W + 0.5 * (al + T_star * inv_i) * tau
        X = X + (U + U_new) * move
        U = U_new
    return U, X, W


@pytest.mark.parametrize("box", [[0.8, 0.5, 0.9], [0.8, 0.3, 0.9]])
def test_compiled_predictor_matches_reference_loop(box):
    """predict_hertz's compiled loop (Verlet pair list) against the plain loop over
    forces_with_velocities: a dense random cluster of 30 spheres between walls (x), periodic along
    y (0.3 cm: fewer than 3 cells, images summed) and z, with a fixed particle; fast enough that
    the pair list is rebuilt and new contacts form during the step."""
    rng = np.random.default_rng(11)
    box = np.array(box)
    n = 30
    R = rng.uniform(0.07, 0.1, n)
    X = rng.uniform(0.1, 0.9, (n, 3)) * box
    X[:, 1] += box[1] * rng.integers(-1, 2, n)           # unwrapped along the periodic y
    U = rng.normal(0, 20, (n, 3))
    W = rng.normal(0, 100, (n, 3))
    m = RHO * 4 / 3 * math.pi * R ** 3
    free = np.ones(n, bool)
    free[3] = False
    m[3] = -1.0                                          # fixed particle: mass not used
    mdl = HertzContact(box, [True, False, False], 1.0e6, NU, 0.7, 0.4, v_reg_cm_s=0.1)
    m_ref = np.where(m > 0, m, 1.0)
    F0, _ = mdl.forces_with_velocities(X, U, R, m_ref, W)
    assert np.count_nonzero(np.abs(F0).sum(1)) > n // 2      # many contacts from the start
    dt, K = 4.0e-3, 200
    g = [-G, 0.0, 0.0]
    U1, X1, W1 = predict_hertz(mdl, X, U, W, R, g, m, dt, K, free)
    Ur, Xr, Wr = _predict_reference(mdl, X, U, W, R, g, m_ref, dt, K, free)
    assert np.abs(X1 - X).max() > 0.05                       # moved several skins
    assert np.all(X1[3] == X[3]) and np.all(U1[3] == U[3]) and np.all(W1[3] == W[3])
    for new, ref in ((U1, Ur), (X1 - X, Xr - X), (W1, Wr)):
        assert np.abs(new - ref).max() <= 1e-10 * np.abs(ref).max()


# ---------------------------------------------------------------------------------------------
def test_elastic_forces_by_hand_and_reuse_of_geometry():
    """forces(X, R) is the undamped Hertz law; min_gap the geometric gap (as ThesisRepulsion)."""
    mdl = model(0.9, mu=0.3)
    X = np.array([[0.5, 1.0, 1.0], [0.5, 1.0, 1.199], [0.099, 0.5, 0.5]])
    R = np.full(3, R0)
    F = mdl.forces(X, R)
    yeff = E_YOUNG / (2 * (1 - NU ** 2))
    fp = 4 / 3 * yeff * math.sqrt(R0 / 2) * 0.001 ** 1.5
    fw = 4 / 3 * yeff * math.sqrt(R0) * 0.001 ** 1.5
    assert F[0] == pytest.approx([0, 0, -fp], rel=1e-12, abs=1e-9)
    assert F[1] == pytest.approx([0, 0, fp], rel=1e-12, abs=1e-9)
    assert F[2] == pytest.approx([fw, 0, 0], rel=1e-12, abs=1e-9)
    ref = ThesisRepulsion(BOX, [True, False, False], 0.01, 1.0, 1.0)
    assert mdl.min_gap(X, R) == pytest.approx(ref.min_gap(X, R), abs=1e-15)


def _brute_force(mdl, X, U, W, R, m, box, periodic):
    """All pairs x images (-1, 0, 1 periods along periodic axes) plus walls, written out in numpy."""
    n = len(R)
    F, T = np.zeros((n, 3)), np.zeros((n, 3))
    shifts = [np.array(k) * box for k in itertools.product(*[(-1, 0, 1) if p else (0,)
                                                              for p in periodic])]

    def add(i, j, nv, delta, reff, meff, vrel):
        sn = 2 * mdl.yeff * math.sqrt(reff * delta)
        vn = vrel @ nv
        fn = 2 / 3 * sn * delta - mdl.damping * math.sqrt(sn * meff) * vn
        vt = vrel - vn * nv
        ft = -mdl.friction * max(fn, 0) * vt / math.sqrt(vt @ vt + mdl.v_reg ** 2)
        F[i] += fn * nv + ft
        T[i] += np.cross(-R[i] * nv, ft)
        if j is not None:
            F[j] -= fn * nv + ft
            T[j] += np.cross(R[j] * nv, -ft)

    for i in range(n):
        for j in range(i + 1, n):
            base = X[i] - X[j]
            base = base - box * periodic * np.round(base / box)       # minimum image
            for sh in shifts:
                d = base + sh
                dist = np.linalg.norm(d)
                if dist < R[i] + R[j]:
                    nv = d / dist
                    vrel = (U[i] + np.cross(W[i], -R[i] * nv)) - (U[j] + np.cross(W[j], R[j] * nv))
                    add(i, j, nv, R[i] + R[j] - dist, R[i] * R[j] / (R[i] + R[j]),
                        m[i] * m[j] / (m[i] + m[j]), vrel)
        for a in range(3):
            if periodic[a]:
                continue
            for dist, sign in ((X[i, a], 1.0), (box[a] - X[i, a], -1.0)):
                if dist < R[i]:
                    nv = np.zeros(3)
                    nv[a] = sign
                    add(i, None, nv, R[i] - dist, R[i], m[i], U[i] + np.cross(W[i], -R[i] * nv))
    return F, T


@pytest.mark.parametrize("box", [[1.0, 0.5, 1.2], [1.0, 0.3, 3.0]])
def test_cell_list_matches_brute_force(box):
    """Dense random packing with overlaps, random velocities and spins: the kernel's cell-list
    search (a box 0.3 cm wide gives fewer than 3 cells along y) equals an all-pairs sum."""
    rng = np.random.default_rng(7)
    box = np.array(box)
    periodic = np.array([False, True, True])
    n = 60
    R = rng.uniform(0.06, 0.1, n)
    X = rng.uniform(0, 1, (n, 3)) * box
    X[:, 1] += box[1] * rng.integers(-2, 3, n)           # unwrapped positions
    U = rng.normal(0, 5, (n, 3))
    W = rng.normal(0, 50, (n, 3))
    m = RHO * 4 / 3 * math.pi * R ** 3
    mdl = HertzContact(box, [True, False, False], E_YOUNG, NU, 0.7, 0.4)
    F, T = mdl.forces_with_velocities(X, U, R, m, W)
    Fb, Tb = _brute_force(mdl, X, U, W, R, m, box, periodic)
    assert np.count_nonzero(np.abs(Fb).sum(1)) > n // 2       # many contacts really tested
    scale = np.abs(Fb).max()
    assert np.abs(F - Fb).max() <= 1e-12 * scale
    assert np.abs(T - Tb).max() <= 1e-12 * scale * R.max()


def test_damping_factor_zero_when_elastic_and_bad_inputs():
    assert damping_factor(1.0) == 0.0
    with pytest.raises(ValueError, match="restitution = 1.5"):
        model(1.5)
    with pytest.raises(ValueError, match="poisson_ratio = 0.5"):
        HertzContact(BOX, [True, False, False], E_YOUNG, 0.5, 0.9, 0.3)
    with pytest.raises(ValueError, match="young_modulus_dyn_cm2 = -1"):
        HertzContact(BOX, [True, False, False], -1.0, 0.3, 0.9, 0.3)


def test_hertz_model_from_case_parameters():
    from slugflow.case import validate
    from dlm.parts import contact_parameters
    case = validate({"name": "t", "domain": {"size_cm": [1.8, 0.8, 3.6]},
                     "fluid": {"density_g_cm3": 1.0, "viscosity_P": 1.0},
                     "particles": {"arrangement": {"type": "none"}},
                     "contact": {"young_modulus_dyn_cm2": 5e7, "poisson_ratio": 0.3, "restitution": 0.9,
                                 "friction": 0.3},
                     "cfddem": {"young_modulus_softening": 0.1}, "run": {"end_time_s": 0.1}})
    params = contact_parameters(case)
    mdl = HertzContact.from_parameters(case["domain"]["size_cm"], [True, False, False], 0.025, params)
    assert mdl.young == pytest.approx(5e6) and mdl.fluid_density == 1.0
    assert list(mdl.geometry.walls) == [True, False, False]
    params["young_modulus_softening"] = 1.0
    assert HertzContact.from_parameters([1.8, 0.8, 3.6], [True, False, False], 0.025,
                                        params).young == pytest.approx(5e7)


# ---------------------------------------------------------------------------------------------
def _liggghts_available():
    try:
        ctypes.CDLL("libliggghts.so.3")
    except OSError:
        return False
    return shutil.which("liggghts") is not None


LIGGGHTS_INPUT = """\
atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region box block -0.01 0.01 -0.01 0.01 -0.01 0.01 units box
create_box 1 box
neighbor 0.0005 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype {E}
fix m2 all property/global poissonsRatio peratomtype {nu}
fix m3 all property/global coefficientRestitution peratomtypepair 1 {e}
fix m4 all property/global coefficientFriction peratomtypepair 1 {mu}
pair_style gran model hertz tangential history
pair_coeff * *
timestep {dt}
create_atoms 1 single -{x0} 0 0 units box
create_atoms 1 single {x0} 0 0 units box
set atom 1 diameter {d} density {rho}
set atom 2 diameter {d} density {rho}
group a1 id 1
group a2 id 2
velocity a1 set {v} 0 0 units box
velocity a2 set -{v} 0 0 units box
fix integrate all nve/sphere
variable x1 equal x[1]
variable x2 equal x[2]
variable v1 equal vx[1]
variable v2 equal vx[2]
thermo_style custom step v_x1 v_x2 v_v1 v_v2
thermo_modify format float %.12g
thermo 1
run {n}
"""


@pytest.mark.cfddem
@pytest.mark.skipif(not _liggghts_available(),
                    reason="LIGGGHTS not installed (libliggghts.so.3 / liggghts executable)")
def test_binary_collision_matches_liggghts(tmp_path):
    """The same head-on collision in LIGGGHTS (SI units) and here: rebound speed and contact
    duration agree within 5 %."""
    e, v = 0.7, 10.0                                  # cm/s each, towards each other
    mdl = model(e, mu=0.3, walls=(False, False, False))
    R = np.full(2, R0)
    m = np.full(2, M0)
    tc = mdl.contact_time(R0 / 2, M0 / 2, 2 * v)
    dt = tc / 2000
    n = 3000
    gap0 = 1e-5                                        # cm
    X = np.array([[1.0 - R0 - gap0 / 2, 1.0, 1.0], [1.0 + R0 + gap0 / 2, 1.0, 1.0]])
    U = np.array([[v, 0, 0], [-v, 0, 0.0]])
    _, U1, _, rec = integrate(mdl, X, U, R, m, dt, n,
                              record=lambda X, U, W: X[1, 0] - X[0, 0] - 2 * R0)
    ours_tc = dt * np.count_nonzero(rec < 0)
    ours_v = U1[1, 0]
    inp = LIGGGHTS_INPUT.format(E=E_YOUNG * 0.1, nu=NU, e=e, mu=0.3, dt=dt, n=n,
                                x0=(R0 + gap0 / 2) * 1e-2, d=2 * R0 * 1e-2, rho=RHO * 1e3,
                                v=v * 1e-2)
    (tmp_path / "in.collision").write_text(inp)
    res = subprocess.run(["liggghts", "-in", "in.collision", "-echo", "none", "-log", "log.txt"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]
    rows = []
    for line in (tmp_path / "log.txt").read_text().splitlines():
        f = line.split()
        if len(f) == 5 and all(re.fullmatch(r"[-+0-9.eE]+", x) for x in f):
            rows.append([float(x) for x in f])
    rows = np.array(rows)
    assert len(rows) > n // 2, "could not read LIGGGHTS's thermo output"
    lig_gap = (rows[:, 2] - rows[:, 1]) * 1e2 - 2 * R0
    lig_tc = dt * np.count_nonzero(lig_gap < 0)
    lig_v = rows[-1, 4] * 1e2
    print(f"restitution ours {ours_v / v:.5f} LIGGGHTS {lig_v / v:.5f}; contact time ours "
          f"{ours_tc:.6e} s LIGGGHTS {lig_tc:.6e} s")
    assert ours_v == pytest.approx(e * v, rel=0.02)
    # the matched-contact target is 5 % (docs/design.md, "Matched contact"); the laws and the step
    # are the same (only the integrators differ),
    # measured agreement is 1e-5, so hold it to 1 %
    assert ours_v == pytest.approx(lig_v, rel=0.01)
    assert ours_tc == pytest.approx(lig_tc, rel=0.01)
