"""Guards of the run loop beyond dlm/callbacks.py: a run far outside the regime the method resolves,
and a stop requested from outside (SIGINT, SIGTERM, the watched parent process gone).

Regime (each stops the run with a line naming the guard, the step and the time):

* ``ParticleReynolds``: the particle Reynolds number rho_f max|U| 2R / mu above ``MAX_PARTICLE_REYNOLDS``.
  The thesis's cases run at Re_p of 1-20 (B, the fastest: slug 43 cm/s at 1 P, Re_p = 8.6); the
  centred advection at d/h = 8 is not meant for Re_p of thousands, where a run only blows up slowly.
* ``TravelPerStep``: a sphere moved more than ``MAX_TRAVEL_H`` cells in one step (the CFL limit keeps
  it below dlm.cfl = 0.4 cells; the collision sub-steps can exceed it only in a runaway).
* ``TimeStepCollapse``: the time-step limit stayed below dlm.dt_max_s / ``COLLAPSE_RATIO`` for
  ``COLLAPSE_STEPS`` steps in a row (dt_min_s itself may never be reached: dt then shrinks as the
  flow accelerates, and a run takes hours to cover milliseconds).

A stop request (``StopRequest``) is checked after every step, after the outputs and the periodic
checkpoint: the step always finishes; ``Interrupted`` then carries the exit status (128 + signal).
"""
from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading

import numpy as np

from .callbacks import Callback
from .simulation import SimulationError

MAX_PARTICLE_REYNOLDS = 1000.0
MAX_TRAVEL_H = 1.0
COLLAPSE_RATIO = 1000.0
COLLAPSE_STEPS = 100


class ParticleReynolds(Callback):
    def __init__(self, radius_cm, rho_f, limit=MAX_PARTICLE_REYNOLDS):
        self.d, self.rho, self.limit = 2 * radius_cm, rho_f, limit

    def after_step(self, sim, dt, limiter):
        if not len(sim.U):
            return
        speed = float(np.sqrt((sim.U ** 2).sum(1)).max())
        re = self.rho * speed * self.d / sim.forcing.viscosity
        if re > self.limit:
            raise SimulationError(
                f"far outside the case's regime at step {sim.step_count}, t = {sim.t:.6g} s: particle "
                f"Reynolds number {re:.3g} (|U| = {speed:.3g} cm/s) > {self.limit:g}")


class TravelPerStep(Callback):
    def __init__(self, h, limit_h=MAX_TRAVEL_H):
        self.h, self.limit = h, limit_h
        self.before = None

    def before_step(self, sim, dt):
        self.before = sim.X.copy() if len(sim.X) else None

    def after_step(self, sim, dt, limiter):
        if self.before is None or self.before.shape != sim.X.shape:
            return
        travel = float(np.sqrt(((sim.X - self.before) ** 2).sum(1)).max())
        if travel > self.limit * self.h:
            raise SimulationError(
                f"far outside the case's regime at step {sim.step_count}, t = {sim.t:.6g} s: a sphere "
                f"moved {travel:.3g} cm in one step of {dt:.3g} s (> {self.limit:g} h = {self.limit * self.h:.3g} cm)")


class TimeStepCollapse(Callback):
    def __init__(self, dt_max, ratio=COLLAPSE_RATIO, steps=COLLAPSE_STEPS):
        self.threshold, self.ratio, self.steps = dt_max / ratio, ratio, steps
        self.count = 0

    def before_step(self, sim, dt):
        self.count = self.count + 1 if dt < self.threshold else 0
        if self.count >= self.steps:
            raise SimulationError(
                f"time step collapsed at step {sim.step_count}, t = {sim.t:.6g} s: the CFL limit stayed "
                f"below dlm.dt_max_s / {self.ratio:g} = {self.threshold:.3g} s for {self.steps} steps "
                f"(dt = {dt:.3g} s, max |u| = {sim.time_step.cfl * sim.grid.h / dt:.3g} cm/s)")


def regime_guards(case, sim):
    return [ParticleReynolds(case["particles"]["radius_cm"], case["fluid"]["density_g_cm3"]),
            TravelPerStep(sim.grid.h), TimeStepCollapse(case["dlm"]["dt_max_s"])]


# ----------------------------------------------------------------------------------------------
# stop requests
# ----------------------------------------------------------------------------------------------
class Interrupted(SimulationError):
    """A stop request honoured after a completed step; ``code`` is the exit status."""

    def __init__(self, message, code):
        super().__init__(message)
        self.code = code


class StopRequest(Callback):
    """Set by a signal handler or the parent watcher; raises Interrupted after the step."""

    def __init__(self):
        self.reason = None
        self.code = None

    def request(self, reason, code):
        if self.reason is None:
            self.reason, self.code = reason, code

    def after_step(self, sim, dt, limiter):
        if self.reason is not None:
            raise Interrupted(f"{self.reason}: stopped after step {sim.step_count}, t = {sim.t:.6g} s", self.code)

    @contextlib.contextmanager
    def installed(self, watch_pid=None):
        """SIGINT/SIGTERM handlers (a second signal stops at once, exit 128 + signal) and, with
        ``watch_pid``, a thread that requests a stop when that process has gone."""
        def handler(signum, frame):
            name = signal.Signals(signum).name
            if self.reason is not None:
                sys.stderr.write(f"\ndlm: {name} again: stopping now, without a new checkpoint\n")
                sys.stderr.flush()
                os._exit(128 + signum)
            self.request(f"interrupted by {name}", 128 + signum)

        main = threading.current_thread() is threading.main_thread()      # signals: main thread only
        old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)} if main else {}
        done = threading.Event()
        if watch_pid:
            def watch():
                while not done.wait(1.0):
                    if not _alive(watch_pid):
                        self.request(f"parent process {watch_pid} exited", 128 + signal.SIGTERM)
                        return
            threading.Thread(target=watch, daemon=True).start()
        try:
            yield self
        finally:
            done.set()
            for s, h in old.items():
                signal.signal(s, h)


def _alive(pid) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"      # a zombie has exited
    except (OSError, IndexError):
        return True


def watch_pid_from_env(env=os.environ):
    """SLUGFLOW_WATCH_PID (set by the Snakemake rule to its own pid): the process whose end stops the run."""
    try:
        pid = int(env.get("SLUGFLOW_WATCH_PID", "") or 0)
    except ValueError:
        return None
    return pid if pid > 1 and pid != os.getpid() else None
