"""mpirun -np 2 (OpenFOAM decomposed along the longest axis, LIGGGHTS' own decomposition) gives
the serial result up to solver tolerances and summation order."""
import numpy as np
import pytest

from cfddem import runner
from slugflow.case import load_case
from pathlib import Path

import pandas as pd

pytestmark = pytest.mark.cfddem
REPO = Path(__file__).resolve().parents[2]


def test_two_ranks_match_serial(tmp_path, solver_built):
    case = load_case(REPO / "cases/A.yaml", ["run.end_time_s=0.05", "run.output_interval_s=0.01"])
    slugs = []
    for n in (1, 2):
        runner.run(case, tmp_path / f"np{n}", n_procs=n, quiet=True)
        slugs.append(pd.read_csv(tmp_path / f"np{n}" / "slug.csv"))
    a, b = slugs
    assert len(a) == len(b)
    for col in ("com_x_cm", "com_z_cm", "vel_z_cm_s", "fluid_flux_cm3_s"):
        scale = max(np.abs(a[col]).max(), 1e-12)
        assert np.abs(a[col] - b[col]).max() <= 1e-5 * scale, col
    pa = pd.read_parquet(tmp_path / "np1/particles.parquet")
    pb = pd.read_parquet(tmp_path / "np2/particles.parquet")
    assert (pa["id"].to_numpy() == pb["id"].to_numpy()).all()
    assert np.abs(pa["z_cm"] - pb["z_cm"]).max() < 1e-6
