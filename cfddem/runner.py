"""Run one validated case: generate, mesh, solve, convert.  Keeps the run directory consistent:
slug.csv (the file the pipeline waits for) is written only after a successful solve."""
from __future__ import annotations

import json
import os
import platform
import shutil
import subprocess
import time
from pathlib import Path

from slugflow import runio
from slugflow.case import positions_digest

from cfddem import build_info, casegen, postprocess


# the contact law LIGGGHTS runs (casegen.write_liggghts), recorded in run.json
CONTACT_MODEL = "liggghts"      # LIGGGHTS Hertz-Mindlin with tangential history


class RunError(RuntimeError):
    """The solver or a tool failed (message is one line)."""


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
        for line in proc.stdout:
            fh.write(line)
            if progress and not quiet and (line.startswith("t = ") or line.startswith("event")
                                           or line.startswith("LIGGGHTS:") or "FOAM FATAL" in line):
                print("[cfddem] " + line.rstrip(), flush=True)
        rc = proc.wait()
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


def run(case, out_dir, n_procs=1, overrides=(), case_file=None, quiet=False, inflow=None) -> int:
    # validate before anything else: nothing is written on bad input
    casegen.check_coupling(case, inflow)
    why = build_info.missing_reason()
    if why:
        raise RunError(why)
    out = Path(out_dir)
    case_dir = out / "case"
    out.mkdir(parents=True, exist_ok=True)
    for f in ("slug.csv", "particles.parquet", "run.json"):
        (out / f).unlink(missing_ok=True)
    if case_dir.exists():
        shutil.rmtree(case_dir)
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
        "simulator": "cfddem",
        "case": case,
        "case_file": str(case_file) if case_file else None,
        "overrides": list(overrides),
        "positions_sha256": positions_digest(case),    # slugflow.case: the same centres as dlm's
        "settings": {k: v for k, v in derived.items() if k != "states"},
        "grid_spacing_cm": list(derived["h_cm"]),          # per axis x, y, z
        "dt_s": {"mean": derived["dt"], "min": derived["dt"], "max": derived["dt"]},   # fixed CFD step
        "coupling_interval_steps": case["cfddem"]["coupling_interval"],
        "contact_model": CONTACT_MODEL,
        "event_states_si": derived["states"],
        "vans_form": "model A (Zhou et al. 2010 set II): -eps grad p in the fluid, -V_p grad p on "
                     "particles; gravity on particles' excess mass",
        "versions": {**build_info.versions(), "python": platform.python_version(),
                     **runio.package_versions(("numpy", "pandas", "pyarrow"))},
        "git_revision": runio.git_revision(),
        "n_procs": n_procs,
        "wall_time_s": time.time() - t0,
        "mesh_time_s": t_mesh,
        "solver_wall_s": t_solve,
        "timings_s": timings,
        "steps": timings.get("steps"),
        "ms_per_step": 1e3 * timings["wall_s"] / max(1, timings.get("steps", 1)),
        "exchange_check": _exchange_check(fluid),
    }
    runio.write_run_json(out / "run.json", info)
    runio.write_slug_csv(out / "slug.csv", slug_rows)     # last: the file that marks a run done
    if not quiet:
        print(f"[cfddem] done in {info['wall_time_s']:.1f} s (CFD {timings['cfd_s']:.1f} s, "
              f"DEM {timings['dem_s']:.1f} s, coupling {timings['coupling_s']:.1f} s) -> {out}",
              flush=True)
    return 0


def _exchange_check(fluid):
    """Largest |sum of particle drag + sum of fluid momentum source| relative to |drag| (N)."""
    import numpy as np
    d = fluid[["drag_sum_x", "drag_sum_y", "drag_sum_z"]].to_numpy()
    s = fluid[["source_sum_x", "source_sum_y", "source_sum_z"]].to_numpy()
    scale = max(float(np.abs(d).max()), 1e-300)
    return {"max_abs_residual_N": float(np.abs(d + s).max()), "max_abs_drag_N": float(np.abs(d).max()),
            "relative": float(np.abs(d + s).max() / scale)}
