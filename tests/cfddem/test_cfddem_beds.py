"""Packed and fluidised beds: the coupled pressure drop against Ergun's equation and against the
bed's buoyant weight per area.

Which packed-bed correlation each closure is held to (computed from the papers' formulas, see
``closure_gradient``; the solver reproduces each closure to 0.02 %, ``test_packed_bed``):
  * Di Felice (1994): within 10 % of Ergun (1952; 150, 1.75) at eps = 0.38-0.40, the porosity of
    the random packings Ergun's data come from (-1.4 %/-6.9 % at eps = 0.38, Re_p = 1/10), but
    14-17 % below it at eps = 0.45-0.48: its voidage function eps^-chi is not Ergun's form.
  * Beetstra et al. (2007): its low-Re limit is Carman-Kozeny's 180 (fitted to lattice-Boltzmann
    beds), 19-21 % above Ergun's 150 at Re_p = 1 at every porosity; it is within 6 % of the
    modified Ergun equation of Macdonald et al. (1979; 180, 1.8) at eps = 0.38-0.48, Re_p = 1-10.
So ``test_packed_bed_correlation`` runs a dense bed (body-centred cubic, eps = 0.38) and asserts
Di Felice against Ergun and Beetstra against Macdonald's form, each within 10 %, at two superficial
velocities a decade apart; both deviations from Ergun's original are printed."""
import math

import numpy as np
import pytest

from cfddem_helpers import make_case, run_case

pytestmark = pytest.mark.cfddem

D = 0.1                      # cm, particle diameter (1 mm)
MU, RHO_F = 0.01, 1.0        # water, CGS


def ergun_gradient(U, eps):
    """Ergun (1952): -dp/dx (dyn/cm^3) at superficial velocity U (cm/s)."""
    return (150 * (1 - eps) ** 2 * MU * U / (eps ** 3 * D ** 2)
            + 1.75 * (1 - eps) * RHO_F * U ** 2 / (eps ** 3 * D))


def macdonald_gradient(U, eps):
    """Macdonald, El-Sayed, Mow & Dullien (1979), the modified Ergun equation (smooth particles):
    -dp/dx = 180 (1-eps)^2 mu U/(eps^3 d^2) + 1.8 (1-eps) rho U^2/(eps^3 d)."""
    return (180 * (1 - eps) ** 2 * MU * U / (eps ** 3 * D ** 2)
            + 1.8 * (1 - eps) * RHO_F * U ** 2 / (eps ** 3 * D))


def closure_gradient(law, U, eps):
    """-dp/dx of a homogeneous bed for the closure itself: n f_d / eps with n = 6 phi/(pi d^3)
    and f_d the closure's drag at interstitial slip U/eps (papers' formulas, CGS)."""
    phi = 1 - eps
    Re = RHO_F * D * U / MU
    w = U / eps
    if law == "difelice":
        Cd = (0.63 + 4.8 / math.sqrt(Re)) ** 2
        chi = 3.7 - 0.65 * math.exp(-(1.5 - math.log10(Re)) ** 2 / 2)
        f = 0.5 * Cd * RHO_F * math.pi * D ** 2 / 4 * eps ** (2 - chi) * w * w
    else:  # beetstra
        F = (10 * phi / eps ** 2 + eps ** 2 * (1 + 1.5 * math.sqrt(phi))
             + 0.413 * Re / (24 * eps ** 2) * (1 / eps + 3 * eps * phi + 8.4 * Re ** -0.343)
             / (1 + 10 ** (3 * phi) * Re ** (-(1 + 4 * phi) / 2)))
        f = 3 * math.pi * MU * D * U * F
    return 6 * phi / (math.pi * D ** 3) * f / eps


def packed_bed_case(G):
    """Fixed simple-cubic array (spacing 1.001 d, eps = 0.4779) filling a periodic box, one sphere
    per cell, driven by the mean gradient G along z."""
    s = 1.001 * D
    n = 4
    return make_case(
        domain={"size_cm": [n * s] * 3, "boundaries": ["periodic"] * 3},
        fluid={"density_g_cm3": RHO_F, "viscosity_P": MU},
        forcing={"mean_pressure_gradient_dyn_cm3": [0.0, 0.0, G], "gravity_cm_s2": [0.0, 0.0, 0.0]},
        particles={"radius_cm": D / 2, "density_g_cm3": 2.5, "motion": "fixed",
                   "arrangement": {"type": "lattice", "counts": [n] * 3, "spacing_cm": [s] * 3,
                                   "first_center_cm": [s / 2] * 3}},
        cfddem={"cell_size_cm": s, "dt_s": 1e-3, "coupling_interval": 100, "smoothing_length_cm": 0.2},
        run={"end_time_s": 0.06, "output_interval_s": 0.01, "field_output_interval_s": 0.06},
    )


BCC_EPS = 0.38


def bcc_bed_case(G, eps=BCC_EPS, n=3):
    """Fixed body-centred cubic array (2 spheres per cubic cell of side a, a^3 = (pi/3) d^3/(1-eps);
    nearest centres sqrt(3)/2 a = 1.031 d apart at eps = 0.38) filling a periodic box of n^3 cells,
    mesh cells = lattice cells, so every mesh cell holds the same volume of solid: a uniform
    eps = 0.38, driven by the mean gradient G along z."""
    a = D * (math.pi / 3 / (1 - eps)) ** (1 / 3)
    corner = [[(i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a]
              for i in range(n) for j in range(n) for k in range(n)]
    centre = [[x + a / 2 for x in c] for c in corner]
    centre = [[x - n * a if x >= n * a else x for x in c] for c in centre]
    return make_case(
        domain={"size_cm": [n * a] * 3, "boundaries": ["periodic"] * 3},
        fluid={"density_g_cm3": RHO_F, "viscosity_P": MU},
        forcing={"mean_pressure_gradient_dyn_cm3": [0.0, 0.0, G], "gravity_cm_s2": [0.0, 0.0, 0.0]},
        particles={"radius_cm": D / 2, "density_g_cm3": 2.5, "motion": "fixed",
                   "arrangement": {"type": "list", "positions_cm": corner + centre}},
        cfddem={"cell_size_cm": a, "dt_s": 1e-3, "coupling_interval": 100, "smoothing_length_cm": 0.2},
        run={"end_time_s": 0.06, "output_interval_s": 0.01, "field_output_interval_s": 0.06},
    )


def _superficial(res, case):
    L = case["domain"]["size_cm"]
    f = res["slug"].iloc[-1]
    return -f["fluid_flux_cm3_s"] / (L[0] * L[1])      # flow along -z


@pytest.mark.parametrize("U_target", [0.1, 1.0])      # Re_p = 1 and 10
@pytest.mark.parametrize("law", ["ergun", "difelice", "beetstra"])
def test_packed_bed(tmp_path, solver_built, law, U_target):
    eps = 1 - math.pi / 6 / 1.001 ** 3
    G = ergun_gradient(U_target, eps) if law == "ergun" else closure_gradient(law, U_target, eps)
    case = packed_bed_case(G)
    res = run_case(case, tmp_path, drag=law)
    U = _superficial(res, case)
    eps_sim = res["fluid"]["eps_min"].iloc[-1], res["fluid"]["eps_max"].iloc[-1]
    ergun = ergun_gradient(U, eps)
    own = ergun if law == "ergun" else closure_gradient(law, U, eps)
    print(f"{law} U_s {U:.5g} cm/s (target {U_target}), G {G:.5g} dyn/cm^3: Ergun {ergun:.5g} "
          f"({G / ergun - 1:+.2%}), closure {own:.5g} ({G / own - 1:+.2%}), eps {eps_sim}")
    assert abs(eps_sim[0] - eps) < 1e-6 and abs(eps_sim[1] - eps) < 1e-6
    # the solver reproduces the bed pressure drop of its closure (uniform bed: exact up to solver
    # tolerances and the flow's approach to steady state)
    assert abs(G / own - 1) < 0.01
    if law == "ergun":
        assert abs(G / ergun - 1) < 0.10


@pytest.mark.parametrize("U_target", [0.1, 1.0])      # Re_p = 1 and 10
@pytest.mark.parametrize("law, reference", [("difelice", "ergun"), ("beetstra", "macdonald")])
def test_packed_bed_correlation(tmp_path, solver_built, law, reference, U_target):
    eps = BCC_EPS
    G = closure_gradient(law, U_target, eps)
    case = bcc_bed_case(G)
    res = run_case(case, tmp_path, drag=law)
    U = _superficial(res, case)
    eps_sim = res["fluid"]["eps_min"].iloc[-1], res["fluid"]["eps_max"].iloc[-1]
    ref = ergun_gradient(U, eps) if reference == "ergun" else macdonald_gradient(U, eps)
    print(f"{law} (eps {eps}) U_s {U:.5g} cm/s, G {G:.5g} dyn/cm^3: {reference} {ref:.5g} "
          f"({G / ref - 1:+.2%}), Ergun {ergun_gradient(U, eps):.5g} "
          f"({G / ergun_gradient(U, eps) - 1:+.2%}), eps {eps_sim}")
    assert abs(eps_sim[0] - eps) < 1e-6 and abs(eps_sim[1] - eps) < 1e-6
    assert abs(U / U_target - 1) < 0.01                # the flow has reached the closure's state
    assert abs(G / ref - 1) < 0.10


@pytest.mark.slow
def test_fluidised_bed_pressure_drop(tmp_path, solver_built):
    """Glass beads (1 mm, 2.5 g/cm^3) in water fluidised by a uniform inflow of about 4 U_mf
    (Wen & Yu: U_mf ~ 0.8 cm/s): once the bed has expanded, the pressure drop inlet -> outlet
    equals the buoyant weight of the bed per area, N (rho_p - rho_f) V g / A, within 2 %.
    Inlet pressure: extrapolated to the face by the solver (the cell value is half a cell into the
    bed, which alone would cost ~5 %)."""
    rho_p, U_in = 2.5, 6.0
    n_side, w = 6, 0.62                          # 6 x 6 spheres across a 0.62 cm periodic section
    case = make_case(
        domain={"size_cm": [3.0, w, w], "boundaries": ["wall", "periodic", "periodic"]},
        fluid={"density_g_cm3": RHO_F, "viscosity_P": MU},
        forcing={"gravity_cm_s2": [-981.0, 0.0, 0.0]},
        particles={"radius_cm": D / 2, "density_g_cm3": rho_p,
                   "arrangement": {"type": "lattice", "counts": [6, n_side, n_side],
                                   "spacing_cm": [0.105, w / n_side, w / n_side],
                                   "first_center_cm": [0.06, w / n_side / 2, w / n_side / 2]}},
        cfddem={"cell_size_cm": 0.1, "dt_s": 5e-4, "coupling_interval": 50, "smoothing_length_cm": 0.1},
        run={"end_time_s": 2.0, "output_interval_s": 0.01, "field_output_interval_s": 1.0},
    )
    res = run_case(case, tmp_path, inflow={"axis": 0, "velocity_m_s": U_in / 100})
    f = res["fluid"]
    # time average over every step of 1 <= t <= 2 s (the pressure fluctuates from step to step
    # as particles move between cells); Pa -> dyn/cm^2
    a, b = f.iloc[(f["t_s"] - 1.0).abs().argmin()], f.iloc[-1]
    dp = float((b["p_integral_Pa_s_xmin"] - a["p_integral_Pa_s_xmin"])
               - (b["p_integral_Pa_s_xmax"] - a["p_integral_Pa_s_xmax"])) / (b["t_s"] - a["t_s"]) * 10
    N = 6 * n_side * n_side
    weight = N * (rho_p - RHO_F) * math.pi / 6 * D ** 3 * 981.0 / w ** 2
    p = res["particles"]
    late = p[p["t_s"] >= 1.0]
    on_wall = float((late["x"] < (D / 2 + 1e-3) / 100).mean())     # fraction of spheres resting
    top = p[p["t_s"] == p["t_s"].max()]["x"].max() * 100
    print(f"fluidised bed: dp {dp:.4g} dyn/cm^2, buoyant weight/area {weight:.4g} "
          f"({dp / weight - 1:+.2%}); {on_wall:.1%} of the spheres rest on the bottom wall; "
          f"bed top {top:.3f} cm")
    assert top > 6 * 0.105 + 0.2                 # the bed has expanded
    assert abs(dp / weight - 1) < 0.02
