"""Matched contact model: Hertz normal force with restitution damping and Coulomb friction, the
same normal law as LIGGGHTS's ``gran model hertz`` used by cfddem/, so a case can be run with one
contact law in both methods (issue 5).

Normal force on particle i from j (or a wall), overlap delta = R_i + R_j - |X_i - X_j| > 0, unit
normal n from j to i, relative contact-point velocity v (v_n = v . n, negative when approaching):

    F_n = (4/3) Y* sqrt(R*) delta^{3/2}  -  gamma_n v_n                 (Hertz, Johnson 1985 §4.2)
    gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*),   S_n = 2 Y* sqrt(R* delta),
    beta = ln e / sqrt(ln^2 e + pi^2)                                    (LIGGGHTS gran model hertz)
    1/Y* = (1 - nu_i^2)/Y_i + (1 - nu_j^2)/Y_j = 2 (1 - nu^2)/Y  (one material, walls included)
    R* = R_i R_j/(R_i + R_j), m* = m_i m_j/(m_i + m_j); wall: R* = R_i, m* = m_i.

The dashpot grows as delta^{1/4}; scaled with the impact velocity the equation of the collision
becomes parameter-free except for the damping factor, so the restitution does not depend on the
impact velocity, and with this factor it equals e (checked to 1e-9 by integrating the scaled
equation; tests/test_contact_hertz.py checks it on full collisions).  As in LIGGGHTS's default
(``limitForce off``) the force may turn slightly attractive just before separation; clipping it
(``limit_force=True``) raises the restitution (e = 0.5 gives 0.55).

Tangential force (our choice, documented deviation from LIGGGHTS's history spring): regularised
Coulomb friction without memory,

    F_t = -mu max(F_n, 0) v_t / sqrt(|v_t|^2 + v_reg^2),

i.e. full Coulomb sliding friction for |v_t| >> v_reg and a linear dashpot below.  It reproduces
sliding (deceleration mu g, the 5/7 rolling speed) but has no elastic stick: a sphere on an incline
creeps at a speed ~ v_reg tan(angle)/mu instead of sticking.  Torques act with lever -R_i n.

Explicit-integration limits: resolve the contact time (``contact_time``; use sub-steps of at most
t_c/50) and keep the sub-step below 2 v_reg m/(mu F_n) (friction dashpot; for a particle resting
under g that is 2 v_reg/(mu g)); ``max_substep`` returns the smaller of the two.

``predict_hertz`` is the thesis's eq. 29 sub-stepping (dlm/collisions.py ``predict``) with this
velocity-dependent law: forces at (X, U, W) and at the predicted (X*, U*, W*), and the angular
velocity advanced by the contact torques.

Which mass the contact decelerates (our choice, measured): eq. 29 integrates the collision with the
*excess* mass m_e = (rho_p - rho_f) V, which is what the constraint step (eq. 30) needs as excess
momentum.  For a contact law whose impulse depends on the colliding masses that is wrong in a
liquid: a collision of two bodies of mass m_e exchanges an impulse ~ 2 m_e v, at rho_p = 1.01 a
hundredth of what stops two rigid spheres of mass m_p = rho_p V (the fluid inside a rigid particle
moves with it), so approaching spheres hardly slow down and sink into each other (case B at
h = 0.05 cm: overlaps beyond R/2 within 0.24 s).  So when the model knows the fluid density
(``make_hertz_model`` sets it from the case), the sub-steps integrate
    m_p dU/dt = m_e g + F(X, U, W),   (2/5) m_p R^2 dW/dt = T(X, U, W)
(the rigid particle's mass and moment of inertia, the hydrodynamic force left to the fluid steps,
as in resolved IBM-DEM couplings, e.g. Kempe & Froehlich 2012, J. Fluid Mech. 709), and the
velocities handed to the constraint carry the same momentum change as excess momentum:
U_half = U + (m_p/m_e)(U_end - U), W_half likewise; X_half is the end of the sub-steps.  Gravity is
unchanged by this (U_half = U + g dt + J/m_e).  With fluid density 0 (vacuum, the binary-collision
tests) m_p = m_e and this is eq. 29 as printed.

Wiring (``dlm.collision.model: hertz``): build with ``make_hertz_model(case)``; in the step call
``U_half, X_half, W_half = predict_hertz(model, X, U, W, R, g, m_pred, dt, K, free)`` in place of
``predict`` and pass W_half to the constraint as W_pred; use K >= ceil(dt / model.max_substep(R,
m_pred, v_max)); only the 'trapezoid' position update (eq. 31's extra term would use the elastic
``forces`` only).  ``forces``/``min_gap`` keep the CollisionModel interface.

Units CGS: cm, g, s, dyn, dyn/cm^2.
"""
from __future__ import annotations

import math
import numbers

import numpy as np

from dlm.collisions import CollisionModel, _Box, _as_state, _check_step
from dlm.contact_kernels import hertz_kernel, predict_hertz_kernel

SQRT_5_6 = math.sqrt(5.0 / 6.0)
JOHNSON_TC = 2.87          # Johnson (1985) ch. 11: t_c = 2.87 (m*^2/(R* E*^2 v))^{1/5}
SUBSTEPS_PER_CONTACT = 50


def _positive(key, v, unit, allow_zero=False, upper=None):
    ok = isinstance(v, numbers.Real) and not isinstance(v, bool) and math.isfinite(v)
    if not ok or v < 0 or (v == 0 and not allow_zero) or (upper is not None and v > upper):
        rng = "non-negative" if allow_zero else "positive"
        extra = f" and at most {upper}" if upper is not None else ""
        raise ValueError(f"HertzContact: {key} = {v!r} {unit}: must be {rng}{extra}")
    return float(v)


def damping_factor(restitution):
    """c = -2 sqrt(5/6) beta of gamma_n = c sqrt(S_n m*) (LIGGGHTS gran model hertz)."""
    le = math.log(restitution)
    beta = le / math.sqrt(le * le + math.pi ** 2)
    return -2.0 * SQRT_5_6 * beta


class HertzContact(CollisionModel):
    """Hertz normal contact with restitution damping and regularised Coulomb friction.

    ``forces_with_velocities(X, U, R, m, W)`` is the full law; ``forces(X, R)`` is its elastic
    part only (particles at rest: no damping, no friction), for callers that know no velocities.
    """

    def __init__(self, box_cm, walls, young_modulus_dyn_cm2, poisson_ratio, restitution,
                 friction, v_reg_cm_s=1.0e-2, limit_force=False, fluid_density_g_cm3=0.0):
        self.geometry = _Box(box_cm, walls)
        # fluid density: the contact sub-steps then move the rigid mass rho_p V (see predict_hertz)
        self.fluid_density = _positive("fluid_density_g_cm3", fluid_density_g_cm3, "g/cm^3",
                                       allow_zero=True)
        self.young = _positive("young_modulus_dyn_cm2", young_modulus_dyn_cm2, "dyn/cm^2")
        self.poisson = _positive("poisson_ratio", poisson_ratio, "-", allow_zero=True, upper=0.4999)
        self.restitution = _positive("restitution", restitution, "-", upper=1.0)
        self.friction = _positive("friction", friction, "-", allow_zero=True)
        self.v_reg = _positive("v_reg_cm_s", v_reg_cm_s, "cm/s")
        self.limit_force = bool(limit_force)
        self.yeff = self.young / (2.0 * (1.0 - self.poisson ** 2))
        self.damping = damping_factor(self.restitution)
        self._layout_key = None
        self._layout = None

    # -- forces --------------------------------------------------------------------------------
    def forces_with_velocities(self, X, U, R, m, W=None):
        """X (N, 3) cm, U (N, 3) cm/s, R (N,) cm, m (N,) g (the mass the integrator divides the
        force by), W (N, 3) 1/s angular velocities (None: zero) -> (F [dyn], T [dyn cm]), (N, 3)."""
        X, R = _as_state(X, R)
        n = len(R)
        U = np.ascontiguousarray(U, dtype=np.float64)
        m = np.ascontiguousarray(m, dtype=np.float64).reshape(-1)
        W = np.zeros((n, 3)) if W is None else np.ascontiguousarray(W, dtype=np.float64)
        if U.shape != (n, 3) or W.shape != (n, 3) or m.shape != (n,):
            raise ValueError(f"HertzContact: U, W (N, 3) and m (N,) needed for N = {n}, got "
                             f"{U.shape}, {W.shape}, {m.shape}")
        if n and not np.all(m > 0):
            i = int(np.flatnonzero(~(m > 0))[0])
            raise ValueError(f"HertzContact: m[{i}] = {m[i]!r} g: masses must be positive")
        return self._evaluate(X, U, W, R, m)

    def _evaluate(self, X, U, W, R, m):
        F = np.empty_like(X)
        T = np.empty_like(X)
        if len(R) == 0:
            return F, T
        geo = self.geometry
        hertz_kernel(X, U, W, R, m, geo.box, geo.periodic, self._contact_layout(R), self.yeff,
                     self.damping, self.friction, self.v_reg, self.limit_force, F, T)
        return F, T

    def _contact_layout(self, R):
        """Cells per axis for the contact cutoff 2 max(R) (cached: depends on max R and N only)."""
        key = (float(R.max()), len(R))
        if key != self._layout_key:
            self._layout = self.geometry.cell_counts(2.0 * key[0], key[1])
            self._layout_key = key
        return self._layout

    def forces(self, X, R):
        X, R = _as_state(X, R)
        n = len(R)
        zero = np.zeros((n, 3))
        return self._evaluate(X, zero, zero, R, np.ones(n))[0]

    def min_gap(self, X, R):
        X, R = _as_state(X, R)
        return self.geometry.min_gap(X, R, float(R.max()) if len(R) else 0.0)

    # -- time scales ---------------------------------------------------------------------------
    def contact_time(self, r_eff, m_eff, v_impact):
        """Elastic Hertz contact duration (Johnson 1985) for effective radius [cm], effective mass
        [g] and normal impact speed [cm/s]."""
        return JOHNSON_TC * (m_eff ** 2 / (r_eff * self.yeff ** 2 * v_impact)) ** 0.2

    def max_substep(self, R, m, v_max, g=981.0):
        """Largest safe explicit sub-step [s] for radii R, masses m and a largest approach speed
        v_max [cm/s]: min(t_c/50 of the lightest pair, friction-dashpot limit 2 v_reg/(mu g)).
        m are the masses ``predict_hertz`` receives (excess masses); with a fluid density set, the
        contact time is that of the rigid masses m + rho_f V the sub-steps move."""
        r = float(np.min(R))
        R = np.asarray(R, dtype=np.float64)
        mm = float(np.min(np.asarray(m, dtype=np.float64) + self.fluid_density * (4.0 / 3.0) * math.pi * R ** 3))
        tc = self.contact_time(0.5 * r, 0.5 * mm, max(float(v_max), 1e-12))
        tau = tc / SUBSTEPS_PER_CONTACT
        if self.friction > 0 and g > 0:
            tau = min(tau, 2.0 * self.v_reg / (self.friction * g))
        return tau


def make_hertz_model(case, softening=None, v_reg_cm_s=1.0e-2) -> HertzContact:
    """HertzContact from ``case['contact']`` and ``case['domain']`` (slugflow/case.py SCHEMA).
    Young's modulus is multiplied by ``softening``; None takes cfddem's
    ``cfddem.young_modulus_softening`` (1 if absent), so the law matches the LIGGGHTS run."""
    c = case["contact"]
    if softening is None:
        softening = case.get("cfddem", {}).get("young_modulus_softening", 1.0)
    softening = _positive("young_modulus_softening", softening, "-")
    walls = [b == "wall" for b in case["domain"]["boundaries"]]
    return HertzContact(case["domain"]["size_cm"], walls, c["young_modulus_dyn_cm2"] * softening,
                        c["poisson_ratio"], c["restitution"], c["friction"], v_reg_cm_s=v_reg_cm_s,
                        fluid_density_g_cm3=case["fluid"]["density_g_cm3"])


def predict_hertz(model, X, U, W, R, g, m_excess, dt, K, free):
    """Thesis eq. 29 with the Hertz law: K Heun sub-steps (tau = dt/K) of

        m dU/dt = m g + F(X, U, W),   I dW/dt = T(X, U, W),   dX/dt = U,   I = (2/5) m R^2,

    with m = m_excess (fluid density 0) or the rigid mass m_p = m_excess + rho_f V and g scaled by
    m_excess/m_p (see the module docstring):  U* = U + (g + F/m) tau, W* = W + T/I tau,
    X* = X + (U + U*)/2 tau, then U' = U + (g + (F + F*)/2/m) tau, W' = W + (T + T*)/2/I tau,
    X <- X + (U + U')/2 tau, where F*, T* are evaluated at (X*, U*, W*); with m_p the returned U, W
    are U + (m_p/m_excess)(U' - U) (the excess momentum the constraint needs).  Non-free particles
    keep X, U, W (they still push the free ones).  tau must resolve the contact
    (``HertzContact.max_substep``).  Returns (U, X, W).

    The loop runs compiled (``contact_kernels.predict_hertz_kernel``) with a Verlet pair list;
    the forces are those of ``forces_with_velocities`` (to round-off: summation order)."""
    X, U, R, m, free, K = _check_step(X, U, R, m_excess, dt, K, free)
    W = np.ascontiguousarray(W, dtype=np.float64)
    if W.shape != X.shape:
        raise ValueError(f"predict_hertz: W must be (N, 3), got {W.shape}")
    g = np.asarray(g, dtype=np.float64).reshape(3)
    n = len(R)
    if n == 0:
        return U.copy(), X.copy(), W.copy()
    tau = dt / K
    m_rigid = m + model.fluid_density * (4.0 / 3.0) * math.pi * R ** 3
    rigid = model.fluid_density > 0.0
    gscale = np.where(rigid & free, m / np.where(free, m_rigid, 1.0), 1.0)
    gf = np.ascontiguousarray(np.where(free[:, None], g[None, :] * gscale[:, None], 0.0))
    m_excess = m
    m = m_rigid if rigid else m
    m_safe = np.where(m > 0, m, 1.0)                 # non-free particles may have m <= 0
    inv_m = np.where(free, 1.0 / m_safe, 0.0)
    inv_i = np.where(free, 1.0 / (0.4 * m_safe * R ** 2), 0.0)
    move = 0.5 * tau * free
    # Verlet-list skin: about twice the distance the fastest particle covers in dt, within
    # [0.1, 0.5] max R (any skin is safe: the kernel rebuilds the list once a particle has moved
    # skin/2; this one keeps that to about once per call)
    rmax = float(R.max())
    vmax = float(np.max(np.abs(U))) * math.sqrt(3.0) + float(np.linalg.norm(g)) * dt
    skin = min(0.5 * rmax, max(0.1 * rmax, 2.0 * vmax * dt))
    geo = model.geometry
    ncell_list = geo.cell_counts(2.0 * rmax + skin, n)
    X = np.ascontiguousarray(X, dtype=np.float64)
    U = np.ascontiguousarray(U, dtype=np.float64)
    R = np.ascontiguousarray(R, dtype=np.float64)
    X_out, U_out, W_out = np.empty_like(X), np.empty_like(X), np.empty_like(X)
    predict_hertz_kernel(X, U, W, R, m_safe, gf, inv_m, inv_i, move, tau, K, geo.box,
                         geo.periodic, model._contact_layout(R), ncell_list, skin, model.yeff,
                         model.damping, model.friction, model.v_reg, model.limit_force,
                         X_out, U_out, W_out)
    if rigid:      # momentum change of the rigid mass, handed on as excess momentum
        amp = np.where(free, m_rigid / np.where(free, m_excess, 1.0), 0.0)[:, None]
        U_out = U + amp * (U_out - U)
        W_out = W + amp * (W_out - W)
    return U_out, X_out, W_out
