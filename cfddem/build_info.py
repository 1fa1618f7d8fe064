"""Where the build lives and whether it is usable."""
from __future__ import annotations

import hashlib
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


SOURCES = Path(__file__).resolve().parent / "src"


def sources_sha256(folder=SOURCES) -> str:
    """sha256 over the solver's sources, the same sum as cfddem/build.sh writes into BUILD_OK:
    sha256 of the lines "<sha256 of file>  <name>" of src/*.C and src/*.H in byte order of the names."""
    lines = "".join(f"{hashlib.sha256(p.read_bytes()).hexdigest()}  {p.name}\n"
                    for p in sorted(folder.glob("*.[CH]"), key=lambda p: p.name.encode()))
    return hashlib.sha256(lines.encode()).hexdigest()


def versions() -> dict:
    """Versions from the build stamp; cfddemFoam is the sha256 of the sources it was built from (a
    stamp older than that record gets the sources of this checkout, marked as such)."""
    out = {}
    if STAMP.exists():
        for line in STAMP.read_text().splitlines():
            if "=" in line:
                k, v = line.split("=", 1)
                out[k] = v
    built = out.pop("sources_sha256", None)
    out.pop("cfddemFoam", None)
    current = sources_sha256()
    if built:
        out["cfddemFoam"] = "sha256:" + built + ("" if built == current else
                                                 " (cfddem/src has changed since: rebuild)")
    else:
        out["cfddemFoam"] = f"sha256:{current} (sources of this checkout; the build stamp has no hash)"
    return out
