"""Benchmark of the DLM/FD step on the production grid of case A (prints figures; not a test).

    python bench/dlm_bench.py [--steps 200] [--threads 2] [--h 0.025]

Runs case A (72 x 32 x 144 cells at h = R/4, 72 spheres) from a developed state, times the full
step and its sub-steps, and, in the same process on the same grid, the bare fast solves of one
step (3 Helmholtz + 1 Poisson), so the ratio is measured under the same machine load.
"""
from __future__ import annotations

import argparse
import resource
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from slugflow.case import load_case  # noqa: E402
from dlm.simulation import SUBSTEPS, Simulation  # noqa: E402


def bare_solves(sim, reps):
    """Time of 3 Helmholtz + 1 Poisson solves on the simulation's grid (same solver objects)."""
    f = [np.random.default_rng(c).standard_normal(sim.grid.n) for c in range(4)]
    nu_dt = 1.0e-4
    best = []
    for _ in range(reps):
        t0 = time.perf_counter()
        for c in range(3):
            sim.helmholtz[c].solve(f[c], nu_dt, out=f[c])
        sim.poisson.solve(f[3], out=f[3])
        best.append(time.perf_counter() - t0)
    return float(np.median(best))


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--warmup", type=int, default=30)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--h", type=float, default=0.025)
    args = ap.parse_args()
    case = load_case(ROOT / "cases" / "A.yaml", [f"dlm.h_cm={args.h}"])
    sim = Simulation(case, threads=args.threads)
    print(f"grid {sim.grid.n} ({sim.grid.ncells} cells), {len(sim.X)} spheres, threads {args.threads}")
    for _ in range(args.warmup):                          # JIT, caches, flow starts
        dt, _ = sim.time_step_limit()
        sim.step(dt)
    t_solve_before = bare_solves(sim, 10)
    sim.timers = dict.fromkeys(SUBSTEPS, 0.0)
    t0 = time.perf_counter()
    for _ in range(args.steps):
        dt, _ = sim.time_step_limit()
        sim.step(dt)
    wall = (time.perf_counter() - t0) / args.steps
    t_solve_after = bare_solves(sim, 10)
    t_solve = 0.5 * (t_solve_before + t_solve_after)
    tot = sum(sim.timers.values())
    print(f"step (incl. dt and loop overhead): {1e3 * wall:8.2f} ms")
    for k in SUBSTEPS:
        print(f"  {k:<11s} {1e3 * sim.timers[k] / args.steps:8.2f} ms  {100 * sim.timers[k] / tot:5.1f} %")
    print(f"bare fast solves (3 Helmholtz + 1 Poisson): {1e3 * t_solve:8.2f} ms "
          f"(before {1e3 * t_solve_before:.2f}, after {1e3 * t_solve_after:.2f})")
    print(f"ratio step / bare solves: {wall / t_solve:.2f}   (target <= 1.3)")
    print(f"peak memory (max RSS): {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB "
          f"(target <= 1024 MB)")
    print(f"simulated time {sim.t:.4g} s, last dt {dt:.3g} s")


if __name__ == "__main__":
    main()
