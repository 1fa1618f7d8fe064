"""analysis.ensemble on synthetic ensembles with known statistics (issue 14)."""
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis import ensemble as ens
from analysis.runs import Run, load_run
from analysis.synthetic import write_run
from slugflow.case import load_case, validate
from slugflow.runio import SLUG_COLUMNS

ROOT = Path(__file__).resolve().parents[2]
T_975 = {4: 2.7764451, 9: 2.2621572}      # Student t quantiles (printed tables, e.g. Abramowitz & Stegun 26.10)


def test_describe_matches_the_t_table():
    d = ens.describe([1.0, 2.0, 3.0, 4.0, 5.0])
    s = math.sqrt(2.5)
    assert d["members"] == 5 and d["mean"] == 3.0 and d["std"] == pytest.approx(s, rel=1e-15)
    assert d["ci95_high"] - 3.0 == pytest.approx(T_975[4] * s / math.sqrt(5), rel=1e-6)
    assert d["prediction_half_width"] == pytest.approx(T_975[4] * s * math.sqrt(1.2), rel=1e-6)
    assert d["single_run_band"] == pytest.approx(T_975[4] * s, rel=1e-6)
    # non-finite values (a lift that never starts) are left out and counted
    d = ens.describe([1.0, float("nan"), 3.0])
    assert d["members"] == 2 and d["mean"] == 2.0
    assert math.isnan(ens.describe([1.0])["std"]) and ens.inside_ensemble(1.0, ens.describe([1.0])) == "n/a"


def test_coverage_of_the_intervals():
    """Normal members, n = 5: the CI holds the true mean and the prediction interval a new member 95 %
    of the time; [min, max] would hold a new member only (n - 1)/(n + 1) = 2/3 of the time."""
    rng = np.random.default_rng(7)
    n, trials, mu = 5, 4000, 10.0
    ci = pred = minmax = 0
    for _ in range(trials):
        x = rng.normal(mu, 2.0, n)
        new = rng.normal(mu, 2.0)
        d = ens.describe(x)
        ci += d["ci95_low"] <= mu <= d["ci95_high"]
        pred += ens.inside_ensemble(new, d) == "yes"
        minmax += d["min"] <= new <= d["max"]
    se = math.sqrt(0.95 * 0.05 / trials)          # binomial standard error, 0.0034
    assert abs(ci / trials - 0.95) < 4 * se and abs(pred / trials - 0.95) < 4 * se
    assert abs(minmax / trials - 2 / 3) < 4 * math.sqrt(2 / 9 / trials)


def test_inside_with_identical_members():
    d = ens.describe([2.0, 2.0, 2.0])
    assert ens.inside_ensemble(2.0, d) == "yes" and ens.inside_ensemble(2.001, d) == "no"


def test_welch():
    rng = np.random.default_rng(3)
    a, b = rng.normal(0, 1, 10), rng.normal(0, 1, 10)
    w = ens.welch(a, b)
    # equal sizes: Welch's statistic equals the pooled Student statistic
    sp = math.sqrt((a.var(ddof=1) + b.var(ddof=1)) / 2)
    assert w["t"] == pytest.approx((a.mean() - b.mean()) / (sp * math.sqrt(2 / 10)), rel=1e-12)
    assert w["diff_ci95_low"] < w["difference"] < w["diff_ci95_high"]
    # equal variances too: df = 2 (n - 1)
    w = ens.welch([1.0, 2.0, 3.0], [11.0, 12.0, 13.0])
    assert w["df"] == pytest.approx(4.0) and w["difference"] == -10.0 and w["p_value"] < 1e-3
    # false-positive rate at 5 % over null trials with unequal variances (binomial se 0.007)
    hits = sum(ens.welch(rng.normal(0, 1, 5), rng.normal(0, 3, 5))["p_value"] < 0.05 for _ in range(1000))
    assert abs(hits / 1000 - 0.05) < 0.025
    assert math.isnan(ens.welch([1.0, 1.0], [1.0, 1.0])["p_value"])


def test_combine_bands():
    assert ens.combine_bands(3.0, 4.0) == 5.0
    assert ens.combine_bands(float("nan"), 4.0) == 4.0 and math.isnan(ens.combine_bands(None, float("nan")))


# ---------------------------------------------------------------------------------------------
# trajectories of in-memory runs
# ---------------------------------------------------------------------------------------------
CASE = validate({"name": "T", "run": {"end_time_s": 1.0},
                 "domain": {"size_cm": [1.0, 1.0, 2.0], "boundaries": ["wall", "periodic", "periodic"]},
                 "fluid": {"viscosity_P": 1.0},
                 "forcing": {"mean_pressure_gradient_dyn_cm3": [0.0, 0.0, 100.0]},
                 "particles": {"radius_cm": 0.1, "arrangement": {"type": "lattice", "counts": [2, 2, 2],
                                                                 "spacing_cm": [0.3, 0.5, 1.0],
                                                                 "first_center_cm": [0.3, 0.25, 0.5]}}})


def make_run(times, X, V, name="m"):
    T, N, _ = X.shape
    slug = pd.DataFrame({c: np.zeros(T) for c in SLUG_COLUMNS})
    slug["t_s"] = times
    slug[["com_x_cm", "com_y_cm", "com_z_cm"]] = X.mean(1)
    slug[["vel_x_cm_s", "vel_y_cm_s", "vel_z_cm_s"]] = V.mean(1)
    rows = []
    for k, t in enumerate(times):
        for i in range(N):
            rows.append({"t_s": t, "id": i, "x_cm": X[k, i, 0], "y_cm": X[k, i, 1], "z_cm": X[k, i, 2],
                         "vx_cm_s": V[k, i, 0], "vy_cm_s": V[k, i, 1], "vz_cm_s": V[k, i, 2],
                         "wx_1_s": 0.0, "wy_1_s": 0.0, "wz_1_s": 0.0, "radius_cm": 0.1, "density_g_cm3": 1.01})
    return Run(path=Path(name), info={"case": CASE}, slug=slug, simulator="test", _particles=pd.DataFrame(rows))


def test_decorrelation_time_of_exponential_separation():
    """Two members apart by d0 exp(t/tau) along x (and one across the periodic z boundary): the RMS
    separation is that distance and reaches R at tau ln(R/d0)."""
    t = np.linspace(0, 1, 201)
    X0 = np.array([[0.3, 0.25, 0.5], [0.6, 0.75, 1.99], [0.3, 0.75, 1.5], [0.6, 0.25, 0.01]])
    d0, tau, R = 1e-3, 0.2, 0.1
    d = d0 * np.exp(t / tau)
    A = np.repeat(X0[None], len(t), 0)
    B = A.copy()
    B[:, :, 0] += d[:, None]
    B[:, 1, 2] = (B[:, 1, 2] + d) % 2.0          # crosses z = 2 -> 0: minimum image
    B[:, 1, 0] -= d
    V = np.zeros_like(A)
    runs = [make_run(t, A, V), make_run(t, B, V)]
    D = ens.separation(runs, t, [1.0, 1.0, 2.0], [False, True, True])
    np.testing.assert_allclose(D, d, rtol=1e-9)
    t_dec = ens.first_time_above(t, D, R)
    exact = tau * math.log(R / d0)
    assert t_dec == pytest.approx(exact, abs=(t[1] - t[0]) * 0.05)   # linear interpolation of an exponential
    assert math.isnan(ens.first_time_above(t, D, 1e9))


def test_symmetry_breaking_time_and_growth():
    """Lattice: mean y velocity at round-off (1e-16 cm/s); a member starting at rest whose mean y velocity
    then grows as 1e-10 exp(t/0.05): 10 x the floor is below the absolute level 1e-12 cm/s, which it
    is above at the first output after t = 0; its peak / floor is s(end) / 1e-16.
    The particles' spread is half the mean in both runs, so its ratio is the same."""
    t = np.linspace(0, 0.5, 101)
    X = np.repeat(CASE_X[None], len(t), 0)
    alt = 1 + 0.5 * np.array([1, -1, 1, -1, 1, -1, 1, -1])
    V_lat = np.zeros_like(X)
    V_lat[:, :, 1] = 1e-16 * alt
    s = 1e-10 * np.exp(t / 0.05)
    s[0] = 0.0                                                # at rest at t = 0
    V = np.zeros_like(X)
    V[:, :, 1] = s[:, None] * alt
    r = ens.symmetry_breaking([make_run(t, X, V)], make_run(t, X, V_lat))
    assert r["lattice_floor_cm_s"] == pytest.approx(1e-16)
    assert r["threshold_cm_s"] == ens.SYMMETRY_ABS_CM_S          # 10 x 1e-16 is below the absolute level
    assert r["members_broken"] == 1
    assert r["t_break_median_s"] == t[1]
    assert r["growth_over_floor"] == pytest.approx(s[-1] / 1e-16, rel=1e-9)
    assert r["vy_spread_ratio"] == pytest.approx(s[-1] / 1e-16, rel=1e-9)
    # a member that stays at the floor is not broken
    r = ens.symmetry_breaking([make_run(t, X, V_lat)], make_run(t, X, V_lat))
    assert r["members_broken"] == 0 and math.isnan(r["t_break_median_s"])


CASE_X = np.array([[0.3, 0.25, 0.5], [0.3, 0.25, 1.5], [0.3, 0.75, 0.5], [0.3, 0.75, 1.5],
                   [0.6, 0.25, 0.5], [0.6, 0.25, 1.5], [0.6, 0.75, 0.5], [0.6, 0.75, 1.5]])


# ---------------------------------------------------------------------------------------------
# whole ensembles of synthetic run directories
# ---------------------------------------------------------------------------------------------
def _synthetic_ensemble(root, sim, speeds, lattice_speed):
    case = load_case(ROOT / "cases/A.yaml", ["run.end_time_s=0.2", "run.output_interval_s=0.01"])
    dirs = []
    for k, u in enumerate(speeds):
        c = load_case(ROOT / "cases/A.yaml", ["run.end_time_s=0.2", "run.output_interval_s=0.01",
                                              "particles.arrangement.jitter_cm=0.01",
                                              f"particles.arrangement.seed={k + 1}"])
        d = root / f"{sim}-ens/A/s{k + 1}"
        write_run(d, c, layer_speeds=(u, u, u), tau=0.002, simulator=sim)
        dirs.append(str(d))
    lat = root / f"{sim}-ens/A/lattice"
    write_run(lat, case, layer_speeds=(lattice_speed,) * 3, tau=0.002, simulator=sim)
    return {"members": dirs, "lattice": str(lat), "production": str(lat)}


def test_whole_ensemble_outputs(tmp_path):
    speeds_a = [10.0, 11.0, 12.0, 13.0, 14.0]
    speeds_b = [20.0, 21.0, 19.0, 20.5, 19.5]
    spec = {"cases": {"A": {"dlm": _synthetic_ensemble(tmp_path, "dlm", speeds_a, 12.5),
                            "cfddem": _synthetic_ensemble(tmp_path, "cfddem", speeds_b, 30.0),
                            "compare": None}}}
    res = ens.write_ensemble(spec, tmp_path / "ensemble.csv", tmp_path / "ensemble/ensemble.json",
                             tmp_path / "ensemble")
    df = pd.read_csv(tmp_path / "ensemble.csv", keep_default_na=False, na_values=[""])
    assert list(df.columns) == ens.CSV_COLUMNS
    per_case = df[~df["metric"].str.startswith("claim ")]
    assert set(per_case["metric"]) == set(ens.METRICS) and len(per_case) == 2 * len(ens.METRICS)
    assert len(per_case) == len(df)     # claims across cases need two ensemble cases (one here)
    row = df[(df.simulator == "dlm") & (df.metric == "slug_speed_steady_cm_s")].iloc[0]
    # each member's steady speed is its layer speed (tau = 0.002 s << the 0.05 s window): exp(-75) ~ 0
    assert row["members"] == 5 and row["mean"] == pytest.approx(12.0, rel=1e-9)
    assert row["std"] == pytest.approx(np.std(speeds_a, ddof=1), rel=1e-9)
    assert row["ci95_high"] - 12.0 == pytest.approx(T_975[4] * row["std"] / math.sqrt(5), rel=1e-6)
    assert row["thesis_lattice_value"] == pytest.approx(12.5) and row["inside_ensemble"] == "yes"
    other = df[(df.simulator == "cfddem") & (df.metric == "slug_speed_steady_cm_s")].iloc[0]
    assert other["inside_ensemble"] == "no"                        # 30 vs 20 +- 2.8 x 0.79 x 1.1
    assert res["cases"]["A"]["positions_match"] is None        # the synthetic runs record no hash
    w = res["cases"]["A"]["welch"]
    assert w["difference"] == pytest.approx(-8.0) and w["p_value"] < 1e-3
    # separation: the jitters' (RMS sqrt(2) x 0.01 cm at t = 0), then the members drift apart along z by
    # (u_a - u_b)(t - tau); over pairs, mean (u_a - u_b)^2 = 2 var = 5 (cm/s)^2, so it reaches R = 0.1 cm
    # at t = tau + sqrt(0.1^2 - 2e-4)/sqrt(5)
    tr = res["cases"]["A"]["ensembles"]["dlm"]["trajectories"]
    assert tr["separation_start_cm"] == pytest.approx(math.sqrt(2) * 0.01, rel=0.15)
    assert tr["decorrelation_time_s"] == pytest.approx(0.002 + math.sqrt(0.01 - 2e-4) / math.sqrt(5), rel=0.05)
    for f in ("envelope", "decorrelation"):
        assert (tmp_path / f"ensemble/A/figures/{f}.png").read_bytes()[:4] == b"\x89PNG"
    md = "\n".join(ens.report_section(tmp_path, lambda p: str(Path(p).relative_to(tmp_path))))
    assert "## Initial-condition ensembles" in md and "ensemble/A/figures/envelope.png" in md
    assert "Welch" in md and "| A | dlm | 5 |" in md
    def no_constants(c):
        raise ValueError(f"not strict JSON: {c}")
    json.loads((tmp_path / "ensemble/ensemble.json").read_text(), parse_constant=no_constants)


def test_no_ensemble_no_section(tmp_path):
    assert ens.report_section(tmp_path, str) == []


def test_claims_over_members_pair_member_k_of_each_case():
    """Claim 5 (U_E / U_A < 1) on three members: ratios 0.5, 0.9, 1.2 -> holds in 2 of 3; the lattice's
    ratio -2 lies outside the members' prediction interval 0.867 +- t(0.975, 2) 0.351 sqrt(4/3) = +- 1.75."""
    def m(u):
        return {"slug_speed_steady_cm_s": u, "com_up_change_cm": 0.0, "gradient_dyn_cm3": 100.0, "phases": []}
    members = {"A": [m(10.0), m(10.0), m(10.0)], "E": [m(5.0), m(9.0), m(12.0)]}
    rows = ens.claims_over_members(members, {"A": m(10.0), "E": m(-20.0)})
    r = next(d for d in rows if d["cases"] == "E vs A" and d["metric"].startswith("U_E / U_A"))
    assert r["members"] == 3 and r["mean"] == pytest.approx((0.5 + 0.9 + 1.2) / 3)
    assert r["members_hold"] == 2 and r["members_judged"] == 3 and r["lattice_holds"] == "yes"
    assert r["thesis_lattice_value"] == -2.0 and r["inside_ensemble"] == "no"
    assert {d["cases"] for d in rows} == {"E vs A"}     # one-case claims are per-case metrics; B, F, G not run
