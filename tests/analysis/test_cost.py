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
