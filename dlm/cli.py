"""Command line: ``dlm run CASE.yaml --out DIR [--set key=value ...] [--resume]``, ``dlm check``."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from slugflow.case import CaseError, load_case, reynolds_particle, reynolds_thesis


def _load(path, overrides):
    """Case + grid checks that need the solver (h divides the box); raises CaseError."""
    case = load_case(path, overrides)
    from .fluid.grid import Grid
    try:
        grid = Grid.from_case(case)
    except ValueError as exc:
        raise CaseError(f"{Path(path).name}: {exc}")
    col = case["dlm"]["collision"]
    r = col["range_h"] * grid.h
    if case["particles"]["motion"] == "free" and case["particles"]["density_g_cm3"] <= \
            case["fluid"]["density_g_cm3"] and case["dlm"]["collision"]["model"] != "none":
        sys.stderr.write("warning: particles not heavier than the fluid: the thesis's collision "
                         "sub-steps act through the excess mass; using the full mass instead\n")
    return case, grid, r


def cmd_check(args):
    case, grid, r = _load(args.case, args.set)
    from slugflow.case import particle_positions
    print(f"{case['name']}: ok | grid {grid.n[0]} x {grid.n[1]} x {grid.n[2]} cells (h = {grid.h} cm) | "
          f"{len(particle_positions(case))} particles | force range {r:.4g} cm | "
          f"Re (thesis formula) = {reynolds_thesis(case):.4g} | Re_p = rho U_max 2R / mu = "
          f"{reynolds_particle(case):.4g}")
    return 0


def cmd_run(args):
    case, grid, _ = _load(args.case, args.set)
    from .runner import Runner, print_summary
    from .simulation import SimulationError
    runner = Runner(case, args.out, threads=args.threads, progress=not args.quiet)
    try:
        info = runner.run(resume=args.resume)
    except SimulationError as exc:
        sys.stderr.write(f"\ndlm: error: {exc} (last checkpoint kept in {Path(args.out) / 'checkpoint.npz'})\n")
        return 3
    print_summary(info)
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(prog="dlm", description=__doc__)
    sub = ap.add_subparsers(dest="command", required=True)
    for name in ("run", "check"):
        p = sub.add_parser(name)
        p.add_argument("case", help="case file (YAML, CGS units)")
        p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                       help="override a case key, e.g. --set dlm.h_cm=0.05 (repeatable)")
        if name == "run":
            p.add_argument("--out", required=True, help="run directory")
            p.add_argument("--resume", action="store_true", help="continue from DIR/checkpoint.npz")
            p.add_argument("--threads", type=int, default=None, help="threads (default: case dlm.threads)")
            p.add_argument("--quiet", action="store_true", help="no progress line")
    args = ap.parse_args(argv)
    try:
        return {"run": cmd_run, "check": cmd_check}[args.command](args)
    except CaseError as exc:
        sys.stderr.write(f"dlm: error: {exc}\n")
        return 2


if __name__ == "__main__":
    sys.exit(main())
