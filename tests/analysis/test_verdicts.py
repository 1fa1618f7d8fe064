"""Claim verdicts under numerical bands (analysis/verdicts.py) and the band study on run levels
(analysis/levels.py -> convergence.csv, bands.csv, claims.csv verdicts, the report's conclusion).

Truths: interval logic on hand-made values and bands; synthetic run directories (analysis.synthetic)
whose velocities scale as (1 + K h^2) with the grid and (1 + L dt) with the time step, so that the
observed orders are 2 and 1 exactly, the extrapolated speed is known, and ratios between cases are
the same on every level (a zero band).
"""
from __future__ import annotations

import copy
import json
import math

import pandas as pd
import pytest

from analysis import verdicts
from analysis.levels import claim_band, load_bands, run_study
from analysis.metrics import run_metrics
from analysis.runs import load_run
from analysis.synthetic import write_run
from analysis.tables import write_claims
from slugflow.case import load_case

H, FAILS, UNDEC = verdicts.HOLDS, verdicts.FAILS, verdicts.UNDECIDED


@pytest.mark.parametrize("test, value, band, expected", [
    (("lt", 1.0), 0.8, 0.1, H), (("lt", 1.0), 0.8, 0.2, UNDEC), (("lt", 1.0), 1.3, 0.2, FAILS),
    (("lt", 1.0), 0.8, 0.0, H), (("lt", 1.0), 1.0, 0.0, FAILS),
    (("gt", 0.0), 0.05, 0.04, H), (("gt", 0.0), 0.05, 0.06, UNDEC), (("gt", 0.0), -0.05, 0.01, FAILS),
    (("between", 1.6, 2.4), 2.0, 0.3, H), (("between", 1.6, 2.4), 2.0, 0.5, UNDEC),
    (("between", 1.6, 2.4), 1.2, 0.3, FAILS), (("between", 1.6, 2.4), 2.6, 0.1, FAILS),
    (("abs_le", 0.05), -0.02, 0.02, H), (("abs_le", 0.05), 0.04, 0.02, UNDEC), (("abs_le", 0.05), -0.1, 0.04, FAILS),
    (("increasing",), [1.0, 2.0, 3.0], [0.4, 0.4, 0.4], H), (("increasing",), [1.0, 2.0, 3.0], [0.6, 0.6, 0.6], UNDEC),
    (("increasing",), [1.0, 3.0, 2.0], [0.1, 0.1, 0.1], FAILS), (("increasing",), [1.0, 3.0, 2.0], [0.1, 0.1, 1.0], UNDEC),
    (("first_lt_last",), [0.2, 0.3], [0.01, 0.01], H), (("first_lt_last",), [0.4, 0.3], [0.01, 0.01], FAILS),
])
def test_verdict_on_intervals(test, value, band, expected):
    assert verdicts.verdict(test, value, band) == expected


def test_missing_value_or_band_is_undecided():
    assert verdicts.verdict(("lt", 1.0), 0.5, None) == UNDEC
    assert verdicts.verdict(("lt", 1.0), float("nan"), 0.1) == UNDEC
    assert verdicts.verdict(("increasing",), [1.0, None, 3.0], 0.1) == UNDEC
    assert verdicts.verdict(("lt", 1.0), 0.5, float("inf")) == UNDEC


def test_agreement_of_two_methods():
    assert verdicts.agreement(20.0, 2.0, 23.0, 1.5) == verdicts.AGREE          # |3| <= 3.5
    assert verdicts.agreement(20.0, 1.0, 23.0, 1.5) == verdicts.DISAGREE       # |3| > 2.5
    assert verdicts.agreement([1.0, 2.0], [0.1, 0.1], [1.05, 2.5], [0.1, 0.1]) == verdicts.DISAGREE
    assert verdicts.agreement(20.0, None, 23.0, 1.0) == UNDEC


# ---------------------------------------------------------------------------------------------
# band study on synthetic levels
# ---------------------------------------------------------------------------------------------
K_H, L_DT = 40.0, 60.0        # speeds x (1 + K h^2) in space, x (1 + L dt) in time
H0, DT0 = 0.05, 2.0e-3        # production level


def _case(name, h, dt):
    c = load_case(f"cases/{name}.yaml", ["run.end_time_s=0.3", "run.output_interval_s=0.01",
                                         "events=[]", f"dlm.h_cm={h}", f"dlm.dt_max_s={dt}"])
    return c


def _levels(tmp_path, cases=("A", "B", "E")):
    levels = {"dlm": (H0, DT0), "dlm-h2": (H0 / 2, DT0), "dlm-h4": (H0 / 4, DT0), "dlm-hc": (2 * H0, DT0),
              "dlm-dt2": (H0, DT0 / 2), "dlm-dt4": (H0, DT0 / 4)}
    base = {"A": (1.0, 2.0, 3.0), "B": (2.0, 3.0, 5.0), "E": (0.5, 0.8, 1.0)}
    for name, (h, dt) in levels.items():
        for c in cases:
            f = (1 + K_H * h ** 2) * (1 + L_DT * dt)
            write_run(tmp_path / name / c, _case(c, h, dt), layer_speeds=[f * u for u in base[c]],
                      layer_rises=(0.0, 0.01 * f, 0.03 * f), tau=0.03, simulator="dlm")
            if name == "dlm":
                m = run_metrics(load_run(tmp_path / name / c))
                (tmp_path / name / c / "metrics.json").write_text(json.dumps(m))
    return levels


SPEC = {"simulator": "dlm", "production": "dlm", "cases": ["A", "B", "E"],
        "axes": {"space": {"formal_order": 2, "cases": ["A", "B", "E"], "levels": ["dlm-hc", "dlm", "dlm-h2"]},
                 "time": {"formal_order": 1, "cases": ["A", "B", "E"], "levels": ["dlm", "dlm-dt2", "dlm-dt4"]}}}


def test_band_study_recovers_orders_and_extrapolation(tmp_path):
    _levels(tmp_path)
    bands = run_study(tmp_path, [SPEC], tmp_path / "convergence.csv", tmp_path / "bands.csv", tmp_path / "traj")
    conv = pd.read_csv(tmp_path / "convergence.csv")
    assert list(conv.columns) == ["simulator", "case", "quantity", "axis", "level", "h_cm", "dt_s", "value"]
    a = conv[(conv.case == "A") & (conv.quantity == "slug_speed_steady_cm_s") & (conv.axis == "space")]
    assert sorted(a["h_cm"]) == pytest.approx([H0 / 2, H0, 2 * H0]) and set(a["level"]) == {"dlm-hc", "dlm", "dlm-h2"}
    b = load_bands(tmp_path / "bands.csv")
    for col in ("simulator", "case", "quantity", "value_finest", "value_extrapolated", "observed_order",
                "convergence", "levels", "band_abs", "band_rel"):
        assert col in b.columns
    u = b[(b.case == "A") & (b.quantity == "slug_speed_steady_cm_s")].set_index("axis")
    assert u.loc["space", "observed_order"] == pytest.approx(2.0, rel=1e-4)
    assert u.loc["time", "observed_order"] == pytest.approx(1.0, rel=1e-4)
    assert u.loc["space", "convergence"] == "monotone" and u.loc["combined", "convergence"] == "monotone"
    prod = u.loc["combined", "value_production"]
    f = (1 + K_H * H0 ** 2) * (1 + L_DT * DT0)
    u_inf = prod / f        # both errors removed
    # space and time studies each remove their own factor; the additive model is exact to the
    # cross term K h^2 L dt
    assert u.loc["combined", "value_extrapolated"] == pytest.approx(u_inf, rel=2 * K_H * H0 ** 2 * L_DT * DT0)
    # bands about the production run: Fs |f_ext - f_prod| per axis, combined in quadrature
    bs = 1.25 * prod * (1 - 1 / (1 + K_H * H0 ** 2))
    bt = 1.25 * prod * (1 - 1 / (1 + L_DT * DT0))
    assert u.loc["space", "band_production_abs"] == pytest.approx(bs, rel=1e-3)
    assert u.loc["time", "band_production_abs"] == pytest.approx(bt, rel=1e-3)
    assert u.loc["combined", "band_abs"] == pytest.approx(math.hypot(bs, bt), rel=1e-3)
    # a ratio of two cases is the same on every level: no numerical band, and its claim verdict is firm
    r = b[(b.case == "B vs A") & (b.axis == "combined") & (b.quantity.str.startswith("claim2#"))
          & b["value_production"].notna()]
    assert len(r) >= 2 and (r["band_abs"] < 1e-8 * r["value_production"].abs()).all()    # round-off
    # trajectory bands: one file per case, flow speed band zero at t = 0 and growing with the speed
    t = pd.read_csv(tmp_path / "traj" / "dlm" / "A.csv")
    assert t["slug_speed_cm_s_band"].iloc[0] == pytest.approx(0.0, abs=1e-12)
    assert t["slug_speed_cm_s_band"].iloc[-1] == pytest.approx(
        math.hypot(bs, bt) * t["slug_speed_cm_s"].iloc[-1] / prod, rel=0.02)


def test_a_level_limited_to_some_cases(tmp_path):
    """Case A lacks the coarse level (a coarse grid it cannot run at): it gets its space band from the
    two finer levels with the assumed order, the others keep the three-level observed order, and a claim
    between A and B uses the levels both have."""
    _levels(tmp_path)
    spec = copy.deepcopy(SPEC)
    spec["axes"]["space"]["levels"] = ["dlm-hc", "dlm", "dlm-h2", "dlm-h4"]
    spec["axes"]["space"]["level_cases"] = {"dlm-hc": ["B", "E"]}
    for c in ("A", "B", "E"):
        assert (tmp_path / "dlm-hc" / c).exists()
    import shutil
    shutil.rmtree(tmp_path / "dlm-hc" / "A")       # as if it had never run
    run_study(tmp_path, [spec], tmp_path / "c.csv", tmp_path / "bands.csv", tmp_path / "traj")
    b = load_bands(tmp_path / "bands.csv")
    sp = b[(b.quantity == "slug_speed_steady_cm_s") & (b.axis == "space")].set_index("case")
    assert int(sp.loc["A", "levels"]) == 3 and int(sp.loc["B", "levels"]) == 4
    assert sp.loc["A", "observed_order"] == pytest.approx(2.0, rel=1e-3)
    assert sp.loc["B", "observed_order"] == pytest.approx(2.0, rel=1e-3)
    conv = pd.read_csv(tmp_path / "c.csv")
    assert not ((conv.case == "A") & (conv.level == "dlm-hc")).any()
    pair = conv[(conv.case == "B vs A") & (conv.axis == "space")]
    assert len(pair) and set(pair["level"]) == {"dlm", "dlm-h2", "dlm-h4"}


def test_model_form_is_the_spread_of_the_alternatives_and_stays_out_of_the_band(tmp_path):
    """An alternative sub-model whose speeds are 0.9 x and 1.05 x the production run's: the model-form
    row is 10 % of the production value, the combined numerical band is the one without it."""
    _levels(tmp_path)
    for name, f in (("dlm-alt1", 0.9), ("dlm-alt2", 1.05)):
        for c in ("A", "B", "E"):
            base = {"A": (1.0, 2.0, 3.0), "B": (2.0, 3.0, 5.0), "E": (0.5, 0.8, 1.0)}[c]
            g = f * (1 + K_H * H0 ** 2) * (1 + L_DT * DT0)
            write_run(tmp_path / name / c, _case(c, H0, DT0), layer_speeds=[g * u for u in base],
                      layer_rises=(0.0, 0.01 * g, 0.03 * g), tau=0.03, simulator="dlm")
    spec = copy.deepcopy(SPEC)
    spec["axes"]["model_form"] = {"formal_order": math.nan, "cases": ["A", "B", "E"],
                                  "levels": ["dlm", "dlm-alt1", "dlm-alt2"]}
    run_study(tmp_path, [SPEC], tmp_path / "c0.csv", tmp_path / "b0.csv", tmp_path / "t0")
    run_study(tmp_path, [spec], tmp_path / "c.csv", tmp_path / "b.csv", tmp_path / "t")
    b0, b = load_bands(tmp_path / "b0.csv"), load_bands(tmp_path / "b.csv")
    q = (b.case == "E") & (b.quantity == "slug_speed_steady_cm_s")
    mf = b[q & (b.axis == "model_form")].iloc[0]
    assert mf["band_rel"] == pytest.approx(0.10, rel=1e-6) and mf["convergence"] == "alternatives"
    assert int(mf["levels"]) == 3 and math.isnan(mf["value_extrapolated"])
    comb = lambda t: t[(t.case == "E") & (t.quantity == "slug_speed_steady_cm_s") & (t.axis == "combined")].iloc[0]
    assert comb(b)["band_abs"] == comb(b0)["band_abs"] and comb(b)["levels"] == comb(b0)["levels"]
    assert (pd.read_csv(tmp_path / "c.csv").axis == "model_form").any()
    from analysis.levels import band_table
    row = band_table(b).set_index(["simulator", "case"]).loc[("dlm", "E")]
    assert row["model form (not in band)"].endswith("(10.0%)") and "model_form" not in row["order per axis"]


def test_space_levels_at_other_time_steps_are_moved_to_the_production_step(tmp_path):
    """dlm's space levels follow the CFL limit, so a finer grid also takes smaller steps. With additive
    errors u (1 + K h^2 + L dt) and the space levels at dt proportional to h, the raw space series mixes
    both errors; moved to the production step with the time axis' own fit it has order 2 exactly, and
    the combined extrapolation recovers u."""
    base = {"A": (1.0, 2.0, 3.0)}["A"]
    levels = {"dlm": (H0, DT0), "dlm-hc": (2 * H0, 2 * DT0), "dlm-h2": (H0 / 2, DT0 / 2),
              "dlm-dt2": (H0, DT0 / 2), "dlm-dt4": (H0, DT0 / 4)}
    for name, (h, dt) in levels.items():
        f = 1 + K_H * h ** 2 + L_DT * dt
        write_run(tmp_path / name / "A", _case("A", h, dt), layer_speeds=[f * u for u in base],
                  layer_rises=(0.0, 0.01 * f, 0.03 * f), tau=0.03, simulator="dlm")
    spec = {"simulator": "dlm", "production": "dlm", "cases": ["A"],
            "axes": {"space": {"formal_order": 2, "cases": ["A"], "levels": ["dlm-hc", "dlm", "dlm-h2"]},
                     "time": {"formal_order": 1, "cases": ["A"], "levels": ["dlm", "dlm-dt2", "dlm-dt4"]}}}
    run_study(tmp_path, [spec], tmp_path / "c.csv", tmp_path / "b.csv", tmp_path / "t")
    b = load_bands(tmp_path / "b.csv")
    u = b[(b.case == "A") & (b.quantity == "slug_speed_steady_cm_s")].set_index("axis")
    assert u.loc["time", "observed_order"] == pytest.approx(1.0, rel=1e-4)
    assert u.loc["space", "observed_order"] == pytest.approx(2.0, rel=1e-4)
    assert u.loc["space", "convergence"] == "monotone" and "moved to the production time step" in u.loc["space", "notes"]
    prod = u.loc["combined", "value_production"]
    u_inf = prod / (1 + K_H * H0 ** 2 + L_DT * DT0)
    assert u.loc["combined", "value_extrapolated"] == pytest.approx(u_inf, rel=1e-4)
    # the raw values stay in convergence.csv, as measured
    conv = pd.read_csv(tmp_path / "c.csv")
    raw = conv[(conv.axis == "space") & (conv.level == "dlm-h2") & (conv.quantity == "slug_speed_steady_cm_s")]
    assert raw["value"].iloc[0] == pytest.approx(u_inf * (1 + K_H * H0 ** 2 / 4 + L_DT * DT0 / 2), rel=1e-3)


def test_production_level_cannot_be_limited():
    from analysis.levels import study
    spec = copy.deepcopy(SPEC)
    spec["axes"]["space"]["level_cases"] = {"dlm": ["A"]}
    with pytest.raises(ValueError, match="production run belongs to every case"):
        study("/nonexistent", spec)


def test_claims_get_verdicts_from_the_bands(tmp_path):
    _levels(tmp_path)
    run_study(tmp_path, [SPEC], tmp_path / "c.csv", tmp_path / "bands.csv", tmp_path / "traj")
    bands = load_bands(tmp_path / "bands.csv")
    m = [json.loads((tmp_path / "dlm" / c / "metrics.json").read_text()) for c in ("A", "B", "E")]
    # a second "simulator": the same runs, with its speeds 30 % higher in case A only and no bands
    m2 = copy.deepcopy(m)
    for x in m2:
        x["simulator"] = "cfddem"
    m2[0]["slug_speed_steady_cm_s"] *= 1.3
    df = write_claims(m + m2, tmp_path / "claims.csv", tmp_path / "claims.md", "test", bands=bands,
                      bands_source="synthetic")
    for col in ("verdict_dlm", "verdict_cfddem", "verdict_agreement", "band", "verdict"):
        assert col in df.columns
    d = df[df.simulator == "dlm"].reset_index(drop=True)
    assert (df[df.simulator == "cfddem"]["verdict"] == UNDEC).all()      # no bands for cfddem
    # claim 1 layer speeds of A: 1 < 2 < 3 (x f) with bands of a few per cent: holds
    row = d[(d.claim == 1) & (d.cases == "A")].iloc[0]
    assert row["verdict"] == H and row["verdict_agreement"] == UNDEC
    # claim 5, U_E / U_A < 1: the same on every level, zero band -> holds, like the plain check
    row = d[(d.claim == 5) & (d.cases == "E vs A")].iloc[0]
    assert row["holds"] == "yes" and row["verdict"] == H
    # verdict_dlm repeats the dlm verdict on the cfddem rows
    assert list(df[df.simulator == "cfddem"]["verdict_dlm"]) == list(d["verdict"])
    assert "Bands: synthetic" in (tmp_path / "claims.md").read_text()
    # claim_band returns None for rows without a band
    assert claim_band(bands, "cfddem", 0, 1, "A", [1, 2, 3]) is None


def test_report_leads_with_a_conclusion_from_the_verdicts(tmp_path):
    from analysis.verdicts import conclusion
    rows = []
    for sim in ("cfddem", "dlm"):
        for k, (v_d, v_c, agr) in enumerate([("holds", "holds", "agree"), ("fails", "holds", "disagree beyond combined band"),
                                             ("undecided", "holds", "undecided")]):
            rows.append({"simulator": sim, "claim": k + 1, "cases": "A", "metric": f"metric {k}: long text",
                         "verdict": v_d if sim == "dlm" else v_c, "verdict_dlm": v_d, "verdict_cfddem": v_c,
                         "verdict_agreement": agr})
    text = conclusion(pd.DataFrame(rows), None, "test bands")
    assert text.startswith("**Conclusion.**") and "test bands" in text
    assert "claim 1 A (metric 0)" in text.split("These fail")[0]          # holds for both
    assert "opposite verdicts, each beyond its band, on: claim 2 A" in text
    assert "1 checks are undecided" in text
    assert "disagree beyond their combined band on 1 checks (claim 2 A" in text


def test_publish_keeps_the_committed_bands_of_a_run_without_levels(tmp_path):
    from analysis.publish import publish
    res, pub = tmp_path / "results", tmp_path / "pub"
    (res / "dlm" / "A").mkdir(parents=True)
    (res / "dlm" / "A" / "run.json").write_text('{"git_revision": "0123abc"}')   # one clean revision
    (res / "summary.csv").write_text("a\n1\n")
    (pub / "convergence" / "dlm").mkdir(parents=True)
    (pub / "bands.csv").write_text("old bands\n")
    (pub / "convergence.csv").write_text("old levels\n")
    (pub / "convergence" / "dlm" / "A.csv").write_text("t_s\n0\n")
    (pub / "stale.csv").write_text("x\n")
    publish(res, pub, "full")
    assert (pub / "bands.csv").read_text() == "old bands\n" and (pub / "convergence" / "dlm" / "A.csv").exists()
    assert not (pub / "stale.csv").exists()
    assert "Kept from the previous docs/results" in (pub / "README.md").read_text()
    # a run with its own levels replaces them
    (res / "bands.csv").write_text("new bands\n")
    publish(res, pub, "full")
    assert (pub / "bands.csv").read_text() == "new bands\n" and not (pub / "convergence.csv").exists()
