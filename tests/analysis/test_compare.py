"""Comparison metrics and Richardson estimates (analysis/compare.py).

Truths: synthetic slug trajectories whose differences are known in closed form (a shifted, a
scaled and a delayed copy of an analytic reference); sequences f(h) = f0 + C h^p with known order
p and limit f0.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from analysis.compare import (agree_within_bands, common_grid, observed_order, richardson,
                              slug_comparison, time_lag, trajectory_differences, uncertainty)
from slugflow.runio import SLUG_COLUMNS

CASE = {"forcing": {"mean_pressure_gradient_dyn_cm3": [0.0, 0.0, 100.0],   # flow along -z
                    "gravity_cm_s2": [-981.0, 0.0, 0.0]},                 # up = +x
        "events": []}
U_INF, T_ACC = 12.0, 0.05          # cm/s, s: flow speed u(t) = U_INF (1 - exp(-t/T))
RISE, T_RISE = 0.2, 0.1            # cm, s: com_x(t) = 0.5 + RISE (1 - exp(-t/T_RISE))
T_END = 1.0


def slug(t, delay=0.0, speed_scale=1.0, x_shift=0.0):
    """Analytic slug series; `delay` shifts the whole motion later (at rest before)."""
    s = np.clip(np.asarray(t, float) - delay, 0.0, None)
    u = speed_scale * U_INF * (1 - np.exp(-s / T_ACC))
    z = -speed_scale * U_INF * (s - T_ACC * (1 - np.exp(-s / T_ACC)))
    x = 0.5 + RISE * (1 - np.exp(-s / T_RISE)) + x_shift
    vx = RISE / T_RISE * np.exp(-s / T_RISE) * (s > 0)
    df = pd.DataFrame({c: np.zeros(len(t)) for c in SLUG_COLUMNS})
    df["t_s"] = t
    df["com_x_cm"], df["com_y_cm"], df["com_z_cm"] = x, 0.4, 1.8 + z
    df["vel_x_cm_s"], df["vel_y_cm_s"], df["vel_z_cm_s"] = vx, 0.0, -u
    return df


T_REF = np.linspace(0.0, T_END, 2001)      # 0.5 ms outputs
T_TEST = np.linspace(0.0, T_END, 1001)     # 1 ms outputs: a different grid on purpose


def test_common_grid_is_overlap_at_coarser_step():
    t = common_grid(slug(np.linspace(0.1, 0.9, 81)), slug(T_REF))
    assert t[0] == pytest.approx(0.1) and t[-1] == pytest.approx(0.9)
    assert np.diff(t) == pytest.approx(np.full(80, 0.01))
    with pytest.raises(ValueError, match="do not overlap"):
        common_grid(slug(np.linspace(0, 1, 11)), slug(np.linspace(2, 3, 11)))


def test_shifted_copy_gives_the_shift():
    d = trajectory_differences(slug(T_TEST, x_shift=0.05), slug(T_REF))
    assert d["com_x_cm"]["rms"] == pytest.approx(0.05, rel=1e-9)
    assert d["com_x_cm"]["max"] == pytest.approx(0.05, rel=1e-9)
    # scale "range" of the reference com_x is the rise over [0, 1] s
    rng = RISE * (1 - math.exp(-T_END / T_RISE))
    assert d["com_x_cm"]["rms_rel"] == pytest.approx(0.05 / rng, rel=1e-9)
    # the 1 ms common grid falls on samples of both runs: the other trajectories agree exactly
    for c in ("com_y_cm", "com_z_cm", "vel_x_cm_s", "vel_z_cm_s"):
        assert d[c]["max"] < 1e-12
    assert math.isnan(d["com_y_cm"]["rms_rel"])        # constant reference: no range to divide by


def test_scaled_copy_gives_the_scale():
    k = 0.8
    test, ref = slug(T_TEST, speed_scale=k), slug(T_REF)
    d = trajectory_differences(test, ref, scale="steady")
    # vel_z difference = (k - 1) u(t): max at the end, |k - 1| U_INF (1 - e^{-20})
    assert d["vel_z_cm_s"]["max"] == pytest.approx((1 - k) * U_INF, rel=1e-6)
    assert d["vel_z_cm_s"]["max_rel"] == pytest.approx(1 - k, rel=1e-6)   # steady |u| = U_INF
    t = T_TEST
    rms = (1 - k) * U_INF * math.sqrt(np.mean((1 - np.exp(-t / T_ACC)) ** 2))
    assert d["vel_z_cm_s"]["rms"] == pytest.approx(rms, rel=1e-6)
    s = slug_comparison(test, ref, CASE)
    assert s["steady_speed_ratio"] == pytest.approx(k, rel=1e-9)
    # scaling keeps the timing; the two output grids (1 ms, 0.5 ms) interpolate the exponential
    # differently by < dt^2 / (8 T) = 2.5e-6 s
    assert s["time_to_90pct_diff_s"] == pytest.approx(0.0, abs=5e-6)
    assert s["com_up_change_diff_cm"] == pytest.approx(0.0, abs=1e-12)


def test_delayed_copy_gives_the_delay():
    tau = 0.0373                        # not a multiple of either output interval
    test, ref = slug(T_TEST, delay=tau), slug(T_REF)
    s = slug_comparison(test, ref, CASE)
    # time to 90 % of the steady speed: T ln 10 in both, shifted by tau; linear interpolation
    # between 1 ms samples of an exponential: error < (dt)^2 / (8 T) ~ 3e-6 s
    assert s["phases"][0]["time_to_90pct_ref_s"] == pytest.approx(T_ACC * math.log(10), abs=1e-5)
    assert s["time_to_90pct_diff_s"] == pytest.approx(tau, abs=1e-5)
    assert s["steady_speed_ratio"] == pytest.approx(1.0, abs=1e-6)
    # final rise of the centre of mass: RISE (1 - e^{-(1 - tau)/T}) against RISE (1 - e^{-1/T})
    exact = RISE * (math.exp(-T_END / T_RISE) - math.exp(-(T_END - tau) / T_RISE))
    assert s["com_up_final_change_diff_cm"] == pytest.approx(exact, rel=1e-6, abs=1e-12)
    assert time_lag(test, ref, "vel_z_cm_s", max_lag_s=0.1) == pytest.approx(tau, abs=2e-4)
    assert time_lag(ref, test, "com_x_cm", max_lag_s=0.1) == pytest.approx(-tau, abs=2e-4)


def test_bad_scale_names_the_choices():
    with pytest.raises(ValueError, match="scale = 'mean'"):
        trajectory_differences(slug(T_TEST), slug(T_REF), scale="mean")


# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("p", [1.0, 1.7, 2.0])
def test_richardson_recovers_order_and_limit(p):
    f0, C, r = 2.0, 0.3, 2.0
    f = [f0 + C * h ** p for h in (0.4, 0.2, 0.1)]          # coarse -> fine
    assert observed_order(*f, r) == pytest.approx(p, rel=1e-10)
    u = uncertainty(f, r, assumed_order=2.0)
    assert u["order_source"] == "observed"
    assert u["extrapolated"] == pytest.approx(f0, rel=1e-12)
    # band = 1.25 x the exact error of the finest level (the estimate is exact here)
    assert u["band"] == pytest.approx(1.25 * C * 0.1 ** p, rel=1e-9)
    two = richardson(f[1], f[2], r, p)
    assert two["extrapolated"] == pytest.approx(f0, rel=1e-12)
    assert two["error_fine"] == pytest.approx(-C * 0.1 ** p, rel=1e-9)


def test_non_monotone_levels_fall_back_to_assumed_order():
    f = [1.0, 1.2, 1.1]                                      # oscillating
    assert math.isnan(observed_order(*f, 2.0))
    u = uncertainty(f, 2.0, assumed_order=2.0)
    assert u["order_source"] == "assumed" and u["safety"] == 3.0
    assert u["band"] == pytest.approx(3.0 * 0.1 / 3.0)      # Fs |f_f - f_m| / (r^p - 1)
    with pytest.raises(ValueError, match="refinement ratio"):
        observed_order(1.0, 2.0, 3.0, 1.0)
    with pytest.raises(ValueError, match="2 or 3"):
        uncertainty([1.0], 2.0, 2.0)


def test_agreement_within_combined_band():
    assert agree_within_bands(1.0, 0.1, 1.25, 0.2)["agree"] is True          # 0.25 <= 0.3
    assert agree_within_bands(1.0, 0.1, 1.35, 0.2)["agree"] is False         # 0.35 > 0.3
    q = agree_within_bands(1.0, 0.3, 1.45, 0.4, combine="quadrature")
    assert q["combined_band"] == pytest.approx(0.5) and q["agree"] is True
    assert agree_within_bands(1.0, 0.3, 1.55, 0.4, combine="quadrature")["agree"] is False


# --- analysis.crossval: the per-case comparison the pipeline runs (rule compare) -------------------
@pytest.mark.parametrize("p, main_is_fine", [(2.0, True), (1.0, True), (2.0, False)])
def test_two_level_band_recovers_the_error_of_a_known_sequence(p, main_is_fine):
    """f(h) = f0 + C h^p: the Richardson estimate of the main level's error is exact, band = 3 x it."""
    from analysis.crossval import band_two_levels
    f0, C = 10.0, 3.0
    f = lambda h: f0 + C * h ** p
    h_main, h_second = (0.05, 0.1) if main_is_fine else (0.1, 0.05)
    b = band_two_levels(f(h_main), h_main, f(h_second), h_second, p)
    assert b["extrapolated"] == pytest.approx(f0, rel=1e-12)
    assert b["band"] == pytest.approx(3.0 * abs(f(h_main) - f0), rel=1e-12)
    with pytest.raises(ValueError, match="same spacing"):
        band_two_levels(1.0, 0.1, 1.0, 0.1, p)


def test_comparison_of_synthetic_runs_returns_the_known_ratio_and_band(tmp_path):
    """Two synthetic runs whose layer speeds differ by a factor 2: steady speed ratio 2; a second dlm
    level with speeds 1.2x gives the band 3 |f_fine - f_coarse| / (2^2 - 1)."""
    from analysis.crossval import write_comparison
    from analysis.runs import load_run
    from analysis.synthetic import write_run
    from slugflow.case import load_case
    over = ["run.end_time_s=0.03", "run.output_interval_s=0.005", "dlm.h_cm=0.05"]
    case = load_case("cases/A.yaml", over)
    write_run(tmp_path / "dlm", case, layer_speeds=(2, 4, 6), tau=0.003, simulator="dlm")
    write_run(tmp_path / "cfd", case, layer_speeds=(1, 2, 3), tau=0.003, simulator="cfddem")
    write_run(tmp_path / "dlm2", load_case("cases/A.yaml", over + ["dlm.h_cm=0.1"]),
              layer_speeds=(2.4, 4.8, 7.2), tau=0.003, simulator="dlm")
    runs = {k: load_run(tmp_path / k) for k in ("dlm", "cfd", "dlm2")}
    c = write_comparison(runs["dlm"], runs["cfd"], tmp_path / "out", test2=runs["dlm2"], orders={"test": 2})
    assert c["slug"]["steady_speed_ratio"] == pytest.approx(2.0, rel=1e-6)
    u = c["bands"]["dlm"]["value"]
    assert c["bands"]["dlm"]["band"] == pytest.approx(3 * 0.2 * u / 3, rel=1e-6)
    assert "agreement" not in c                      # cfddem has no second level here
    row = pd.read_csv(tmp_path / "out" / "compare.csv", keep_default_na=False)
    assert row["agree_within_band"].iloc[0] == "n/a"
    for f in ("overlay.png", "snapshots.png"):
        assert (tmp_path / "out" / f).read_bytes()[:4] == b"\x89PNG"


def test_bands_csv_replaces_the_two_level_band_only_for_the_runs_it_holds(tmp_path):
    """Where bands.csv (convergence levels) has a run's steady speed at the run's own production value,
    the comparison takes its combined band, with the space and time parts and the time axis' extrapolation;
    a row whose production value is another run's (an older scheme) does not attach, so the run keeps its
    two-level band, or none; the contact models of both runs are recorded."""
    from analysis.crossval import write_comparison
    from analysis.metrics import run_metrics
    from analysis.runs import load_run
    from analysis.synthetic import write_run
    from slugflow.case import load_case
    over = ["run.end_time_s=0.03", "run.output_interval_s=0.005", "dlm.h_cm=0.05"]
    write_run(tmp_path / "dlm", load_case("cases/A.yaml", over), layer_speeds=(2, 4, 6), tau=0.003, simulator="dlm")
    write_run(tmp_path / "cfd", load_case("cases/A.yaml", over), layer_speeds=(1, 2, 3), tau=0.003,
              simulator="cfddem")
    write_run(tmp_path / "dlm2", load_case("cases/A.yaml", over + ["dlm.h_cm=0.1"]),
              layer_speeds=(2.4, 4.8, 7.2), tau=0.003, simulator="dlm")
    runs = {k: load_run(tmp_path / k) for k in ("dlm", "cfd", "dlm2")}
    u, v = (run_metrics(runs[k])["slug_speed_steady_cm_s"] for k in ("dlm", "cfd"))
    row = lambda sim, axis, prod, band, extra=None, order=float("nan"): dict(
        simulator=sim, case="A", quantity="slug_speed_steady_cm_s", axis=axis, value_production=prod,
        band_abs=band, band_production_abs=band, value_extrapolated=extra if extra is not None else prod,
        order_used=order, convergence="monotone", levels="space 3, time 3")
    bands = pd.DataFrame([row("dlm", "space", u, 0.3, order=2.0), row("dlm", "time", u, 0.4, extra=1.05 * u),
                          row("dlm", "combined", u, 0.5),
                          row("cfddem", "combined", 1.01 * v, 0.7)])      # another run's value: not v's
    c = write_comparison(runs["dlm"], runs["cfd"], tmp_path / "out", test2=runs["dlm2"], orders={"test": 2},
                         bands=bands)
    b = c["bands"]["dlm"]
    assert (b["source"], b["band"], b["band_space"], b["band_time"], b["order"]) == (
        "convergence levels", 0.5, 0.3, 0.4, 2.0)
    assert "cfddem" not in c["bands"] and "agreement" not in c        # its row is not this run's
    assert c["test_contact"] == "thesis" and c["ref_contact"] == "liggghts"
    out = pd.read_csv(tmp_path / "out" / "compare.csv", keep_default_na=False)
    assert float(out["band_dlm_time_cm_s"].iloc[0]) == pytest.approx(0.4)
    assert float(out["steady_speed_dlm_dt0_cm_s"].iloc[0]) == pytest.approx(1.05 * u)
    # the other way round: dlm's row is an older run's, so dlm keeps its two-level band; cfddem's matches
    # to the round-off that another machine leaves (2e-4, within SAME_RUN_RTOL)
    bands = pd.DataFrame([row("dlm", "combined", 0.9 * u, 0.5), row("cfddem", "combined", 1.0002 * v, 0.7)])
    c = write_comparison(runs["dlm"], runs["cfd"], tmp_path / "out2", test2=runs["dlm2"], orders={"test": 2},
                         bands=bands)
    assert c["bands"]["dlm"]["order_source"] == "assumed"
    assert c["bands"]["dlm"]["band"] == pytest.approx(3 * 0.2 * u / 3, rel=1e-6)
    assert c["bands"]["cfddem"]["band"] == 0.7
    assert c["agreement"]["combined_band"] == pytest.approx(0.7 + c["bands"]["dlm"]["band"])


def test_contact_decomposition_splits_the_difference():
    """thesis - cfddem = (thesis - hertz) + (hertz - cfddem), per case, in cm/s and % of cfddem."""
    from analysis.report import contact_decomposition
    main = pd.DataFrame([{"case": "A", "test": "dlm", "ref": "cfddem", "steady_speed_dlm_cm_s": 20.0,
                          "steady_speed_cfddem_cm_s": 23.0, "band_dlm_cm_s": 1.0}])
    hz = pd.DataFrame([{"case": "A", "test": "dlm", "ref": "cfddem", "steady_speed_dlm_cm_s": 21.5,
                        "steady_speed_cfddem_cm_s": 23.0}])
    d = contact_decomposition(main, hz).iloc[0]
    assert d["contact: thesis - hertz"] == pytest.approx(-1.5) and d["coupling: hertz - cfddem"] == pytest.approx(-1.5)
    assert d["total dlm - cfddem"] == pytest.approx(d["contact: thesis - hertz"] + d["coupling: hertz - cfddem"])
    assert d["coupling (%)"] == pytest.approx(-150 / 23)


def test_claims_pivot_puts_the_simulators_side_by_side():
    from analysis.report import claims_pivot
    rows = [{"simulator": s, "claim": 1, "cases": "A", "metric": m, "expected": "> 0", "value": v, "holds": h}
            for s, m, v, h in (("dlm", "m1", 1.0, "yes"), ("cfddem", "m1", -1.0, "no"), ("dlm", "m2", 2.0, "yes"),
                               ("cfddem", "m2", 3.0, "yes"))]
    p = claims_pivot(pd.DataFrame(rows))
    assert list(p.columns) == ["claim", "cases", "metric", "expected", "dlm value", "dlm holds",
                               "cfddem value", "cfddem holds"]
    assert p.set_index("metric").loc["m1", "cfddem holds"] == "no" and len(p) == 2
