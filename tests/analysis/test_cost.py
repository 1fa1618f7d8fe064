"""analysis.cost: which committed runs the default target's time counts."""
import json

from analysis.cost import default_target_seconds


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
