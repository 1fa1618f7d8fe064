"""`python -m cfddem check CASE [--set key=value ...]` and
`python -m cfddem run CASE --out DIR [--set key=value ...] [--np N] [--force]`

Validates the case and the coupling rules before anything starts (OpenFOAM and LIGGGHTS exit the
process on bad input), writes the OpenFOAM/LIGGGHTS case under DIR/case, runs blockMesh and
cfddemFoam (mpirun -np N with a simple decomposition when N > 1), then writes DIR/slug.csv,
DIR/particles.parquet and DIR/run.json (the shared formats of slugflow.runio).
Bad input or an unusable run directory: one line on stderr, exit status 2, nothing written;
solver failure: exit status 1, the previous completed run (if any) is kept.
"""
from __future__ import annotations

import argparse
import sys

from slugflow.case import CaseError, load_case
from slugflow.rundir import RunDirError

PROG = "cfddem"


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.exit(2, f"{PROG}: error: {message} (see python -m cfddem --help)\n")


def _message(exc) -> str:
    msg = str(exc)
    return msg[len(PROG) + 2:] if msg.startswith(PROG + ": ") else msg


def build_parser():
    from cfddem import __version__
    from slugflow import runio
    ap = _Parser(prog="python -m cfddem", description="CFD-DEM reference (OpenFOAM VANS + LIGGGHTS "
                 "in one process) for the slugflow case files (CGS units).",
                 epilog="Exit status: 0 done, 2 bad input or run directory, 1 solver failed.")
    ap.add_argument("--version", action="version",
                    version=f"cfddem {__version__} (git {runio.git_revision()})")
    sub = ap.add_subparsers(dest="cmd", required=True, metavar="COMMAND", parser_class=_Parser)
    for name, text in (("check", "validate a case with the mesh and coupling rules; print the mesh"),
                       ("run", "run one case into a run directory")):
        p = sub.add_parser(name, help=text, description=text)
        p.add_argument("case", help="case file (YAML, CGS units)")
        p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                       help="override a case key (YAML value), e.g. --set cfddem.cell_size_cm=0.2")
        p.add_argument("--np", type=int, default=1, help="MPI ranks (mpirun -np N; default 1)")
        if name == "run":
            p.add_argument("--out", required=True, help="run directory (no spaces; new, empty or an "
                           "earlier cfddem run)")
            p.add_argument("--force", action="store_true",
                           help="replace a completed run in DIR (kept until the new run has finished)")
            p.add_argument("--quiet", action="store_true", help="no progress lines")
    return ap


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    from cfddem import runner
    try:
        case = load_case(args.case, args.set)
        if args.cmd == "check":
            print(runner.check(case, n_procs=args.np))
            return 0
        return runner.run(case, args.out, n_procs=args.np, overrides=args.set,
                          case_file=args.case, quiet=args.quiet, force=args.force)
    except (CaseError, RunDirError) as exc:
        print(f"{PROG}: error: {_message(exc)}", file=sys.stderr)
        return 2
    except runner.RunError as exc:
        print(f"{PROG}: error: {_message(exc)}", file=sys.stderr)
        return 1
    except runner.Interrupted as exc:
        print(f"\n{PROG}: {exc}", file=sys.stderr)
        return exc.code
