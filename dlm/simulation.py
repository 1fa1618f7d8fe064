"""Time integrator: one Marchuk-Yanenko cycle per step (thesis §4.6), on the MAC grid.

Step n -> n+1 (dt adaptive from a CFL number):
  1. advection + body force, explicit: u* = u^n - dt AB2[(u.grad)u] - dt grad(p_mean)/rho_L
     (thesis eq. 28's advection; Adams-Bashforth 2 with variable step, centred fluxes), plus the
     multipliers of the last constraint step as a body force (constraint.py, "memory"; carried
     with the particle and, for prescribed motion, extrapolated in time: docs/scheme.md) and, with
     the incremental pressure correction (dlm.time_scheme, timescheme.py), - dt grad p^n / rho_L;
     with the markers also the rigid share of the predictor's change (step 4) at the velocity
     points inside the spheres (markers.py, share_with_interior)
  2. viscous step, implicit, one fast direct Helmholtz solve per component (eq. 27's viscous
     part, alpha + beta = 1, gamma = 0): backward Euler, or Crank-Nicolson (dlm.viscous_scheme,
     timescheme.py)
  3. pressure projection, one fast direct Poisson solve: div u = 0 to round-off (eq. 27);
     p^{n+1} = p^n + rho phi / dt (incremental, the default) or rho phi / dt (thesis)
  4. particle predictor with K collision sub-steps (eq. 29): U^{n+1/2}, X^{n+1/2}; it needs no
     fluid and runs first, so that step 1 can use it
  5. (dlm.coupling_iterations > 0) implicit coupling, coupling.py: GMRES on a footprint forcing g
     whose response through the viscous step and the projection leaves nothing for step 6 to
     correct; u += P H g (off by default: docs/scheme.md, section 5)
  6. rigid-body constraint in closed form at X^{n+1/2} (eq. 30 with the L2 inner product,
     constraint.py): U^{n+1}, w^{n+1}, and u^{n+1} = U + w x r inside the particles.
     With dlm.footprint: markers, the memory of 1 and steps 5-6 are those of surface markers with
     a smoothed kernel (markers.py: the coupling finds U^{n+1}, w^{n+1}; docs/scheme.md, section 6)
  7. positions: X^{n+1} = X^n + dt (U^n + U^{n+1})/2.  The thesis's eq. 31 (option 'thesis') adds
     F' dt^2 / (2 m_e) on top, although U^{n+1} already carries the collision impulse: a sphere
     resting on a wall then has X fixed but U = -F' dt/(2 m_e) != 0 (-0.18 cm/s measured for
     rho_p = 1.1, dt = 5e-4 s), which drives a spurious steady flow through the constraint.
The thesis orders its sub-problems Stokes -> advection -> constraint; we advect first so that the
constraint acts right after the projection (docs/design.md, "Scheme and ordering": a constraint
placed before the projection gave an O(dt) splitting error of 10-48 % in the drag of a fixed sphere).
The fluid's own weight is balanced by a hydrostatic pressure and not computed; gravity acts on the
particles' excess mass in the predictor.  The mean pressure gradient acts as a body force
everywhere, inside the particles too, so each particle feels -grad(p_mean) V_h through step 5.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import time
from typing import NamedTuple

import numpy as np

from slugflow import runio
from slugflow.case import flow_axis, particle_positions

from .constraint import RigidBodyConstraint
from .coupling import ImplicitCoupling
from .markers import MarkerCoupling
from .forcing import Forcing
from .frame import SolverFrame
from .fluid import operators as ops
from .fluid.fastsolve import HelmholtzSolver, PoissonSolver
from .fluid.grid import Grid
from .geometry import indicator_field, sphere_volume
from .parts import Contact, Domain, TimeStepController
from .timescheme import make_scheme, make_viscous

SUBSTEPS = ("predictor", "advection", "viscous", "projection", "coupling", "constraint", "positions")


class Prediction(NamedTuple):
    """The particle predictor's result (sub-step 4), for the constraint and the positions."""
    rho_p: float            # particle density now (events may change it)
    m_excess: np.ndarray    # the mass the contact sub-steps divide by (particle_masses)
    U: np.ndarray           # U^{n+1/2}
    X: np.ndarray           # X^{n+1/2}
    W: np.ndarray           # W^{n+1/2}


class SimulationError(RuntimeError):
    """The run cannot go on (NaN, CFL violation, runaway overlap); the message names step and time."""


def case_digest(case) -> str:
    """Hash of the physics/numerics of a case (run-control keys excluded) for resume checks."""
    c = {k: v for k, v in case.items() if k not in ("run", "description", "notes", "name")}
    return hashlib.sha256(json.dumps(c, sort_keys=True).encode()).hexdigest()[:16]


class Simulation:
    """One run's state and its step.  It computes in ``frame``'s axes (dlm/frame.py; by default the
    case turned so that its wall axes come last): the grid, u, p, X, U, W, indicator() are in the
    solver's axes; slug_row, particle_frame, particles, fields, mean_velocity and case_grid answer
    in the case's."""

    def __init__(self, case, threads=None, frame=None):
        self.case = case
        self.frame = frame if frame is not None else SolverFrame.walls_last(case)
        case = self.frame.case(case)
        self.domain = Domain.from_case(case)
        self.grid = Grid.from_case(case)
        g = self.grid
        self.time_step = TimeStepController.from_case(case, g.h)
        self.flow_axis = flow_axis(case)
        nthreads = threads if threads is not None else case["dlm"]["threads"]
        nthreads = nthreads or os.cpu_count() or 1
        try:
            import numba
            numba.set_num_threads(min(nthreads, numba.config.NUMBA_NUM_THREADS))
            self._adv_chunks = 2 * numba.get_num_threads()      # slabs of the advection kernel
        except (ImportError, ValueError):
            self._adv_chunks = 2
        self.workers = nthreads
        self.walls = np.array(g.walls)
        self.rho_l = case["fluid"]["density_g_cm3"]
        self.forcing = Forcing(case)
        self.helmholtz = [HelmholtzSolver(g, c, self.workers) for c in range(3)]
        self.poisson = PoissonSolver(g, self.workers)
        self.scheme = make_scheme(case["dlm"]["time_scheme"])
        self.viscous = make_viscous(case["dlm"]["viscous_scheme"])
        # fluid state and work arrays
        self.u = g.zeros_velocity()
        self.p = g.zeros()
        self.N_adv = g.zeros_velocity()
        self.N_old = g.zeros_velocity()
        self.have_old = False
        self.dt_old = 0.0
        self._u_next = g.zeros_velocity()          # the advection writes here; swapped with u,
        #                                            so it holds u^n until the next advection
        self.div = g.zeros()
        # particles
        X = particle_positions(case)
        n_p = len(X)
        self.X = X.copy()
        self.R = np.full(n_p, case["particles"]["radius_cm"])
        motion = case["particles"]["motion"]
        self.free = np.full(n_p, motion == "free")
        v_set = np.array(case["particles"]["prescribed_velocity_cm_s"]) if motion == "prescribed" \
            else np.zeros(3)
        self.U_set = np.tile(v_set, (n_p, 1))
        self.U = self.U_set.copy() if motion != "free" else np.zeros((n_p, 3))
        self.W = np.zeros((n_p, 3))
        self.impulse = np.zeros((n_p, 3))
        self.contact = Contact.from_case(case, self.domain, g.h)
        iters, tol = case["dlm"]["coupling_iterations"], case["dlm"]["coupling_tolerance"]
        if case["dlm"]["footprint"] == "markers":     # one object plays both parts (markers.py)
            self.constraint = self.coupling = MarkerCoupling(
                g, self.R, case["dlm"]["marker_retraction_h"], self.helmholtz, self.poisson, iters, tol,
                axes=self.frame.order)
        else:
            self.constraint = RigidBodyConstraint(g, self.R, case["dlm"]["indicator_width_h"],
                                                  memory=case["dlm"]["multiplier_memory"],
                                                  offset_h=case["dlm"]["footprint_offset_h"],
                                                  memory_frame=case["dlm"]["multiplier_memory_frame"],
                                                  extrapolate=self._extrapolated(case),
                                                  footprint=case["dlm"]["footprint"],
                                                  confine=iters > 0)
            self.coupling = ImplicitCoupling(g, self.helmholtz, self.poisson, self.constraint, iters,
                                             tol) if iters else None
        self.t = 0.0
        self.step_count = 0
        self.timers = dict.fromkeys(SUBSTEPS, 0.0)
        self.last_max_div = 0.0
        self.fluid_umax = 0.0
        self._gap_key, self._gap = None, math.inf

    def _extrapolated(self, case):
        """Per particle: are its multipliers extrapolated in time (dlm.multiplier_memory_extrapolation)."""
        mode = case["dlm"]["multiplier_memory_extrapolation"]
        return np.full(len(self.free), mode == "all") | ((mode == "prescribed") & ~self.free)

    # ------------------------------------------------------------------------------------------
    def particle_masses(self):
        V = sphere_volume(self.R)
        rho_p = self.forcing.particle_density
        m_excess = (rho_p - self.rho_l) * V
        # collisions act through the excess mass (eq. 29); for rho_p <= rho_L (verification only)
        # fall back to the full mass so the sub-steps stay finite
        return rho_p, np.where(m_excess > 0, m_excess, rho_p * V)

    def time_step_limit(self):
        """(dt, limiter): the CFL limit on fluid and particle speeds, capped by dt_max."""
        # the projected field's max (kept from the last step) bounds the fluid; inside the particles
        # the velocity is U + w x r, bounded by |U| + |w| R
        umax = self.fluid_umax if self.step_count else ops.max_abs(self.u)
        if self.U.size:
            umax = max(umax, float(np.max(np.abs(self.U).max(1) + np.linalg.norm(self.W, axis=1) * self.R)))
        if not math.isfinite(umax):
            raise SimulationError(f"non-finite velocity at step {self.step_count}, t = {self.t:.6g} s")
        return self.time_step.limit(umax)

    def step(self, dt, measure_div=False):
        """Advance by dt: the sub-steps 1-7 of the module docstring, each timed (SUBSTEPS), the
        predictor (4) first: it needs no fluid, and sub-step 1 shares its change with the fluid
        inside the spheres (markers).  With measure_div, record max|div u| right after the
        projection."""
        tm = time.perf_counter
        t0 = tm()
        half = self._move_particles(dt) if len(self.X) else None
        t1 = tm()
        self._advect(dt, half)
        t2 = tm()
        self._viscous(dt)
        t3 = tm()
        self._project(dt, measure_div)
        t4 = tm()
        if half is not None:
            self._couple(dt, half)
            t5 = tm()
            U_new, W_new = self._constrain(dt, half)
            t6 = tm()
            self._update_positions(dt, half, U_new, W_new)
        else:
            t5 = t6 = tm()
        t7 = tm()
        for name, a, b in zip(SUBSTEPS, (t0, t1, t2, t3, t4, t5, t6), (t1, t2, t3, t4, t5, t6, t7)):
            self.timers[name] += b - a
        self.t += dt
        self.step_count += 1

    def _advect(self, dt, half=None):
        """1. advection (AB2, variable step), the mean-pressure-gradient body force, the
        multipliers of the last constraint step ("memory") and, with the markers, the predictor's
        change shared with the fluid inside the spheres."""
        g, u, f = self.grid, self.u, self.forcing
        if self.have_old:
            a_new, a_old = 1.0 + 0.5 * dt / self.dt_old, -0.5 * dt / self.dt_old
        else:
            a_new, a_old = 1.0, 0.0
        body = -f.grad_p / self.rho_l
        ops.advect_update_planes(u, self.walls, g.h, self.N_adv, self.N_old, a_new, a_old, dt,
                                 body, self._u_next, self._adv_chunks)
        self.u, self._u_next = self._u_next, self.u
        u = self.u
        self.constraint.apply_memory(u, dt, self.U, self.X + 0.5 * dt * self.U)
        if half is not None:
            self.constraint.share_with_interior(u, half.X, half.U - self.U, half.W - self.W,
                                                half.rho_p, self.rho_l, self.free)
        self.scheme.predict_pressure(u, self.p, self.walls, g.h, dt, self.rho_l)
        self.N_adv, self.N_old = self.N_old, self.N_adv
        self.have_old, self.dt_old = True, dt

    @property
    def implicit_nu(self):
        """The viscous step's implicit share of the kinematic viscosity, which a coupling's
        response goes through (timescheme.py)."""
        return self.viscous.share * self.forcing.viscosity / self.rho_l

    def _viscous(self, dt):
        """2. implicit viscous step (dlm.viscous_scheme, timescheme.py); u^n is in _u_next."""
        self.viscous.solve(self.helmholtz, self.u, self._u_next, self.forcing.viscosity / self.rho_l, dt)

    def _project(self, dt, measure_div):
        """3. projection (dlm.time_scheme, timescheme.py): L phi = div u*, u -= grad phi, p updated
        (phi left in the solver's own array)."""
        g, u = self.grid, self.u
        self.fluid_umax = self.scheme.project(u, self.p, self.div, self.poisson, self.walls, g.h,
                                              dt, self.rho_l, self.viscous.share * self.forcing.viscosity)
        if measure_div:
            ops.divergence(u, self.walls, g.h, self.div)
            self.last_max_div = float(ops.max_abs(self.div))

    def _move_particles(self, dt):
        """4. particle predictor with the contact sub-steps (eq. 29): U, X, W at n+1/2."""
        f = self.forcing
        rho_p, m_excess = self.particle_masses()
        grav = f.gravity
        K = self.contact.model.substeps_needed(dt, self.contact.substeps, self.R, m_excess, self.U,
                                               grav)
        U_half, X_half, W_half = self.contact.model.predict(self.X, self.U, self.W, self.R, grav,
                                                            m_excess, dt, K, self.free)
        # the predictor holds the other particles in place (they push the free ones from X^n);
        # their constraint acts at the time-centred X^{n+1/2} too (docs/scheme.md, section 5)
        X_half = np.where(self.free[:, None], X_half, self.X + 0.5 * dt * self.U_set)
        return Prediction(rho_p, m_excess, U_half, X_half, W_half)

    def _couple(self, dt, half):
        """5. implicit coupling (dlm.coupling_iterations; coupling.py)."""
        if self.coupling is not None:
            self.coupling.correct(self.u, self.p, half.X, half.U, half.W, half.rho_p, self.rho_l,
                                  self.free, self.U_set, dt, self.implicit_nu)

    def _constrain(self, dt, half):
        """6. rigid-body constraint at X^{n+1/2} (eq. 30): U^{n+1}, W^{n+1}, u inside the particles."""
        U_new, W_new, self.impulse = self.constraint.apply(
            self.u, half.X, half.U, half.W, half.rho_p, self.rho_l, self.free, self.U_set, dt)
        return U_new, W_new

    def _update_positions(self, dt, half, U_new, W_new):
        """7. positions X^{n+1} (trapezoid, or the thesis's eq. 31)."""
        if self.contact.position_update == "thesis":
            X_new = self.contact.model.thesis_positions(self.X, self.U, U_new, self.R, half.m_excess,
                                                        dt, self.contact.substeps, self.free)
        else:
            X_new = self.X + 0.5 * dt * (self.U + U_new)
        X_new[~self.free] = self.X[~self.free] + dt * self.U_set[~self.free]
        self.X, self.U, self.W = X_new, U_new, W_new

    # ------------------------------------------------------------------------------------------
    def fluid_flux(self):
        """Volume flux (cm^3/s) through a section normal to the flow axis."""
        a = self.flow_axis
        return float(self.u[a].sum() * self.grid.h ** 3 / self.grid.size[a])

    def min_gap(self):
        """Smallest surface gap [cm] (pairs and walls); computed once per step and position array."""
        key = (self.step_count, self.X)
        if self._gap_key is None or self._gap_key[0] != key[0] or self._gap_key[1] is not key[1]:
            self._gap = float(self.contact.model.min_gap(self.X, self.R)) if len(self.X) else math.inf
            self._gap_key = key
        return self._gap

    # -- answers in the case's axes ---------------------------------------------------------------
    def particles(self):
        """(X, U, W) in the case's axes."""
        back = self.frame.vectors_back
        return back(self.X), back(self.U), back(self.W)

    def mean_velocity(self):
        """The fluid's mean velocity (cm/s) in the case's axes."""
        return self.frame.vectors_back(self.u.reshape(3, -1).mean(axis=1))

    def slug_row(self, dt, max_div):
        com, vel, om = runio.slug_metrics(*self.particles())
        return [self.t, *com, *vel, *om, self.min_gap(), self.fluid_flux(), max_div, dt]

    def particle_frame(self):
        n = len(self.X)
        X, U, W = self.particles()                   # new arrays: the columns need no copies
        return {"t_s": np.full(n, self.t), "id": np.arange(n),
                "x_cm": X[:, 0], "y_cm": X[:, 1], "z_cm": X[:, 2],
                "vx_cm_s": U[:, 0], "vy_cm_s": U[:, 1], "vz_cm_s": U[:, 2],
                "wx_1_s": W[:, 0], "wy_1_s": W[:, 1], "wz_1_s": W[:, 2],
                "radius_cm": self.R.copy(), "density_g_cm3": np.full(n, self.forcing.particle_density)}

    @property
    def case_grid(self):
        """The grid in the case's axes."""
        return self.frame.grid_back(self.grid)

    def fields(self):
        """(grid, u, p, indicator) in the case's axes, for the field output."""
        fr = self.frame
        return self.case_grid, fr.velocity_back(self.u), fr.field_back(self.p), fr.field_back(self.indicator())

    def indicator(self):
        """The particles' indicator on the solver's grid."""
        out = self.grid.zeros()
        if len(self.X):
            indicator_field(self.X, self.constraint.Rf, self.constraint.w, self.grid.h,
                            np.array(self.grid.n, dtype=np.int64), self.walls, out)
        return out

    # ------------------------------------------------------------------------------------------
    def state(self):
        return {"u": self.u, "p": self.p, "N_old": self.N_old, "have_old": self.have_old,
                "dt_old": self.dt_old, "X": self.X, "U": self.U, "W": self.W, "t": self.t,
                "step": self.step_count, "forcing": self.forcing.state(), "fluid_umax": self.fluid_umax,
                "timers": dict(self.timers), "Lam": self.constraint.Lam, "lo": self.constraint.lo,
                "LamInc": self.constraint.Inc, "axes": list(self.frame.order)}

    def restore(self, s):
        self.u[...] = s["u"]
        self.p[...] = s["p"]
        self.N_old[...] = s["N_old"]
        self.have_old = bool(s["have_old"])
        self.dt_old = float(s["dt_old"])
        self.X, self.U, self.W = (np.array(s[k], dtype=float) for k in ("X", "U", "W"))
        self.t = float(s["t"])
        self.step_count = int(s["step"])
        # checkpoints written before the CFL bound was kept in the state: recompute it
        self.fluid_umax = float(s["fluid_umax"]) if "fluid_umax" in s else float(ops.max_abs(self.u))
        self.forcing.restore(s["forcing"])
        self.timers.update(s["timers"])
        self.constraint.set_memory(s["Lam"], s["lo"], s.get("LamInc"))
