"""The contact-model interface, its registry, the periodic box and the checks of a particle state.

A contact model gives the force on every sphere from the others and the walls and integrates the
particles' collision sub-steps of one fluid step (thesis eq. 29).  Every model has the same calls:

    model.substeps_needed(dt, K, R, m_excess, U, g) -> K'   sub-steps for this step (>= K)
    model.predict(X, U, W, R, g, m_excess, dt, K, free) -> (U_half, X_half, W_half)
    model.forces(X, R) -> F;   model.min_gap(X, R) -> smallest surface gap

Models register under the case's name (``dlm.collision.model``) with ``@register("name")`` and are
built by ``make_contact_model``.  Units CGS: X (N, 3) unwrapped centres [cm], R (N,) radii [cm],
U (N, 3) [cm/s], W (N, 3) [1/s], m_excess (N,) = (rho_p - rho_L) V [g], g (3,) [cm/s^2].
"""
from __future__ import annotations

import math

import numpy as np

from .neighbours import pair_gap_within, smallest_pair_gap

CONTACT_MODELS = {}


def register(name):
    """Class decorator: the contact model of ``dlm.collision.model: name``."""
    def add(cls):
        CONTACT_MODELS[name] = cls
        cls.name = name
        return cls
    return add


def make_contact_model(name, box_cm, walls, grid_h, params):
    """The registered model ``name`` for a box (cm) with walls (3 booleans), grid spacing h (cm)
    and its parameters (``ContactModel.from_parameters``)."""
    if name not in CONTACT_MODELS:
        raise ValueError(f"key 'dlm.collision.model' = {name!r}: expected "
                         + ", ".join(sorted(CONTACT_MODELS)))
    if not (math.isfinite(grid_h) and grid_h > 0):
        raise ValueError(f"make_contact_model: grid_h = {grid_h!r} cm: must be positive")
    return CONTACT_MODELS[name].from_parameters(box_cm, walls, grid_h, params)


# ----------------------------------------------------------------------------------------------
# state checks
# ----------------------------------------------------------------------------------------------
def as_state(X, R):
    """X (N, 3), R (N,) as float64 C-contiguous arrays; ValueError on other shapes."""
    X = np.ascontiguousarray(X, dtype=np.float64)
    R = np.ascontiguousarray(R, dtype=np.float64)
    if X.ndim != 2 or X.shape[1] != 3 or R.shape != (X.shape[0],):
        raise ValueError(f"collisions: X must be (N, 3) and R (N,) in cm, got {X.shape} and {R.shape}")
    return X, R


def check_mass(m, free):
    if np.any(free & ~(m > 0)):
        i = int(np.flatnonzero(free & ~(m > 0))[0])
        raise ValueError(f"collisions: m_excess[{i}] = {m[i]!r} g for a free particle: the thesis's "
                         f"sub-steps divide by (rho_d - rho_L) V, which must be positive")


def check_step(X, U, R, m_excess, dt, K, free, check_masses=True):
    """The arguments of a sub-stepped integration as arrays, checked; returns X, U, R, m, free, K."""
    X, R = as_state(X, R)
    U = np.asarray(U, dtype=np.float64)
    m = np.asarray(m_excess, dtype=np.float64).reshape(-1)
    free = np.asarray(free, dtype=bool).reshape(-1)
    n = len(R)
    if U.shape != (n, 3) or m.shape != (n,) or free.shape != (n,):
        raise ValueError(f"collisions: U (N, 3), m_excess (N,), free (N,) needed for N = {n}, got "
                         f"{U.shape}, {m.shape}, {free.shape}")
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"collisions: dt = {dt!r} s: must be positive")
    if int(K) != K or K < 1:
        raise ValueError(f"collisions: K = {K!r} sub-steps: must be a positive integer")
    if check_masses:
        check_mass(m, free)
    return X, U, R, m, free, int(K)


# ----------------------------------------------------------------------------------------------
# the box
# ----------------------------------------------------------------------------------------------
class PeriodicBox:
    """Box size and per-axis walls/periodicity, with the cell-list layout for a cutoff."""

    def __init__(self, box_cm, walls):
        box = np.asarray(box_cm, dtype=np.float64).reshape(-1)
        w = np.asarray(walls, dtype=bool).reshape(-1)
        if box.shape != (3,) or not np.all(np.isfinite(box)) or np.any(box <= 0):
            raise ValueError(f"collisions: box_cm = {list(box_cm)} cm: need 3 positive lengths")
        if w.shape != (3,):
            raise ValueError(f"collisions: walls = {list(walls)}: need 3 booleans")
        self.box = box
        self.walls = w
        self.periodic = ~w

    def cell_counts(self, cutoff, n):
        """Cells per axis, each at least ``cutoff`` wide; total capped near 4 N (cells only grow)."""
        nc = np.maximum(1, np.floor(self.box / cutoff)).astype(np.int64)
        cap = max(27, 4 * n)
        if nc.prod() > cap:
            shrink = (nc.prod() / cap) ** (1.0 / 3.0)
            nc = np.maximum(1, np.floor(nc / shrink)).astype(np.int64)
        return nc

    def wall_gap(self, X, R):
        """Smallest particle-wall surface gap (inf with no walls or no particles)."""
        if len(R) == 0 or not self.walls.any():
            return math.inf
        Xw = X[:, self.walls]
        gaps = np.minimum(Xw, self.box[self.walls] - Xw) - R[:, None]
        return float(gaps.min())

    def self_image_gap(self, R):
        """Gap between a sphere and its own nearest periodic image (inf with no periodic axis)."""
        if len(R) == 0 or not self.periodic.any():
            return math.inf
        return float(self.box[self.periodic].min() - 2.0 * R.max())

    def pair_gap(self, X, R, rng):
        """Exact smallest pair gap over all images: the pairs within range (cell-list search with
        cutoff 2 max(R) + rng), falling back to all pairs when none is within range."""
        if len(R) < 2:
            return math.inf
        cutoff = 2.0 * R.max() + rng
        g = pair_gap_within(X, R, self.box, self.periodic, self.cell_counts(cutoff, len(R)), rng)
        # g is the smallest gap of the pairs within range; exact unless there are none
        if g > rng:
            g = smallest_pair_gap(X, R, self.box, self.periodic, rng)
        return float(g)

    def min_gap(self, X, R, rng):
        X, R = as_state(X, R)
        return min(self.pair_gap(X, R, rng), self.wall_gap(X, R), self.self_image_gap(R))


# ----------------------------------------------------------------------------------------------
# the interface
# ----------------------------------------------------------------------------------------------
class ContactModel:
    """Force on each sphere from the others and the walls, and the collision sub-steps.

    A model implements ``elastic_forces(X, R)`` (on checked arrays: ``as_state``) and
    ``min_gap``; ``predict`` here is the plain eq.-29 loop over those forces, which a model may
    replace by a compiled one with the same arithmetic.
    """

    name = None
    geometry: PeriodicBox

    @classmethod
    def from_parameters(cls, box_cm, walls, grid_h, params):
        raise NotImplementedError

    def elastic_forces(self, X, R):
        """F (N, 3) [dyn] for spheres at rest at X; X, R as returned by ``as_state``."""
        raise NotImplementedError

    def forces(self, X, R):
        """X (N, 3) unwrapped centres [cm], R (N,) radii [cm] -> F (N, 3) [dyn]."""
        X, R = as_state(X, R)
        return self.elastic_forces(X, R)

    def min_gap(self, X, R):
        """Smallest surface gap among particle pairs (periodic images included) and
        particle-wall [cm]; inf if there is none."""
        raise NotImplementedError

    def substeps_needed(self, dt, K, R, m_excess, U, g):
        """Sub-steps for a fluid step dt: the case's K (``dlm.collision.substeps``)."""
        return K

    def predict(self, X, U, W, R, g, m_excess, dt, K, free):
        """Thesis eq. 29: K Heun-like sub-steps of  m_excess dU/dt = m_excess g + F'(X),  dX/dt = U.

        For k = 1..K, with tau = dt/K:
            U*  = U + (g + F'(X)/m) tau
            X*  = X + (U + U*)/2 tau
            U'  = U + (g + (F'(X) + F'(X*))/2 / m) tau
            X  <- X + (U + U')/2 tau,  U <- U'
        The thesis writes F'(X^{*n,k-1}) in the U' update; X^{*n,k-1} is the previous sub-step's
        predictor, which makes no sense for a trapezoidal corrector, so we read it as F' at the
        current predicted position X* = X^{*n,k}.
        Non-free particles keep U and X (they still push the free ones); W is unchanged.
        Returns (U_half, X_half, W).
        """
        X, U, R, m, free, K = check_step(X, U, R, m_excess, dt, K, free)
        g = np.ascontiguousarray(g, dtype=np.float64).reshape(3)
        tau = dt / K
        gf = np.where(free[:, None], g[None, :], 0.0)       # gravity on free particles only
        inv_m = np.where(free, 1.0 / np.where(free, m, 1.0), 0.0)[:, None]   # 0: not free
        move = 0.5 * tau * free[:, None]          # non-free particles keep X (and U: gf, a are 0)
        force = self.elastic_forces
        X = X.copy()
        U = U.copy()
        a = force(X, R) * inv_m
        for k in range(K):
            U_star = U + (gf + a) * tau
            X_star = X + (U + U_star) * move
            a_star = force(X_star, R) * inv_m
            U_new = U + (gf + 0.5 * (a + a_star)) * tau
            X = X + (U + U_new) * move
            U = U_new
            if k < K - 1:
                a = force(X, R) * inv_m
        return U, X, W

    def thesis_positions(self, X, U_n, U_np1, R, m_excess, dt, K, free):
        """Thesis eq. 31: positions at n+1 from the mean velocity plus the repulsion sub-steps.

        The thesis's eq. 31 is garbled (X^{n,k} = X^{*n,k-1} + ...).  Our reading, with tau = dt/K,
        starting from X = X^n:
            X* = X + (U^n + U^{n+1})/2 tau
            X <- X* + (F'(X) + F'(X*))/2 / m_excess * dt^2/(2K)
        i.e. the thesis's factor dt^2/(2K) as printed (not (dt/K)^2/2).  U^{n+1} already contains
        the collision impulse of the predictor, so this term adds the collision displacement a
        second time (docs/design.md, "Position update").  Non-free particles keep X.  Returns X^{n+1}.
        """
        X, U_n, R, m, free, K = check_step(X, U_n, R, m_excess, dt, K, free)
        U_np1 = np.asarray(U_np1, dtype=np.float64)
        if U_np1.shape != U_n.shape:
            raise ValueError(f"collisions: U_np1 shape {U_np1.shape} != U_n shape {U_n.shape}")
        tau = dt / K
        corr = dt * dt / (2 * K)
        step = np.where(free[:, None], 0.5 * (U_n + U_np1) * tau, 0.0)
        inv_m = np.where(free, 1.0 / np.where(free, m, 1.0), 0.0)[:, None]   # 0: not free
        force = self.elastic_forces
        X = X.copy()
        a = force(X, R) * inv_m
        for k in range(K):
            X_star = X + step
            a_star = force(X_star, R) * inv_m
            X = X_star + 0.5 * (a + a_star) * corr
            if k < K - 1:
                a = force(X, R) * inv_m
        return X


@register("none")
class NoContact(ContactModel):
    """Zero forces.  With the box given, ``min_gap`` still reports the geometric gap."""

    def __init__(self, box_cm=None, walls=None):
        self.geometry = None if box_cm is None else PeriodicBox(box_cm, walls)

    @classmethod
    def from_parameters(cls, box_cm, walls, grid_h, params):
        return cls(box_cm, walls)

    def elastic_forces(self, X, R):
        return np.zeros_like(X)

    def min_gap(self, X, R):
        if self.geometry is None:
            return math.inf
        X, R = as_state(X, R)
        return self.geometry.min_gap(X, R, float(R.max()) if len(R) else 0.0)
