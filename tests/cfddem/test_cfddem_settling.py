"""A single sphere settling between horizontal walls in a large periodic box reaches the terminal
velocity of its drag law, obtained independently by integrating the particle ODE
    m dv/dt = (rho_p - rho_f) V g - beta(|v - u|) (v - u)      (eps -> 1)
with the drag law re-implemented here from the papers (Di Felice 1994; Beetstra et al. 2007).

``test_terminal_velocity``: the issue's check.  An isolated sphere (u = 0, eps = 1 in the ODE) in
cells of 5 d at Re_t ~ 50 and ~ 450; the whole velocity history must follow the ODE within 2 % of
the terminal velocity.  In this regime the sphere crosses a cell in less than the cell's viscous
time, so the momentum it leaves in a cell raises the fluid velocity there by only about
du/U ~ C_D (pi/8) (d/h)^2 (~1 %, measured 0.1-0.2 %).

``test_driven_by_local_fluid``: the hard regime of unresolved coupling (Re_t ~ 1.5, cells of 2 d):
the sphere drags the fluid of its own cells along (u_f@p ~ 1.0 cm/s here), the known
self-induced-velocity error of coarse CFD-DEM for an isolated particle, which keeps growing as that
disturbance diffuses.  There the ODE is driven by the fluid velocity and void fraction that the
solver has at the particle (0.993; Beetstra's drag is sensitive to it), and must reproduce the
simulated particle velocity within 2 %; the slip is also checked against the isolated terminal
velocity (5 %: the sphere still accelerates slightly with its fluid)."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from cfddem_helpers import make_case, run_case

pytestmark = pytest.mark.cfddem

R, RHO_P, RHO_F, MU, G = 0.1, 2.0, 1.0, 0.5, 981.0     # CGS: d = 2 mm, Re_t ~ 1.5
T_END = 0.25


def drag_beta(law, v, eps, rho_p=RHO_P, mu=MU):
    """beta (g/s) of one sphere at slip speed v (cm/s) and local void fraction eps; Re uses the
    superficial slip eps v."""
    d = 2 * R
    phi = 1 - eps
    Re = max(RHO_F * d * eps * v / mu, 1e-12)
    if law == "difelice":          # 1/2 Cd rho pi R^2 eps^(2 - chi) v
        Cd = (0.63 + 4.8 / math.sqrt(Re)) ** 2
        chi = 3.7 - 0.65 * math.exp(-(1.5 - math.log10(Re)) ** 2 / 2)
        return 0.5 * Cd * RHO_F * math.pi * R ** 2 * eps ** (2 - chi) * v
    F = (10 * phi / eps ** 2 + eps ** 2 * (1 + 1.5 * math.sqrt(phi))
         + 0.413 * Re / (24 * eps ** 2) * (1 / eps + 3 * eps * phi + 8.4 * Re ** -0.343)
         / (1 + 10 ** (3 * phi) * Re ** (-(1 + 4 * phi) / 2)))
    return 3 * math.pi * mu * d * eps * F


def ode_velocity(law, t_eval, u_fluid=None, eps=None, rho_p=RHO_P, mu=MU):
    """v(t) (cm/s, downward) of  m dv/dt = W - beta(|v - u|, eps) (v - u);  u(t), eps(t) are the
    fluid velocity and void fraction at the particle (callables; default 0 and 1)."""
    u_fluid = u_fluid or (lambda t: 0.0)
    eps = eps or (lambda t: 1.0)
    m = rho_p * 4 / 3 * math.pi * R ** 3
    W = (rho_p - RHO_F) * 4 / 3 * math.pi * R ** 3 * G

    def rhs(t, y):
        w = y[0] - u_fluid(t)
        return [(W - drag_beta(law, max(abs(w), 1e-9), eps(t), rho_p, mu) * w) / m]
    sol = solve_ivp(rhs, (0, t_eval[-1]), [0.0], t_eval=t_eval, rtol=1e-9, atol=1e-12, max_step=1e-3)
    return sol.y[0]


@pytest.mark.parametrize("law", ["difelice", "beetstra"])
@pytest.mark.parametrize("rho_p, mu", [(2.0, 0.05), (2.5, 0.01)])      # Re_t ~ 50, ~ 450
def test_terminal_velocity(tmp_path, solver_built, law, rho_p, mu):
    h, t_end = 1.0, 0.3                                  # cells of 5 d; box 14 x 4 x 4 cm
    case = make_case(
        domain={"size_cm": [14.0, 4.0, 4.0], "boundaries": ["wall", "periodic", "periodic"]},
        fluid={"density_g_cm3": RHO_F, "viscosity_P": mu},
        forcing={"gravity_cm_s2": [-G, 0.0, 0.0]},
        particles={"radius_cm": R, "density_g_cm3": rho_p,
                   "arrangement": {"type": "list", "positions_cm": [[12.0, 2.0, 2.0]]}},
        cfddem={"cell_size_cm": h, "dt_s": 1e-3, "coupling_interval": 100, "drag": law,
                "smoothing_length_cm": 1.0},
        run={"end_time_s": t_end, "output_interval_s": 0.0015, "field_output_interval_s": t_end},
    )
    res = run_case(case, tmp_path)
    p = res["particles"].sort_values("t_s")
    t = p["t_s"].to_numpy()
    v_sim = -p["vx"].to_numpy() * 100                   # cm/s, falling along -x
    v_ode = ode_velocity(law, t, rho_p=rho_p, mu=mu)     # isolated sphere: fluid at rest, eps = 1
    v_t = v_ode[-1]
    dev = float(np.max(np.abs(v_sim - v_ode)) / v_t)
    err = float(v_sim[-1] / v_t - 1)
    u_f = float(-p["ufx"].iloc[-1] * 100)
    print(f"{law} Re_t {RHO_F * 2 * R * v_t / mu:.0f}: v_sim {v_sim[-1]:.4f} cm/s, isolated terminal "
          f"{v_t:.4f} cm/s ({err:+.2%}); largest |v_sim - v_ode|/v_t {dev:.2%}; u_f@p {u_f:.3f} cm/s")
    assert p["x"].min() * 100 > 2.0                   # still falling, away from the wall
    assert v_ode[-1] / v_ode[-len(t) // 4] - 1 < 1e-3   # the ODE has reached its terminal velocity
    assert abs(err) < 0.02
    assert dev < 0.02


@pytest.mark.parametrize("law", ["difelice", "beetstra"])
def test_driven_by_local_fluid(tmp_path, solver_built, law):
    case = make_case(
        domain={"size_cm": [4.0, 2.0, 2.0], "boundaries": ["wall", "periodic", "periodic"]},
        fluid={"density_g_cm3": RHO_F, "viscosity_P": MU},
        forcing={"gravity_cm_s2": [-G, 0.0, 0.0]},
        particles={"radius_cm": R, "density_g_cm3": RHO_P,
                   "arrangement": {"type": "list", "positions_cm": [[3.5, 1.0, 1.0]]}},
        cfddem={"cell_size_cm": 0.4, "dt_s": 1e-3, "coupling_interval": 100, "drag": law,
                "smoothing_length_cm": 0.8},
        run={"end_time_s": T_END, "output_interval_s": 0.001, "field_output_interval_s": T_END},
    )
    res = run_case(case, tmp_path)
    p = res["particles"].sort_values("t_s")
    t = p["t_s"].to_numpy()
    v_sim = -p["vx"].to_numpy() * 100                   # cm/s, falling along -x
    u_sim = -p["ufx"].to_numpy() * 100
    # the drag-law ODE driven by the fluid velocity and void fraction the solver has at the sphere
    v_ode = ode_velocity(law, t, lambda s: np.interp(s, t, u_sim), lambda s: np.interp(s, t, p["eps"]))
    late = t >= 0.05
    err = float(np.mean(v_sim[late]) / np.mean(v_ode[late]) - 1)
    dev = float(np.max(np.abs(v_sim[late] / v_ode[late] - 1)))
    eps_mean = float(p["eps"][late].mean())
    v_iso = ode_velocity(law, np.array([0.0, T_END]), eps=lambda s: eps_mean)[-1]
    print(f"{law}: v_sim {v_sim[-1]:.4f} cm/s, driven ODE {v_ode[-1]:.4f} cm/s (mean over t >= 0.05 s "
          f"{err:+.2%}, largest {dev:.2%}); mean slip {np.mean(v_sim[late] - u_sim[late]):.4f} cm/s vs terminal at the mean eps "
          f"{v_iso:.4f} cm/s; self-induced u_f@p {u_sim[-1]:.3f} cm/s")
    assert p["x"].min() * 100 > 1.0                   # still falling, away from the wall
    assert abs(err) < 0.02
    # the slip is the isolated sphere's terminal velocity to within the unresolved-coupling error
    slip = float(np.mean(v_sim[late] - u_sim[late]))
    assert abs(slip / v_iso - 1) < 0.05
