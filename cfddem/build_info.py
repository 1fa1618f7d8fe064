"""Where the build lives and whether it is usable."""
from __future__ import annotations

from pathlib import Path

BUILD_DIR = Path(__file__).resolve().parent / "build"
SOLVER = BUILD_DIR / "bin" / "cfddemFoam"
STAMP = BUILD_DIR / "BUILD_OK"
OPENFOAM_ENV = {"WM_PROJECT_DIR": "/usr/share/openfoam", "WM_PROJECT": "OpenFOAM",
                "WM_PROJECT_VERSION": "v1912"}


def missing_reason() -> str | None:
    """None if the solver is built, else a one-line reason."""
    if not STAMP.exists() or not SOLVER.exists():
        return f"cfddem solver not built ({SOLVER} or {STAMP.name} missing): run `bash cfddem/build.sh`"
    for tool in ("/usr/bin/blockMesh",):
        if not Path(tool).exists():
            return f"{tool} missing: install the Debian package openfoam (bash cfddem/build.sh does)"
    return None


def versions() -> dict:
    out = {}
    if STAMP.exists():
        for line in STAMP.read_text().splitlines():
            if "=" in line:
                k, v = line.split("=", 1)
                out[k] = v
    return out
