"""Benchmark of the DLM/FD step on the production grid of case A (prints figures; not a test).

    python bench/dlm_bench.py [--steps 200] [--threads 2] [--h 0.025]

Runs case A (72 x 32 x 144 cells at h = R/4, 72 spheres) after a warm-up, times each step and
its sub-steps and, interleaved with the steps in the same process on the same grid, the bare fast
solves of one step (3 Helmholtz + 1 Poisson), so that both see the same machine load; the ratio is
that of the medians.  With the implicit coupling (--set dlm.coupling_iterations=K) each of its
iterations solves one more such set (coupling.py); the ratio is then also given per set solved.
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


def bare_solves_once(sim, f, nu_dt):
    """Times (total, Helmholtz part) of 3 Helmholtz + 1 Poisson solves on the simulation's grid
    (same solver objects)."""
    t0 = time.perf_counter()
    for c in range(3):
        sim.helmholtz[c].solve(f[c], nu_dt, out=f[c])
    t1 = time.perf_counter()
    sim.poisson.solve(f[3], out=f[3])
    return time.perf_counter() - t0, t1 - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--warmup", type=int, default=30)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--h", type=float, default=0.025)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="case override, e.g. dlm.time_scheme=thesis (repeatable)")
    args = ap.parse_args()
    case = load_case(ROOT / "cases" / "A.yaml", [f"dlm.h_cm={args.h}"] + args.set)
    sim = Simulation(case, threads=args.threads)
    print(f"grid {sim.grid.n} ({sim.grid.ncells} cells), {len(sim.X)} spheres, threads {args.threads}")
    for _ in range(args.warmup):                          # JIT, caches, flow starts
        dt, _ = sim.time_step_limit()
        sim.step(dt)
    # steps and bare solves interleaved, medians of each: robust to the load of a shared machine
    f = [np.random.default_rng(c).standard_normal(sim.grid.n) for c in range(4)]
    sim.timers = dict.fromkeys(SUBSTEPS, 0.0)
    t_step, t_solve, t_helm = [], [], []
    t_sub = {k: [] for k in SUBSTEPS}
    sets = []                                             # solve sets per step (1 + coupling iterations)
    for _ in range(args.steps):
        before = dict(sim.timers)
        t0 = time.perf_counter()
        dt, _ = sim.time_step_limit()
        sim.step(dt)
        t_step.append(time.perf_counter() - t0)
        sets.append(1 + (sim.coupling.last_iterations if sim.coupling else 0))
        for k in SUBSTEPS:
            t_sub[k].append(sim.timers[k] - before[k])
        ts, th = bare_solves_once(sim, f, 1.0e-4)
        t_solve.append(ts)
        t_helm.append(th)
    step, solve = float(np.median(t_step)), float(np.median(t_solve))
    tot = sum(sim.timers.values())
    print(f"step (median, incl. dt and loop overhead): {1e3 * step:8.2f} ms  (mean {1e3 * np.mean(t_step):.2f})")
    print("  sub-step      mean ms  share   median ms")
    for k in SUBSTEPS:
        print(f"  {k:<11s} {1e3 * sim.timers[k] / args.steps:8.2f}  {100 * sim.timers[k] / tot:5.1f} %  "
              f"{1e3 * np.median(t_sub[k]):8.2f}")
    print(f"bare fast solves, 3 Helmholtz + 1 Poisson (median): {1e3 * solve:8.2f} ms  "
          f"(mean {1e3 * np.mean(t_solve):.2f}; 3 Helmholtz alone: median {1e3 * np.median(t_helm):.2f})")
    print(f"ratio step / bare solves (medians, interleaved): {step / solve:.2f}   (target <= 1.4)")
    if sim.coupling:
        n = float(np.mean(sets))
        print(f"solve sets per step (1 + coupling iterations): {n:.2f}; ratio step / (sets x bare solves): "
              f"{step / (n * solve):.2f}")
    print(f"peak memory (max RSS): {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB "
          f"(target <= 1024 MB)")
    print(f"simulated time {sim.t:.4g} s, last dt {dt:.3g} s")


if __name__ == "__main__":
    main()
