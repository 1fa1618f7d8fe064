"""Run one validated case: generate, mesh, solve, convert.  Keeps the run directory consistent
(slugflow/rundir.py): run.json says "running" first and "completed" only after slug.csv and
particles.parquet of a successful solve; a completed run is replaced only with ``force``, and then
only once the new run has finished (it works in DIR/.next meanwhile)."""
from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import threading
import time
from pathlib import Path

from slugflow import runio
from slugflow.case import positions_digest
from slugflow.case import CaseError
from slugflow.rundir import RunDir

from cfddem import build_info, casegen, postprocess


# the contact law LIGGGHTS runs (casegen.write_liggghts), recorded in run.json
CONTACT_MODEL = "liggghts"      # LIGGGHTS Hertz-Mindlin with tangential history


class RunError(RuntimeError):
    """The solver or a tool failed (message is one line)."""


class Interrupted(RuntimeError):
    """SIGINT/SIGTERM during a run; ``code`` is the exit status (130 or 143)."""

    def __init__(self, message, code):
        super().__init__(message)
        self.code = code


RUN_FILES = ("slug.csv", "particles.parquet", "run.json")
RUN_DIRS = ("case",)
# OpenFOAM's memory per cell for this solver (mesh, about 15 volume fields, matrices), with margin;
# LIGGGHTS per particle (neighbour lists, per-atom arrays)
BYTES_PER_CELL = 4096
BYTES_PER_PARTICLE = 4096
MAX_CELLS = 50_000_000


def check(case, n_procs=1, inflow=None) -> str:
    """Everything `run` checks before it writes a file; returns the one-line summary of `check`."""
    d = casegen.check_coupling(case, inflow)
    check_resources(case, d, n_procs)
    n = d["n"]
    return (f"{case['name']}: ok | mesh {n[0]} x {n[1]} x {n[2]} cells ({', '.join(f'{h:.3g}' for h in d['h_cm'])} cm) | "
            f"{d['n_particles']} particles | dt {d['dt']:g} s, DEM dt {d['dt_dem']:g} s"
            + (f" (Rayleigh time {d['rayleigh_time_s']:.3g} s)" if d["rayleigh_time_s"] else "")
            + f" | Courant estimate {d['cfl_estimate']:.3g} | memory about {_size(memory_bytes(d))}"
            + f" | {n_procs} rank(s)")


def memory_bytes(derived) -> int:
    return 200 * 2 ** 20 + BYTES_PER_CELL * math.prod(derived["n"]) + BYTES_PER_PARTICLE * derived["n_particles"]


def _size(b):
    return f"{b / 2 ** 30:.3g} GiB" if b >= 2 ** 30 else f"{b / 2 ** 20:.0f} MB"


def check_resources(case, derived, n_procs):
    cores = os.cpu_count() or 1
    if not 1 <= n_procs <= cores:
        raise CaseError(f"--np = {n_procs}: must be in 1..{cores} (the cores of this machine)")
    cells = math.prod(derived["n"])
    L = case["domain"]["size_cm"]
    if n_procs > 1 and cells // n_procs < 8:
        raise CaseError(f"--np = {n_procs}: {cells} cells are too few for {n_procs} ranks")
    if n_procs > 1 and derived["n"][max(range(3), key=lambda a: L[a])] < n_procs:
        raise CaseError(f"--np = {n_procs}: the mesh has fewer cells along its longest axis than ranks")
    need = memory_bytes(derived)
    try:
        with open("/proc/meminfo") as fh:
            have = next(int(ln.split()[1]) * 1024 for ln in fh if ln.startswith("MemAvailable:"))
    except (OSError, StopIteration, ValueError):
        have = None
    if cells > MAX_CELLS or (have is not None and need > have):
        raise CaseError(f"{case['name']}: key 'cfddem.cell_size_cm' = {case['cfddem']['cell_size_cm']} cm: "
                        f"mesh of {cells} cells needs about {_size(need)}"
                        + (f", {_size(have)} available" if have is not None else "")
                        + f" (at most {MAX_CELLS} cells)")


def _env(cwd):
    env = dict(os.environ)
    env["PWD"] = str(Path(cwd).resolve())
    env.update(build_info.OPENFOAM_ENV)
    env.setdefault("OMPI_MCA_btl_vader_single_copy_mechanism", "none")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    return env


def _tool(cmd, case_dir, log_name, quiet=True, progress=False):
    log = Path(case_dir) / log_name
    with open(log, "w") as fh:
        proc = subprocess.Popen(cmd, cwd=case_dir, env=_env(case_dir), stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True, bufsize=1)
        try:
            for line in proc.stdout:
                fh.write(line)
                if progress and not quiet and (line.startswith("t = ") or line.startswith("event")
                                               or line.startswith("LIGGGHTS:") or "FOAM FATAL" in line):
                    print("[cfddem] " + line.rstrip(), flush=True)
            rc = proc.wait()
        except BaseException:          # a signal (Interrupted) or an error here: stop the tool too
            proc.terminate()
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
            raise
    if rc != 0:
        tail = [ln for ln in log.read_text(errors="replace").splitlines() if ln.strip()][-12:]
        dem_screen = Path(case_dir) / "log.liggghts.screen"
        if dem_screen.exists():   # LIGGGHTS reports its errors there, then aborts MPI
            tail += [ln for ln in dem_screen.read_text(errors="replace").splitlines()
                     if ln.startswith("ERROR")]
        why = next((ln.strip() for ln in reversed(tail) if "ERROR" in ln or "FATAL" in ln or "rror" in ln),
                   tail[-1].strip() if tail else "no output")
        raise RunError(f"{cmd[0] if cmd[0] != 'mpirun' else cmd[3]} failed (exit {rc}): {why} "
                       f"(see {log})")


def _decompose(case_dir, n_procs, case):
    # split along the longest axis (simple method), enough for periodic slabs
    L = case["domain"]["size_cm"]
    nd = [1, 1, 1]
    nd[max(range(3), key=lambda a: L[a])] = n_procs
    Path(case_dir, "system/decomposeParDict").write_text(
        casegen.FOAM_HEADER.format(cls="dictionary", loc="system", obj="decomposeParDict")
        + f"numberOfSubdomains {n_procs};\nmethod simple;\n"
          f"coeffs {{ n ({nd[0]} {nd[1]} {nd[2]}); delta 0.001; }}\n")
    _tool(["decomposePar", "-force"], case_dir, "log.decomposePar")


def run(case, out_dir, n_procs=1, overrides=(), case_file=None, quiet=False, inflow=None,
        force=False) -> int:
    # validate before anything else: nothing is written on bad input
    check(case, n_procs, inflow)
    # the run directory checks its path (no spaces, not a file) here and writes nothing until open()
    rd = RunDir(out_dir, "cfddem", RUN_FILES, RUN_DIRS, allow_spaces=False, resumable=False)
    why = build_info.missing_reason()
    if why:
        raise RunError(why)
    rd.open(force=force)
    base = {"simulator": "cfddem", "status": "running", "case": case,
            "git_revision": runio.git_revision(),
            "versions": {**build_info.versions(), **runio.package_versions(("numpy", "pandas", "pyarrow"))},
            **runio.provenance(case_file, overrides, n_procs=n_procs)}
    base["case_file"] = str(case_file) if case_file else None
    main = threading.current_thread() is threading.main_thread()          # signals: main thread only
    previous = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)} if main else {}

    def on_signal(signum, frame):
        raise Interrupted(f"interrupted by {signal.Signals(signum).name}", 128 + signum)

    try:
        for s in previous:
            signal.signal(s, on_signal)
        rd.write_status(base)
        _run(case, rd, base, n_procs, quiet, inflow)
    except (RunError, Interrupted, OSError) as exc:
        status = "interrupted" if isinstance(exc, Interrupted) else "failed"
        why = f"cannot write {exc.filename}: {exc.strerror}" if isinstance(exc, OSError) else str(exc)
        try:
            rd.write_status({**base, "status": status, "error": why, "ended_utc": runio.utc_now()})
        except OSError:
            pass
        if isinstance(exc, Interrupted):
            raise Interrupted(f"{why}; run.json status 'interrupted' in {rd.work}; rerun the same "
                              "command to start again (cfddem runs do not resume)", exc.code)
        if isinstance(exc, OSError):
            raise RunError(why)
        raise
    finally:
        for s, h in previous.items():
            signal.signal(s, h)
        try:
            rd.write_manifest("case")      # a later run removes only what this one wrote in case/
        except OSError:
            pass
        rd.close()
    return 0


def _run(case, rd, base, n_procs, quiet, inflow):
    out = rd.work
    case_dir = out / "case"
    t0 = time.time()
    derived = casegen.generate(case, case_dir, inflow)
    _tool(["blockMesh"], case_dir, "log.blockMesh")
    t_mesh = time.time() - t0
    if not quiet:
        n = derived["n"]
        print(f"[cfddem] {case['name']}: mesh {n[0]}x{n[1]}x{n[2]} cells, {derived['n_particles']} "
              f"particles, dt {derived['dt']:g} s (DEM {derived['dt_dem']:g} s), "
              f"end {case['run']['end_time_s']:g} s, {n_procs} rank(s)", flush=True)
    t1 = time.time()
    if n_procs > 1:
        _decompose(case_dir, n_procs, case)
        _tool(["mpirun", "-np", str(n_procs), str(build_info.SOLVER), "-parallel"],
              case_dir, "log.cfddemFoam", quiet=quiet, progress=True)
    else:
        _tool([str(build_info.SOLVER)], case_dir, "log.cfddemFoam", quiet=quiet, progress=True)
    t_solve = time.time() - t1
    fluid, slug_rows = postprocess.convert(case_dir / "series", out, case, write_slug=False)
    timings = json.loads((case_dir / "series/timings.json").read_text())
    info = {
        **base,
        "status": "completed",
        "positions_sha256": positions_digest(case),    # slugflow.case: the same centres as dlm's
        "settings": {k: v for k, v in derived.items() if k != "states"},
        "grid_spacing_cm": list(derived["h_cm"]),          # per axis x, y, z
        "dt_s": {"mean": derived["dt"], "min": derived["dt"], "max": derived["dt"]},   # fixed CFD step
        "coupling_interval_steps": case["cfddem"]["coupling_interval"],
        "contact_model": CONTACT_MODEL,
        "event_states_si": derived["states"],
        "vans_form": "model A (Zhou et al. 2010 set II): -eps grad p in the fluid, -V_p grad p on "
                     "particles; gravity on particles' excess mass",
        "wall_time_s": time.time() - t0,
        "mesh_time_s": t_mesh,
        "solver_wall_s": t_solve,
        "timings_s": timings,
        "steps": timings.get("steps"),
        "ms_per_step": 1e3 * timings["wall_s"] / max(1, timings.get("steps", 1)),
        "exchange_check": _exchange_check(fluid),
        "ended_utc": runio.utc_now(),
    }
    runio.write_slug_csv(out / "slug.csv", slug_rows)
    rd.write_status(info)                                 # last: "completed" marks the run done
    rd.promote()
    if not quiet:
        print(f"[cfddem] done in {info['wall_time_s']:.1f} s (CFD {timings['cfd_s']:.1f} s, "
              f"DEM {timings['dem_s']:.1f} s, coupling {timings['coupling_s']:.1f} s) -> {rd.out}",
              flush=True)


def _exchange_check(fluid):
    """Largest |sum of particle drag + sum of fluid momentum source| relative to |drag| (N)."""
    import numpy as np
    d = fluid[["drag_sum_x", "drag_sum_y", "drag_sum_z"]].to_numpy()
    s = fluid[["source_sum_x", "source_sum_y", "source_sum_z"]].to_numpy()
    scale = max(float(np.abs(d).max()), 1e-300)
    return {"max_abs_residual_N": float(np.abs(d + s).max()), "max_abs_drag_N": float(np.abs(d).max()),
            "relative": float(np.abs(d + s).max() / scale)}
