"""Run orchestration: the time loop, with its guards and statistics as callbacks
(dlm/callbacks.py), outputs at fixed times, events, checkpoints and resume.

Steps are clipped so that output times, field-output times and event times are hit exactly; the
run is then a deterministic function of the case, and ``resume`` from a checkpoint reproduces an
uninterrupted run bit for bit (same thread count assumed).
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from slugflow import runio
from slugflow.case import positions_digest

from .callbacks import (Every, FiniteValues, MinimumTimeStep, OverlapRunaway, OverlapStatistics,
                        TimeStepStatistics, new_statistics)
from .io import vtk
from .guards import regime_guards
from .io.checkpoint import save_checkpoint
from .io.progress import ProgressReporter
from .resume import CheckpointError, read_checkpoint
from .simulation import SUBSTEPS, Simulation, SimulationError, case_digest

TIME_TOL = 1e-12          # s; two times closer than this are the same


class OutputSchedule:
    """Output, field-output and end times, and the clipping of steps so that they are hit exactly.

    ``n_out``/``n_field``: rows/snapshots written so far; the next are due at n_out * interval.
    """

    def __init__(self, run):
        self.d_out = run["output_interval_s"]
        self.d_field = run["field_output_interval_s"]
        self.t_end = run["end_time_s"]
        self.n_out = 0
        self.n_field = 0

    def clip(self, t, dt, limiter, t_event):
        """(dt, limiter) ending at the next stop time (output, field output, event, end) when it
        is within reach, or halving the distance to it to avoid a sliver step after the next."""
        stop = min(self.n_out * self.d_out, self.n_field * self.d_field, t_event, self.t_end)
        if t + dt >= stop - TIME_TOL:
            return stop - t, "clipped"
        if t + 1.5 * dt > stop:
            return 0.5 * (stop - t), "clipped"
        return dt, limiter

    def output_due(self, t):
        return abs(t - self.n_out * self.d_out) <= TIME_TOL

    def field_output_due(self, t):
        return abs(t - self.n_field * self.d_field) <= TIME_TOL


class Runner:
    def __init__(self, case, out_dir, threads=None, progress=True, stream=None, extra_callbacks=()):
        self.case = case
        self.out = Path(out_dir)
        self.sim = Simulation(case, threads=threads)
        self.progress = progress
        self.stream = stream if stream is not None else sys.stderr
        self.rows = []
        self.frames = []
        self.schedule = OutputSchedule(case["run"])
        self.wall_before = 0.0   # wall time of earlier (resumed) segments
        self.dt_stats = new_statistics()
        self.ckpt_path = self.out / "checkpoint.npz"
        # called in this order (dlm/callbacks.py); the guards raise SimulationError
        self.callbacks = [
            MinimumTimeStep(self.sim.time_step.dt_min),
            TimeStepStatistics(self.dt_stats),
            FiniteValues(),
            OverlapStatistics(self.dt_stats),
            OverlapRunaway.half_smallest_radius(self.sim.R),
            *regime_guards(case, self.sim),
            Every(self._write_due_outputs),
            Every(self._checkpoint, every=case["dlm"]["checkpoint_every_steps"]),
            *extra_callbacks,                 # e.g. a stop request (dlm/guards.py): after the outputs
        ]
        self._resume_state = None
        self.checkpoint_step = None      # step of the last checkpoint written or read

    # ------------------------------------------------------------------------------------------
    def _save_checkpoint(self):
        self.checkpoint_step = self.sim.step_count
        save_checkpoint(self.ckpt_path, {
            "digest": case_digest(self.case), "sim": self.sim.state(),
            "rows": np.array(self.rows), "frames": self.frames, "n_out": self.schedule.n_out,
            "n_field": self.schedule.n_field,
            "wall": self.wall_before + (time.perf_counter() - self.t_wall0),
            "dt_stats": dict(self.dt_stats),
            "run": {k: self.case["run"][k] for k in ("output_interval_s", "field_output_interval_s")}})

    def prepare_resume(self):
        """Read and check the checkpoint (dlm/resume.py: CheckpointError, nothing written)."""
        if not self.ckpt_path.exists():
            raise CheckpointError(f"--resume: no checkpoint in {self.out}")
        self._resume_state = read_checkpoint(self.ckpt_path, self.case, self.sim)

    def _load_checkpoint(self):
        if self._resume_state is None:
            self.prepare_resume()
        s, self._resume_state = self._resume_state, None
        self.sim.restore(s["sim"])
        self.checkpoint_step = self.sim.step_count
        self.rows = [list(r) for r in np.asarray(s["rows"]).reshape(-1, len(runio.SLUG_COLUMNS))]
        self.frames = list(s["frames"])
        self.schedule.n_out, self.schedule.n_field = int(s["n_out"]), int(s["n_field"])
        self.wall_before = float(s["wall"])
        self.dt_stats.update(s["dt_stats"])

    def _write_series(self):
        runio.write_slug_csv(self.out / "slug.csv", self.rows)
        runio.write_particles(self.out / "particles.parquet", self.frames)

    def _write_fields(self):
        sim = self.sim
        vtk_dir = self.out / "vtk"
        vtk_dir.mkdir(parents=True, exist_ok=True)
        name = f"{self.schedule.n_field:05d}"
        grid, u, p, indicator = sim.fields()
        vtk.write_fluid_vtr(vtk_dir / f"fluid_{name}.vtr", grid, u, p, indicator, sim.t)
        self.pvd_fluid.add(sim.t, f"vtk/fluid_{name}.vtr")
        if len(sim.X):
            X, U, W = sim.particles()
            vtk.write_particles_vtp(vtk_dir / f"particles_{name}.vtp", X, sim.R, U, W,
                                    np.arange(len(X)), sim.t, grid)
            self.pvd_particles.add(sim.t, f"vtk/particles_{name}.vtp")
        self.schedule.n_field += 1

    def _record(self, dt):
        self.rows.append(self.sim.slug_row(dt, self.sim.last_max_div))
        self.frames.append(self.sim.particle_frame())
        self.schedule.n_out += 1
        runio.write_slug_csv(self.out / "slug.csv", self.rows)

    def _write_due_outputs(self, sim, dt, limiter):
        if self.schedule.output_due(sim.t):
            self._record(dt)
        if self.schedule.field_output_due(sim.t):
            self._write_fields()

    def _checkpoint(self, sim, dt, limiter):
        self._write_series()
        self._save_checkpoint()

    def save_now(self):
        """The series and a checkpoint of the state after the last completed step (on a stop request)."""
        self._checkpoint(self.sim, None, None)

    def _apply_events(self, bar):
        first = self.sim.forcing.next_event
        for k, _ in enumerate(self.sim.forcing.apply_due(self.sim.t, TIME_TOL)):
            ev = self.case["events"][first + k]          # as the case file has it (the solver's is turned)
            if bar:
                self.stream.write(f"\nevent at t = {ev['time_s']} s: {ev['set']}\n")

    # ------------------------------------------------------------------------------------------
    def run(self, resume=False):
        sim, schedule = self.sim, self.schedule
        self.out.mkdir(parents=True, exist_ok=True)
        self.t_wall0 = time.perf_counter()
        if resume:
            self._load_checkpoint()
            self.pvd_fluid = vtk.PvdCollection(self.out / "fluid.pvd", resume_time=sim.t)
            self.pvd_particles = vtk.PvdCollection(self.out / "particles.pvd", resume_time=sim.t)
        else:
            self.pvd_fluid = vtk.PvdCollection(self.out / "fluid.pvd")
            self.pvd_particles = vtk.PvdCollection(self.out / "particles.pvd")
            sim.forcing.apply_due(0.0, TIME_TOL)
            self._record(0.0)
            self._write_fields()
        steps0 = sim.step_count
        bar = ProgressReporter(schedule.t_end, stream=self.stream) if self.progress else None
        try:
            while sim.t < schedule.t_end - TIME_TOL:
                self._apply_events(bar)
                dt, limiter = sim.time_step_limit()
                for cb in self.callbacks:
                    if cb.due(sim.step_count):
                        cb.before_step(sim, dt)
                dt, limiter = schedule.clip(sim.t, dt, limiter, sim.forcing.next_event_time())
                sim.step(dt, measure_div=schedule.output_due(sim.t + dt))
                for cb in self.callbacks:
                    if cb.due(sim.step_count):
                        cb.after_step(sim, dt, limiter)
                if bar:
                    bar.update(sim.step_count, sim.t, dt)
        except SimulationError:
            if bar:
                bar.close()
            raise
        if bar:
            bar.close()
        self._write_series()
        self._save_checkpoint()
        wall = self.wall_before + (time.perf_counter() - self.t_wall0)
        info = self.summary(wall, sim.step_count - steps0, resume)
        runio.write_run_json(self.out / "run.json", info)
        return info

    def summary(self, wall, steps_this_segment, resumed):
        sim = self.sim
        tot = sum(sim.timers.values())
        st = self.dt_stats
        nsteps = max(sim.step_count, 1)
        return {
            "simulator": "dlm", "status": "completed", "case": self.case,
            "git_revision": runio.git_revision(), "versions": runio.package_versions(),
            "grid": {"n": list(sim.case_grid.n), "h_cm": sim.grid.h, "walls": list(sim.case_grid.walls),
                     "solver_axes": list(sim.frame.order)},
            "particles": len(sim.X), "threads": sim.workers,
            "positions_sha256": positions_digest(self.case),      # slugflow.case: the same centres as cfddem's
            "wall_time_s": wall, "steps": sim.step_count,
            "ms_per_step": 1e3 * tot / nsteps,
            "substep_share": {k: (v / tot if tot else 0.0) for k, v in sim.timers.items()},
            "dt_s": {"min": st["min"], "max": st["max"], "mean": st["sum"] / nsteps,
                     "steps_limited_by": {k: st[k] for k in ("cfl", "dt_max", "clipped")}},
            "contacts": {"steps_with_overlap": st["overlap_steps"],
                         "deepest_overlap_cm": st["deepest_overlap_cm"]},
            "resumed": bool(resumed), "steps_this_segment": steps_this_segment,
        }


def print_summary(info, stream=sys.stderr):
    stream.write(f"{info['steps']} steps, wall {info['wall_time_s']:.1f} s, "
                 f"{info['ms_per_step']:.2f} ms/step on grid {info['grid']['n']}\n")
    for k in SUBSTEPS:
        stream.write(f"  {k:<11s} {100 * info['substep_share'][k]:5.1f} %\n")
    d = info["dt_s"]
    stream.write(f"  dt min {d['min']:.3g} s, max {d['max']:.3g} s, mean {d['mean']:.3g} s; steps limited "
                 f"by {d['steps_limited_by']}\n")
    c = info["contacts"]
    stream.write(f"  steps with overlapping spheres: {c['steps_with_overlap']}, deepest overlap "
                 f"{c['deepest_overlap_cm']:.3g} cm\n")
