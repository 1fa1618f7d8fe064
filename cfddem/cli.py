"""`python -m cfddem run CASE --out DIR [--set key=value ...] [--np N]`

Validates the case and the coupling rules before anything starts (OpenFOAM and LIGGGHTS exit the
process on bad input), writes the OpenFOAM/LIGGGHTS case under DIR/case, runs blockMesh and
cfddemFoam (mpirun -np N with a simple decomposition when N > 1), then writes DIR/slug.csv,
DIR/particles.parquet and DIR/run.json (the shared formats of slugflow.runio).
Bad input: a one-line error and exit status 2; solver failure: exit status 1, no slug.csv.
"""
from __future__ import annotations

import argparse
import sys

from slugflow.case import CaseError, load_case


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m cfddem", description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="run one case")
    r.add_argument("case")
    r.add_argument("--out", required=True, help="run directory")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a case key (YAML value), e.g. --set cfddem.cell_size_cm=0.2")
    r.add_argument("--np", type=int, default=1, help="MPI ranks (mpirun -np N; default 1)")
    r.add_argument("--quiet", action="store_true", help="no progress lines")
    args = ap.parse_args(argv)

    from cfddem import runner
    try:
        if args.np < 1:
            raise CaseError(f"--np: value {args.np!r}: must be >= 1")
        case = load_case(args.case, args.set)
        return runner.run(case, args.out, n_procs=args.np, overrides=args.set,
                          case_file=args.case, quiet=args.quiet)
    except CaseError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except runner.RunError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
