"""Benchmark: dlm's step computed in the case's axes and in the turned ones (dlm/frame.py: the wall
axes last), in one process, in alternating blocks (prints figures; not a test).

    python bench/solver_axes.py [cases/A.yaml ...] [--steps 20] [--blocks 3] [--set KEY=VALUE]

For each case: two simulations from the same start, one per axis order; after a warm-up of 5 steps
each, blocks of ``--steps`` steps alternate between them; prints the median ms per step of each, their
ratio, and how far the two slug series drifted apart (the turned problem is the same discrete one, so
only round-off).
"""
import argparse
import statistics
import time

import numpy as np

from dlm.frame import SolverFrame
from dlm.simulation import Simulation
from slugflow.case import load_case


def advance(sim, steps, rows):
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.forcing.apply_due(sim.t, 1e-12)
        dt, _ = sim.time_step_limit()
        sim.step(dt)
        rows.append(sim.slug_row(dt, 0.0))
    return 1e3 * (time.perf_counter() - t0) / steps


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("cases", nargs="*", default=["cases/A.yaml", "cases/A-duct.yaml", "cases/E.yaml"])
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--blocks", type=int, default=3)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    a = ap.parse_args()
    for path in a.cases:
        case = load_case(path, a.set + ["dlm.threads=1"])
        sims = {"case axes": Simulation(case, threads=1, frame=SolverFrame()),
                "turned": Simulation(case, threads=1)}
        rows = {k: [] for k in sims}
        times = {k: [] for k in sims}
        for k, sim in sims.items():
            advance(sim, 5, rows[k])
        for _ in range(a.blocks):
            for k, sim in sims.items():
                times[k].append(advance(sim, a.steps, rows[k]))
        ms = {k: statistics.median(v) for k, v in times.items()}
        r0, r1 = np.array(rows["case axes"]), np.array(rows["turned"])
        drift = float((np.abs(r0 - r1).max(0) / np.maximum(np.abs(r0).max(0), 1e-300))[1:10].max())
        print(f"{case['name']}: grid {sims['case axes'].grid.n} -> {sims['turned'].grid.n} "
              f"{sims['turned'].frame.order}: {ms['case axes']:.1f} / {ms['turned']:.1f} ms per step, "
              f"ratio {ms['turned'] / ms['case axes']:.3f}; slug series apart by {drift:.1e} "
              f"(largest relative, over com, velocity, spin) after {len(r0)} steps")


if __name__ == "__main__":
    main()
