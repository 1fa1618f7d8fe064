"""Sizes are checked before anything is allocated: the overlap check of a 15 625-sphere lattice uses a
k-d tree (not an N x N array), and `dlm check` estimates the memory of the grid and refuses what does
not fit (the issue's h = 0.0001 cm: 18000 x 8000 x 36000 cells)."""
import time
import tracemalloc
from pathlib import Path

from dlm.cli import main
from slugflow.case import closest_overlap, load_case

ROOT = Path(__file__).resolve().parents[2]
CASE_A = str(ROOT / "cases" / "A.yaml")


def test_large_lattice_overlap_check_is_cheap():
    sets = ["domain.size_cm=[6.4, 6.4, 6.4]", "particles.arrangement.counts=[25, 25, 25]",
            "particles.arrangement.spacing_cm=[0.25, 0.25, 0.25]",
            "particles.arrangement.first_center_cm=[0.15, 0.1, 0.1]"]
    tracemalloc.start()
    t0 = time.perf_counter()
    case = load_case(CASE_A, sets)
    elapsed = time.perf_counter() - t0
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert case["particles"]["arrangement"]["counts"] == [25, 25, 25]
    assert peak < 100 * 2 ** 20 and elapsed < 20          # the N x N check took 5.5 GiB
    # and it still finds an overlap, across the periodic boundary too
    import numpy as np
    X = np.array([[0.5, 0.05, 1.0], [0.5, 0.75, 1.0], [1.2, 0.4, 2.0]])
    i, j, d = closest_overlap(X, 0.2, [1.8, 0.8, 3.6], [True, False, False])
    assert (i, j) == (0, 1) and abs(d - 0.1) < 1e-12
    assert closest_overlap(X, 0.2, [1.8, 0.8, 3.6], [True, True, False]) is None


def test_check_refuses_a_grid_that_does_not_fit(capsys):
    assert main(["check", CASE_A, "--set", "dlm.h_cm=0.0001"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "grid 18000 x 8000 x 36000 needs about" in err and "TiB" not in err
    assert main(["check", CASE_A, "--max-memory-gib", "0.1"]) == 2
    assert "available" in capsys.readouterr().err
    assert main(["check", CASE_A]) == 0
    assert "memory about" in capsys.readouterr().out
