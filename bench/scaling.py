"""Cost growth: case A against a 10x longer channel (z period 36 cm, 720 spheres) on the same machine,
for both simulators (prints figures; not a test).

    .venv/bin/python bench/scaling.py [--h 0.025] [--steps 20] [--rounds 2] [--cfddem-end 0.02] [--no-cfddem]

The long channel is case A's box and lattice repeated ten times along the flow (A's 8 rows of 3 x 3
spheres every 3.6 cm), so its physics is A's (a periodic replica) and any change of the cost per cell
or per particle is the code's, not the flow's.  Each run is a fresh process (peak RSS is that
process's); A and the long channel alternate for --rounds rounds so that both see similar load, and
the ratios are taken within a round.
  dlm:    --steps steps after --warmup steps (JIT, flow start), median ms/step, one thread, both
          simulations in one process stepping alternately (the same load for both); peak RSS of
          each case in its own process, with a baseline process (dlm imported, no grid) and a 3x
          channel for a linear fit of memory against cells;
  cfddem: `python -m cfddem run` for --cfddem-end s of simulated time, ms per CFD step from its time
          loop (run.json), peak RSS of the solver process tree.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

COPIES = 10


def long_case(path: Path, copies=COPIES) -> Path:
    """Case A with its z period and lattice repeated `copies` times (written to `path`)."""
    from slugflow.case import load_case, particle_positions
    base = load_case(ROOT / "cases" / "A.yaml")
    X = particle_positions(base)
    Lz = base["domain"]["size_cm"][2]
    pos = [[float(x), float(y), float(z + k * Lz)] for k in range(copies) for x, y, z in X]
    raw = yaml.safe_load((ROOT / "cases" / "A.yaml").read_text())
    raw["name"] = f"A-x{copies}"
    raw["description"] = f"case A repeated {copies} times along the flow (bench/scaling.py)"
    raw["notes"] = []
    raw["domain"]["size_cm"][2] = Lz * copies
    raw["particles"]["arrangement"] = {"type": "list", "positions_cm": pos}
    raw["run"]["snapshot_times_s"] = []
    path.write_text(yaml.safe_dump(raw, sort_keys=False))
    return path


DLM_TIMING = r"""
import json, statistics, sys, time
sys.path.insert(0, sys.argv[1])
from slugflow.case import load_case
from dlm.simulation import Simulation
h, steps, warmup = sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
sims = [Simulation(load_case(p, [f"dlm.h_cm={h}", "dlm.collision.model=hertz"]), threads=1) for p in sys.argv[5:]]
for _ in range(warmup):
    for sim in sims:
        dt, _ = sim.time_step_limit(); sim.step(dt)
t = [[] for _ in sims]
for _ in range(steps):            # one step of each, alternating: both see the same load
    for k, sim in enumerate(sims):
        t0 = time.perf_counter(); dt, _ = sim.time_step_limit(); sim.step(dt); t[k].append(time.perf_counter() - t0)
print(json.dumps([{"cells": int(s.grid.ncells), "particles": int(len(s.X)), "ms_per_step": 1e3 * statistics.median(tk)}
                  for s, tk in zip(sims, t)]))
"""

DLM_MEMORY = r"""
import json, resource, sys
sys.path.insert(0, sys.argv[1])
from slugflow.case import load_case
from dlm.simulation import Simulation
cells = 0
if sys.argv[3] != "none":       # "none": the interpreter with dlm imported, the baseline
    sim = Simulation(load_case(sys.argv[3], [f"dlm.h_cm={sys.argv[2]}", "dlm.collision.model=hertz"]), threads=1)
    for _ in range(3):
        dt, _ = sim.time_step_limit(); sim.step(dt)
    cells = int(sim.grid.ncells)
print(json.dumps({"cells": cells, "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


def _child(code, *args):
    env = dict(os.environ, NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1")
    r = subprocess.run([sys.executable, "-c", code, str(ROOT), *map(str, args)], capture_output=True, text=True,
                       env=env, check=True)
    return json.loads(r.stdout.strip().splitlines()[-1])


def run_dlm(case_paths, h, steps, warmup) -> list[dict]:
    """Timings of every case in one process, steps alternating; peak RSS of each in its own process."""
    rows = _child(DLM_TIMING, h, steps, warmup, *case_paths)
    for row, p in zip(rows, case_paths):
        row["peak_rss_mb"] = _child(DLM_MEMORY, h, p)["peak_rss_mb"]
    return rows


def dlm_memory_fit(case_paths, h) -> dict:
    """Peak RSS against cells of each case (least-squares line; its intercept holds the interpreter, the
    libraries and the compiled kernels); the baseline process (dlm imported, no grid, nothing compiled)
    for comparison."""
    base = _child(DLM_MEMORY, h, "none")
    pts = [_child(DLM_MEMORY, h, p) for p in case_paths]
    c = np.array([p["cells"] for p in pts], float)
    m = np.array([p["peak_rss_mb"] for p in pts], float)
    slope, icpt = np.polyfit(c, m, 1)
    resid = m - (icpt + slope * c)
    return {"points": [base] + pts, "bytes_per_cell": slope * 2 ** 20, "baseline_mb": icpt,
            "max_residual_mb": float(np.abs(resid).max())}


CFD_CHILD = r"""
import json, resource, subprocess, sys
r = subprocess.run(sys.argv[1:], capture_output=True, text=True)
if r.returncode:
    sys.stderr.write(r.stdout[-2000:] + r.stderr[-2000:]); sys.exit(r.returncode)
print(json.dumps({"peak_rss_mb": resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024}))
"""


def run_cfddem(case_path, end, workdir) -> dict:
    out = Path(tempfile.mkdtemp(dir=workdir))
    cmd = [sys.executable, "-m", "cfddem", "run", str(case_path), "--out", str(out / "run"),
           "--set", f"run.end_time_s={end}", "--set", f"run.output_interval_s={end / 2}",
           "--set", f"run.field_output_interval_s={end}"]
    r = subprocess.run([sys.executable, "-c", CFD_CHILD, *cmd], capture_output=True, text=True, cwd=ROOT,
                       env=dict(os.environ, PYTHONPATH=str(ROOT)))
    if r.returncode:
        raise RuntimeError(f"cfddem run failed: {r.stderr[-1500:]}")
    info = json.loads((out / "run" / "run.json").read_text())
    t = info["timings_s"]
    return {"cells": int(t["cells"]), "particles": int(t["particles"]), "ms_per_step": float(info["ms_per_step"]),
            "peak_rss_mb": json.loads(r.stdout.strip().splitlines()[-1])["peak_rss_mb"]}


def report(name, rows):
    print(f"\n{name}")
    print(f"{'round':>5} {'case':>8} {'cells':>9} {'particles':>9} {'ms/step':>9} {'us/cell':>9} "
          f"{'us/particle':>11} {'peak RSS MB':>11}")
    ratios = []
    for k, (a, b) in enumerate(rows):
        for label, m in (("A", a), (f"A-x{COPIES}", b)):
            print(f"{k:>5} {label:>8} {m['cells']:>9} {m['particles']:>9} {m['ms_per_step']:>9.2f} "
                  f"{1e3 * m['ms_per_step'] / m['cells']:>9.4f} {1e3 * m['ms_per_step'] / m['particles']:>11.3f} "
                  f"{m['peak_rss_mb']:>11.0f}")
        per_cell = (b["ms_per_step"] / b["cells"]) / (a["ms_per_step"] / a["cells"])
        mem = b["peak_rss_mb"] / a["peak_rss_mb"]
        ratios.append((per_cell, mem, b["cells"] / a["cells"]))
        print(f"      ratio long/A: cost per cell {per_cell:.3f}, cost per particle "
              f"{(b['ms_per_step'] / b['particles']) / (a['ms_per_step'] / a['particles']):.3f}, "
              f"memory {mem:.2f} for {b['cells'] / a['cells']:.0f}x the cells")
    if ratios:
        print(f"  median cost-per-cell ratio {statistics.median(r[0] for r in ratios):.3f}, "
              f"memory ratio {statistics.median(r[1] for r in ratios):.2f}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--h", type=float, default=0.025, help="dlm grid spacing (cm); production R/4")
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--warmup", type=int, default=5)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--cfddem-end", type=float, default=0.02, help="cfddem simulated time per run (s)")
    ap.add_argument("--no-cfddem", action="store_true")
    ap.add_argument("--no-dlm", action="store_true")
    a = ap.parse_args(argv)
    print(f"load average at start: {os.getloadavg()[0]:.2f} ({os.cpu_count()} CPUs)")
    with tempfile.TemporaryDirectory() as tmp:
        long_path = long_case(Path(tmp) / f"A-x{COPIES}.yaml")
        a_path = ROOT / "cases" / "A.yaml"
        if not a.no_dlm:
            rows = []
            for _ in range(a.rounds):
                t0 = time.time()
                rows.append(tuple(run_dlm([a_path, long_path], a.h, a.steps, a.warmup)))
                print(f"  dlm round {len(rows)}: {time.time() - t0:.0f} s wall", flush=True)
            report(f"dlm (h = {a.h} cm, Hertz contact, 1 thread, median of {a.steps} steps, the two "
                   "simulations stepping alternately in one process)", rows)
            mid = long_case(Path(tmp) / "A-x3.yaml", copies=3)
            fit = dlm_memory_fit([a_path, mid, long_path], a.h)
            print("  dlm peak RSS against cells (baseline: dlm imported, no grid): " +
                  ", ".join(f"{p['cells']} cells {p['peak_rss_mb']:.0f} MB" for p in fit["points"]))
            print(f"  linear fit over the three channels: {fit['baseline_mb']:.0f} MB + {fit['bytes_per_cell']:.0f} B/cell, "
                  f"largest residual {fit['max_residual_mb']:.1f} MB")
        if not a.no_cfddem:
            from cfddem import build_info
            why = build_info.missing_reason()
            if why:
                print(f"cfddem: {why}")
            else:
                rows = [(run_cfddem(a_path, a.cfddem_end, tmp), run_cfddem(long_path, a.cfddem_end, tmp))
                        for _ in range(a.rounds)]
                report(f"cfddem (case mesh, {a.cfddem_end} s simulated, 1 rank)", rows)
    print(f"load average at end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
