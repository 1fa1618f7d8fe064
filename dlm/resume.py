"""Reading a checkpoint for ``dlm run --resume``: every way a checkpoint can be damaged or not fit the
run is one line (``CheckpointError``) naming the file and what is wrong, before anything is written.

Checked: the file is a readable slugflow checkpoint (not truncated, not a directory, not random bytes,
the format marker), every key the runner needs is there with its type, the arrays have the shapes of
this case's grid and particles and hold finite numbers, the series agree with the output counters, the
case is the same (physics and numerics digest), and the run control is compatible: the same
``run.output_interval_s`` and ``run.field_output_interval_s`` (a changed interval would leave a gap or a
negative step in slug.csv), and ``run.end_time_s`` not before the checkpoint's time.
"""
from __future__ import annotations

import math
from numbers import Number

import numpy as np

from slugflow import runio
from slugflow.caseyaml import short

from .io.checkpoint import load_checkpoint
from .simulation import case_digest

TOP = ("digest", "sim", "rows", "frames", "n_out", "n_field", "wall", "dt_stats")
SIM = ("u", "p", "N_old", "have_old", "dt_old", "X", "U", "W", "t", "step", "forcing", "timers", "Lam", "lo")
REL_TOL = 1e-9


class CheckpointError(ValueError):
    """A checkpoint that cannot be resumed from; one line."""


def read_checkpoint(path, case, sim) -> dict:
    """The checkpoint's state, validated against ``case`` and the freshly built ``sim``."""
    def fail(why):
        raise CheckpointError(f"--resume: {path}: {why}")

    if path.is_dir():
        fail("is a directory, not a checkpoint file")
    try:
        s = load_checkpoint(path)
    except Exception as exc:             # zipfile, zlib, json, numpy and OS errors alike
        fail(f"damaged or not a checkpoint ({type(exc).__name__}: {short(str(exc))})")
    if not isinstance(s, dict):
        fail("damaged (its state is not a mapping)")
    missing = [k for k in TOP if k not in s] or [f"sim.{k}" for k in SIM if k not in (s.get("sim") or {})]
    if missing or not isinstance(s["sim"], dict):
        fail(f"damaged (missing {', '.join(missing) or 'sim'})")
    if s["digest"] != case_digest(case):
        fail("written for a different case (physics or numerics changed); start again with --force")
    st = s["sim"]
    try:                                            # checkpoints before dlm/frame.py: the case's axes
        axes = tuple(int(a) for a in st.get("axes", (0, 1, 2)))
    except (TypeError, ValueError):
        fail(f"damaged (sim.axes = {short(st['axes'])})")
    if axes != sim.frame.order:
        fail(f"written by a dlm computing in the axis order {list(axes)}, this one computes in "
             f"{list(sim.frame.order)} (dlm/frame.py); start again with --force")
    expect = {"u": sim.u.shape, "p": sim.p.shape, "N_old": sim.N_old.shape, "X": sim.X.shape,
              "U": sim.U.shape, "W": sim.W.shape}
    for key, shape in expect.items():
        a = st[key]
        if not isinstance(a, np.ndarray) or a.dtype.kind not in "fi":
            fail(f"damaged (sim.{key} is not a numeric array)")
        if a.shape != shape:
            fail(f"sim.{key} has shape {a.shape}, this case needs {shape} (grid or particles changed)")
        if not np.isfinite(a).all():
            fail(f"sim.{key} holds non-finite values (NaN or inf)")
    for key in ("t", "dt_old"):
        if not isinstance(st[key], Number) or not math.isfinite(float(st[key])):
            fail(f"damaged (sim.{key} = {short(st[key])})")
    for key in ("n_out", "n_field", "step"):
        v = s[key] if key != "step" else st[key]
        if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or v < 0:
            fail(f"damaged ({key} = {short(v)})")
    rows = np.asarray(s["rows"])
    ncol = len(runio.SLUG_COLUMNS)
    if rows.dtype.kind not in "fi" or rows.size % ncol or len(rows.reshape(-1, ncol)) != s["n_out"] \
            or not isinstance(s["frames"], list) or len(s["frames"]) != s["n_out"]:
        fail(f"damaged (its {rows.size // max(ncol, 1)} slug rows and {short(len(s['frames']))} particle frames "
             f"do not match n_out = {s['n_out']})")
    try:
        sim.restore(st)
    except (KeyError, TypeError, ValueError, IndexError, AttributeError) as exc:
        fail(f"damaged ({type(exc).__name__} restoring the state: {short(str(exc))})")
    _check_run_control(fail, s, rows.reshape(-1, ncol), case, float(st["t"]))
    return s


def _check_run_control(fail, s, rows, case, t):
    run = case["run"]
    saved = s.get("run") or {}
    if "output_interval_s" not in saved and len(rows) > 1:       # checkpoints before the key was saved
        saved = {"output_interval_s": float(rows[1, 0] - rows[0, 0])}
    for key in ("output_interval_s", "field_output_interval_s"):
        old = saved.get(key)
        if old is not None and abs(old - run[key]) > REL_TOL * max(abs(old), 1e-300):
            fail(f"key 'run.{key}' = {run[key]} s differs from the checkpoint's {old:g} s (slug.csv would get "
                 f"a gap or go back in time); resume with {old:g} s or start again with --force")
    if run["end_time_s"] < t - 1e-12:
        fail(f"key 'run.end_time_s' = {run['end_time_s']} s is before the checkpoint's time {t:.6g} s")
