"""Simulation (dlm/simulation.py) and its typed parts (dlm/parts.py): step() runs the named
sub-steps in the scheme's order and times each; the time-step controller; the contact model is the
one the case names, built from the registry."""
import math
from pathlib import Path

import numpy as np
import pytest

from dlm.parts import Contact, Domain, TimeStepController
from dlm.particles import CONTACT_MODELS, HertzContact, NoContact, ThesisRepulsion
from dlm.simulation import SUBSTEPS, Simulation
from slugflow.case import load_case

CASE_A = Path(__file__).resolve().parents[2] / "cases" / "A.yaml"
SMALL = ["dlm.h_cm=0.1", "dlm.threads=1"]
ORDER = ["_move_particles", "_advect", "_viscous", "_project", "_couple", "_constrain", "_update_positions"]


def small_case(extra=()):
    return load_case(CASE_A, SMALL + list(extra))


def record_calls(sim, monkeypatch):
    calls = []
    for name in ORDER:
        real = getattr(sim, name)

        def wrapped(*a, _real=real, _name=name, **k):
            calls.append(_name)
            return _real(*a, **k)
        monkeypatch.setattr(sim, name, wrapped)
    return calls


def test_step_runs_the_sub_steps_in_order(monkeypatch):
    sim = Simulation(small_case(), threads=1)
    calls = record_calls(sim, monkeypatch)
    X0 = sim.X.copy()
    sim.step(1e-3)
    sim.step(1e-3)
    assert calls == ORDER * 2
    assert sim.step_count == 2 and sim.t == pytest.approx(2e-3)
    assert set(sim.timers) == set(SUBSTEPS) and all(v > 0 for v in sim.timers.values())
    assert np.any(sim.X != X0)                                # the particles moved (sub-step 6)


def test_step_without_particles_skips_the_particle_sub_steps(monkeypatch):
    sim = Simulation(small_case(["particles.arrangement.type=none"]), threads=1)
    calls = record_calls(sim, monkeypatch)
    sim.step(1e-3)
    assert calls == ORDER[1:4]


def test_time_step_controller():
    c = TimeStepController(cfl=0.4, h=0.05, dt_max=1e-3, dt_min=1e-7)
    assert c.limit(100.0) == (pytest.approx(0.4 * 0.05 / 100.0), "cfl")
    assert c.limit(10.0) == (1e-3, "dt_max")
    assert c.limit(0.0) == (1e-3, "dt_max")
    sim = Simulation(small_case(["dlm.cfl=0.2", "dlm.dt_max_s=5e-4"]), threads=1)
    assert sim.time_step == TimeStepController(0.2, 0.1, 5e-4, 1e-7)
    sim.U[0] = [0.0, 0.0, 100.0]                              # particle speed bounds dt
    assert sim.time_step_limit() == (pytest.approx(0.2 * 0.1 / 100.0), "cfl")


@pytest.mark.parametrize("name, cls", [("thesis", ThesisRepulsion), ("hertz", HertzContact),
                                       ("none", NoContact)])
def test_contact_model_from_the_case_name(name, cls):
    assert CONTACT_MODELS[name] is cls
    case = small_case([f"dlm.collision.model={name}", "dlm.collision.substeps=7",
                       "cfddem.young_modulus_softening=0.5"])
    contact = Contact.from_case(case, Domain.from_case(case), 0.1)
    assert isinstance(contact.model, cls) and contact.substeps == 7
    assert list(contact.model.geometry.walls) == [True, False, False]
    if name == "hertz":          # the softening comes in as a parameter, as cfddem applies it
        assert contact.model.young == pytest.approx(0.5 * case["contact"]["young_modulus_dyn_cm2"])
    if name == "thesis":
        assert contact.model.range_cm == pytest.approx(1.5 * 0.1)


def test_every_model_answers_the_same_calls():
    """One interface: substeps_needed -> int >= K, predict -> (U, X, W) of the input shapes."""
    case = small_case()
    domain = Domain.from_case(case)
    X = np.array([[0.3, 0.2, 0.5], [0.52, 0.2, 0.5]])
    U = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    W, R, m = np.zeros((2, 3)), np.full(2, 0.1), np.full(2, 0.01)
    for name in CONTACT_MODELS:
        model = Contact.from_case(small_case([f"dlm.collision.model={name}"]), domain, 0.1).model
        K = model.substeps_needed(1e-3, 5, R, m, U, np.array([-981.0, 0, 0]))
        assert isinstance(K, int) and K >= 5
        out = model.predict(X, U, W, R, [-981.0, 0, 0], m, 1e-3, K, np.ones(2, bool))
        assert [a.shape for a in out] == [(2, 3)] * 3 and all(np.all(np.isfinite(a)) for a in out)
        assert math.isfinite(model.min_gap(X, R))
