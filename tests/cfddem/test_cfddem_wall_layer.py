"""The wall layer of a bed (cfddem.wall_layer, cfddem/src/wallLayer.H) against Brinkman's channel.

A fixed simple-cubic bed fills a channel between two walls (its first layer half a spacing from each
wall, so the deposited and smoothed void fraction and drag coefficient are uniform across it) and
a mean pressure gradient G drives the fluid through it at Re << 1 (Ergun's drag, whose inertial
part is then below 1e-4 of its viscous part).  The steady VANS balance is Brinkman's equation
    eps mu U'' - K U = eps G,     U = 0 at both walls,
so the superficial velocity is exactly
    U_s = -(eps^2 G / K) (1 - (2 delta / H) tanh(H / (2 delta))),   delta = sqrt(eps mu / K),
with K and eps read from the run's own fields.  Here delta = 0.045 cm, and cells of 0.25 and
0.125 cm (5.6 and 2.8 delta) do not resolve the layer, as in the thesis slugs
(docs/trials/cfddem-wall-layer/README.md).  The layer's model must meet the solution within 1.5 % on both (measured 0.99 % and
0.67 %: the model is exact for a semi-infinite layer; the channel's second wall and the interior
scheme's second-order error remain), and be at least three times closer than the mesh alone
(measured 6.5 % and 4.1 %).
"""
import math
import re
from pathlib import Path

import numpy as np
import pytest

from cfddem_helpers import make_case, run_case

pytestmark = [pytest.mark.cfddem, pytest.mark.slow]

SPACING, LAYERS, MU, G = 0.25, 4, 1.0, 1.0      # cm, layers across the channel, P, dyn/cm^3


def channel_case(cell_cm, wall_layer):
    L = [LAYERS * SPACING, 2 * SPACING, 2 * SPACING]
    return make_case(
        domain={"size_cm": L, "boundaries": ["wall", "periodic", "periodic"]},
        fluid={"density_g_cm3": 1.0, "viscosity_P": MU},
        forcing={"mean_pressure_gradient_dyn_cm3": [0.0, 0.0, G], "gravity_cm_s2": [0.0, 0.0, 0.0]},
        particles={"radius_cm": 0.1, "density_g_cm3": 2.5, "motion": "fixed",
                   "arrangement": {"type": "lattice", "counts": [LAYERS, 2, 2],
                                   "spacing_cm": [SPACING] * 3, "first_center_cm": [SPACING / 2] * 3}},
        cfddem={"cell_size_cm": cell_cm, "dt_s": 1e-3, "coupling_interval": 100,
                "smoothing_length_cm": 0.5, "wall_layer": wall_layer},
        run={"end_time_s": 0.3, "output_interval_s": 0.01, "field_output_interval_s": 0.3},
    )


def internal_field(path):
    text = Path(path).read_text()
    m = re.search(r"internalField\s+nonuniform\s+List<scalar>\s*(\d+)\s*\(", text)
    return np.array(text[m.end():].split(")")[0].split(), float)


def error_against_brinkman(tmp_path, cell_cm, wall_layer):
    case = channel_case(cell_cm, wall_layer)
    out = tmp_path / f"{wall_layer}-{cell_cm}"
    res = run_case(case, out, drag="ergun")
    L = case["domain"]["size_cm"]
    U_s = -res["slug"]["fluid_flux_cm3_s"].iloc[-1] / (L[0] * L[1])
    K = internal_field(out / "case/0.3/Ksl") * 1e-3             # kg/m^3/s -> g/cm^3/s
    eps = internal_field(out / "case/0.3/voidfraction")
    assert np.ptp(K) < 1e-4 * K.mean() and np.ptp(eps) < 1e-6  # uniform: Brinkman's premise
    K, eps, H = K.mean(), eps.mean(), L[0]
    delta = math.sqrt(eps * MU / K)
    exact = (eps ** 2 * G / K) * (1 - (2 * delta / H) * math.tanh(H / (2 * delta)))
    print(f"{wall_layer}: cells {cell_cm} cm = {cell_cm / delta:.2f} delta (delta {delta:.4f} cm): "
          f"U_s {U_s:.6g} against {exact:.6g} cm/s ({U_s / exact - 1:+.2%})")
    return U_s / exact - 1


@pytest.mark.parametrize("cell_cm", [0.25, 0.125])
def test_brinkman_wall_layer_meets_the_channel_solution(tmp_path, solver_built, cell_cm):
    model = error_against_brinkman(tmp_path, cell_cm, "brinkman")
    mesh = error_against_brinkman(tmp_path, cell_cm, "resolved")
    assert abs(model) < 0.015
    assert abs(mesh) > 3 * abs(model)
