"""Slug metrics, claims and tables on synthetic trajectories whose answers are known in closed form
(analysis.synthetic: layer k moves with the flow at U_k (1 - exp(-t/tau)) and rises a_k (1 - exp(-t/tau)))."""
import json
import shutil
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis import claims, metrics, profiles, synthetic, tables
from analysis.index import write_index
from analysis.runs import RunError, load_run
from slugflow.case import load_case

ROOT = Path(__file__).resolve().parents[2]
SPEEDS = (1.0, 2.0, 3.0)      # cm/s, bottom, middle, top layer
RISES = (0.0, 0.05, 0.2)      # cm
TAU = 0.05                    # s


def case(name, **over):
    return load_case(ROOT / "cases" / f"{name}.yaml", [f"{k}={v}" for k, v in over.items()])


@pytest.fixture(scope="module")
def run_a(tmp_path_factory):
    d = tmp_path_factory.mktemp("A")
    synthetic.write_run(d, case("A"), SPEEDS, RISES, TAU)
    return load_run(d)


def test_time_to_reach_exponential():
    # y = U (1 - e^{-t/tau}) reaches 90 % of U at tau ln 10; linear interpolation between samples
    # errs by at most dt^2 / (8 tau) in time (curvature bound), 2.5e-6 s here
    t = np.arange(0, 1.0 + 1e-12, 1e-3)
    y = 4.0 * (1 - np.exp(-t / 0.1))
    got = metrics.time_to_reach(t, y, 0.0, 1.0, 4.0)
    assert got == pytest.approx(0.1 * math.log(10), abs=1e-3 ** 2 / (8 * 0.1) * 1.01)
    # a decreasing signal: 90 % of the drop from 5 to 1 after t0 = 0.2
    y2 = np.where(t < 0.2, 5.0, 1.0 + 4.0 * np.exp(-(t - 0.2) / 0.05))
    assert metrics.time_to_reach(t, y2, 0.2, 1.0, 1.0) == pytest.approx(0.05 * math.log(10), abs=1e-5)
    # never reached -> nan
    assert math.isnan(metrics.time_to_reach(t, y, 0.0, 0.1, 4.0))


def test_window_mean_of_linear_signal_is_window_midpoint():
    t = np.linspace(0, 1, 101)
    assert metrics.window_mean(t, 3 * t + 1, 0.0, 1.0, 0.25) == pytest.approx(3 * 0.875 + 1, rel=1e-12)
    # drift of a ramp a t over the last quarter of [0, 1]: 0.25 a / (0.875 a)
    assert metrics.window_drift(t, 3 * t, 0.0, 1.0, 0.25) == pytest.approx(0.25 / 0.875, rel=1e-12)


def test_first_upward_crossing():
    t = np.linspace(0, 0.6, 61)
    assert metrics.first_upward_crossing(t, np.sin(2 * np.pi * (t - 0.3))) == pytest.approx(0.3, abs=1e-12)
    assert math.isnan(metrics.first_upward_crossing(t, -1 - t))


def test_flow_direction_follows_minus_gradient():
    assert metrics.flow_direction(case("A")).tolist() == [0.0, 0.0, -1.0]
    assert metrics.up_axis(case("A")) == 0


def test_run_metrics_known_answers(run_a):
    m = metrics.run_metrics(run_a)
    T = run_a.slug["t_s"].iloc[-1]
    assert T == pytest.approx(0.9)
    # steady speed: layers hold 24 spheres each -> mean of the layer speeds (transient e^{-13.5} ~ 1e-6)
    assert m["slug_speed_steady_cm_s"] == pytest.approx(np.mean(SPEEDS), rel=1e-5)
    # 90 % time: tau ln 10, interpolation error <= dt^2/(8 tau) with dt = 0.005 s output interval
    assert m["time_to_90pct_s"] == pytest.approx(TAU * math.log(10), abs=0.005 ** 2 / (8 * TAU) * 1.05)
    # centre of mass rise: mean of the layer rises times (1 - e^{-T/tau})
    assert m["com_up_change_cm"] == pytest.approx(np.mean(RISES) * (1 - math.exp(-T / TAU)), rel=1e-9)
    assert m["layer_speed_initial_cm_s"] == pytest.approx(SPEEDS, rel=1e-5)
    # rises keep the layers ordered, so binning by current height gives the same layers
    assert m["layer_speed_current_cm_s"] == pytest.approx(SPEEDS, rel=1e-5)
    assert m["layer_up_change_cm"] == pytest.approx(RISES, abs=1e-7)
    assert m["event_times_s"] == [] and len(m["phases"]) == 1
    assert abs(m["steady_drift"]) < 1e-5


def test_current_height_binning_differs_when_layers_cross(tmp_path):
    # bottom layer lifted above the top one: by current height its speed is the top bin's
    synthetic.write_run(tmp_path, case("A"), SPEEDS, (1.0, 0.0, 0.0), 0.01)
    m = metrics.run_metrics(load_run(tmp_path))
    assert m["layer_speed_initial_cm_s"] == pytest.approx(SPEEDS, rel=1e-5)
    assert m["layer_speed_current_cm_s"] == pytest.approx((2.0, 3.0, 1.0), rel=1e-5)


def test_event_phases(tmp_path):
    # D: speeds cut to 20 % at the event, approached with tau_e = 0.02 s
    # run to 0.8 s (independent of the case file's length) so the post-event window is settled
    synthetic.write_run(tmp_path, case("D", **{"run.end_time_s": 0.8}), SPEEDS, RISES, TAU, event_factor=0.2,
                        tau_event=0.02)
    m = metrics.run_metrics(load_run(tmp_path))
    pre, post = m["phases"]
    assert pre["t_end_s"] == post["t_start_s"] == 0.402
    # steady window: outputs in the last quarter of [0, 0.402], still 0.1 % short of the 2 cm/s limit
    tw = np.arange(0.305, 0.4001, 0.005)
    assert pre["slug_speed_steady_cm_s"] == pytest.approx(np.mean(2.0 * (1 - np.exp(-tw / TAU))), rel=1e-9)
    assert post["slug_speed_steady_cm_s"] == pytest.approx(0.4, rel=1e-4)
    assert m["slug_speed_final_cm_s"] == post["slug_speed_steady_cm_s"]
    # 90 % of the drop at tau_e ln 10 = 0.046 s; the event falls between outputs (0.400, 0.405), so
    # the speed at the event is interpolated across the kink: allow one output interval
    assert post["time_to_90pct_s"] == pytest.approx(0.02 * math.log(10), abs=0.005)


def test_load_run_errors(tmp_path, run_a):
    with pytest.raises(RunError, match="run.json"):
        load_run(tmp_path)
    (tmp_path / "run.json").write_text(json.dumps({"case": run_a.case}))
    run_a.slug.drop(columns=["com_x_cm"]).to_csv(tmp_path / "slug.csv", index=False)
    with pytest.raises(RunError, match="com_x_cm"):
        load_run(tmp_path)


def _m(U, G, rise=0.0, layers=(1, 2, 3), layer_rise=(0.0, 0.0, 0.1), phases=None):
    return {"slug_speed_steady_cm_s": U, "gradient_dyn_cm3": G, "com_up_change_cm": rise, "lift_onset_s": 0.3,
            "layer_speed_initial_cm_s": list(layers), "layer_up_change_cm": list(layer_rise),
            "phases": phases or [], "time_to_90pct_s": 0.1}


def _ph(U, t90, rise):
    return {"slug_speed_steady_cm_s": U, "time_to_90pct_s": t90, "com_up_change_cm": rise}


def thesis_like():
    return {"A": _m(10, 100, 0.1), "B": {**_m(11, 200, 0.1), "lift_onset_s": 0.2},
            "C": _m(20, 400, phases=[_ph(20, 0.2, 0.0), _ph(25, 0.1, 0.2)]),
            "D": _m(20, 400, phases=[_ph(20, 0.2, 0.0), _ph(2, 0.05, -0.1)]),
            "E": _m(2, 100, -0.05), "F": _m(4.1, 200, 0.0), "G": _m(2, 200, -0.1)}


def test_claims_hold_on_thesis_like_metrics():
    rows = claims.evaluate(thesis_like())
    assert {r["claim"] for r in rows} == set(claims.CLAIMS)
    assert [r for r in rows if r["holds"] != "yes"] == []
    assert {r["note"] for r in rows} == {""}


def test_claims_flag_unsteady_cases():
    m = thesis_like()
    m["E"]["phases"] = [{**_ph(2, 0.1, 0.0), "steady_drift": 0.3}]
    notes = {r["cases"]: r["note"] for r in claims.evaluate(m)}
    assert "E phase 0" in notes["F vs E"] and "E phase 0" in notes["E vs A"] and notes["G vs F"] == ""


@pytest.mark.parametrize("change, claim", [
    (lambda m: m["A"].update(layer_speed_initial_cm_s=[3, 2, 1]), 1),
    (lambda m: m["B"].update(slug_speed_steady_cm_s=25), 2),
    (lambda m: m["B"].update(lift_onset_s=0.4), 2),
    (lambda m: m["C"]["phases"][1].update(slug_speed_steady_cm_s=15), 3),
    (lambda m: m["D"]["phases"][1].update(time_to_90pct_s=0.3), 4),
    (lambda m: m["G"].update(com_up_change_cm=0.5), 5),
    (lambda m: m["F"].update(slug_speed_steady_cm_s=6), 6),
])
def test_each_claim_can_fail(change, claim):
    m = thesis_like()
    change(m)
    failed = {r["claim"] for r in claims.evaluate(m) if r["holds"] == "no"}
    assert failed == {claim}


def test_claims_not_applicable_without_cases():
    rows = claims.evaluate({"A": thesis_like()["A"]})
    assert {r["holds"] for r in rows if r["cases"] != "A"} == {"n/a"}


def test_profiles_translate_into_valid_overrides():
    import yaml
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    smoke, full = cfg["profiles"]["smoke"], cfg["profiles"]["full"]
    for name in cfg["cases"]:
        path = ROOT / "cases" / f"{name}.yaml"
        # the full profile runs each case file as it is: its grid (E, G h = 0.02 cm) and step are the file's
        assert profiles.case_overrides(path, full) == []
        prod = load_case(path)
        assert prod["dlm"]["h_cm"] == (0.02 if name in ("E", "G") else 0.025)
        assert prod["dlm"]["collision"]["range_h"] * prod["dlm"]["h_cm"] == pytest.approx(0.0375)
        c = load_case(path, profiles.case_overrides(path, smoke))
        assert c["dlm"]["h_cm"] == 0.05 and c["run"]["end_time_s"] == 0.03
        # the thesis's force range in cm is kept: 1.5 h(full) = 0.75 h(smoke)
        assert c["dlm"]["collision"]["range_h"] * 0.05 == pytest.approx(1.5 * 0.025)
        orig = load_case(path)
        f = 0.03 / orig["run"]["end_time_s"]
        assert [e["time_s"] for e in c["events"]] == pytest.approx([e["time_s"] * f for e in orig["events"]])
        assert [e["set"] for e in c["events"]] == [e["set"] for e in orig["events"]]


def test_tables_and_index(tmp_path, run_a):
    m = metrics.run_metrics(run_a)
    mp = tmp_path / "m.json"
    mp.write_text(json.dumps(m))
    df = tables.write_summary(tables.load_metrics([mp]), tmp_path / "s.csv", tmp_path / "s.md", "test",
                              ROOT / "cases")
    row = df.iloc[0]
    assert row["Re_thesis_formula"] == pytest.approx(4.05) and row["Re_thesis_printed"] == 4.05
    assert row["Re_particle_ours"] == pytest.approx(8.1)
    assert "synthetic" in (tmp_path / "s.md").read_text()
    cl = tables.write_claims([m], tmp_path / "c.csv", tmp_path / "c.md", "test")
    assert set(cl["holds"]) <= {"yes", "no", "n/a"} and len(pd.read_csv(tmp_path / "c.csv")) == len(cl)
    from analysis.figures import all_figures
    pngs = all_figures(run_a, tmp_path / "figs")
    assert all(p.stat().st_size > 10_000 and p.read_bytes()[:4] == b"\x89PNG" for p in pngs)
    write_index(tmp_path / "index.html", pngs, tmp_path / "s.csv", tmp_path / "c.csv")
    html = (tmp_path / "index.html").read_text()
    assert all(f"figs/{p.name}" in html for p in pngs)
    assert "4.05" in html


def test_publish_copies_small_outputs_only(tmp_path, run_a):
    from analysis.publish import publish
    res = tmp_path / "results"
    shutil.copytree(run_a.path, res / "dlm" / "A")
    info = json.loads((res / "dlm/A/run.json").read_text())
    info["git_revision"] = "0123456789ab"        # publish takes one clean revision only (a dirty tree here)
    (res / "dlm/A/run.json").write_text(json.dumps(info))
    (res / "summary.csv").write_text("a\n1\n")
    (res / "smoke" / "dlm").mkdir(parents=True)
    (res / "smoke" / "summary.csv").write_text("a\n1\n")
    publish(res, tmp_path / "pub", "full")
    got = sorted(str(p.relative_to(tmp_path / "pub")) for p in (tmp_path / "pub").rglob("*") if p.is_file())
    assert got == ["README.md", "dlm/A/run.json", "dlm/A/slug.csv", "summary.csv"]
    readme = (tmp_path / "pub" / "README.md").read_text()
    # one row per run: simulator folder, case, ..., synthetic flag from run.json
    assert "| dlm | A |" in readme and readme.rstrip().endswith("| True |")


def test_claim_one_separates_bottom_lift_from_top_lift():
    m = thesis_like()
    m["A"]["layer_up_change_cm"] = [0.01, -0.05, -0.06]     # bottom hardly moves, top settles
    rows = [r for r in claims.evaluate(m) if r["cases"] == "A"]
    assert [r["holds"] for r in rows] == ["yes", "yes", "no"]


def test_publish_names_the_analysis_revision_and_whether_the_simulators_changed(tmp_path):
    """In a scratch repository: runs of commit 1, analysis at commit 2 (docs changed only: the same
    simulators' code) and at commit 3 (dlm changed); a change inside dest (which publish replaces) does not
    make the analysis revision dirty, one elsewhere does."""
    import subprocess
    from analysis.publish import analysis_line
    repo = tmp_path / "repo"
    (repo / "dlm").mkdir(parents=True)
    (repo / "pub").mkdir()
    git = lambda *a: subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", *a], cwd=repo,
                                    check=True, capture_output=True, text=True).stdout.strip()
    git("init", "-q")
    revs = []
    for path, text in (("dlm/step.py", "a = 1\n"), ("notes.md", "docs\n"), ("dlm/step.py", "a = 2\n")):
        (repo / path).write_text(text)
        (repo / "pub" / "README.md").write_text(path)
        git("add", "-A")
        git("commit", "-qm", path)
        revs.append(git("rev-parse", "--short=12", "HEAD"))
    line = lambda: analysis_line(revs[0], repo / "pub", repo)
    git("checkout", "-q", revs[0])
    assert "ran at the same revision" in line()
    git("checkout", "-q", revs[1])
    assert f"ran at git revision `{revs[1]}`;" in line() and f"is the same as at `{revs[0]}`" in line()
    (repo / "pub" / "README.md").unlink()                 # publish replaces dest: still clean
    assert f"`{revs[1]}`;" in line()
    (repo / "notes.md").write_text("edited\n")
    assert f"`{revs[1]}-dirty`" in line()
    git("checkout", "-q", "-f", revs[2])
    assert f"is not the same as at `{revs[0]}`" in line()
