"""dlm command line: bad input gets a one-line error and writes nothing; resume reproduces an
uninterrupted run bit for bit; the run directory holds every promised output."""
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from dlm.cli import main
from slugflow.runio import PARTICLE_COLUMNS, SLUG_COLUMNS

ROOT = Path(__file__).resolve().parents[2]
CASE_A = ROOT / "cases" / "A.yaml"
SMOKE = ["dlm.h_cm=0.1", "run.output_interval_s=0.002", "run.field_output_interval_s=0.004",
         "dlm.threads=1"]


def args_for(out, end, extra=()):
    a = ["run", str(CASE_A), "--out", str(out), "--quiet", "--set", f"run.end_time_s={end}"]
    for s in SMOKE + list(extra):
        a += ["--set", s]
    return a


@pytest.mark.parametrize("override,needle", [
    ("fluid.viscosity_P=-1", "'fluid.viscosity_P' = -1.0 P: must be > 0"),
    ("fluid.viscosity_P=abc", "'fluid.viscosity_P' = 'abc' P: expected a finite number"),
    ("fluid.density_g_cm3=0", "'fluid.density_g_cm3' = 0.0 g/cm^3: must be > 0"),
    ("particles.density_g_cm3=-2", "'particles.density_g_cm3' = -2.0 g/cm^3: must be > 0"),
    ("fluid.colour=red", "'fluid.colour'"),
    ("dlm.h_cm=0.07", "'dlm.h_cm' = 0.07 cm: does not divide"),
    ("particles.arrangement.first_center_cm=[0.05,0.1,0.5]", "overlaps the wall"),
    ("particles.arrangement.first_center_cm=[0.14,0.1,3.0]", "centre outside the periodic box"),
    ("particles.arrangement.spacing_cm=[0.28,0.15,0.28]", "overlaps particle"),
    ("domain.boundaries=[wall,periodic,slip]", "'domain.boundaries'"),
    ("run.end_time_s=0", "'run.end_time_s' = 0.0 s: must be > 0"),
    ("dlm.collision.model=hertz & dlm.collision.position_update=thesis", "'dlm.collision.position_update'"),
])
def test_bad_input_one_line_error_nothing_written(tmp_path, capsys, override, needle):
    out = tmp_path / "run"
    sets = [a for o in override.split(" & ") for a in ("--set", o)]
    rc = main(["run", str(CASE_A), "--out", str(out)] + sets)
    err = capsys.readouterr().err.strip()
    assert rc == 2
    assert needle in err, err
    assert len(err.splitlines()) == 1
    assert not out.exists()
    assert main(["check", str(CASE_A)] + sets) == 2


def test_unknown_key_in_file(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text(CASE_A.read_text() + "\nsolver: fast\n")
    assert main(["check", str(bad)]) == 2
    assert "key 'solver'" in capsys.readouterr().err


def test_hertz_contact_runs(tmp_path):
    """The matched-contact model (dlm/particles/hertz.py) plugs into the integrator."""
    assert main(args_for(tmp_path / "h", 0.004, ["dlm.collision.model=hertz"])) == 0
    slug = pd.read_csv(tmp_path / "h" / "slug.csv")
    assert np.isfinite(slug.to_numpy()).all() and (slug["vel_z_cm_s"].iloc[-1] < 0)


def test_check_prints_reynolds(capsys):
    assert main(["check", str(CASE_A)]) == 0
    out = capsys.readouterr().out
    assert "Re (thesis formula) = 4.05" in out


def test_run_outputs_and_resume_is_bitwise_identical(tmp_path, monkeypatch):
    full, part = tmp_path / "full", tmp_path / "part"
    end = 0.012
    assert main(args_for(full, end, ["dlm.checkpoint_every_steps=4"])) == 0

    # the same run killed after step 9 (the last checkpoint is at step 8), then resumed
    import dlm.simulation as simmod
    real_step = simmod.Simulation.step

    def dying_step(self, dt, measure_div=False):
        if self.step_count == 9:
            raise KeyboardInterrupt("simulated kill")
        return real_step(self, dt, measure_div)

    monkeypatch.setattr(simmod.Simulation, "step", dying_step)
    with pytest.raises(KeyboardInterrupt):
        main(args_for(part, end, ["dlm.checkpoint_every_steps=4"]))
    monkeypatch.setattr(simmod.Simulation, "step", real_step)
    assert (part / "checkpoint.npz").exists()
    assert json.loads((part / "run.json").read_text())["status"] == "running"     # never "completed"
    assert main(args_for(part, end, ["dlm.checkpoint_every_steps=4"]) + ["--resume"]) == 0

    assert (full / "slug.csv").read_bytes() == (part / "slug.csv").read_bytes()
    pf, pp = pd.read_parquet(full / "particles.parquet"), pd.read_parquet(part / "particles.parquet")
    pd.testing.assert_frame_equal(pf, pp, check_exact=True)
    info_f = json.loads((full / "run.json").read_text())
    info_p = json.loads((part / "run.json").read_text())
    assert info_f["steps"] == info_p["steps"] and info_p["resumed"]

    # the promised outputs
    slug = pd.read_csv(full / "slug.csv")
    assert list(slug.columns) == SLUG_COLUMNS
    assert np.allclose(slug["t_s"], np.arange(0, end + 1e-9, 0.002))
    assert list(pf.columns) == PARTICLE_COLUMNS and pf["t_s"].nunique() == len(slug)
    for key in ("case", "git_revision", "versions", "wall_time_s", "steps", "ms_per_step"):
        assert key in info_f
    assert (full / "fluid.pvd").exists() and (full / "particles.pvd").exists()
    assert len(list((full / "vtk").glob("fluid_*.vtr"))) == 4          # t = 0, 0.004, 0.008, 0.012
    # divergence right after the projection is round-off: max|div u| h / max|u| < 1e-10
    umax = np.abs(pf[["vx_cm_s", "vy_cm_s", "vz_cm_s"]]).to_numpy().max()
    assert (slug["max_div_1_s"] * 0.1 / max(umax, 1e-30)).max() < 1e-10


def test_resume_refuses_a_changed_case(tmp_path, capsys):
    out = tmp_path / "r"
    assert main(args_for(out, 0.004)) == 0
    rc = main(args_for(out, 0.008, ["fluid.viscosity_P=2"]) + ["--resume"])
    assert rc == 2          # a checkpoint that does not fit the case: bad input, nothing written
    assert "different case" in capsys.readouterr().err


def test_blow_up_stops_with_step_and_time(tmp_path, capsys):
    """An unstable time step (CFL far above 1, inviscid-ish fluid) must stop the run with a
    message naming the step and time, and say truthfully whether a checkpoint was kept (the regime
    guards of dlm/guards.py catch this one at its first step, before any checkpoint)."""
    out = tmp_path / "boom"
    rc = main(args_for(out, 0.5, ["dlm.cfl=40", "dlm.dt_max_s=0.05", "fluid.viscosity_P=0.0001",
                                  "forcing.mean_pressure_gradient_dyn_cm3=[0,0,5000]",
                                  "dlm.checkpoint_every_steps=2", "dlm.collision.model=none"]))
    err = capsys.readouterr().err
    assert rc == 3, err
    assert "at step" in err and "t =" in err
    assert ("kept in" in err) == (out / "checkpoint.npz").exists()
    assert "no checkpoint was written" in err or "kept in" in err
