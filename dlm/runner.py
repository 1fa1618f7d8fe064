"""Run orchestration: time loop, outputs at fixed times, events, checkpoints and resume.

Steps are clipped so that output times, field-output times and event times are hit exactly; the
run is then a deterministic function of the case, and ``resume`` from a checkpoint reproduces an
uninterrupted run bit for bit (same thread count assumed).
"""
from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

from slugflow import runio
from slugflow.case import positions_digest

from . import output
from .simulation import SUBSTEPS, Simulation, SimulationError, case_digest

TIME_TOL = 1e-12          # s; two times closer than this are the same


def _stop_times(case):
    r = case["run"]
    return r["output_interval_s"], r["field_output_interval_s"], r["end_time_s"]


class Runner:
    def __init__(self, case, out_dir, threads=None, progress=True, stream=None):
        self.case = case
        self.out = Path(out_dir)
        self.sim = Simulation(case, threads=threads)
        self.progress = progress
        self.stream = stream if stream is not None else sys.stderr
        self.rows = []
        self.frames = []
        self.n_out = 0           # output rows written
        self.n_field = 0         # field snapshots written
        self.wall_before = 0.0   # wall time of earlier (resumed) segments
        self.dt_stats = {"min": math.inf, "max": 0.0, "sum": 0.0, "cfl": 0, "dt_max": 0, "clipped": 0,
                         "overlap_steps": 0, "deepest_overlap_cm": 0.0}
        self.ckpt_path = self.out / "checkpoint.npz"

    # ------------------------------------------------------------------------------------------
    def _save_checkpoint(self):
        output.save_checkpoint(self.ckpt_path, {
            "digest": case_digest(self.case), "sim": self.sim.state(),
            "rows": np.array(self.rows), "frames": self.frames, "n_out": self.n_out,
            "n_field": self.n_field, "wall": self.wall_before + (time.perf_counter() - self.t_wall0),
            "dt_stats": dict(self.dt_stats)})

    def _load_checkpoint(self):
        if not self.ckpt_path.exists():
            raise SimulationError(f"--resume: no checkpoint in {self.out}")
        s = output.load_checkpoint(self.ckpt_path)
        if s["digest"] != case_digest(self.case):
            raise SimulationError(f"--resume: {self.ckpt_path} was written for a different case "
                                  "(physics or numerics changed)")
        self.sim.restore(s["sim"])
        self.rows = [list(r) for r in np.asarray(s["rows"]).reshape(-1, len(runio.SLUG_COLUMNS))]
        self.frames = list(s["frames"])
        self.n_out, self.n_field = int(s["n_out"]), int(s["n_field"])
        self.wall_before = float(s["wall"])
        self.dt_stats.update(s["dt_stats"])

    def _write_series(self):
        runio.write_slug_csv(self.out / "slug.csv", self.rows)
        runio.write_particles(self.out / "particles.parquet", self.frames)

    def _write_fields(self):
        sim = self.sim
        vtk = self.out / "vtk"
        vtk.mkdir(parents=True, exist_ok=True)
        name = f"{self.n_field:05d}"
        output.write_fluid_vtr(vtk / f"fluid_{name}.vtr", sim.grid, sim.u, sim.p, sim.indicator(), sim.t)
        self.pvd_fluid.add(sim.t, f"vtk/fluid_{name}.vtr")
        if len(sim.X):
            output.write_particles_vtp(vtk / f"particles_{name}.vtp", sim.X, sim.R, sim.U, sim.W,
                                       np.arange(len(sim.X)), sim.t, sim.grid)
            self.pvd_particles.add(sim.t, f"vtk/particles_{name}.vtp")
        self.n_field += 1

    def _record(self, dt):
        self.rows.append(self.sim.slug_row(dt, self.sim.last_max_div))
        self.frames.append(self.sim.particle_frame())
        self.n_out += 1
        runio.write_slug_csv(self.out / "slug.csv", self.rows)

    # ------------------------------------------------------------------------------------------
    def run(self, resume=False):
        case, sim = self.case, self.sim
        d_out, d_field, t_end = _stop_times(case)
        ckpt_every = case["dlm"]["checkpoint_every_steps"]
        # the thesis's soft repulsion lets fast spheres overlap a little (it can absorb a relative
        # speed of ~13 cm/s between two R = 0.1 cm spheres); such overlaps are counted and reported,
        # an overlap of half a radius is a runaway
        overlap_limit = 0.5 * float(sim.R.min()) if len(sim.R) else math.inf
        self.out.mkdir(parents=True, exist_ok=True)
        self.t_wall0 = time.perf_counter()
        if resume:
            self._load_checkpoint()
            self.pvd_fluid = output.PvdCollection(self.out / "fluid.pvd", resume_time=sim.t)
            self.pvd_particles = output.PvdCollection(self.out / "particles.pvd", resume_time=sim.t)
        else:
            self.pvd_fluid = output.PvdCollection(self.out / "fluid.pvd")
            self.pvd_particles = output.PvdCollection(self.out / "particles.pvd")
            sim.forcing.apply_due(0.0, TIME_TOL)
            self._record(0.0)
            self._write_fields()
        steps0 = sim.step_count
        bar = output.ProgressReporter(t_end, stream=self.stream) if self.progress else None
        try:
            while sim.t < t_end - TIME_TOL:
                for ev in sim.forcing.apply_due(sim.t, TIME_TOL):
                    if bar:
                        self.stream.write(f"\nevent at t = {ev['time_s']} s: {ev['set']}\n")
                dt, limiter = sim.time_step_limit()
                if dt < case["dlm"]["dt_min_s"]:
                    raise SimulationError(
                        f"CFL violation at step {sim.step_count}, t = {sim.t:.6g} s: dt = {dt:.3g} s "
                        f"< dlm.dt_min_s = {case['dlm']['dt_min_s']} s")
                t_out = self.n_out * d_out
                t_field = self.n_field * d_field
                stop = min(t_out, t_field, sim.forcing.next_event_time(), t_end)
                if sim.t + dt >= stop - TIME_TOL:
                    dt, limiter = stop - sim.t, "clipped"
                elif sim.t + 1.5 * dt > stop:
                    dt, limiter = 0.5 * (stop - sim.t), "clipped"   # avoid a sliver step
                at_out = abs(sim.t + dt - t_out) <= TIME_TOL
                sim.step(dt, measure_div=at_out)
                st = self.dt_stats
                st["min"], st["max"], st["sum"] = min(st["min"], dt), max(st["max"], dt), st["sum"] + dt
                st[limiter] += 1
                if not math.isfinite(sim.last_max_div) or not np.all(np.isfinite(sim.U)):
                    raise SimulationError(f"non-finite values at step {sim.step_count}, t = {sim.t:.6g} s")
                gap = sim.min_gap()
                if gap < 0.0:
                    st["overlap_steps"] += 1
                    st["deepest_overlap_cm"] = max(st["deepest_overlap_cm"], -gap)
                if gap < -overlap_limit:
                    raise SimulationError(
                        f"runaway overlap at step {sim.step_count}, t = {sim.t:.6g} s: smallest gap "
                        f"{gap:.3g} cm < -{overlap_limit:.3g} cm (half the smallest radius)")
                if at_out:
                    self._record(dt)
                if abs(sim.t - t_field) <= TIME_TOL:
                    self._write_fields()
                if sim.step_count % ckpt_every == 0:
                    self._write_series()
                    self._save_checkpoint()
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
            "grid": {"n": list(sim.grid.n), "h_cm": sim.grid.h, "walls": list(sim.grid.walls)},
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
