"""The axes dlm computes in (dlm/frame.py): the case turned so that its wall axes come last, and
turned back at the boundary.  Truths: the turned case is the case's own values permuted (events and
the spheres' numbering included); a field built from the case's coordinates comes back as that
field; and rotation invariance of the MAC scheme: a channel and a duct computed in the case's axes
and in the turned ones give the same slug series to round-off."""
from pathlib import Path

import numpy as np
import pytest

from dlm.frame import SolverFrame
from dlm.simulation import Simulation
from slugflow.case import load_case, particle_positions

CASES = Path(__file__).resolve().parents[2] / "cases"
# h = R/2 and the repulsion's range at the profile's 0.0375 cm, as in test_dlm_faults.py
COARSE = ["dlm.h_cm=0.05", "dlm.collision.range_h=0.75", "dlm.threads=1"]
EVENT = ["events=[{time_s: 0.01, set: {forcing.gravity_cm_s2: [-98.0, 0.0, 0.0], "
         "forcing.mean_pressure_gradient_dyn_cm3: [0.0, 0.0, 150.0]}}]"]


@pytest.mark.parametrize("boundaries, order", [
    (["wall", "periodic", "periodic"], (1, 2, 0)),
    (["wall", "wall", "periodic"], (2, 0, 1)),
    (["periodic", "periodic", "wall"], (0, 1, 2)),
    (["periodic"] * 3, (0, 1, 2))])
def test_walls_come_last(boundaries, order):
    fr = SolverFrame.walls_last({"domain": {"boundaries": boundaries}})
    assert fr.order == order
    assert [fr.order[b] for b in fr.back] == [0, 1, 2]


def test_the_turned_case_is_the_case_permuted():
    case = load_case(CASES / "A.yaml", ["particles.arrangement.jitter_cm=0.005",
                                        "particles.arrangement.seed=3", *EVENT])
    fr = SolverFrame.walls_last(case)
    turned = fr.case(case)
    for section, key in (("domain", "size_cm"), ("domain", "boundaries"),
                         ("forcing", "mean_pressure_gradient_dyn_cm3"), ("forcing", "gravity_cm_s2")):
        assert turned[section][key] == [case[section][key][a] for a in (1, 2, 0)], key
    new = turned["events"][0]["set"]
    assert new["forcing.gravity_cm_s2"] == [0.0, 0.0, -98.0]
    assert new["forcing.mean_pressure_gradient_dyn_cm3"] == [0.0, 150.0, 0.0]
    X = particle_positions(case)                                     # jittered, in the case's axes
    assert np.array_equal(particle_positions(turned), X[:, [1, 2, 0]])
    assert np.array_equal(fr.vectors_back(fr.vectors(X)), X)
    assert case["domain"]["boundaries"] == ["wall", "periodic", "periodic"]     # not changed


def test_fields_come_back_in_the_case_axes():
    """u_a = a + 10 x + 100 y + 1000 z at each component's own points, p = x + 2 y + 3 z, set on the
    solver's grid from the case coordinates those points have; fields() must return them on the case's
    grid exactly."""
    case = load_case(CASES / "A-duct.yaml", COARSE)
    sim = Simulation(case, threads=1)
    fr, g = sim.frame, sim.grid
    assert fr.order == (2, 0, 1)
    for i in range(3):
        s = np.meshgrid(*g.component_coords(i), indexing="ij")        # solver axes
        x, y, z = (s[fr.back[a]] for a in range(3))                    # case coordinates
        sim.u[i] = fr.order[i] + 10 * x + 100 * y + 1000 * z
    c = np.meshgrid(*(g.centres(fr.back[a]) for a in range(3)), indexing="ij")
    sim.p[...] = np.transpose(c[0] + 2 * c[1] + 3 * c[2], fr.order)
    grid, u, p, _ = sim.fields()
    assert grid.n == (36, 16, 72) and grid.walls == (True, True, False)
    for a in range(3):
        x, y, z = np.meshgrid(*grid.component_coords(a), indexing="ij")
        assert np.array_equal(u[a], a + 10 * x + 100 * y + 1000 * z), a
    x, y, z = np.meshgrid(*(grid.centres(a) for a in range(3)), indexing="ij")
    assert np.array_equal(p, x + 2 * y + 3 * z)


@pytest.mark.parametrize("name", ["A", "A-duct"])
def test_computing_in_turned_axes_changes_only_round_off(name):
    """The default scheme (surface markers, coupling, thesis repulsion), free spheres, and an event
    that changes gravity and the pressure gradient, for 40 steps: the same discrete problem in other
    axes differs only in the order of floating-point sums, so the slug series agree to round-off
    amplified over the steps (measured on A's production grid after 40 steps: 7e-12 of each
    column's largest value); 1e-9 leaves room and catches any axis-dependent term (a marker shell
    laid about another axis alone changes omega by 7e-4 within 0.1 s)."""
    case = load_case(CASES / f"{name}.yaml", COARSE + EVENT)
    series = []
    for frame in (SolverFrame(), None):
        sim = Simulation(case, threads=1, frame=frame)
        rows = []
        for _ in range(40):
            sim.forcing.apply_due(sim.t, 1e-12)
            dt, _ = sim.time_step_limit()
            sim.step(dt)
            rows.append(sim.slug_row(dt, 0.0))
        series.append(np.array(rows))
    assert sim.frame.order != (0, 1, 2) and sim.t > 0.02          # turned, and past the event
    a, b = series
    speed = np.abs(a[:, 4:7]).max()
    assert speed > 1.0                                             # the slug did move
    scale = np.maximum(np.abs(a).max(axis=0), 1e-3 * speed)
    assert np.all(np.abs(a - b) <= 1e-9 * scale), np.abs(a - b).max(axis=0) / scale


def test_an_event_is_reported_as_the_case_file_has_it(tmp_path):
    """The solver's copy of an event is turned; the progress line quotes the case's."""
    import io

    from dlm.runner import Runner
    case = load_case(CASES / "A.yaml", COARSE + ["run.end_time_s=0.012", "run.output_interval_s=0.004",
                                                 "run.field_output_interval_s=0.012", *EVENT])
    stream = io.StringIO()
    Runner(case, tmp_path / "r", threads=1, progress=True, stream=stream).run()
    assert "event at t = 0.01 s: {'forcing.gravity_cm_s2': [-98.0, 0.0, 0.0]" in stream.getvalue()
