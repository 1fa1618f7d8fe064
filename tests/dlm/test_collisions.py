"""Thesis repulsion (eqs 12-13) and its sub-stepping (eqs 29, 31): dlm/particles/repulsion.py, base.py.

Truths used: hand-computed forces; an independent O(N^2 x images) numpy evaluation of eqs 12-13;
Newton's third law; the closed-form equilibrium gap of eq. 13 against the buoyant weight;
brute-force gaps; exact kinematics under constant acceleration.
"""
from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from dlm.particles import NoContact, ThesisRepulsion, make_contact_model


def predict(model, X, U, R, g, m, dt, K, free):
    """Eq. 29 sub-steps without rotation: (U_half, X_half)."""
    U_half, X_half, _ = model.predict(X, U, np.zeros(np.shape(U)), R, g, m, dt, K, free)
    return U_half, X_half


def update_positions(model, X, U_n, U_np1, R, m, dt, K, free):
    return model.thesis_positions(X, U_n, U_np1, R, m, dt, K, free)

H = 0.025                    # thesis grid (case A), cm
RNG = 1.5 * H                # force range rho = 1.5 h
EPS_W = 1.0e-5               # cm^3/dyn
EPS_P = 2.0e-5
R0 = 0.1
V0 = 4.0 / 3.0 * math.pi * R0 ** 3
REL = 1e-12                  # hand values: a handful of float operations, round-off ~1e-16


def thesis(box, walls):
    return ThesisRepulsion(box, walls, RNG, EPS_P, EPS_W)


# ---------------------------------------------------------------------------------------------
# (a) hand computations
# ---------------------------------------------------------------------------------------------
def test_pair_and_wall_force_by_hand():
    model = thesis([1.8, 0.8, 3.6], [True, False, False])
    # pair along z, d = 0.22: F = (1/2e-5) * 0.22 * (0.2375 - 0.22)^2 = 5e4 * 0.22 * 3.0625e-4
    X = np.array([[0.9, 0.4, 1.0], [0.9, 0.4, 1.22]])
    F = model.forces(X, np.full(2, R0))
    assert F[0] == pytest.approx([0.0, 0.0, -3.36875], rel=REL, abs=1e-15)
    assert F[1] == pytest.approx([0.0, 0.0, 3.36875], rel=REL, abs=1e-15)
    # same pair across the periodic z boundary (period 3.6), j unwrapped two periods away
    X = np.array([[0.9, 0.4, 0.05], [0.9, 0.4, 0.05 - 0.22 + 2 * 3.6]])
    F = model.forces(X, np.full(2, R0))
    assert F[0] == pytest.approx([0.0, 0.0, 3.36875], rel=REL, abs=1e-15)
    # oblique, unequal radii, across the periodic y boundary (period 0.8):
    # X_j - X_i = (0.12, 0.16, 0), d = 0.2, reach = 0.1 + 0.12 + 0.0375, s = 0.0575
    # F_i = 5e4 * 0.0575^2 * (-0.12, -0.16, 0) = (-19.8375, -26.45, 0): not normalised (eq. 12)
    X = np.array([[0.5, 0.7, 2.0], [0.62, 0.86, 2.0]])
    F = model.forces(X, np.array([0.1, 0.12]))
    assert F[0] == pytest.approx([-19.8375, -26.45, 0.0], rel=REL, abs=1e-15)
    assert F[1] == pytest.approx([19.8375, 26.45, 0.0], rel=REL, abs=1e-15)
    # just outside the range: nothing
    X = np.array([[0.9, 0.4, 1.0], [0.9, 0.4, 1.0 + 0.2375 + 1e-9]])
    assert np.all(model.forces(X, np.full(2, R0)) == 0.0)

    # walls at x = 0 and 1.8 (eq. 13 with the mirrored image): centre 0.11 from the wall,
    # d = 0.22, F = 1e5 * 0.22 * (0.2375 - 0.22)^2 = 6.7375 dyn, away from the wall;
    # y and z are periodic: no wall force there however close to y = 0 or z = 0
    X = np.array([[0.11, 0.01, 0.9], [1.8 - 0.11, 0.4, 0.001], [0.9, 0.4, 1.8]])
    F = model.forces(X, np.full(3, R0))
    assert F[0] == pytest.approx([6.7375, 0.0, 0.0], rel=REL, abs=1e-15)
    assert F[1] == pytest.approx([-6.7375, 0.0, 0.0], rel=REL, abs=1e-15)
    assert np.all(F[2] == 0.0)


# ---------------------------------------------------------------------------------------------
# (b) cell lists against an independent all-pairs, all-images reference
# ---------------------------------------------------------------------------------------------
def reference_forces(X, R, box, walls):
    """Eqs 12-13 in plain numpy: every pair, every image within two periods."""
    n = len(R)
    F = np.zeros((n, 3))
    per = ~np.asarray(walls)
    D0 = X[:, None, :] - X[None, :, :]
    D0[..., per] -= box[per] * np.round(D0[..., per] / box[per])   # undo the unwrapping
    shifts = [np.arange(-2, 3) * box[a] if per[a] else np.zeros(1) for a in range(3)]
    for s in itertools.product(*shifts):
        D = D0 + np.array(s)                                    # X_i - (X_j - shift)
        d = np.linalg.norm(D, axis=2)
        reach = R[:, None] + R[None, :] + RNG
        act = (d < reach) & ~np.eye(n, dtype=bool)              # self images cancel pairwise
        w = np.where(act, (reach - d) ** 2 / EPS_P, 0.0)
        F += np.einsum("ij,ijk->ik", w, D)
    for a in range(3):
        if walls[a]:
            for wall in (0.0, box[a]):
                diff = 2.0 * (X[:, a] - wall)                   # X_i - X_image
                d = np.abs(diff)
                F[:, a] += np.where(d < 2 * R + RNG, diff * (2 * R + RNG - d) ** 2 / EPS_W, 0.0)
    return F


def reference_gaps(X, R, box, walls):
    """Smallest pair gap over the nearest images, and smallest wall gap (brute force)."""
    D = X[:, None, :] - X[None, :, :]
    per = ~np.asarray(walls)
    D[..., per] -= np.asarray(box)[per] * np.round(D[..., per] / np.asarray(box)[per])
    g = np.linalg.norm(D, axis=2) - R[:, None] - R[None, :]
    np.fill_diagonal(g, np.inf)
    wall_gap = min([np.min(np.minimum(X[:, a], box[a] - X[:, a]) - R) for a in range(3)
                    if walls[a]], default=np.inf)
    return g.min(), wall_gap


def random_packing(rng, box, walls, n, region=None):
    """Random sequential placement of n non-overlapping spheres (radii 0.08-0.12 cm), many of
    them within the force range of a neighbour; then unwrapped by random whole periods."""
    box = np.asarray(box, float)
    lo, hi = (np.zeros(3), box) if region is None else region
    X, R = [], []
    while len(R) < n:
        r = rng.uniform(0.08, 0.12)
        x = rng.uniform(lo, hi)
        x = np.where(walls, np.clip(x, r + 1e-3, box - r - 1e-3), x)
        if X:
            D = np.array(X) - x
            D[:, ~walls] -= box[~walls] * np.round(D[:, ~walls] / box[~walls])
            if np.any(np.linalg.norm(D, axis=1) < np.array(R) + r):
                continue
        X.append(x)
        R.append(r)
    X = np.array(X)
    X[:, ~walls] += box[~walls] * rng.integers(-3, 4, size=(n, int((~walls).sum())))
    return X, np.array(R)


CONFIGS = [((1.6, 1.0, 2.0), w, 200) for w in itertools.product([True, False], repeat=3)] + [
    ((1.2, 0.3, 0.5), (True, False, False), 12),    # periods 0.3, 0.5 cm: 1 and 2 cells, many images
    ((0.5, 0.3, 0.8), (False, False, False), 8),
    ((1.0, 1.0, 1.0), (True, True, True), 40),     # box 4 cutoffs wide
]


@pytest.mark.parametrize("box,walls,n", CONFIGS)
def test_cell_list_matches_all_pairs(box, walls, n):
    rng = np.random.default_rng(abs(hash((box, walls))) % 2**32)
    walls = np.array(walls)
    X, R = random_packing(rng, box, walls, n)
    F = thesis(box, walls).forces(X, R)
    Fref = reference_forces(X, R, np.array(box), walls)
    # not a vacuous comparison: enough pairs and the walls (if any) must be active
    assert np.count_nonzero(np.linalg.norm(Fref, axis=1)) >= n // 4
    # same formula, different summation order: round-off ~ (terms per particle) * 1e-16
    assert np.max(np.abs(F - Fref)) <= 1e-11 * np.max(np.abs(Fref))
    # min_gap against brute force (exact up to round-off of the distances)
    g_pair, g_wall = reference_gaps(X, R, np.array(box), walls)
    g_self = min([box[a] - 2 * R.max() for a in range(3) if not walls[a]], default=np.inf)
    assert thesis(box, walls).min_gap(X, R) == pytest.approx(min(g_pair, g_wall, g_self), abs=1e-12)


def test_large_sparse_box_cell_cap_and_boundary_cluster():
    """A big periodic box (cell count capped, cells larger than the cutoff) with a cluster
    straddling the corner where all three periodic boundaries meet."""
    box = np.array([20.0, 20.0, 20.0])
    walls = np.array([False, False, False])
    rng = np.random.default_rng(7)
    X, R = random_packing(rng, box, walls, 150, region=(-0.8 * np.ones(3), 0.8 * np.ones(3)))
    F = thesis(box, walls).forces(X, R)
    Fref = reference_forces(X, R, box, walls)
    assert np.count_nonzero(np.linalg.norm(Fref, axis=1)) >= 40
    assert np.max(np.abs(F - Fref)) <= 1e-11 * np.max(np.abs(Fref))


# ---------------------------------------------------------------------------------------------
# (c) momentum: eq. 12 is antisymmetric, the pair sum cancels in a fully periodic box
# ---------------------------------------------------------------------------------------------
def test_total_force_vanishes_fully_periodic():
    box = (1.6, 1.0, 2.0)
    walls = np.array([False, False, False])
    X, R = random_packing(np.random.default_rng(3), box, walls, 200)
    F = thesis(box, walls).forces(X, R)
    total = np.abs(F).sum()
    assert total > 100.0                                    # many active pairs (dyn)
    # each pair adds +f and -f exactly; only summation round-off remains
    assert np.max(np.abs(F.sum(axis=0))) <= 1e-13 * total


# ---------------------------------------------------------------------------------------------
# (d) sub-stepped motion with the thesis parameters (no fluid: U^{n+1} = U^{n+2/4})
# ---------------------------------------------------------------------------------------------
def drive(model, X, U, R, g, m, dt, K, steps):
    """Predictor + position update with U^{n+1} = U_half; yields (X_half, X_new, U_new)."""
    free = np.ones(len(R), bool)
    for _ in range(steps):
        U_half, X_half = predict(model, X, U, R, g, m, dt, K, free)
        X = update_positions(model, X, U, U_half, R, m, dt, K, free)
        U = U_half
        yield X_half, X, U


@pytest.mark.parametrize("rho_d", [1.01, 1.1])
@pytest.mark.parametrize("v_rel", [1.0, 10.0, 30.0])
def test_two_spheres_never_touch(rho_d, v_rel):
    """Head-on approach at v_rel (cm/s), dt = 1e-3 s, K = 20: the centres never come closer
    than R_i + R_j, the spheres rebound, and the total momentum stays zero."""
    box = [2.0, 2.0, 4.0]
    model = thesis(box, [False, False, False])
    e = np.array([0.6, 0.0, 0.8])                            # oblique line, crossing z = 0
    start = 2 * R0 + RNG + 0.002                             # just outside the range
    X = np.array([[1.0, 1.0, 0.0] - 0.5 * start * e, [1.0, 1.0, 0.0] + 0.5 * start * e])
    U = np.array([0.5 * v_rel * e, -0.5 * v_rel * e])
    R = np.full(2, R0)
    m = np.full(2, (rho_d - 1.0) * V0)

    def sep(Y):
        d = Y[1] - Y[0]
        d -= np.array(box) * np.round(d / np.array(box))
        return np.linalg.norm(d)

    closest = np.inf
    for X_half, X_new, U_new in drive(model, X, U, R, np.zeros(3), m, 1e-3, 20,
                                      steps=int(max(0.02, 10 * RNG / v_rel) / 1e-3)):
        closest = min(closest, sep(X_half), sep(X_new))
        assert np.max(np.abs(U_new.sum(axis=0))) <= 1e-12 * v_rel   # equal masses, +f / -f
    assert closest > 2 * R0                                  # never touched
    assert closest < 2 * R0 + RNG                            # the repulsion did act
    assert np.dot(U_new[1] - U_new[0], e) > 0                 # rebounded


def equilibrium_gap(rho_d, g=981.0):
    """Root of eq. 13 = buoyant weight: (1/eps_w) 2(R + s) (rho - 2 s)^2 = (rho_d - 1) V g,
    s = surface gap (d = 2(R + s)); the cubic in s via numpy.roots, root in (0, rho/2)."""
    w = (rho_d - 1.0) * V0 * g * EPS_W
    # 2 (R + s)(rho - 2 s)^2 - w = 8 s^3 + (8R - 8 rho) s^2 + (2 rho^2 - 8 R rho) s + 2 R rho^2 - w
    roots = np.roots([8.0, 8 * R0 - 8 * RNG, 2 * RNG ** 2 - 8 * R0 * RNG, 2 * R0 * RNG ** 2 - w])
    s = [r.real for r in roots if abs(r.imag) < 1e-12 and 0 < r.real < RNG / 2]
    assert len(s) == 1
    return s[0]


@pytest.mark.parametrize("rho_d", [1.01, 1.1])
def test_sphere_settles_on_wall(rho_d):
    """Dropped from a gap of 0.05 cm under g = -981 cm/s^2 onto the wall x = 0."""
    model = thesis([1.0, 1.0, 1.0], [True, False, False])
    R = np.array([R0])
    m = np.array([(rho_d - 1.0) * V0])
    g = np.array([-981.0, 0.0, 0.0])
    X0 = np.array([[R0 + 0.05, 0.5, 0.5]])
    s_eq = equilibrium_gap(rho_d)

    # dt = 1e-3 s, K = 20 (largest thesis-like step): never touches the wall
    run = list(drive(model, X0, np.zeros((1, 3)), R, g, m, 1e-3, 20, 300))
    assert min(min(Xh[0, 0], Xn[0, 0]) for Xh, Xn, _ in run) - R0 > 0.0
    assert abs(run[-1][1][0, 0] - R0 - s_eq) < 0.02 * s_eq   # settles; O(dt) offset, see below

    # dt = 5e-4 s: comes to rest at the equilibrium gap.  Tolerance 1 %: without fluid the
    # resting state of eqs 29 + 31 sits above the exact root by an O(dt) amount because
    # eq. 31 adds F' dt^2/2 to the position on top of a velocity that already carries F'
    # (measured +0.31 % / +0.36 % at dt = 5e-4 for rho_d = 1.01 / 1.1; +1.0 % / +1.3 % at 1e-3).
    xs = [Xn[0, 0] for _, Xn, _ in drive(model, X0, np.zeros((1, 3)), R, g, m, 5e-4, 20, 600)]
    assert min(xs) - R0 > 0.0
    assert np.ptp(xs[-20:]) < 1e-8                           # at rest (cm)
    assert xs[-1] - R0 == pytest.approx(s_eq, rel=0.01)


# ---------------------------------------------------------------------------------------------
# sub-step kinematics, the free mask, construction and errors
# ---------------------------------------------------------------------------------------------
def test_substeps_exact_without_forces():
    """Constant acceleration: Heun sub-steps are exact, so U = U0 + g dt, X = X0 + U0 dt +
    g dt^2/2 (eq. 29); eq. 31 gives X0 + (U^n + U^{n+1})/2 dt."""
    rng = np.random.default_rng(1)
    X0, U0 = rng.uniform(0, 1, (5, 3)), rng.normal(0, 10, (5, 3))
    R, m, free = np.full(5, 0.1), np.full(5, 1e-4), np.ones(5, bool)
    g, dt = np.array([-981.0, 5.0, 0.0]), 1e-3
    Uh, Xh = predict(NoContact(), X0, U0, R, g, m, dt, 7, free)
    assert np.allclose(Uh, U0 + g * dt, rtol=0, atol=1e-12)
    assert np.allclose(Xh, X0 + U0 * dt + 0.5 * g * dt ** 2, rtol=0, atol=1e-14)
    Xn = update_positions(NoContact(), X0, U0, Uh, R, m, dt, 7, free)
    assert np.allclose(Xn, X0 + 0.5 * (U0 + Uh) * dt, rtol=0, atol=1e-14)


def test_predictor_second_order_against_ode():
    """Eq. 29 over one dt for a head-on pair already inside the range, against a tight
    DOP853 solution of  r'' = 2 F(r)/m,  F = (1/eps_p) r (R_i + R_j + rho - r)^2  (eq. 12 on the
    line of centres).  Heun sub-steps: error O((dt/K)^2), so halving dt/K divides it by ~4
    (an Euler-like corrector gives ~2 and a 40x larger error at K = 20, measured)."""
    m, v0, r0, dt = 0.1 * V0, 10.0, 2 * R0 + RNG - 0.01, 1e-3
    reach = 2 * R0 + RNG
    ref = solve_ivp(lambda t, y: [y[1], 2 / m * y[0] * (reach - y[0]) ** 2 / EPS_P],
                    (0, dt), [r0, -v0], method="DOP853", rtol=1e-12, atol=1e-14).y[:, -1]
    model = thesis([2.0, 2.0, 2.0], [False] * 3)
    X = np.array([[1.0, 1.0, 1.0 - r0 / 2], [1.0, 1.0, 1.0 + r0 / 2]])
    U = np.array([[0.0, 0.0, v0 / 2], [0.0, 0.0, -v0 / 2]])
    err = {}
    for K in (20, 40):
        Uh, _ = predict(model, X, U, np.full(2, R0), np.zeros(3), np.full(2, m), dt, K,
                        np.ones(2, bool))
        err[K] = abs(Uh[1, 2] - Uh[0, 2] - ref[1])
    dv = abs(ref[1] + v0)                                     # ~10 cm/s velocity change
    assert err[20] < 1e-3 * dv                               # measured 3e-4 dv
    assert math.log2(err[20] / err[40]) > 1.8                # measured order 1.97


def test_non_free_particles_keep_state_but_push():
    model = thesis([1.0, 1.0, 1.0], [False, False, False])
    X = np.array([[0.5, 0.5, 0.3], [0.5, 0.5, 0.52]])       # in range: d = 0.22
    U = np.array([[0.0, 0.0, 2.0], [0.0, 0.0, 0.0]])        # the held one has a prescribed U
    R, m = np.full(2, R0), np.array([0.0, 0.01 * V0])       # held particle's m_excess unused
    free = np.array([False, True])
    Uh, Xh = predict(model, X, U, R, [0.0, 0.0, -981.0], m, 1e-3, 20, free)
    assert np.array_equal(Uh[0], U[0]) and np.array_equal(Xh[0], X[0])
    assert Uh[1, 2] > 0 and Xh[1, 2] > X[1, 2]              # pushed away despite gravity
    Xn = update_positions(model, X, U, Uh, R, m, 1e-3, 20, free)
    assert np.array_equal(Xn[0], X[0]) and Xn[1, 2] > X[1, 2]


def test_min_gap_cases():
    box, walls = [1.0, 1.0, 1.0], [True, False, False]
    model, none = thesis(box, walls), NoContact(box, walls)
    R = np.full(2, R0)
    # pair gap 0.05, wall gap 0.03
    X = np.array([[0.13, 0.5, 0.2], [0.5, 0.5, 0.45]])
    X[1] = X[0] + [0.0, 0.0, 0.25]
    assert model.min_gap(X, R) == pytest.approx(0.03, abs=1e-14)
    # pair gap 0.01 across the z boundary (unwrapped far away), walls far
    X = np.array([[0.5, 0.5, 0.05], [0.5, 0.5, 0.05 - 0.21 - 3.0]])
    assert model.min_gap(X, R) == pytest.approx(0.01, abs=1e-13)
    # dilute pair (gap 0.5 > range: the all-pairs fallback), fully periodic 4 cm box
    per = thesis([4.0, 4.0, 4.0], [False] * 3)
    X = np.array([[1.0, 1.0, 1.0], [1.0, 1.0, 1.7]])
    assert per.min_gap(X, R) == pytest.approx(0.5, abs=1e-14)
    assert NoContact([4.0] * 3, [False] * 3).min_gap(X, R) == pytest.approx(0.5, abs=1e-14)
    # pair beyond the neighbour cells (capped layout, 1 x 1 x 22 cells): the all-pairs search
    far = thesis([1.0, 1.0, 20.0], [True, True, False])
    X = np.array([[0.5, 0.5, 1.0], [0.5, 0.5, 4.0]])
    assert far.geometry.pair_gap(X, R, RNG) == pytest.approx(2.8, abs=1e-14)
    assert far.min_gap(X, R) == pytest.approx(0.4, abs=1e-14)       # the walls are closer
    # overlap is a negative gap; one sphere in a short period sees its own image
    X = np.array([[0.5, 0.5, 0.5], [0.5, 0.5, 0.68]])
    assert model.min_gap(X, R) == pytest.approx(-0.02, abs=1e-14)
    assert none.min_gap(X, R) == pytest.approx(-0.02, abs=1e-14)
    short = thesis([1.0, 0.5, 1.0], [True, False, True])
    assert short.min_gap(np.array([[0.5, 0.25, 0.5]]), np.array([R0])) == pytest.approx(0.3)
    # nothing at all
    assert per.min_gap(np.zeros((0, 3)), np.zeros(0)) == math.inf
    assert per.min_gap(np.array([[1.0, 1.0, 1.0]]), np.array([R0])) == pytest.approx(3.8)
    assert NoContact().min_gap(X, R) == math.inf
    assert np.all(none.forces(X, R) == 0.0)


def test_make_contact_model_by_name():
    box, walls = [1.8, 0.8, 3.6], [True, False, False]
    params = {"range_h": 1.5, "eps_w": 1e-5, "eps_p": 2e-5, "substeps": 20}
    m = make_contact_model("thesis", box, walls, 0.025, params)
    assert isinstance(m, ThesisRepulsion)
    assert m.range_cm == pytest.approx(0.0375) and m.eps_p == 2e-5 and m.eps_w == 1e-5
    assert list(m.geometry.walls) == [True, False, False]
    assert isinstance(make_contact_model("none", box, walls, 0.025, params), NoContact)
    with pytest.raises(ValueError, match="dlm.collision.model' = 'soft'"):
        make_contact_model("soft", box, walls, 0.025, params)


def test_bad_input_errors():
    with pytest.raises(ValueError, match="eps_p"):
        ThesisRepulsion([1, 1, 1], [True] * 3, RNG, 0.0, EPS_W)
    with pytest.raises(ValueError, match="box_cm"):
        ThesisRepulsion([1, -1, 1], [True] * 3, RNG, EPS_P, EPS_W)
    X, U, R = np.full((1, 3), 0.5), np.zeros((1, 3)), np.full(1, R0)
    with pytest.raises(ValueError, match=r"m_excess\[0\]"):
        predict(NoContact(), X, U, R, [0, 0, 0], [0.0], 1e-3, 20, [True])
    with pytest.raises(ValueError, match=r"m_excess\[1\]"):       # checked in the kernel
        predict(thesis([1, 1, 1], [True] * 3), np.vstack([X, X + 0.3]), np.zeros((2, 3)),
                np.full(2, R0), [0, 0, 0], [1e-4, -1e-4], 1e-3, 20, [True, True])
    with pytest.raises(ValueError, match="K"):
        predict(NoContact(), X, U, R, [0, 0, 0], [1e-4], 1e-3, 0, [True])


# ---------------------------------------------------------------------------------------------
# the compiled eq.-29 loop (Verlet pair list) against the plain sub-step loop
# ---------------------------------------------------------------------------------------------
def reference_predict(model, X, U, R, g, m, dt, K, free):
    """Eq. 29 as a plain numpy Heun loop, forces from ``model.forces`` (cell list rebuilt at
    each of the 2K evaluations)."""
    tau = dt / K
    gf = np.where(free[:, None], g[None, :], 0.0)
    inv_m = np.where(free, 1.0 / np.where(free, m, 1.0), 0.0)[:, None]
    move = 0.5 * tau * free[:, None]
    X, U = X.copy(), U.copy()
    a = model.forces(X, R) * inv_m
    for k in range(K):
        U_star = U + (gf + a) * tau
        X_star = X + (U + U_star) * move
        a_star = model.forces(X_star, R) * inv_m
        U_new = U + (gf + 0.5 * (a + a_star)) * tau
        X = X + (U + U_new) * move
        U = U_new
        if k < K - 1:
            a = model.forces(X, R) * inv_m
    return U, X


@pytest.mark.parametrize("box,walls", [((1.0, 0.45, 1.0), (True, False, True)),   # 1 cell, images
                                       ((1.2, 1.2, 1.2), (True, False, False))])
def test_predict_pair_list_matches_plain_loop(box, walls):
    """Dense cluster of 30 spheres, walls and periodic axes, fast enough that the pair list is
    rebuilt within a call: the same trajectory as the plain loop up to summation round-off."""
    rng = np.random.default_rng(11)
    walls = np.array(walls)
    X, R = random_packing(rng, box, walls, 30, region=(np.zeros(3), np.array([0.9, 0.45, 0.9])))
    m = 0.1 * (4.0 / 3.0) * math.pi * R ** 3
    free = np.ones(30, bool)
    free[3] = False                                     # a held sphere still pushes the others
    g, dt, K = np.array([-981.0, 0.0, 0.0]), 1e-3, 20
    U = rng.normal(0.0, 80.0, (30, 3))                  # a few pairs close in by > skin
    model = thesis(box, walls)
    assert np.count_nonzero(np.linalg.norm(model.forces(X, R), axis=1)) >= 10
    builds = 0
    for _ in range(3):                                  # chained calls, each from the same input
        Uh, Xh = predict(model, X, U, R, g, m, dt, K, free)
        builds = max(builds, model.list_builds)
        Ur, Xr = reference_predict(model, X, U, R, g, m, dt, K, free)
        assert np.max(np.abs(Uh - Ur)) <= 1e-10 * np.max(np.abs(Ur - U))
        assert np.max(np.abs(Xh - Xr)) <= 1e-10 * np.max(np.abs(Xr - X))
        assert np.array_equal(Xh[3], X[3]) and np.array_equal(Uh[3], U[3])
        X, U = Xh, Uh
    assert builds >= 2                                  # the list was rebuilt mid-call
