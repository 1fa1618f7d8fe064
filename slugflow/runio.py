"""Run-directory formats shared by both simulators, so analysis/ treats dlm and cfddem alike.

A run directory holds
  slug.csv            one row per output time, columns SLUG_COLUMNS (CGS units in the names)
  particles.parquet   per-particle states at output times, columns PARTICLE_COLUMNS (long format)
  run.json            resolved case, versions, git revision, wall time, step count, ms/step
Files are written atomically (temporary file + rename), so a killed run never leaves a half file.
"""
from __future__ import annotations

import datetime
import hashlib
import io
import json
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

SLUG_COLUMNS = [
    "t_s",
    "com_x_cm", "com_y_cm", "com_z_cm",            # centre of mass (unwrapped), thesis ch. 5
    "vel_x_cm_s", "vel_y_cm_s", "vel_z_cm_s",      # mean translational velocity
    "omega_x_1_s", "omega_y_1_s", "omega_z_1_s",   # mean angular velocity
    "min_gap_cm",                                  # smallest surface gap (particle-particle or wall)
    "fluid_flux_cm3_s",                            # volume flux through a section normal to the flow
    "max_div_1_s",                                 # max |div u| after the projection
    "dt_s",                                        # time step in use
]

PARTICLE_COLUMNS = [
    "t_s", "id",
    "x_cm", "y_cm", "z_cm",                        # unwrapped centre
    "vx_cm_s", "vy_cm_s", "vz_cm_s",
    "wx_1_s", "wy_1_s", "wz_1_s",
    "radius_cm", "density_g_cm3",
]


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def atomic_write_bytes(path, data: bytes):
    """Write ``data`` to ``path`` through a temporary file and a rename, with the mode an ordinary
    open() would give (0666 less the umask; mkstemp alone would give 0600)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix="." + path.name + ".")
    try:
        os.fchmod(fd, 0o666 & ~_umask())
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write_text(path, text: str):
    atomic_write_bytes(path, text.encode())


def write_slug_csv(path, rows):
    """rows: iterable of dicts (or sequences in SLUG_COLUMNS order)."""
    lines = [",".join(SLUG_COLUMNS)]
    for r in rows:
        vals = [r[c] for c in SLUG_COLUMNS] if isinstance(r, dict) else list(r)
        lines.append(",".join(f"{float(v):.10g}" for v in vals))
    atomic_write_text(path, "\n".join(lines) + "\n")


def write_particles(path, frames):
    """frames: list of dicts of equal-length arrays keyed by PARTICLE_COLUMNS."""
    import pandas as pd
    if frames:
        df = pd.concat([pd.DataFrame({c: np.asarray(f[c]) for c in PARTICLE_COLUMNS})
                        for f in frames], ignore_index=True)
    else:
        df = pd.DataFrame({c: [] for c in PARTICLE_COLUMNS})
    df["id"] = df["id"].astype("int64")
    buf = io.BytesIO()
    df.to_parquet(buf, index=False)
    atomic_write_bytes(path, buf.getvalue())


def slug_metrics(X, U, W):
    """Centre of mass and mean velocities of the slug (thesis ch. 5: mean of the particle x_i)."""
    if len(X) == 0:
        return np.zeros(3), np.zeros(3), np.zeros(3)
    return X.mean(0), U.mean(0), W.mean(0)


def git_revision(cwd=None, exclude=()) -> str:
    """Short revision of the checkout holding cwd (default: this package), with -dirty for uncommitted
    changes to tracked files outside the paths in exclude (e.g. a folder a command is about to replace)."""
    cwd = cwd or Path(__file__).parent
    git = lambda *a: subprocess.run(["git", *a], cwd=cwd, capture_output=True, text=True,
                                    timeout=10).stdout.strip()
    try:
        rev = git("rev-parse", "--short=12", "HEAD")
        if not rev:
            return "unknown"
        skip = [f":(exclude){Path(p).resolve()}" for p in exclude]
        dirty = git("status", "--porcelain", "--untracked-files=no", "--", git("rev-parse", "--show-toplevel"), *skip)
        return rev + ("-dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def package_versions(names=("numpy", "scipy", "numba", "pandas", "pyarrow")) -> dict:
    from importlib.metadata import PackageNotFoundError, version
    out = {}
    for n in names:
        try:
            out[n] = version(n)
        except PackageNotFoundError:
            out[n] = None
    return out


def utc_now() -> str:
    return datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


def file_sha256(path) -> str | None:
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return None


def provenance(case_file, overrides, **extra) -> dict:
    """What run.json records about how a run was started (both simulators)."""
    return {
        "case_file": str(Path(case_file).resolve()) if case_file else None,
        "case_file_sha256": file_sha256(case_file) if case_file else None,
        "overrides": list(overrides or []),
        "command": [os.path.basename(sys.argv[0])] + sys.argv[1:],
        "python": platform.python_version(),
        "host": platform.node(),
        "started_utc": utc_now(),
        **extra,
    }


def write_run_json(path, info: dict):
    atomic_write_text(path, json.dumps(info, indent=2, default=_json_default) + "\n")


def _json_default(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o))
