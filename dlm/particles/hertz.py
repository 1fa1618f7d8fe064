"""Matched contact model: Hertz normal force with restitution damping and regularised Coulomb
friction, the normal law of LIGGGHTS's ``gran model hertz`` used by cfddem/, so that a case can run
with one contact law in both methods (docs/design.md, "Matched contact").

    F_n = (4/3) Y* sqrt(R*) delta^{3/2} - gamma_n v_n             (Hertz, Johnson 1985 §4.2)
    gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*),  S_n = 2 Y* sqrt(R* delta),
    beta = ln e / sqrt(ln^2 e + pi^2)                               (LIGGGHTS gran model hertz)
    F_t = -mu max(F_n, 0) v_t / sqrt(|v_t|^2 + v_reg^2)            (no history: our choice)
    1/Y* = 2 (1 - nu^2)/Y,  R* = R_i R_j/(R_i + R_j),  m* = m_i m_j/(m_i + m_j); wall: R* = R_i, m* = m_i

The eq.-29 sub-steps (``predict``) move the rigid mass rho_p V when the fluid density is known and
hand the momentum change on as excess momentum (docs/design.md, "Which mass a collision moves").
Units CGS: cm, g, s, dyn, dyn/cm^2.
"""
from __future__ import annotations

import math
import numbers

import numpy as np
from numba import njit

from ..geometry import sphere_volume
from .base import ContactModel, PeriodicBox, as_state, check_step, register
from .neighbours import build_pairs, image_shifts, minimum_image, moved_beyond, verlet_skin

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


@register("hertz")
class HertzContact(ContactModel):
    """Hertz normal contact with restitution damping and regularised Coulomb friction.

    ``forces_with_velocities(X, U, R, m, W)`` is the full law; ``forces(X, R)`` is its elastic
    part only (particles at rest: no damping, no friction), for callers that know no velocities.
    As in LIGGGHTS's default (``limitForce off``) the force may turn slightly attractive just
    before separation; ``limit_force=True`` clips it (e = 0.5 then gives 0.55).
    """

    def __init__(self, box_cm, walls, young_modulus_dyn_cm2, poisson_ratio, restitution,
                 friction, v_reg_cm_s=1.0e-2, limit_force=False, fluid_density_g_cm3=0.0):
        self.geometry = PeriodicBox(box_cm, walls)
        # fluid density: the contact sub-steps then move the rigid mass rho_p V (see predict)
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

    @classmethod
    def from_parameters(cls, box_cm, walls, grid_h, params, v_reg_cm_s=1.0e-2):
        """params: ``young_modulus_dyn_cm2`` (multiplied by ``young_modulus_softening``, as cfddem
        softens LIGGGHTS's), ``poisson_ratio``, ``restitution``, ``friction`` and
        ``fluid_density_g_cm3`` (dlm/parts.py ``Contact`` gathers them from the case)."""
        softening = _positive("young_modulus_softening", params["young_modulus_softening"], "-")
        return cls(box_cm, walls, params["young_modulus_dyn_cm2"] * softening,
                   params["poisson_ratio"], params["restitution"], params["friction"],
                   v_reg_cm_s=v_reg_cm_s, fluid_density_g_cm3=params["fluid_density_g_cm3"])

    # -- forces --------------------------------------------------------------------------------
    def forces_with_velocities(self, X, U, R, m, W=None):
        """X (N, 3) cm, U (N, 3) cm/s, R (N,) cm, m (N,) g (the mass the integrator divides the
        force by), W (N, 3) 1/s angular velocities (None: zero) -> (F [dyn], T [dyn cm]), (N, 3)."""
        X, R = as_state(X, R)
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

    def elastic_forces(self, X, R):
        n = len(R)
        zero = np.zeros((n, 3))
        return self._evaluate(X, zero, zero, R, np.ones(n))[0]

    def min_gap(self, X, R):
        X, R = as_state(X, R)
        return self.geometry.min_gap(X, R, float(R.max()) if len(R) else 0.0)

    # -- time scales ---------------------------------------------------------------------------
    def contact_time(self, r_eff, m_eff, v_impact):
        """Elastic Hertz contact duration (Johnson 1985) for effective radius [cm], effective mass
        [g] and normal impact speed [cm/s]."""
        return JOHNSON_TC * (m_eff ** 2 / (r_eff * self.yeff ** 2 * v_impact)) ** 0.2

    def max_substep(self, R, m, v_max, g=981.0):
        """Largest safe explicit sub-step [s] for radii R, masses m and a largest approach speed
        v_max [cm/s]: min(t_c/50 of the lightest pair, friction-dashpot limit 2 v_reg/(mu g)).
        m are the masses ``predict`` receives (excess masses); with a fluid density set, the
        contact time is that of the rigid masses m + rho_f V the sub-steps move."""
        r = float(np.min(R))
        R = np.asarray(R, dtype=np.float64)
        mm = float(np.min(np.asarray(m, dtype=np.float64) + self.fluid_density * sphere_volume(R)))
        tc = self.contact_time(0.5 * r, 0.5 * mm, max(float(v_max), 1e-12))
        tau = tc / SUBSTEPS_PER_CONTACT
        if self.friction > 0 and g > 0:
            tau = min(tau, 2.0 * self.v_reg / (self.friction * g))
        return tau



    # -- sub-steps -----------------------------------------------------------------------------
    def substeps_needed(self, dt, K, R, m_excess, U, g):
        """At least K, and enough that a sub-step resolves the contact (``max_substep``).

        Approach speed bound: two spheres head on, each at the largest velocity component,
        2 max|U_i,a|, plus 1 cm/s so that spheres at rest get a finite contact time (about what
        gravity adds in one step, 981 cm/s^2 x 1e-3 s).  t_c ~ v^(-1/5), so neither the floor nor
        the component-for-norm bound (t_c off by at most 3^(1/10) = 1.12) is critical next to the
        50 sub-steps per contact (docs/design.md, "Matched contact")."""
        v_max = 2.0 * float(np.max(np.abs(U))) + 1.0
        tau = self.max_substep(R, m_excess, v_max, float(np.linalg.norm(g)))
        return max(K, int(math.ceil(dt / tau)))

    def predict(self, X, U, W, R, g, m_excess, dt, K, free):
        """Thesis eq. 29 with the Hertz law: K Heun sub-steps (tau = dt/K) of

            m dU/dt = m g + F(X, U, W),   I dW/dt = T(X, U, W),   dX/dt = U,   I = (2/5) m R^2,

        with m = m_excess (fluid density 0) or the rigid mass m_p = m_excess + rho_f V and g scaled
        by m_excess/m_p:  U* = U + (g + F/m) tau, W* = W + T/I tau, X* = X + (U + U*)/2 tau, then
        U' = U + (g + (F + F*)/2/m) tau, W' = W + (T + T*)/2/I tau, X <- X + (U + U')/2 tau, where
        F*, T* are evaluated at (X*, U*, W*); with m_p the returned U, W are U + (m_p/m_excess)(U' - U)
        (the excess momentum the constraint needs).  Non-free particles keep X, U, W (they still
        push the free ones).  tau must resolve the contact (``substeps_needed``).  Returns (U, X, W).

        The loop runs compiled (``predict_hertz_kernel``) with a Verlet pair list; the forces are
        those of ``forces_with_velocities`` (to round-off: summation order)."""
        X, U, R, m, free, K = check_step(X, U, R, m_excess, dt, K, free)
        W = np.ascontiguousarray(W, dtype=np.float64)
        if W.shape != X.shape:
            raise ValueError(f"HertzContact.predict: W must be (N, 3), got {W.shape}")
        g = np.asarray(g, dtype=np.float64).reshape(3)
        n = len(R)
        if n == 0:
            return U.copy(), X.copy(), W.copy()
        tau = dt / K
        m_rigid = m + self.fluid_density * sphere_volume(R)
        rigid = self.fluid_density > 0.0
        gscale = np.where(rigid & free, m / np.where(free, m_rigid, 1.0), 1.0)
        gf = np.ascontiguousarray(np.where(free[:, None], g[None, :] * gscale[:, None], 0.0))
        m_excess = m
        m = m_rigid if rigid else m
        m_safe = np.where(m > 0, m, 1.0)                 # non-free particles may have m <= 0
        inv_m = np.where(free, 1.0 / m_safe, 0.0)
        inv_i = np.where(free, 1.0 / (0.4 * m_safe * R ** 2), 0.0)
        move = 0.5 * tau * free
        rmax = float(R.max())
        # speed bound: |U| <= sqrt(3) max component, plus what gravity adds in dt
        vmax = float(np.max(np.abs(U))) * math.sqrt(3.0) + float(np.linalg.norm(g)) * dt
        skin = verlet_skin(rmax, vmax, dt)
        geo = self.geometry
        ncell_list = geo.cell_counts(2.0 * rmax + skin, n)
        X = np.ascontiguousarray(X, dtype=np.float64)
        U = np.ascontiguousarray(U, dtype=np.float64)
        R = np.ascontiguousarray(R, dtype=np.float64)
        X_out, U_out, W_out = np.empty_like(X), np.empty_like(X), np.empty_like(X)
        predict_hertz_kernel(X, U, W, R, m_safe, gf, inv_m, inv_i, move, tau, K, geo.box,
                             geo.periodic, self._contact_layout(R), ncell_list, skin, self.yeff,
                             self.damping, self.friction, self.v_reg, self.limit_force,
                             X_out, U_out, W_out)
        if rigid:      # momentum change of the rigid mass, handed on as excess momentum
            amp = np.where(free, m_rigid / np.where(free, m_excess, 1.0), 0.0)[:, None]
            U_out = U + amp * (U_out - U)
            W_out = W + amp * (W_out - W)
        return U_out, X_out, W_out


# ----------------------------------------------------------------------------------------------
# kernels
# ----------------------------------------------------------------------------------------------
@njit(cache=True)
def hertz_kernel(X, U, W, R, m, box, periodic, ncell, yeff, damping, mu, v_reg, limit_force, F, T):
    """Fill F, T (N, 3) with the contact forces and torques; return the smallest surface gap of
    the pairs in contact (inf if none).  ``damping`` is the factor c of the normal dashpot
    gamma_n = c sqrt(S_n m*) (LIGGGHTS: c = -2 sqrt(5/6) beta, see damping_factor).  ncell: cells
    at least 2 max R wide."""
    n = X.shape[0]
    F[:, :] = 0.0
    T[:, :] = 0.0
    if n == 0:
        return np.inf
    rmax = 0.0
    for i in range(n):
        rmax = max(rmax, R[i])
    pairs = build_pairs(X, R, box, periodic, ncell, 0.0)        # the overlapping pairs
    shifts = image_shifts(box, periodic, ncell, 2.0 * rmax)
    return _pair_forces(X, U, W, R, m, box, periodic, shifts, pairs, yeff, damping, mu, v_reg,
                        limit_force, F, T, np.zeros(3))


@njit(cache=True)
def _walls(X, U, W, R, m, box, periodic, yeff, damping, mu, v_reg, limit_force, F, T, nrm):
    """Add the particle-wall contacts: a plane of the same material, R* = R_i, m* = m_i (as
    LIGGGHTS's wall/gran); nrm is a (3,) work array."""
    n = X.shape[0]
    for i in range(n):
        for a in range(3):
            if periodic[a]:
                continue
            for side in range(2):
                dist = X[i, a] if side == 0 else box[a] - X[i, a]
                delta = R[i] - dist
                if delta <= 0.0:
                    continue
                nrm[:] = 0.0
                nrm[a] = 1.0 if side == 0 else -1.0          # from the wall into the particle
                # contact point X_i - R_i n moves at U_i - R_i (W_i x n); the wall is at rest
                vx = U[i, 0] - R[i] * (W[i, 1] * nrm[2] - W[i, 2] * nrm[1])
                vy = U[i, 1] - R[i] * (W[i, 2] * nrm[0] - W[i, 0] * nrm[2])
                vz = U[i, 2] - R[i] * (W[i, 0] * nrm[1] - W[i, 1] * nrm[0])
                _contact(i, -1, nrm[0], nrm[1], nrm[2], delta, R[i], m[i], R[i], 0.0,
                         vx, vy, vz, yeff, damping, mu, v_reg, limit_force, F, T)


@njit(cache=True)
def _pair(i, j, X, U, W, R, m, box, periodic, shifts, yeff, damping, mu, v_reg, limit_force, F, T,
          best_gap):
    """Contacts of the pair (i, j) over its images; returns the updated smallest gap."""
    b0, b1, b2 = minimum_image(X, i, j, box, periodic)
    rsum = R[i] + R[j]
    for k in range(shifts.shape[0]):
        dx, dy, dz = b0 + shifts[k, 0], b1 + shifts[k, 1], b2 + shifts[k, 2]
        dist = math.sqrt(dx * dx + dy * dy + dz * dz)
        best_gap = min(best_gap, dist - rsum)
        if dist >= rsum or dist == 0.0:
            continue
        nx, ny, nz = dx / dist, dy / dist, dz / dist          # from j to i
        # contact-point velocities: i at X_i - R_i n, j at X_j + R_j n
        vx = (U[i, 0] - U[j, 0]) - (R[i] * (W[i, 1] * nz - W[i, 2] * ny)
                                    + R[j] * (W[j, 1] * nz - W[j, 2] * ny))
        vy = (U[i, 1] - U[j, 1]) - (R[i] * (W[i, 2] * nx - W[i, 0] * nz)
                                    + R[j] * (W[j, 2] * nx - W[j, 0] * nz))
        vz = (U[i, 2] - U[j, 2]) - (R[i] * (W[i, 0] * ny - W[i, 1] * nx)
                                    + R[j] * (W[j, 0] * ny - W[j, 1] * nx))
        reff = R[i] * R[j] / rsum
        meff = m[i] * m[j] / (m[i] + m[j])
        _contact(i, j, nx, ny, nz, rsum - dist, reff, meff, R[i], R[j],
                 vx, vy, vz, yeff, damping, mu, v_reg, limit_force, F, T)
    return best_gap


@njit(cache=True)
def _contact(i, j, nx, ny, nz, delta, reff, meff, ri, rj, vx, vy, vz, yeff, damping, mu, v_reg,
             limit_force, F, T):
    """Add one contact: n from j (or the wall, j = -1) to i, overlap delta > 0, relative
    contact-point velocity v = v_i - v_j.

    Normal (Hertz, Johnson 1985 eq. 4.22; damping as LIGGGHTS gran model hertz):
        S_n = 2 Y* sqrt(R* delta),  k_n = (2/3) S_n,  F_n = k_n delta - gamma_n v_n,
        gamma_n = c sqrt(S_n m*),   v_n = v . n (< 0 approaching)
    Tangential (regularised Coulomb, no history): F_t = -mu max(F_n, 0) v_t / sqrt(|v_t|^2 + v_reg^2).
    """
    sq = math.sqrt(reff * delta)
    sn = 2.0 * yeff * sq
    vn = vx * nx + vy * ny + vz * nz
    fn = (2.0 / 3.0) * sn * delta - damping * math.sqrt(sn * meff) * vn
    if limit_force and fn < 0.0:
        fn = 0.0
    tx, ty, tz = vx - vn * nx, vy - vn * ny, vz - vn * nz
    ft = 0.0
    if mu > 0.0 and fn > 0.0:
        ft = -mu * fn / math.sqrt(tx * tx + ty * ty + tz * tz + v_reg * v_reg)
    fx, fy, fz = fn * nx + ft * tx, fn * ny + ft * ty, fn * nz + ft * tz
    # torque of the tangential part about each centre: r_c x F_t with r_c = -R_i n (i), +R_j n (j)
    cx = ny * (ft * tz) - nz * (ft * ty)
    cy = nz * (ft * tx) - nx * (ft * tz)
    cz = nx * (ft * ty) - ny * (ft * tx)
    F[i, 0] += fx
    F[i, 1] += fy
    F[i, 2] += fz
    T[i, 0] -= ri * cx
    T[i, 1] -= ri * cy
    T[i, 2] -= ri * cz
    if j >= 0:
        F[j, 0] -= fx
        F[j, 1] -= fy
        F[j, 2] -= fz
        T[j, 0] -= rj * cx
        T[j, 1] -= rj * cy
        T[j, 2] -= rj * cz


# ----------------------------------------------------------------------------------------------
# sub-stepped predictor (HertzContact.predict) in one compiled loop, with a pair list
# ----------------------------------------------------------------------------------------------


@njit(cache=True)
def _pair_forces(X, U, W, R, m, box, periodic, shifts, pairs, yeff, damping, mu, v_reg,
                 limit_force, F, T, nrm):
    """Contact forces and torques over a pair list (each pair once) plus the walls; returns the
    smallest surface gap of the listed pairs."""
    F[:, :] = 0.0
    T[:, :] = 0.0
    gap = np.inf
    for p in range(pairs.shape[0]):
        gap = _pair(pairs[p, 0], pairs[p, 1], X, U, W, R, m, box, periodic, shifts, yeff, damping,
                    mu, v_reg, limit_force, F, T, gap)
    _walls(X, U, W, R, m, box, periodic, yeff, damping, mu, v_reg, limit_force, F, T, nrm)
    return gap


@njit(cache=True)
def predict_hertz_kernel(X, U, W, R, m, gf, inv_m, inv_i, move, tau, K, box, periodic, ncell,
                         ncell_list, skin, yeff, damping, mu, v_reg, limit_force,
                         X_out, U_out, W_out):
    """The K Heun sub-steps of ``HertzContact.predict`` (same arithmetic, its docstring
    gives the scheme); gf, inv_m, inv_i, move (= tau/2) are zero for non-free particles.

    Pairs come from a Verlet list (``build_pairs``, skin > 0) rebuilt before a force evaluation
    whenever some particle has moved more than skin/2 since the last build: a pair left out had
    a centre distance >= R_i + R_j + skin, and both its particles together moved at most skin, so it
    cannot touch.  ncell is the contact layout (cutoff 2 max R, gives the images as hertz_kernel),
    ncell_list the list layout (cutoff 2 max R + skin).  Returns the number of list builds."""
    n = X.shape[0]
    rmax = 0.0
    for i in range(n):
        rmax = max(rmax, R[i])
    shifts = image_shifts(box, periodic, ncell, 2.0 * rmax)     # contact images
    F = np.empty((n, 3))
    T = np.empty((n, 3))
    Fs = np.empty((n, 3))
    Ts = np.empty((n, 3))
    A = np.empty((n, 3))
    AL = np.empty((n, 3))
    Xs = np.empty((n, 3))
    Us = np.empty((n, 3))
    Ws = np.empty((n, 3))
    nrm = np.zeros(3)
    for i in range(n):
        for a in range(3):
            X_out[i, a] = X[i, a]
            U_out[i, a] = U[i, a]
            W_out[i, a] = W[i, a]
    Xref = X_out.copy()
    pairs = build_pairs(Xref, R, box, periodic, ncell_list, skin)
    builds = 1
    half2 = 0.25 * skin * skin
    _pair_forces(X_out, U_out, W_out, R, m, box, periodic, shifts, pairs, yeff, damping, mu, v_reg,
                 limit_force, F, T, nrm)
    for k in range(K):
        # predictor (X*, U*, W*) from the forces at (X, U, W)
        for i in range(n):
            for a in range(3):
                A[i, a] = F[i, a] * inv_m[i]
                AL[i, a] = T[i, a] * inv_i[i]
                Us[i, a] = U_out[i, a] + (gf[i, a] + A[i, a]) * tau
                Ws[i, a] = W_out[i, a] + AL[i, a] * tau
                Xs[i, a] = X_out[i, a] + (U_out[i, a] + Us[i, a]) * move[i]
        if moved_beyond(Xs, Xref, half2):
            Xref[:, :] = Xs
            pairs = build_pairs(Xref, R, box, periodic, ncell_list, skin)
            builds += 1
        _pair_forces(Xs, Us, Ws, R, m, box, periodic, shifts, pairs, yeff, damping, mu, v_reg,
                     limit_force, Fs, Ts, nrm)
        # corrector: average of the forces at (X, U, W) and (X*, U*, W*)
        for i in range(n):
            for a in range(3):
                u_new = U_out[i, a] + (gf[i, a] + 0.5 * (A[i, a] + Fs[i, a] * inv_m[i])) * tau
                W_out[i, a] = W_out[i, a] + 0.5 * (AL[i, a] + Ts[i, a] * inv_i[i]) * tau
                X_out[i, a] = X_out[i, a] + (U_out[i, a] + u_new) * move[i]
                U_out[i, a] = u_new
        if k < K - 1:
            if moved_beyond(X_out, Xref, half2):
                Xref[:, :] = X_out
                pairs = build_pairs(Xref, R, box, periodic, ncell_list, skin)
                builds += 1
            _pair_forces(X_out, U_out, W_out, R, m, box, periodic, shifts, pairs, yeff, damping, mu,
                         v_reg, limit_force, F, T, nrm)
    return builds
