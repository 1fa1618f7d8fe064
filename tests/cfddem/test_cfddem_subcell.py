"""Cells smaller than a particle: at a fixed smoothing length the coupled result does not depend
on the cell (diffusion-based coarse graining, Sun & Xiao 2015; Capecelatro & Desjardins 2013).

Void fraction, drag coefficient and particle momentum are deposited with the particle's footprint
and averaged by the kernel S (an implicit diffusion over the smoothing length); the particles see
S(U).  So the exchange happens over the smoothing length whatever the cell, and refining at a fixed
length converges to the continuous kernel.  Two checks, each at cells of 0.5 d and 2 d with the
same smoothing length, must agree within 1 %:
  * a fixed bed (simple-cubic array, periodic, driven by a mean pressure gradient): the superficial
    velocity, i.e. the pressure drop at a given flow;
  * a single sphere settling at Re_t ~ 50: its terminal velocity (also printed against the isolated
    sphere's ODE of test_cfddem_settling, which it must meet within 2 %).
"""
import math

import numpy as np
import pytest

from cfddem_helpers import make_case, run_case
from test_cfddem_beds import closure_gradient
from test_cfddem_settling import ode_velocity

pytestmark = [pytest.mark.cfddem, pytest.mark.slow]

BED_D, BED_MU, N_SIDE, SPACING = 0.1, 0.01, 6, 1.001     # cm, P, spheres per side, spacing / d
BED_SMOOTHING = 0.4                                       # cm = 4 d
SPHERE_R, SPHERE_RHO, SPHERE_MU = 0.1, 2.0, 0.05         # d = 2 mm, Re_t ~ 50
SPHERE_SMOOTHING = 0.8                                    # cm = 4 d


def bed_case(cell_d, G):
    s = SPACING * BED_D
    L = N_SIDE * s
    return make_case(
        domain={"size_cm": [L] * 3, "boundaries": ["periodic"] * 3},
        fluid={"density_g_cm3": 1.0, "viscosity_P": BED_MU},
        forcing={"mean_pressure_gradient_dyn_cm3": [0.0, 0.0, G], "gravity_cm_s2": [0.0, 0.0, 0.0]},
        particles={"radius_cm": BED_D / 2, "density_g_cm3": 2.5, "motion": "fixed",
                   "arrangement": {"type": "lattice", "counts": [N_SIDE] * 3, "spacing_cm": [s] * 3,
                                   "first_center_cm": [s / 2] * 3}},
        cfddem={"cell_size_cm": cell_d * BED_D, "dt_s": 1e-3, "coupling_interval": 100,
                "smoothing_length_cm": BED_SMOOTHING},
        run={"end_time_s": 0.06, "output_interval_s": 0.01, "field_output_interval_s": 0.06},
    )


def sphere_case(cell_d):
    return make_case(
        domain={"size_cm": [6.0, 1.6, 1.6], "boundaries": ["wall", "periodic", "periodic"]},
        fluid={"density_g_cm3": 1.0, "viscosity_P": SPHERE_MU},
        forcing={"gravity_cm_s2": [-981.0, 0.0, 0.0]},
        particles={"radius_cm": SPHERE_R, "density_g_cm3": SPHERE_RHO,
                   "arrangement": {"type": "list", "positions_cm": [[5.5, 0.8, 0.8]]}},
        cfddem={"cell_size_cm": cell_d * 2 * SPHERE_R, "dt_s": 1e-3, "coupling_interval": 100,
                "smoothing_length_cm": SPHERE_SMOOTHING},
        run={"end_time_s": 0.3, "output_interval_s": 0.003, "field_output_interval_s": 0.3},
    )


@pytest.mark.parametrize("U_target", [0.1, 1.0])          # Re_p = 1 and 10
def test_fixed_bed_independent_of_cell(tmp_path, solver_built, U_target):
    eps = 1 - math.pi / 6 / SPACING ** 3
    G = closure_gradient("difelice", U_target, eps)
    U = {}
    for cell_d in (0.5, 2.0):
        case = bed_case(cell_d, G)
        res = run_case(case, tmp_path / f"h{cell_d}")
        L = case["domain"]["size_cm"]
        U[cell_d] = -res["slug"]["fluid_flux_cm3_s"].iloc[-1] / (L[0] * L[1])
    diff = U[0.5] / U[2.0] - 1
    print(f"fixed bed (Di Felice, eps {eps:.4f}, smoothing {BED_SMOOTHING} cm), G {G:.5g} dyn/cm^3: "
          f"U_s {U[0.5]:.5g} cm/s (cells 0.5 d) vs {U[2.0]:.5g} cm/s (cells 2 d): {diff:+.3%}; "
          f"closure {U_target}")
    assert abs(diff) < 0.01
    assert abs(U[2.0] / U_target - 1) < 0.01              # the closure's own bed


def test_settling_sphere_independent_of_cell(tmp_path, solver_built):
    v = {}
    for cell_d in (0.5, 2.0):
        res = run_case(sphere_case(cell_d), tmp_path / f"h{cell_d}")
        p = res["particles"].sort_values("t_s")
        assert p["x"].min() * 100 > 1.0                      # still falling, away from the wall
        t = p["t_s"].to_numpy()
        v[cell_d] = (t, -p["vx"].to_numpy() * 100, -p["ufx"].to_numpy() * 100)
    t, v_fine, u_fine = v[0.5]
    _, v_coarse, u_coarse = v[2.0]
    v_ode = ode_velocity("difelice", t, rho_p=SPHERE_RHO, mu=SPHERE_MU)
    v_t = v_ode[-1]
    diff = v_fine[-1] / v_coarse[-1] - 1
    hist = float(np.max(np.abs(v_fine - v_coarse)) / v_t)
    print(f"settling sphere (Di Felice, Re_t {2 * SPHERE_R * v_t / SPHERE_MU:.0f}, smoothing "
          f"{SPHERE_SMOOTHING} cm): v {v_fine[-1]:.4f} cm/s (cells 0.5 d) vs {v_coarse[-1]:.4f} cm/s "
          f"(cells 2 d): {diff:+.3%}; largest history difference {hist:.3%} of v_t; isolated ODE "
          f"{v_t:.4f} cm/s ({v_fine[-1] / v_t - 1:+.2%} / {v_coarse[-1] / v_t - 1:+.2%}); u_f@p "
          f"{u_fine[-1]:.4f} / {u_coarse[-1]:.4f} cm/s")
    assert abs(diff) < 0.01
    assert hist < 0.01
    assert abs(v_fine[-1] / v_t - 1) < 0.02 and abs(v_coarse[-1] / v_t - 1) < 0.02
