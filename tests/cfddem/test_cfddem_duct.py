"""Clear rectangular duct (no particles) started from rest: flux against the analytic series."""
import math

import numpy as np
import pytest

from cfddem_helpers import make_case, run_case

pytestmark = pytest.mark.cfddem

W = H = 1.0        # cm (walls in x and y)
MU = 1.0           # P
RHO = 1.0          # g/cm^3
G = 100.0          # dyn/cm^3, along z
T_END = 0.1        # s: the slowest mode has decayed to exp(-2 pi^2 0.1) = 0.14


def series_flux(t, terms=199):
    """Volume flux (cm^3/s) of the duct started from rest (design notes: A_mn series):
    u = sum_{m,n odd} A_mn sin(m pi y/W) sin(n pi x/H)(1 - exp(-nu k_mn t)); the section mean of
    sin(m pi y/W) sin(n pi x/H) is 4/(m n pi^2)."""
    nu = MU / RHO
    q = 0.0
    for m in range(1, terms + 1, 2):
        for n in range(1, terms + 1, 2):
            k = math.pi ** 2 * (m * m / W ** 2 + n * n / H ** 2)
            A = 16 * G / (MU * math.pi ** 2 * m * n * k)
            q += A * 4 / (m * n * math.pi ** 2) * (1 - math.exp(-nu * k * t))
    return q * W * H


def duct_case(cells):
    h = W / cells
    return make_case(
        domain={"size_cm": [H, W, 2 * h], "boundaries": ["wall", "wall", "periodic"]},
        fluid={"density_g_cm3": RHO, "viscosity_P": MU},
        forcing={"mean_pressure_gradient_dyn_cm3": [0.0, 0.0, -G], "gravity_cm_s2": [0.0, 0.0, 0.0]},
        particles={"arrangement": {"type": "none"}},
        cfddem={"cell_size_cm": h, "dt_s": 5e-4},
        run={"end_time_s": T_END, "output_interval_s": 0.01, "field_output_interval_s": T_END},
    )


def test_duct_flux_converges(tmp_path, solver_built):
    errors = []
    for cells in (8, 16):
        res = run_case(duct_case(cells), tmp_path / f"n{cells}")
        slug = res["slug"]
        t = slug["t_s"].to_numpy()
        q = slug["fluid_flux_cm3_s"].to_numpy()
        # the gradient -G along z drives the flow along +z; compare over the second half of the run
        sel = t >= 0.05
        exact = np.array([series_flux(ti) for ti in t[sel]])
        errors.append(float(np.max(np.abs(q[sel] - exact)) / series_flux(T_END)))
        assert np.all(slug["max_div_1_s"] < 1e-6)
    print(f"duct flux max relative error: 8 cells {errors[0]:.3e}, 16 cells {errors[1]:.3e}")
    # second-order finite volumes: error falls by ~4 when h halves (accept >= 2.5)
    assert errors[1] < errors[0] / 2.5
    assert errors[1] < 0.02
