"""Collision models and the thesis's collision sub-stepping (thesis §4.2 eqs 12-13, §4.6 eqs 29, 31).

API used by the time integrator:
  * ``CollisionModel.forces(X, R) -> F``: repulsive force F' on every particle [dyn];
    ``CollisionModel.min_gap(X, R)``: smallest surface gap particle-particle and particle-wall [cm].
  * ``ThesisRepulsion``: eqs 12-13 with a cell-list neighbour search (Numba kernel in
    ``dlm/collision_kernels.py``); ``NoCollisions``: zero forces.
  * ``make_collision_model(case, grid_h)`` from the case file's ``dlm.collision`` section.
  * ``predict`` (eq. 29) and ``update_positions`` (eq. 31): the K sub-step particle integrations.

Units CGS.  X (N, 3) unwrapped centres [cm], R (N,) radii [cm], U (N, 3) [cm/s],
m_excess (N,) = (1 - rho_L/rho_d) M = (rho_d - rho_L) V [g], g (3,) [cm/s^2].
"""
from __future__ import annotations

import math
import numbers

import numpy as np

from dlm.collision_kernels import predict_kernel, repulsion_kernel, smallest_pair_gap


# ----------------------------------------------------------------------------------------------
# geometry shared by every model
# ----------------------------------------------------------------------------------------------
def _as_state(X, R):
    X = np.ascontiguousarray(X, dtype=np.float64)
    R = np.ascontiguousarray(R, dtype=np.float64)
    if X.ndim != 2 or X.shape[1] != 3 or R.shape != (X.shape[0],):
        raise ValueError(f"collisions: X must be (N, 3) and R (N,) in cm, got {X.shape} and {R.shape}")
    return X, R


class _Box:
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
        F = np.empty_like(X)
        cutoff = 2.0 * R.max() + rng
        g = repulsion_kernel(X, R, self.box, self.periodic, self.cell_counts(cutoff, len(R)),
                             rng, 0.0, 0.0, F)
        # g is the smallest gap of the pairs within range; exact unless there are none
        if g > rng:
            g = smallest_pair_gap(X, R, self.box, self.periodic, rng)
        return float(g)

    def min_gap(self, X, R, rng):
        X, R = _as_state(X, R)
        return min(self.pair_gap(X, R, rng), self.wall_gap(X, R), self.self_image_gap(R))


# ----------------------------------------------------------------------------------------------
# models
# ----------------------------------------------------------------------------------------------
class CollisionModel:
    """Interface: repulsive/contact force on each particle from the others and the walls."""

    def forces(self, X, R):
        """X (N, 3) unwrapped centres [cm], R (N,) radii [cm] -> F (N, 3) [dyn]."""
        raise NotImplementedError

    def min_gap(self, X, R):
        """Smallest surface gap among particle pairs (periodic images included) and
        particle-wall [cm]; inf if there is none."""
        raise NotImplementedError


class ThesisRepulsion(CollisionModel):
    """Short-range repulsion of thesis §4.2.

    eq. 12  F_ij = (1/eps_p) (X_i - X_j) (R_i + R_j + rho - d_ij)^2   for d_ij < R_i + R_j + rho
    eq. 13  F_iw = (1/eps_w) (X_i - X_i') (2 R_i + rho - d_i)^2       for d_i  < 2 R_i + rho
    with X_i' the image of particle i mirrored across the wall (d_i = 2 x distance to the wall).
    The vectors X_i - X_j are not normalised (as written in the thesis); CGS, so 1/eps in dyn/cm^3.
    Along periodic axes the separation is taken over the periodic images.
    """

    def __init__(self, box_cm, walls, range_cm, eps_p, eps_w):
        self.geometry = _Box(box_cm, walls)
        for key, v in (("range_cm", range_cm), ("eps_p", eps_p), ("eps_w", eps_w)):
            ok = isinstance(v, numbers.Real) and not isinstance(v, bool)
            if not (ok and math.isfinite(v) and v > 0):
                unit = "cm" if key == "range_cm" else "cm^3/dyn"
                raise ValueError(f"ThesisRepulsion: {key} = {v!r} {unit}: must be a positive number")
        self.range_cm = float(range_cm)
        self.eps_p = float(eps_p)
        self.eps_w = float(eps_w)
        self._layout_key = None
        self._layout = None
        self.list_builds = 0

    def forces(self, X, R):
        F, _ = self.forces_and_gap(X, R)
        return F

    def forces_and_gap(self, X, R):
        """Forces, and the smallest pair gap if it is below the force range (else inf)."""
        X, R = _as_state(X, R)
        return self._forces_and_gap(X, R)

    def _cell_layouts(self, R):
        """Cell counts of the force search (cutoff 2 max R + rho) and of the pair list (cutoff
        2 max R + rho + the largest skin, 0.5 max R); they depend on max R and N only."""
        key = (float(R.max()), len(R))
        if key != self._layout_key:
            geo, rng = self.geometry, self.range_cm
            self._layout = (geo.cell_counts(2.0 * key[0] + rng, key[1]),
                            geo.cell_counts(2.5 * key[0] + rng, key[1]))
            self._layout_key = key
        return self._layout

    def _forces_and_gap(self, X, R):
        # X, R already float64 C-contiguous (_as_state)
        F = np.empty_like(X)
        if len(R) == 0:
            return F, math.inf
        geo = self.geometry
        g = repulsion_kernel(X, R, geo.box, geo.periodic, self._cell_layouts(R)[0],
                             self.range_cm, 1.0 / self.eps_p, 1.0 / self.eps_w, F)
        return F, (g if g <= self.range_cm else math.inf)

    def min_gap(self, X, R):
        return self.geometry.min_gap(X, R, self.range_cm)

    def predict_compiled(self, X, U, R, g, m, free, dt, K):
        """``predict``'s sub-step loop as one Numba kernel (same arithmetic, no Python per step),
        the pairs from a Verlet list; arguments as returned by ``_check_step`` (the mass check is
        done in the kernel: few Python calls, they are slow next to the threaded solves)."""
        ncell, ncell_list = self._cell_layouts(R)
        geo = self.geometry
        X_out, U_out = np.empty_like(X), np.empty_like(X)
        builds = predict_kernel(X, np.ascontiguousarray(U), R, g, m, free, dt, K, geo.box,
                                geo.periodic, ncell, ncell_list, self.range_cm, 1.0 / self.eps_p,
                                1.0 / self.eps_w, X_out, U_out)
        if builds < 0:
            _check_mass(m, free)                     # raises
        self.list_builds = builds                    # pair-list builds (tests)
        return U_out, X_out


class NoCollisions(CollisionModel):
    """Zero forces.  With the box given, ``min_gap`` still reports the geometric gap."""

    def __init__(self, box_cm=None, walls=None):
        self.geometry = None if box_cm is None else _Box(box_cm, walls)

    def forces(self, X, R):
        X, R = _as_state(X, R)
        return np.zeros_like(X)

    def min_gap(self, X, R):
        if self.geometry is None:
            return math.inf
        X, R = _as_state(X, R)
        return self.geometry.min_gap(X, R, float(R.max()) if len(R) else 0.0)


def make_collision_model(case, grid_h) -> CollisionModel:
    """Model from ``case['dlm']['collision']`` (see slugflow/case.py SCHEMA); force range
    rho = range_h * h (thesis: 1.5 h), box and walls from ``case['domain']``."""
    col = case["dlm"]["collision"]
    box = case["domain"]["size_cm"]
    walls = [b == "wall" for b in case["domain"]["boundaries"]]
    if not (math.isfinite(grid_h) and grid_h > 0):
        raise ValueError(f"make_collision_model: grid_h = {grid_h!r} cm: must be positive")
    if col["model"] == "none":
        return NoCollisions(box, walls)
    if col["model"] == "thesis":
        return ThesisRepulsion(box, walls, col["range_h"] * grid_h, col["eps_p"], col["eps_w"])
    if col["model"] == "hertz":
        from dlm.contact_hertz import make_hertz_model      # imports this module
        return make_hertz_model(case)
    raise ValueError(f"key 'dlm.collision.model' = {col['model']!r}: expected thesis, hertz or none")


# ----------------------------------------------------------------------------------------------
# sub-stepped particle integration (thesis §4.6 step 3)
# ----------------------------------------------------------------------------------------------
def _check_mass(m, free):
    if np.any(free & ~(m > 0)):
        i = int(np.flatnonzero(free & ~(m > 0))[0])
        raise ValueError(f"collisions: m_excess[{i}] = {m[i]!r} g for a free particle: the thesis's "
                         f"sub-steps divide by (rho_d - rho_L) V, which must be positive")


def _check_step(X, U, R, m_excess, dt, K, free, check_mass=True):
    X, R = _as_state(X, R)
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
    if check_mass:
        _check_mass(m, free)
    return X, U, R, m, free, int(K)


def _force_fn(model):
    """The model's force function; the thesis model skips re-validating X, R every sub-step."""
    if isinstance(model, ThesisRepulsion):
        return lambda X, R: model._forces_and_gap(X, R)[0]
    return model.forces


def predict(model, X, U, R, g, m_excess, dt, K, free):
    """Thesis eq. 29: K Heun-like sub-steps of  m_excess dU/dt = m_excess g + F'(X),  dX/dt = U.

    For k = 1..K, with tau = dt/K:
        U*  = U + (g + F'(X)/m) tau
        X*  = X + (U + U*)/2 tau
        U'  = U + (g + (F'(X) + F'(X*))/2 / m) tau
        X  <- X + (U + U')/2 tau,  U <- U'
    The thesis writes F'(X^{*n,k-1}) in the U' update; X^{*n,k-1} is the previous sub-step's
    predictor, which makes no sense for a trapezoidal corrector, so we read it as F' at the
    current predicted position X* = X^{*n,k}.
    Non-free particles keep U and X (they still push the free ones).  Returns (U_half, X_half).
    """
    compiled = isinstance(model, ThesisRepulsion)     # its kernel checks the masses
    X, U, R, m, free, K = _check_step(X, U, R, m_excess, dt, K, free, check_mass=not compiled)
    g = np.ascontiguousarray(g, dtype=np.float64).reshape(3)
    if compiled and len(R):
        return model.predict_compiled(X, U, R, g, m, free, dt, K)
    tau = dt / K
    gf = np.where(free[:, None], g[None, :], 0.0)       # gravity on free particles only
    inv_m = np.where(free, 1.0 / np.where(free, m, 1.0), 0.0)[:, None]   # 0: not free
    move = 0.5 * tau * free[:, None]          # non-free particles keep X (and U: gf, a are 0)
    force = _force_fn(model)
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
    return U, X


def update_positions(model, X, U_n, U_np1, R, m_excess, dt, K, free):
    """Thesis eq. 31: positions at n+1 from the mean velocity plus the repulsion sub-steps.

    The thesis's eq. 31 is garbled (X^{n,k} = X^{*n,k-1} + ...).  Our reading, with tau = dt/K,
    starting from X = X^n:
        X* = X + (U^n + U^{n+1})/2 tau
        X <- X* + (F'(X) + F'(X*))/2 / m_excess * dt^2/(2K)
    i.e. the thesis's factor dt^2/(2K) as printed (not (dt/K)^2/2).  Note that U^{n+1} already
    contains the collision impulse of the predictor, so this term adds the collision displacement
    a second time: it is an extra push apart (and, without fluid, a numerical damping), and it
    shifts a particle resting on a wall by O(dt) (see tests/test_collisions.py).
    Non-free particles keep X.  Returns X^{n+1}.
    """
    X, U_n, R, m, free, K = _check_step(X, U_n, R, m_excess, dt, K, free)
    U_np1 = np.asarray(U_np1, dtype=np.float64)
    if U_np1.shape != U_n.shape:
        raise ValueError(f"collisions: U_np1 shape {U_np1.shape} != U_n shape {U_n.shape}")
    tau = dt / K
    corr = dt * dt / (2 * K)
    step = np.where(free[:, None], 0.5 * (U_n + U_np1) * tau, 0.0)
    inv_m = np.where(free, 1.0 / np.where(free, m, 1.0), 0.0)[:, None]   # 0: not free
    force = _force_fn(model)
    X = X.copy()
    a = force(X, R) * inv_m
    for k in range(K):
        X_star = X + step
        a_star = force(X_star, R) * inv_m
        X = X_star + 0.5 * (a + a_star) * corr
        if k < K - 1:
            a = force(X, R) * inv_m
    return X
