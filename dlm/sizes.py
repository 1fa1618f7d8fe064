"""Memory a dlm run will need, estimated from the case before anything is allocated.

Per grid cell the solver keeps about 23 float64 arrays (velocity, its advection terms at two steps, the
next velocity, pressure, divergence, indicator, multiplier memory, the fast solvers' work arrays):
measured with tracemalloc on case A, the peak grows by 184 bytes per cell between h = 0.05 and 0.025 cm;
we take 250.  Per particle the footprint holds about 12 numbers per velocity point within R + 2h.
The process itself (Python, numpy, scipy, numba and their compiled kernels) takes about 150 MB.
The implicit coupling keeps, per iteration, a response field and its potential (4 float64 per cell)
and, once, its lists of footprint points (15 numbers each, room for three boxes of side 2R/h + 3.5
cells per particle): on case A with 4 iterations the peak RSS grows by 81 MB (bench/dlm_bench.py),
the estimate by 78 MB.  The markers' own arrays are smaller than these lists.
"""
from __future__ import annotations

import math
import os

BYTES_PER_CELL = 250
BYTES_PER_FOOTPRINT_POINT = 12 * 8 * 3
BASE_BYTES = 150 * 2 ** 20
BYTES_PER_CELL_PER_COUPLING_ITERATION = 4 * 8
BYTES_PER_COUPLING_POINT = 15 * 8


def estimate_bytes(grid, n_particles, radius_cm, coupling_iterations=0) -> int:
    cells = math.prod(grid.n)
    reach = radius_cm / grid.h + 2
    footprint = 4 / 3 * math.pi * reach ** 3
    need = BASE_BYTES + BYTES_PER_CELL * cells + BYTES_PER_FOOTPRINT_POINT * footprint * n_particles
    if coupling_iterations:
        box = 3 * (2 * radius_cm / grid.h + 3.5) ** 3
        need += (BYTES_PER_CELL_PER_COUPLING_ITERATION * cells * coupling_iterations
                 + BYTES_PER_COUPLING_POINT * box * n_particles)
    return int(need)


def available_bytes() -> int | None:
    """MemAvailable of this machine (Linux), or None where unknown."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def gib(n) -> str:
    return f"{n / 2 ** 30:.3g} GiB" if n >= 2 ** 30 else f"{n / 2 ** 20:.0f} MB"
