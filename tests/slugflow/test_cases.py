"""Every thesis case file parses, documents each thesis ambiguity, and reproduces the thesis's numbers."""
import math
import os
import re
from pathlib import Path

import numpy as np
import pytest

from slugflow.case import (load_case, particle_positions, reynolds_particle, reynolds_thesis,
                           wall_height)

ROOT = Path(__file__).resolve().parents[2]
CASES = ["A", "B", "C", "D", "E", "F", "G", "A-duct"]
THESIS = Path(os.environ.get("SLUGFLOW_THESIS", "/work/shared/seeds/000_34df3c96122f3653.txt"))

# Values printed in thesis chapter 5 (the independent truth here), per case:
# gradient (dyn/cm^3) and viscosity (P) stated in the text, Re printed below "Reynolds number is calculated as".
THESIS_TEXT_VALUES = {
    "A": dict(gradient=100, viscosity=1.0, re_printed=4.05),
    "B": dict(gradient=200, viscosity=1.0, re_printed=4.05),   # printed Re uses 100 (see B's notes)
    "C": dict(gradient=400, viscosity=1.0, re_printed=16.2),
    "D": dict(gradient=400, viscosity=1.0, re_printed=16.2),
    "E": dict(gradient=100, viscosity=5.0, re_printed=0.162),
    "F": dict(gradient=200, viscosity=5.0, re_printed=0.324),
    "G": dict(gradient=200, viscosity=10.0, re_printed=0.081),
}
# note topics each case must carry (the thesis ambiguities it resolves)
REQUIRED_NOTES = {c: {"Domain", "Lattice", "Run length", "Repulsion"} for c in CASES}
REQUIRED_NOTES["B"] |= {"Gradient", "Reynolds"}
REQUIRED_NOTES["C"] |= {"Gradient", "Event"}
REQUIRED_NOTES["D"] |= {"Gradient", "Switch time"}


def load(name):
    return load_case(ROOT / "cases" / f"{name}.yaml")


@pytest.mark.parametrize("name", CASES)
def test_case_parses_with_thesis_constants(name):
    case = load(name)
    assert case["name"] == name
    assert case["fluid"]["density_g_cm3"] == 1.0
    assert case["particles"]["radius_cm"] == 0.1
    assert wall_height(case) == 1.8
    assert case["forcing"]["gravity_cm_s2"] == [-981.0, 0.0, 0.0]
    # the thesis's figures go to about 0.8-1 s; C and D (G = 400, CFL step ~6e-5 s) stop at 0.6 s,
    # past the last time the thesis shows for them (0.549 s) and 0.2 s after their event
    lo = 0.6 if name in ("C", "D") else 0.8
    assert lo <= case["run"]["end_time_s"] <= 1.0
    assert all(ev["time_s"] + 0.15 <= case["run"]["end_time_s"] for ev in case["events"])
    assert all(0 <= t <= case["run"]["end_time_s"] for t in case["run"]["snapshot_times_s"])
    assert len(particle_positions(case)) == 72


@pytest.mark.parametrize("name", sorted(THESIS_TEXT_VALUES))
def test_gradient_and_viscosity_as_in_thesis_text(name):
    case = load(name)
    v = THESIS_TEXT_VALUES[name]
    assert case["forcing"]["mean_pressure_gradient_dyn_cm3"] == [0.0, 0.0, float(v["gradient"])]
    assert case["fluid"]["viscosity_P"] == v["viscosity"]


@pytest.mark.parametrize("name", sorted(THESIS_TEXT_VALUES))
def test_thesis_reynolds_reproduces_printed_value(name):
    case = load(name)
    printed = THESIS_TEXT_VALUES[name]["re_printed"]
    # B: the printed value was computed with 100 dyn/cm^3 although the text doubles the gradient
    gradient = 100.0 if name == "B" else None
    assert reynolds_thesis(case, gradient=gradient) == pytest.approx(printed, rel=1e-12)


def test_case_b_prints_both_reynolds_numbers():
    b = load("B")
    assert reynolds_thesis(b) == pytest.approx(8.1, rel=1e-12)
    assert reynolds_thesis(b, gradient=100.0) == pytest.approx(4.05, rel=1e-12)


def test_particle_reynolds_is_twice_thesis_form_for_unit_density():
    # rho U_max 2R / mu with U_max = G h^2 / (8 mu) equals 2 * R h^2 G / (8 mu^2) when rho = 1
    for name in CASES:
        case = load(name)
        assert reynolds_particle(case) == pytest.approx(2 * reynolds_thesis(case), rel=1e-12)


@pytest.mark.parametrize("name", CASES)
def test_each_ambiguity_has_a_note(name):
    case = load(name)
    topics = {n.split(":", 1)[0].strip() for n in case["notes"] if isinstance(n, str) and ":" in n}
    missing = REQUIRED_NOTES[name] - topics
    assert not missing, f"{name}: notes missing for {sorted(missing)}"
    for n in case["notes"]:
        assert re.search(r'"[^"]{10,}"', n), f"{name}: note without a thesis quotation: {n[:60]}"


@pytest.mark.skipif(not THESIS.exists(), reason="thesis text not available (set SLUGFLOW_THESIS)")
@pytest.mark.parametrize("name", CASES)
def test_quotations_are_verbatim_thesis_text(name):
    squash = lambda s: re.sub(r"\s+", " ", s)
    thesis = squash(THESIS.read_text())
    for n in load(name)["notes"]:
        for quote in re.findall(r'"([^"]{10,})"', n):
            assert squash(quote) in thesis, f"{name}: not in the thesis: {quote!r}"


def test_events_of_c_and_d():
    c, d = load("C"), load("D")
    assert [e["time_s"] for e in c["events"]] == [0.402]
    assert c["events"][0]["set"] == {"forcing.gravity_cm_s2": [-98.0, 0.0, 0.0]}
    assert len(d["events"]) == 1
    assert d["events"][0]["set"] == {"forcing.mean_pressure_gradient_dyn_cm3": [0.0, 0.0, 10.0],
                                     "particles.density_g_cm3": 1.1}
    for name in "ABEFG":
        assert load(name)["events"] == []


def _surface_gaps(case):
    X = particle_positions(case)
    R = case["particles"]["radius_cm"]
    L = np.array(case["domain"]["size_cm"])
    walls = [b == "wall" for b in case["domain"]["boundaries"]]
    wall_gap = min(min(X[:, a].min() - R, L[a] - X[:, a].max() - R) for a in range(3) if walls[a])
    d = X[:, None, :] - X[None, :, :]
    for a in range(3):
        if not walls[a]:
            d[..., a] -= L[a] * np.round(d[..., a] / L[a])
    dist = np.sqrt((d ** 2).sum(-1)) + np.eye(len(X)) * 1e9
    return wall_gap, dist.min() - 2 * R


@pytest.mark.parametrize("name", CASES)
def test_no_initial_repulsion_at_full_resolution(name):
    # thesis eqs 12-13: the particle force acts below a surface gap rho, the wall force below rho/2
    # (distance to the image sphere < 2R + rho); rho = 1.5 h with h = R/4 in the full profile
    case = load(name)
    rho = case["dlm"]["collision"]["range_h"] * 0.025
    wall_gap, pair_gap = _surface_gaps(case)
    assert wall_gap > rho / 2
    assert pair_gap > rho


def test_duct_has_side_walls_and_b_is_more_compact():
    duct, a, b = load("A-duct"), load("A"), load("B")
    assert duct["domain"]["boundaries"] == ["wall", "wall", "periodic"]
    assert a["domain"]["boundaries"] == ["wall", "periodic", "periodic"]
    cell = lambda c: np.prod(c["particles"]["arrangement"]["spacing_cm"])
    # solid fraction of one lattice cell: B's packing is denser than A's
    vol = 4 / 3 * math.pi * 0.1 ** 3
    assert vol / cell(b) > 1.3 * vol / cell(a)
    # every lattice fills the y period (A, B) and sits mainly in the lower half of the channel
    for c in (a, b):
        X = particle_positions(c)
        assert X[:, 0].mean() < 0.9 / 2 + 0.1 + 0.05


def test_exponent_floats_without_a_dot_are_numbers():
    """`--set dlm.dt_max_s=5e-4` and `dt_max_s: 5e-4` in a case file mean 5e-4 s (YAML 1.2 reading);
    a word that merely looks like one stays text and is refused with the key named."""
    from slugflow.case import CaseError, load_case
    case = load_case(Path("cases/A.yaml"), ["dlm.dt_max_s=5e-4", "dlm.cfl=2E-1"])
    assert case["dlm"]["dt_max_s"] == 5e-4 and case["dlm"]["cfl"] == 0.2
    with pytest.raises(CaseError, match="dlm.dt_max_s"):
        load_case(Path("cases/A.yaml"), ["dlm.dt_max_s=e-4"])
