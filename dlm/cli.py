"""Command line of the DLM/FD solver (CGS case files, see cases/ and slugflow/case.py).

  dlm check CASE [--set KEY=VALUE ...]
  dlm run CASE --out DIR [--set KEY=VALUE ...] [--resume | --force] [--threads N] [--quiet]

Exit status: 0 done; 2 bad input or unusable run directory (one line on stderr, nothing written);
3 the simulation stopped (blow-up, runaway overlap); 1 the run could not write its files.
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from slugflow import runio
from slugflow.case import CaseError, load_case, reynolds_particle, reynolds_thesis
from slugflow.rundir import RunDir, RunDirError, os_reason

from . import __version__, sizes

# what a dlm run writes into its directory (slugflow/rundir.py removes the stale ones)
RUN_FILES = ("slug.csv", "particles.parquet", "run.json", "checkpoint.npz", "fluid.pvd", "particles.pvd")
RUN_DIRS = ("vtk",)


class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage mistake in one line, like every other error."""

    def error(self, message):
        self.exit(2, f"dlm: error: {message} (see {self.prog} --help)\n")


def _load(path, overrides, threads=None, max_memory_gib=None):
    """Case + the checks that need the solver (h divides the box, memory); raises CaseError."""
    case = load_case(path, overrides)
    src = Path(path).name
    from .fluid.grid import Grid
    try:
        grid = Grid.from_case(case)
    except ValueError as exc:
        raise CaseError(f"{src}: {exc}")
    col = case["dlm"]["collision"]
    cores = os.cpu_count() or 1
    for where, n in (("--threads", threads), ("key 'dlm.threads'", case["dlm"]["threads"])):
        if n is not None and not 0 <= n <= cores:
            raise CaseError(f"{src}: {where} = {n}: must be in 0..{cores} (0 = all {cores} cores)")
    from slugflow.case import particle_positions
    n_particles = len(particle_positions(case))
    need = sizes.estimate_bytes(grid, n_particles, case["particles"]["radius_cm"],
                                case["dlm"]["coupling_iterations"])
    have = max_memory_gib * 2 ** 30 if max_memory_gib else sizes.available_bytes()
    if have is not None and need > have:
        raise CaseError(f"{src}: key 'dlm.h_cm' = {grid.h} cm: grid {grid.n[0]} x {grid.n[1]} x {grid.n[2]} "
                        f"needs about {sizes.gib(need)} of memory, {sizes.gib(have)} available "
                        "(coarser h, or --max-memory-gib on a bigger machine)")
    r = col["range_h"] * grid.h
    if case["particles"]["motion"] == "free" and case["particles"]["density_g_cm3"] <= \
            case["fluid"]["density_g_cm3"] and case["dlm"]["collision"]["model"] != "none":
        sys.stderr.write("dlm: warning: particles not heavier than the fluid: the thesis's collision "
                         "sub-steps act through the excess mass; using the full mass instead\n")
    return case, grid, r, n_particles, need


def cmd_check(args):
    case, grid, r, n_particles, need = _load(args.case, args.set, max_memory_gib=args.max_memory_gib)
    print(f"{case['name']}: ok | grid {grid.n[0]} x {grid.n[1]} x {grid.n[2]} cells (h = {grid.h} cm) | "
          f"{n_particles} particles | memory about {sizes.gib(need)} | force range {r:.4g} cm | "
          f"Re (thesis formula) = {reynolds_thesis(case):.4g} | Re_p = rho U_max 2R / mu = "
          f"{reynolds_particle(case):.4g}")
    from .guards import MAX_PARTICLE_REYNOLDS
    if reynolds_particle(case) > 10 * MAX_PARTICLE_REYNOLDS:
        print(f"{case['name']}: warning: the clear-channel Re_p estimate {reynolds_particle(case):.3g} is far above "
              f"the {MAX_PARTICLE_REYNOLDS:g} the run allows (dlm/guards.py); the run will stop early")
    return 0


def cmd_run(args):
    case, grid, _, _, _ = _load(args.case, args.set, args.threads, args.max_memory_gib)
    rd = RunDir(args.out, "dlm", RUN_FILES, RUN_DIRS)
    if args.resume and not (rd.out / "checkpoint.npz").is_file():
        raise RunDirError(f"--resume: no checkpoint.npz in {rd.out} (nothing to resume; run "
                          "without --resume)")
    rd.open(resume=args.resume, force=args.force)
    try:
        return _run(case, args, rd)
    finally:
        try:
            rd.write_manifest("vtk")       # a later run removes only the VTK files this one wrote
        except OSError:
            pass
        rd.close()


def _run(case, args, rd):
    from .guards import Interrupted, StopRequest, watch_pid_from_env
    from .resume import CheckpointError
    from .runner import Runner, print_summary
    from .simulation import SimulationError
    threads = args.threads if args.threads is not None else (case["dlm"]["threads"] or os.cpu_count())
    base = {"simulator": "dlm", "status": "running", "case": case,
            "git_revision": runio.git_revision(), "versions": {**runio.package_versions(), "dlm": __version__},
            **runio.provenance(args.case, args.set, threads=threads, resumed=bool(args.resume))}
    stop = StopRequest()
    runner = Runner(case, rd.work, threads=args.threads, progress=not args.quiet, extra_callbacks=[stop])
    if args.resume:
        try:
            runner.prepare_resume()          # every check before anything is written
        except CheckpointError as exc:
            raise RunDirError(str(exc))
    try:
        rd.write_status(base)
        with stop.installed(watch_pid_from_env()):
            info = runner.run(resume=args.resume)
    except Interrupted as exc:
        return _interrupted(runner, rd, base, args, exc)
    except SimulationError as exc:
        _write_failed(rd, base, str(exc))
        where = (f"last checkpoint, step {runner.checkpoint_step}, kept in {runner.ckpt_path}"
                 if runner.checkpoint_step is not None else "no checkpoint was written")
        sys.stderr.write(f"\ndlm: error: {exc} ({where})\n")
        return 3
    except OSError as exc:
        _write_failed(rd, base, f"cannot write {exc.filename}: {os_reason(exc)}")
        sys.stderr.write(f"\ndlm: error: cannot write {exc.filename or rd.work}: {os_reason(exc)}\n")
        return 1
    info = {**base, **info, "status": "completed", "ended_utc": runio.utc_now()}
    try:
        rd.write_status(info)
        rd.promote()
    except OSError as exc:
        sys.stderr.write(f"dlm: error: cannot write {exc.filename or rd.work}: {os_reason(exc)}\n")
        return 1
    print_summary(info, stream=sys.stderr)
    return 0


def _interrupted(runner, rd, base, args, exc):
    """After a stop request: checkpoint, run.json "interrupted", one line on how to resume."""
    import shlex
    import time
    try:
        runner.save_now()
        wall = runner.wall_before + (time.perf_counter() - runner.t_wall0)
        rd.write_status({**base, **runner.summary(wall, None, args.resume), "status": "interrupted",
                         "error": str(exc), "ended_utc": runio.utc_now()})
    except OSError as err:
        sys.stderr.write(f"\ndlm: {exc}; could not write the checkpoint ({os_reason(err)})\n")
        return exc.code
    if rd.replacing:
        how = ("the completed run in it is kept; rerun with --force to replace it "
               f"(the stopped run's files are in {rd.work})")
    else:
        cmd = ["dlm", "run", args.case, "--out", args.out] + [a for s in args.set for a in ("--set", s)]
        how = f"checkpoint in {runner.ckpt_path}; resume with: {shlex.join(cmd + ['--resume'])}"
    sys.stderr.write(f"\ndlm: {exc}; {how}\n")
    return exc.code


def _write_failed(rd, base, why):
    try:
        rd.write_status({**base, "status": "failed", "error": why, "ended_utc": runio.utc_now()})
    except OSError:
        pass


def build_parser():
    ap = _Parser(prog="dlm", description="DLM/FD simulator of slugs of spheres in a periodic channel "
                 "(M. M. R. Qureshi, MS thesis, NJIT, 2003). Case files: cases/*.yaml, CGS units.",
                 epilog="Exit status: 0 done, 2 bad input or run directory, 3 simulation stopped, "
                        "1 cannot write outputs.")
    ap.add_argument("--version", action="version", version=f"dlm {__version__} (git {runio.git_revision()})")
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=_Parser)
    helps = {"check": "validate a case; print its grid, memory estimate and Reynolds numbers",
             "run": "run a case into a run directory (slug.csv, particles.parquet, run.json, VTK)"}
    for name in ("run", "check"):
        p = sub.add_parser(name, help=helps[name], description=helps[name])
        p.add_argument("case", help="case file (YAML, CGS units)")
        p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                       help="override a case key, e.g. --set dlm.h_cm=0.05 (repeatable)")
        p.add_argument("--max-memory-gib", type=float, default=None, metavar="GIB",
                       help="memory the run may use (default: what this machine has available)")
        if name == "run":
            p.add_argument("--out", required=True, help="run directory (new, empty, or an earlier dlm run)")
            mode = p.add_mutually_exclusive_group()
            mode.add_argument("--resume", action="store_true", help="continue from DIR/checkpoint.npz")
            mode.add_argument("--force", action="store_true",
                              help="replace a completed run in DIR (kept until the new run has finished)")
            p.add_argument("--threads", type=int, default=None, help="threads (default: case dlm.threads)")
            p.add_argument("--quiet", action="store_true", help="no progress line")
    return ap


def main(argv=None):
    args = build_parser().parse_args(argv)
    try:
        return {"run": cmd_run, "check": cmd_check}[args.command](args)
    except (CaseError, RunDirError) as exc:
        sys.stderr.write(f"dlm: error: {exc}\n")
        return 2


if __name__ == "__main__":
    sys.exit(main())
