"""Benchmark of the CFD-DEM reference: case A on the coarse mesh for 1 s of simulated time.

    .venv/bin/python bench/cfddem_bench.py [--end 1.0] [--cell 0.2] [--np 1] [--out DIR]

Prints the wall time and its split between CFD (PISO), DEM (LIGGGHTS) and coupling (void
fraction, drag, exchange), as measured inside cfddemFoam, plus ms per CFD step.  Needs the build
(bash cfddem/build.sh).  Not a test: figures only.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from cfddem import build_info, runner  # noqa: E402
from slugflow.case import load_case  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default=str(REPO / "cases/A.yaml"))
    ap.add_argument("--end", type=float, default=1.0, help="simulated time (s)")
    ap.add_argument("--cell", type=float, default=None, help="cfddem.cell_size_cm (default: case)")
    ap.add_argument("--np", type=int, default=1, help="MPI ranks")
    ap.add_argument("--out", default=None, help="run directory (default: a temporary one)")
    args = ap.parse_args(argv)
    why = build_info.missing_reason()
    if why:
        print(why, file=sys.stderr)
        return 1
    sets = [f"run.end_time_s={args.end}"]
    if args.cell:
        sets.append(f"cfddem.cell_size_cm={args.cell}")
    case = load_case(args.case, sets)
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="cfddem_bench_"))
    t0 = time.perf_counter()
    runner.run(case, out, n_procs=args.np, overrides=sets, quiet=True)
    wall = time.perf_counter() - t0
    info = json.loads((out / "run.json").read_text())
    t = info["timings_s"]
    other = t["wall_s"] - t["cfd_s"] - t["dem_s"] - t["coupling_s"]
    n = info["settings"]["n"]
    print(f"cfddem benchmark: case {case['name']}, {t['cells']} cells ({n[0]}x{n[1]}x{n[2]}), "
          f"{t['particles']} particles, {args.end:g} s simulated, {t['steps']} CFD steps x "
          f"{case['cfddem']['coupling_interval']} DEM steps, {args.np} rank(s), "
          f"{os.cpu_count()} cores visible")
    print(f"  total wall (incl. case generation, blockMesh, post-processing): {wall:.2f} s")
    print(f"  solver loop: {t['wall_s']:.2f} s = CFD {t['cfd_s']:.2f} s ({t['cfd_s'] / t['wall_s']:.0%})"
          f" + DEM {t['dem_s']:.2f} s ({t['dem_s'] / t['wall_s']:.0%}) + coupling {t['coupling_s']:.2f} s"
          f" ({t['coupling_s'] / t['wall_s']:.0%}) + output/other {other:.2f} s")
    print(f"  {info['ms_per_step']:.2f} ms per CFD step; run directory {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
