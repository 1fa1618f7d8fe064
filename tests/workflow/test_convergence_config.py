"""The profile key `convergence` (workflow/rules/convergence_levels.smk): bad levels are refused with
one line naming the key and value, before anything runs; the smoke profile plans its levels."""
from __future__ import annotations

import pytest
import yaml

from test_workflow import repo_copy, snakemake


def _with_levels(repo, levels):
    cfg_path = repo / "config" / "config.yaml"
    cfg = yaml.safe_load(cfg_path.read_text())
    cfg["profiles"]["smoke"]["convergence"]["dlm"]["space"]["levels"] = levels
    cfg_path.write_text(yaml.safe_dump(cfg, sort_keys=False))


@pytest.mark.workflow
@pytest.mark.parametrize("levels, axis, message", [
    ([{"name": "dlm-res2"}, {"name": "dlm-h8", "set": {"dlm.h_cm": 0.025}}], "space",
     "the production run dlm must be one of the levels"),
    ([{"name": "dlm"}, {"name": "dlm-hertz", "set": {"dlm.h_cm": 0.025}}], "space", "a level with `set` needs a name"),
    ([{"name": "dlm"}, {"name": "dlm-h8"}], "space", "no rule of this profile makes dlm-h8/A"),
    # the time axis defines dlm-dt4 again, with its own `set`
    ([{"name": "dlm"}, {"name": "dlm-dt4", "set": {"dlm.h_cm": 0.025}}], "time", "defined twice with different `set`"),
    # a level may name its cases, within the axis's; the production run belongs to every case
    ([{"name": "dlm-res2"}, {"name": "dlm"}, {"name": "dlm-h8", "set": {"dlm.h_cm": 0.025}, "cases": ["B"]}],
     "space", "not a case of this axis"),
    ([{"name": "dlm-res2"}, {"name": "dlm", "cases": ["A"]}], "space", "the production run belongs to every case"),
    # per-case keys: only for the level's own cases, and only on a level that runs (has `set`)
    ([{"name": "dlm-res2"}, {"name": "dlm"},
      {"name": "dlm-h8", "set": {"dlm.h_cm": 0.025}, "case_set": {"B": {"dlm.cfl": 0.3}}}],
     "space", "not a case of this level"),
    ([{"name": "dlm-res2", "case_set": {"A": {"dlm.cfl": 0.3}}}, {"name": "dlm"}], "space",
     "belongs to a level with `set`"),
])
def test_bad_levels_are_refused(tmp_path, levels, axis, message):
    repo = repo_copy(tmp_path / "repo")
    _with_levels(repo, levels)
    r = snakemake("-n", "--cores", "1", "--config", "profile=smoke", cwd=repo, timeout=300)
    out = r.stdout + r.stderr
    assert r.returncode != 0 and f"profiles.smoke.convergence.dlm.{axis}.levels" in out and message in out, out[-1500:]
    assert not (repo / "results").exists()


@pytest.mark.workflow
def test_convergence_target_plans_the_levels(tmp_path):
    repo = repo_copy(tmp_path / "repo")
    r = snakemake("-n", "--cores", "1", "convergence", "--config", "profile=smoke", cwd=repo, timeout=300)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out[-2000:]
    for d in ("dlm-h8", "dlm-dt4", "cfddem-c04", "cfddem-dt2"):
        assert f"results/smoke/{d}/A/slug.csv" in out
    assert "results/smoke/bands.csv" in out and "results/smoke/convergence/dlm/A.csv" in out


@pytest.mark.workflow
def test_budget_levels_plan_every_level_but_the_ones_a_case_cannot_run(tmp_path):
    repo = repo_copy(tmp_path / "repo")
    r = snakemake("-n", "--cores", "1", "--configfile", "config/convergence-budget.yaml", "--", "convergence",
                  cwd=repo, timeout=300)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out[-2000:]
    for d in ("cfddem-c014", "cfddem-c010", "cfddem-dt2", "cfddem-ci40", "cfddem-beetstra", "dlm-dt4", "dlm-h16"):
        assert f"results/{d}/E/slug.csv" in out
    assert "results/bands.csv" in out
    # A has no d/h = 4 (it runs away there); G no Beetstra run at the production step; B, C, D no dt / 8
    # and no d/h 16
    assert "results/dlm-h16/A/slug.csv" in out and "results/dlm-res2/A/" not in out
    assert "results/cfddem-beetstra/G/" not in out and "results/dlm-dt8/B/" not in out
    assert "results/dlm-dt8/A/slug.csv" in out and "results/dlm-h16/B/" not in out
    assert "results/cfddem-beetstra-dt2/G/slug.csv" in out     # G's Beetstra run at half the CFD step


@pytest.mark.workflow
def test_full_levels_plan_d_h_12_and_16_for_every_case(tmp_path):
    """The full profile's levels: d/h 12 and 16 for all eight cases (B, C, D too since 2026-12-23:
    they run away at d/h 4, so d/h 16 is their third level), at the production step where the case
    holds it (case_set), and three time levels for each case."""
    repo = repo_copy(tmp_path / "repo")
    r = snakemake("-n", "-p", "--cores", "1", "convergence", cwd=repo, timeout=300)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out[-2000:]
    for case in ("A", "A-duct", "B", "C", "D", "E", "F", "G"):
        assert f"results/dlm-h12/{case}/slug.csv" in out
        assert f"results/dlm-h16/{case}/slug.csv" in out
    for case in ("A", "B", "C", "D", "F"):          # the d/h 4 level only where the repulsion allows it
        assert f"results/dlm-res2/{case}/" not in out
    commands = {line.split("--out ")[1].split()[0]: line for line in out.splitlines() if " run cases/" in line}
    # A, B, C, D hold their production step (CFL 0.2 at d/h 8) on the finer grids: CFL x h fixed
    for case in ("A", "B", "C", "D"):
        assert "--set dlm.cfl=0.3" in commands[f"results/dlm-h12/{case}"]
        assert "--set dlm.cfl=0.4" in commands[f"results/dlm-h16/{case}"]
    for case in ("A-duct", "E", "F", "G"):          # they keep their CFL number
        assert "dlm.cfl" not in commands[f"results/dlm-h16/{case}"]
    # time: the cases at CFL 0.2 have their own step / 1, 2, 4; the others the default's
    for case in ("A", "B", "C", "D", "F"):
        assert f"results/dlm-dt8/{case}/slug.csv" in out and f"results/dlm-dt2/{case}/" not in out
    for case in ("A-duct", "E", "G"):
        assert f"results/dlm-dt2/{case}/slug.csv" in out and f"results/dlm-dt8/{case}/" not in out


@pytest.mark.workflow
@pytest.mark.parametrize("axis, extra, message", [
    ("model_form", {"formal_order": 1}, "formal_order belongs to the numerical axes"),
    ("space", {"formal_order": None}, "formal_order belongs to the numerical axes"),
])
def test_formal_order_only_on_numerical_axes(tmp_path, axis, extra, message):
    repo = repo_copy(tmp_path / "repo")
    cfg_path = repo / "config" / "config.yaml"
    cfg = yaml.safe_load(cfg_path.read_text())
    conv = cfg["profiles"]["smoke"]["convergence"]["cfddem"]
    conv[axis].update(extra)
    conv[axis] = {k: v for k, v in conv[axis].items() if v is not None}
    cfg_path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    r = snakemake("-n", "--cores", "1", "--config", "profile=smoke", cwd=repo, timeout=300)
    out = r.stdout + r.stderr
    assert r.returncode != 0 and f"profiles.smoke.convergence.cfddem.{axis}" in out and message in out, out[-1500:]


@pytest.mark.workflow
def test_bands_of_fewer_levels_are_used_and_never_rebuilt(tmp_path):
    """After make convergence-budget, a plain run uses results/bands.csv as it is: it must not plan the
    configured levels it lacks (hours of dlm-h16)."""
    repo = repo_copy(tmp_path / "repo")
    (repo / "results").mkdir()
    (repo / "results" / "bands.csv").write_text("simulator,case,quantity,axis\n")
    r = snakemake("-n", "-p", "--cores", "1", "results/claims.csv", cwd=repo, timeout=300)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out[-2000:]
    assert "level_run" not in out and "dlm-h16" not in out and "convergence_tables" not in out
    assert "an earlier convergence run with fewer levels" in out
