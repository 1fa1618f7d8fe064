"""The run loop (dlm/runner.py) and its callbacks (dlm/callbacks.py): each guard stops the run with
its message (step and time named) through `dlm run` (exit 3, checkpoint kept), the statistics count
what they should, and the output schedule hits every stop time exactly without sliver steps."""
import json
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from dlm.callbacks import (Every, FiniteValues, MinimumTimeStep, OverlapRunaway, OverlapStatistics,
                           TimeStepStatistics, new_statistics)
from dlm.cli import main
from dlm.runner import OutputSchedule
from dlm.simulation import Simulation, SimulationError

CASE_A = Path(__file__).resolve().parents[2] / "cases" / "A.yaml"
FAST = ["dlm.h_cm=0.1", "run.end_time_s=0.004", "run.output_interval_s=0.002",
        "run.field_output_interval_s=0.004", "dlm.threads=1"]


def run_cli(out, extra=()):
    args = ["run", str(CASE_A), "--out", str(out), "--quiet"]
    for s in FAST + list(extra):
        args += ["--set", s]
    return main(args)


def fake_sim(**kw):
    base = dict(step_count=7, t=0.0125, last_max_div=0.0, U=np.zeros((2, 3)), min_gap=lambda: 0.01)
    base.update(kw)
    return SimpleNamespace(**base)


# ---------------------------------------------------------------------------------------------
# guards, one by one
# ---------------------------------------------------------------------------------------------
def test_minimum_time_step_guard():
    MinimumTimeStep(1e-7).before_step(fake_sim(), 2e-7)          # above: nothing
    with pytest.raises(SimulationError, match=r"CFL violation at step 7, t = 0.0125 s: dt = 5e-08 s "
                                              r"< dlm.dt_min_s = 1e-07 s"):
        MinimumTimeStep(1e-7).before_step(fake_sim(), 5e-8)


@pytest.mark.parametrize("bad", [dict(last_max_div=math.nan),
                                 dict(U=np.array([[0.0, math.inf, 0.0], [0, 0, 0]]))])
def test_finite_values_guard(bad):
    FiniteValues().after_step(fake_sim(), 1e-3, "cfl")
    with pytest.raises(SimulationError, match=r"non-finite values at step 7, t = 0.0125 s"):
        FiniteValues().after_step(fake_sim(**bad), 1e-3, "cfl")


def test_overlap_runaway_guard_and_statistics():
    R = np.array([0.1, 0.08])
    guard = OverlapRunaway.half_smallest_radius(R)
    assert guard.limit == pytest.approx(0.04)
    stats = new_statistics()
    count = OverlapStatistics(stats)
    for gap in (0.01, -0.01, -0.03):
        sim = fake_sim(min_gap=lambda g=gap: g)
        count.after_step(sim, 1e-3, "cfl")
        guard.after_step(sim, 1e-3, "cfl")
    assert stats["overlap_steps"] == 2 and stats["deepest_overlap_cm"] == pytest.approx(0.03)
    with pytest.raises(SimulationError, match=r"runaway overlap at step 7, t = 0.0125 s: smallest gap "
                                              r"-0.05 cm < -0.04 cm \(half the smallest radius\)"):
        guard.after_step(fake_sim(min_gap=lambda: -0.05), 1e-3, "cfl")
    assert math.isinf(OverlapRunaway.half_smallest_radius(np.zeros(0)).limit)


def test_time_step_statistics_and_cadence():
    stats = new_statistics()
    ts = TimeStepStatistics(stats)
    for dt, lim in ((1e-3, "dt_max"), (4e-4, "cfl"), (2e-4, "clipped")):
        ts.after_step(fake_sim(), dt, lim)
    assert (stats["min"], stats["max"]) == (2e-4, 1e-3) and stats["sum"] == pytest.approx(1.6e-3)
    assert (stats["cfl"], stats["dt_max"], stats["clipped"]) == (1, 1, 1)
    calls = []
    every3 = Every(lambda sim, dt, lim: calls.append(sim.step_count), every=3)
    for n in range(1, 10):
        if every3.due(n):
            every3.after_step(fake_sim(step_count=n), 1e-3, "cfl")
    assert calls == [3, 6, 9]


# ---------------------------------------------------------------------------------------------
# guards in a run: `dlm run` stops with exit 3 and the message, the checkpoint stays
# ---------------------------------------------------------------------------------------------
def test_run_stops_below_dt_min(tmp_path, capsys):
    # dt_min above dt_max is refused as input; a tiny CFL number drives the limit below dt_min at step 1
    assert run_cli(tmp_path / "r", ["dlm.dt_min_s=0.0009", "dlm.cfl=0.0001"]) == 3
    err = capsys.readouterr().err
    assert "dlm: error: CFL violation at step 1, t = 0.001 s: dt = " in err and "< dlm.dt_min_s = 0.0009 s" in err
    # the message says what is true (no checkpoint before step 500), run.json says "failed"
    assert "no checkpoint was written" in err and not (tmp_path / "r" / "checkpoint.npz").exists()
    assert json.loads((tmp_path / "r" / "run.json").read_text())["status"] == "failed"


def test_run_stops_on_nan_and_on_runaway_overlap(tmp_path, capsys, monkeypatch):
    real_step = Simulation.step

    def nan_at_step_2(self, dt, measure_div=False):
        real_step(self, dt, measure_div)
        if self.step_count == 2:
            self.U[0, 0] = math.nan

    monkeypatch.setattr(Simulation, "step", nan_at_step_2)
    assert run_cli(tmp_path / "nan") == 3
    assert "dlm: error: non-finite values at step 2, t = 0.002 s" in capsys.readouterr().err

    monkeypatch.setattr(Simulation, "step", real_step)
    monkeypatch.setattr(Simulation, "min_gap", lambda self: -0.06 if self.step_count >= 3 else 0.01)
    assert run_cli(tmp_path / "overlap") == 3
    err = capsys.readouterr().err
    assert "dlm: error: runaway overlap at step 3, t = 0.003 s: smallest gap -0.06 cm < -0.05 cm" in err


# ---------------------------------------------------------------------------------------------
# the output schedule
# ---------------------------------------------------------------------------------------------
def test_schedule_hits_stop_times_without_slivers():
    s = OutputSchedule({"output_interval_s": 0.01, "field_output_interval_s": 0.025, "end_time_s": 0.05})
    s.n_out, s.n_field = 1, 1
    assert s.clip(0.0, 0.004, "cfl", math.inf) == (0.004, "cfl")          # far from a stop
    assert s.clip(0.008, 0.004, "cfl", math.inf) == pytest.approx((0.002, "clipped"))   # reaches it
    dt, lim = s.clip(0.005, 0.004, "cfl", math.inf)                     # 1.5 dt would pass it
    assert lim == "clipped" and dt == pytest.approx(0.0025)
    assert s.clip(0.0, 0.004, "dt_max", 0.003) == (0.003, "clipped")    # an event comes first
    assert s.output_due(0.01) and not s.output_due(0.0101)
    # a whole run of constant proposals lands on every output time exactly
    t, hits = 0.0, []
    s = OutputSchedule({"output_interval_s": 0.01, "field_output_interval_s": 0.025, "end_time_s": 0.05})
    s.n_out = s.n_field = 1
    while t < 0.05 - 1e-12:
        dt, _ = s.clip(t, 0.0037, "cfl", math.inf)
        assert dt > 0.4 * 0.0037 or abs(t + dt - 0.025) < 1e-12 or s.output_due(t + dt)
        t += dt
        if s.output_due(t):
            hits.append(round(t, 12))
            s.n_out += 1
        if s.field_output_due(t):
            s.n_field += 1
    assert hits == [0.01, 0.02, 0.03, 0.04, 0.05] and s.n_field == 3
