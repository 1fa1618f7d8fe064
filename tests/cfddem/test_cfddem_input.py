"""Bad input is rejected before OpenFOAM or LIGGGHTS start, with a one-line error; momentum exchange."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.cfddem


def _cli(tmp_path, *sets, keep=True):
    out = tmp_path / "run"
    out.mkdir()
    if keep:
        (out / "keep.txt").write_text("x")
    proc = subprocess.run([sys.executable, "-m", "cfddem", "run", str(REPO / "cases/A.yaml"),
                           "--out", str(out), *[a for s in sets for a in ("--set", s)]],
                          cwd=REPO, capture_output=True, text=True, timeout=120)
    return proc, out


@pytest.mark.parametrize("sets, key", [
    (["cfddem.dt_s=0.002"], "cfddem.dt_s"),                     # DEM dt above 0.2 Rayleigh times
    (["cfddem.smoothing_length_cm=0.1"], "cfddem.smoothing_length_cm"),   # averages over < 1 particle
    (["cfddem.cell_size_cm=0.04"], "cfddem.cell_size_cm"),      # below the quadrature spacing d/4
    (["cfddem.cell_size_cm=2.0"], "cfddem.cell_size_cm"),       # box cannot be split so
    (["contact.restitution=1.5"], "contact.restitution"),
    (["cfddem.drag=stokes"], "cfddem.drag"),                    # schema choice
    (["cfddem.wall_layer=wallfunction"], "cfddem.wall_layer"),   # schema choice
    (["run.end_time_s=0.00015"], "run.end_time_s"),             # not whole steps
])
def test_bad_input_fails_before_start(tmp_path, sets, key):
    proc, out = _cli(tmp_path, *sets)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and key in lines[0], proc.stderr
    # nothing written, nothing started
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]


def test_momentum_exchange_is_conservative(tmp_path, solver_built):
    """Sum of drag forces on the particles = - sum of the fluid's momentum source (same state), to
    round-off, at every output time of a short case-A run (particles moving, walls, periodic)."""
    proc, out = _cli(tmp_path, "run.end_time_s=0.02", "run.output_interval_s=0.002", keep=False)
    assert proc.returncode == 0, proc.stderr
    import pandas as pd
    f = pd.read_csv(out / "case/series/fluid.csv")
    d = f[["drag_sum_x", "drag_sum_y", "drag_sum_z"]].to_numpy()
    s = f[["source_sum_x", "source_sum_y", "source_sum_z"]].to_numpy()
    scale = np.abs(d).max()
    assert scale > 1e-6            # a real exchange (N)
    assert np.abs(d + s).max() <= 1e-12 * scale
    slug = pd.read_csv(out / "slug.csv")
    parts = pd.read_parquet(out / "particles.parquet")
    assert np.isfinite(slug["min_gap_cm"]).all()              # every row has its particle frame
    assert parts["t_s"].nunique() == len(slug) and len(parts) == 72 * len(slug)
    assert np.allclose(slug["t_s"], np.round(slug["t_s"] / 0.002) * 0.002)
    info = json.loads((out / "run.json").read_text())
    assert info["exchange_check"]["relative"] <= 1e-12
    assert set(info["timings_s"]) >= {"cfd_s", "dem_s", "coupling_s"}


def test_initial_positions_are_the_case_files(tmp_path):
    """The LIGGGHTS data file holds exactly slugflow.case.particle_positions (cm -> m), by id."""
    from cfddem import casegen
    from slugflow.case import load_case, particle_positions
    case = load_case(REPO / "cases/A.yaml")
    casegen.generate(case, tmp_path)
    lines = (tmp_path / "particles.data").read_text().splitlines()
    atoms = lines[lines.index("Atoms") + 2:]
    data = np.array([[float(v) for v in ln.split()] for ln in atoms if ln.strip()])
    X = particle_positions(case)
    assert len(data) == len(X)
    assert np.array_equal(data[:, 0], np.arange(1, len(X) + 1))        # id = row + 1
    assert np.allclose(data[:, 4:7], X * 1e-2, rtol=0, atol=1e-15)
    assert np.allclose(data[:, 2], 2 * case["particles"]["radius_cm"] * 1e-2)
