"""Jittered initial positions (issue 14): validation of particles.arrangement.jitter_cm and seed, the
bound from the contact range, and both simulators starting from exactly the same centres."""
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from dlm.parts import Contact, Domain
from slugflow.case import (CaseError, arrangement_positions, contact_ranges_cm, jitter_limit_cm, load_case,
                           particle_positions, positions_digest, validate)

ROOT = Path(__file__).resolve().parents[2]
A = ROOT / "cases/A.yaml"


def jittered(path, jitter, seed=1, extra=()):
    return load_case(path, [f"particles.arrangement.jitter_cm={jitter}", f"particles.arrangement.seed={seed}",
                            *extra])


@pytest.mark.parametrize("value, why", [("-0.01", "must be >= 0"), ("abc", "expected a finite number"),
                                        ("[0.01]", "expected a finite number"), ("true", "expected a finite number"),
                                        ("0.02", "too large")])
def test_bad_jitter_is_refused_with_one_line(value, why):
    with pytest.raises(CaseError) as e:
        load_case(A, [f"particles.arrangement.jitter_cm={value}"])
    msg = str(e.value)
    assert "\n" not in msg and "'particles.arrangement.jitter_cm'" in msg and why in msg and " cm" in msg


@pytest.mark.parametrize("value, why", [("1.5", "expected an integer"), ("-1", "must be >= 0"),
                                        ("x", "expected an integer")])
def test_bad_seed_is_refused(value, why):
    with pytest.raises(CaseError, match=why):
        load_case(A, [f"particles.arrangement.seed={value}"])


def test_limit_of_case_a_is_the_row_gap_over_two():
    """Case A: the closest lattice neighbours are the rows in y, 0.8/3 cm apart (surface gap 0.0667 cm);
    two centres moving towards each other by `jitter` each close the gap by 2 jitter, so it stays above
    the thesis repulsion range rho = 1.5 x 0.025 cm while jitter <= (0.8/3 - 0.2 - rho)/2.  The wall
    (gap 0.04 cm, force below rho/2) allows more."""
    case = load_case(A)
    rho = 1.5 * 0.025
    assert contact_ranges_cm(case) == pytest.approx((rho, rho / 2))
    exact = (0.8 / 3 - 0.2 - rho) / 2
    assert jitter_limit_cm(case) == pytest.approx(exact, rel=1e-12)
    jittered(A, f"{exact * (1 - 1e-9)!r}")
    with pytest.raises(CaseError, match="allows at most 0.01458 cm"):
        jittered(A, f"{exact * (1 + 1e-6)!r}")
    # with the Hertz law (force on overlap only) the bound is the overlap: the y gap over two
    hertz = load_case(A, ["dlm.collision.model=hertz"])
    assert contact_ranges_cm(hertz) == (0.0, 0.0)
    assert jitter_limit_cm(hertz) == pytest.approx((0.8 / 3 - 0.2) / 2, rel=1e-12)


def test_bound_is_attained_by_the_worst_displacement():
    """Two spheres 0.3 cm apart along x between walls: the bound (0.3 - 0.2 - rho)/2 is exact (the
    worst case moves both towards each other along x), not a conservative estimate."""
    raw = {"name": "pair", "run": {"end_time_s": 1.0},
           "domain": {"size_cm": [2.0, 1.0, 1.0], "boundaries": ["wall", "periodic", "periodic"]},
           "fluid": {"viscosity_P": 1.0},
           "particles": {"radius_cm": 0.1, "arrangement": {"type": "list",
                                                           "positions_cm": [[0.85, 0.5, 0.5], [1.15, 0.5, 0.5]]}},
           "dlm": {"h_cm": 0.02, "collision": {"range_h": 1.0}}}
    case = validate(raw)
    assert jitter_limit_cm(case) == pytest.approx((0.3 - 0.2 - 0.02) / 2, rel=1e-12)


@pytest.mark.parametrize("name", ["A", "B", "A-duct"])
def test_every_seed_keeps_the_gaps_above_the_force_range(name):
    """100 seeds at 99.9 % of the bound: dlm's own gap computation (exact, all images) never finds a
    gap below the repulsion range, so no repulsion acts at t = 0 and no sphere overlaps."""
    path = ROOT / f"cases/{name}.yaml"
    limit = jitter_limit_cm(load_case(path))
    for seed in range(100):
        case = jittered(path, repr(0.999 * limit), seed)
        X = particle_positions(case)
        model = Contact.from_case(case, Domain.from_case(case), case["dlm"]["h_cm"]).model
        R = np.full(len(X), case["particles"]["radius_cm"])
        pair = model.geometry.pair_gap(X, R, model.range_cm)
        wall = model.geometry.wall_gap(X, R)
        assert pair >= model.range_cm and wall >= model.range_cm / 2, (seed, pair, wall)


def test_positions_are_deterministic_and_bounded():
    X0 = arrangement_positions(load_case(A))
    a, b, c = (particle_positions(jittered(A, 0.01, s)) for s in (1, 1, 2))
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert np.abs(a - X0).max() <= 0.01 and np.abs(a - X0).max() > 0.009      # uniform over [-j, j]
    # the draw is numpy's default_rng(seed).uniform(-j, j, (N, 3)) (documented, so reproducible elsewhere)
    ref = X0 + np.random.default_rng(1).uniform(-0.01, 0.01, X0.shape)
    assert np.array_equal(a, ref)
    assert positions_digest(jittered(A, 0.01, 1)) == positions_digest(jittered(A, 0.01, 1))
    assert positions_digest(jittered(A, 0.01, 1)) != positions_digest(jittered(A, 0.01, 2))
    # no jitter: the lattice, bit for bit, whatever the seed
    assert np.array_equal(particle_positions(load_case(A, ["particles.arrangement.seed=5"])), X0)


def test_periodic_components_are_wrapped():
    raw = {"name": "edge", "run": {"end_time_s": 1.0},
           "domain": {"size_cm": [1.0, 1.0, 1.0], "boundaries": ["wall", "periodic", "periodic"]},
           "fluid": {"viscosity_P": 1.0},
           "particles": {"radius_cm": 0.1, "arrangement": {"type": "list", "positions_cm": [[0.5, 0.0, 0.0]],
                                                           "jitter_cm": 0.05, "seed": 0}}}
    X = particle_positions(validate(raw))
    assert np.all((X[:, 1:] >= 0) & (X[:, 1:] < 1.0))


# ---------------------------------------------------------------------------------------------
# both simulators start from the same centres
# ---------------------------------------------------------------------------------------------
SHORT = ["dlm.h_cm=0.1", "dlm.collision.range_h=0.375", "dlm.threads=1", "run.end_time_s=0.0004",
         "run.output_interval_s=0.0002", "run.field_output_interval_s=0.0004", "dlm.dt_max_s=0.0002"]


@pytest.fixture(scope="module")
def dlm_run(tmp_path_factory):
    from dlm.runner import Runner
    case = jittered(A, 0.01, 3, SHORT)
    out = tmp_path_factory.mktemp("dlm")
    Runner(case, out, progress=False).run()
    return case, out


def t0_positions(run_dir):
    p = pd.read_parquet(Path(run_dir) / "particles.parquet")
    return p[p["t_s"] == 0].sort_values("id")[["x_cm", "y_cm", "z_cm"]].to_numpy()


@pytest.mark.slow
def test_dlm_starts_from_the_case_positions(dlm_run):
    case, out = dlm_run
    X = t0_positions(out)
    assert np.array_equal(X, particle_positions(case))                       # bit for bit
    assert np.abs(X - arrangement_positions(case)).max() > 0.005             # the jitter is in
    assert json.loads((out / "run.json").read_text())["positions_sha256"] == positions_digest(case)


@pytest.mark.slow
@pytest.mark.cfddem
def test_dlm_and_cfddem_start_from_the_same_positions(dlm_run, tmp_path):
    """cfddem's t = 0 particles.parquet equals dlm's to the 12 significant digits (in metres) of
    cfddemFoam's particle series, 1e-12 of the 3.6 cm box: < 1e-10 cm, 1e-8 of the 0.01 cm jitter."""
    from cfddem import build_info, runner
    if build_info.missing_reason():
        pytest.skip(build_info.missing_reason())
    case, dlm_out = dlm_run
    runner.run(case, tmp_path, quiet=True)
    X_cfd, X_dlm = t0_positions(tmp_path), t0_positions(dlm_out)
    assert np.abs(X_cfd - X_dlm).max() < 1e-10
    info = json.loads((tmp_path / "run.json").read_text())
    assert info["positions_sha256"] == json.loads((dlm_out / "run.json").read_text())["positions_sha256"]


@pytest.mark.parametrize("module", ["dlm.cli", "cfddem"])
def test_simulators_refuse_a_bad_jitter_and_write_nothing(module, tmp_path):
    import subprocess
    import sys
    out = tmp_path / "run"
    r = subprocess.run([sys.executable, "-m", module, "run", str(A), "--out", str(out),
                        "--set", "particles.arrangement.jitter_cm=0.05"], capture_output=True, text=True,
                       cwd=ROOT, timeout=120)
    assert r.returncode != 0 and not out.exists()
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "'particles.arrangement.jitter_cm' = 0.05 cm: too large" in lines[0]
