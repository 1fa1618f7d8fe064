"""analysis.cost: which committed runs the default target's time counts."""
import json

from analysis.cost import committed_wall, default_target_seconds


def test_default_target_counts_every_run_but_the_convergence_levels_and_the_regime_map(tmp_path):
    walls = {"dlm/A": 100, "dlm/B": 50, "dlm-hertz/A": 30, "dlm-ens/A/s1": 7, "dlm-dt2/A": 1000,
             "dlm-h12/A": 4000, "cfddem/A": 5, "cfddem-c010/A": 60, "regime/dlm/g981_G100_mu1": 90}
    for d, w in walls.items():
        (tmp_path / d).mkdir(parents=True)
        (tmp_path / d / "run.json").write_text(json.dumps({"wall_time_s": w}))
    levels = lambda *names: [{"name": "dlm"}] + [{"name": n, "set": {"x": 1}} for n in names]
    cfg = {"simulators": ["dlm", "cfddem"],
           "profiles": {"full": {"convergence": {"dlm": {"space": {"levels": levels("dlm-h12")},
                                                         "time": {"levels": levels("dlm-dt2")}},
                                                 "cfddem": {"space": {"levels": levels("cfddem-c010")}}}}}}
    assert default_target_seconds(cfg, "full", tmp_path) == {"cfddem": 5, "dlm": 150, "dlm-ens": 7, "dlm-hertz": 30}
    cfg["profiles"]["full"]["convergence"]["default_target"] = True       # smoke: levels in the default target
    assert default_target_seconds(cfg, "full", tmp_path) == {}


def test_committed_wall_is_the_runs_priority_and_zero_without_a_readable_run(tmp_path):
    """The workflow starts the longest committed runs first (workflow/rules/common.smk run_priority)."""
    (tmp_path / "dlm/C").mkdir(parents=True)
    (tmp_path / "dlm/C/run.json").write_text(json.dumps({"wall_time_s": 991.7}))
    (tmp_path / "dlm/B").mkdir(parents=True)
    (tmp_path / "dlm/B/run.json").write_text("{not json")
    (tmp_path / "dlm/F").mkdir(parents=True)
    (tmp_path / "dlm/F/run.json").write_text(json.dumps({"status": "running"}))
    assert committed_wall(tmp_path, "dlm/C") == 991
    assert [committed_wall(tmp_path, r) for r in ("dlm/B", "dlm/F", "dlm/none")] == [0, 0, 0]
    assert committed_wall(tmp_path / "absent", "dlm/C") == 0


def test_level_estimates_lay_the_case_file_as_it_reads_now_under_the_level(tmp_path):
    """A committed run made at CFL 0.4 and h = 0.025 cm, its case file now at CFL 0.2 (A) or h = 0.02 cm:
    the level's steps and cells scale from the committed run to the level over the case file's values."""
    import pytest
    import yaml

    from analysis.cost import estimate
    root = __import__("pathlib").Path(__file__).resolve().parents[2]
    cases = tmp_path / "cases"
    cases.mkdir()
    for name, dlm in (("A", {"cfl": 0.2}), ("E", {"h_cm": 0.02, "collision": {"range_h": 1.875}})):
        c = yaml.safe_load((root / "cases" / f"{name}.yaml").read_text())
        c["dlm"] = dlm
        (cases / f"{name}.yaml").write_text(yaml.safe_dump(c))
    runs = tmp_path / "runs"
    committed = {"h_cm": 0.025, "cfl": 0.4, "dt_max_s": 1e-3}
    for name, limited in (("A", {"cfl": 1000, "dt_max": 0}), ("E", {"cfl": 0, "dt_max": 1000})):
        (runs / "dlm" / name).mkdir(parents=True)
        (runs / "dlm" / name / "run.json").write_text(json.dumps(
            {"simulator": "dlm", "case": {"dlm": committed}, "steps": 1000, "ms_per_step": 100.0,
             "dt_s": {"steps_limited_by": limited}, "wall_time_s": 100.0}))
    levels = [{"name": "dlm"},
              {"name": "dlm-h12", "set": {"dlm.h_cm": 0.025 / 1.5}, "case_set": {"A": {"dlm.cfl": 0.3}}},
              {"name": "dlm-t2", "set": {"dlm.dt_max_s": 5e-4}}]
    cfg = {"simulators": ["dlm"], "cases": ["A", "E"],
           "profiles": {"full": {"set": {}, "convergence": {"dlm": {"space": {"levels": levels}}}}}}
    got = {(r["level"], r["case"]): r["seconds"] for r in estimate(cfg, "full", runs, cases)}
    # A at d/h 12, CFL 0.3 (case_set): steps x 0.4/0.3 x 1.5 (CFL-limited), cells x 1.5^3
    assert got[("dlm-h12", "A")] == pytest.approx(1000 * 0.4 / 0.3 * 1.5 * 0.1 * 1.5 ** 3)
    # A at half dt_max, CFL 0.2 from its case file: steps x 2 (0.4 / 0.2), same cells
    assert got[("dlm-t2", "A")] == pytest.approx(1000 * 2 * 0.1)
    # E at half dt_max on its case file's grid h = 0.02 cm: steps x 2 (dt_max-limited), cells x 1.25^3
    assert got[("dlm-t2", "E")] == pytest.approx(1000 * 2 * 0.1 * 1.25 ** 3)
