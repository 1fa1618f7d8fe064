"""Callbacks of the run loop: guards that stop a run which cannot go on, and the run statistics.

The loop (``dlm/runner.py``) calls, for every callback whose cadence is due, ``before_step(sim, dt)``
with the step the time-step limit proposes (before clipping to an output time) and ``after_step(sim,
dt, limiter)`` with the step taken, in the order of its list.  A guard raises ``SimulationError``
with a message naming the step and the time; ``every`` is the cadence in steps (the step count
before the step for ``before_step``, after it for ``after_step``).
"""
from __future__ import annotations

import math

import numpy as np

from .simulation import SimulationError


class Callback:
    """Base: no-op hooks, called every ``every`` steps."""

    every = 1

    def due(self, step_count):
        return step_count % self.every == 0

    def before_step(self, sim, dt):
        pass

    def after_step(self, sim, dt, limiter):
        pass


# ----------------------------------------------------------------------------------------------
# guards
# ----------------------------------------------------------------------------------------------
class MinimumTimeStep(Callback):
    """The CFL limit fell below dlm.dt_min_s: the flow has run away (or the case asks too much)."""

    def __init__(self, dt_min):
        self.dt_min = dt_min

    def before_step(self, sim, dt):
        if dt < self.dt_min:
            raise SimulationError(
                f"CFL violation at step {sim.step_count}, t = {sim.t:.6g} s: dt = {dt:.3g} s "
                f"< dlm.dt_min_s = {self.dt_min} s")


class FiniteValues(Callback):
    """NaN/inf in the divergence or the particle velocities."""

    def after_step(self, sim, dt, limiter):
        if not math.isfinite(sim.last_max_div) or not np.all(np.isfinite(sim.U)):
            raise SimulationError(f"non-finite values at step {sim.step_count}, t = {sim.t:.6g} s")


class OverlapRunaway(Callback):
    """Two spheres (or a sphere and a wall) overlapping by more than ``limit_cm``.

    The thesis's soft repulsion lets fast spheres overlap a little (it can absorb a relative speed
    of ~13 cm/s between two R = 0.1 cm spheres); such overlaps are counted (``RunStatistics``), an
    overlap of half the smallest radius is a runaway.
    """

    def __init__(self, limit_cm):
        self.limit = limit_cm

    @classmethod
    def half_smallest_radius(cls, R):
        return cls(0.5 * float(R.min()) if len(R) else math.inf)

    def after_step(self, sim, dt, limiter):
        gap = sim.min_gap()
        if gap < -self.limit:
            raise SimulationError(
                f"runaway overlap at step {sim.step_count}, t = {sim.t:.6g} s: smallest gap "
                f"{gap:.3g} cm < -{self.limit:.3g} cm (half the smallest radius)")


# ----------------------------------------------------------------------------------------------
# statistics
# ----------------------------------------------------------------------------------------------
class TimeStepStatistics(Callback):
    """dt min/max/sum and the count of steps per limiter ('cfl', 'dt_max', 'clipped'), in
    ``values`` (the dict the checkpoint keeps)."""

    def __init__(self, values):
        self.values = values

    def after_step(self, sim, dt, limiter):
        st = self.values
        st["min"], st["max"], st["sum"] = min(st["min"], dt), max(st["max"], dt), st["sum"] + dt
        st[limiter] += 1


class OverlapStatistics(Callback):
    """Steps with overlapping spheres and the deepest overlap, in ``values``."""

    def __init__(self, values):
        self.values = values

    def after_step(self, sim, dt, limiter):
        gap = sim.min_gap()
        if gap < 0.0:
            self.values["overlap_steps"] += 1
            self.values["deepest_overlap_cm"] = max(self.values["deepest_overlap_cm"], -gap)


def new_statistics():
    """The statistics dict of a run (saved in checkpoints, summarised in run.json)."""
    return {"min": math.inf, "max": 0.0, "sum": 0.0, "cfl": 0, "dt_max": 0, "clipped": 0,
            "overlap_steps": 0, "deepest_overlap_cm": 0.0}


class Every(Callback):
    """``func(sim, dt, limiter)`` after every ``every``-th step (outputs, checkpoints)."""

    def __init__(self, func, every=1):
        self.func = func
        self.every = every

    def after_step(self, sim, dt, limiter):
        self.func(sim, dt, limiter)
