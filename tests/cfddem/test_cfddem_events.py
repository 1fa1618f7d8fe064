"""Events change the particle density, the mean pressure gradient and the viscosity mid-run."""
import math

import numpy as np
import pandas as pd
import pytest

from cfddem_helpers import make_case, run_case

pytestmark = pytest.mark.cfddem


def test_events_take_effect(tmp_path, solver_built):
    """Plane channel (walls 1 cm apart) carrying one free sphere: at t = 0.6 s the gradient and
    the viscosity double, so the steady plane-Poiseuille flux G H^3 W/(12 mu) must be the same
    before and after (checked against its analytic value); the sphere's density switches too."""
    H, W, L, mu, G = 1.0, 0.4, 0.4, 1.0, 50.0
    case = make_case(
        domain={"size_cm": [H, W, L], "boundaries": ["wall", "periodic", "periodic"]},
        fluid={"density_g_cm3": 1.0, "viscosity_P": mu},
        forcing={"mean_pressure_gradient_dyn_cm3": [0.0, 0.0, -G], "gravity_cm_s2": [0.0, 0.0, 0.0]},
        particles={"radius_cm": 0.05, "density_g_cm3": 2.0,
                   "arrangement": {"type": "list", "positions_cm": [[0.3, 0.2, 0.2]]}},
        # smoothing length = d: the kernel must stay small against the channel, else the sphere
        # sees a kernel-averaged Poiseuille profile, slower by (sigma^2/2) G/mu, and its drag
        # redistributes momentum across the channel (measured: flux -6 % at the default 0.5 cm)
        cfddem={"cell_size_cm": 0.1, "dt_s": 1e-3, "coupling_interval": 100, "smoothing_length_cm": 0.1},
        run={"end_time_s": 1.2, "output_interval_s": 0.01, "field_output_interval_s": 1.2},
        events=[{"time_s": 0.6, "set": {"forcing.mean_pressure_gradient_dyn_cm3": [0.0, 0.0, -2 * G],
                                       "fluid.viscosity_P": 2 * mu,
                                       "particles.density_g_cm3": 3.0}}],
    )
    res = run_case(case, tmp_path)
    slug = res["slug"].set_index("t_s")
    q_exact = G * H ** 3 * W / (12 * mu)
    before, after = slug.loc[0.59, "fluid_flux_cm3_s"], slug.loc[1.2, "fluid_flux_cm3_s"]
    mid = slug.loc[0.7, "fluid_flux_cm3_s"]
    print(f"flux {before:.5g} -> {after:.5g} cm^3/s, analytic {q_exact:.5g}")
    # 10 cells across: second-order error ~1 %; the sphere moving with the flow costs little
    assert abs(before / q_exact - 1) < 0.02 and abs(after / q_exact - 1) < 0.02
    assert abs(after / before - 1) < 0.005 and abs(mid / before - 1) < 0.02
    parts = pd.read_parquet(tmp_path / "particles.parquet")
    rho = parts.set_index("t_s")["density_g_cm3"]
    assert np.allclose(rho[rho.index < 0.6], 2.0) and np.allclose(rho[rho.index > 0.6], 3.0)
