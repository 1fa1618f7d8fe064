"""The ensemble rules (issue 14): planned jobs and member directories, and a jitter the cases cannot take
refused when the workflow is parsed."""
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from test_workflow import CONFIG, SIMULATORS, repo_copy, snakemake

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.workflow
@pytest.mark.parametrize("profile, prefix", [("full", "results"), ("smoke", "results/smoke")])
def test_dry_run_plans_the_ensembles(profile, prefix, tmp_path):
    repo = repo_copy(tmp_path / "repo")
    r = snakemake("-n", "-p", "--cores", "2", "--config", f"profile={profile}", cwd=repo)
    assert r.returncode == 0, r.stderr
    out = r.stdout + r.stderr
    ens = CONFIG["profiles"][profile]["ensembles"]
    # the unperturbed twins: runs of the profile with the same settings where there are, else <sim>-ens/<case>/lattice
    twins = {line.split("results/")[-1] for line in out.splitlines() if "-ens/" in line and "/lattice/slug.csv" in line}
    n = len(ens["cases"]) * len(SIMULATORS) * ens["members"] + len(twins)
    assert any(line.split()[:2] == ["ensemble_run", str(n)] for line in out.splitlines()), out[-3000:]
    assert any(line.split()[:2] == ["ensemble", "1"] for line in out.splitlines())
    first, case = ens.get("first_seed", 1), ens["cases"][0]
    for sim in SIMULATORS:
        assert f"{prefix}/{sim}-ens/{case}/s{first}/slug.csv" in out
        assert f"{prefix}/{sim}-ens/{case}/s{first + ens['members'] - 1}/run.json" in out
    assert f"--set particles.arrangement.jitter_cm={ens['jitter_cm']}" in out
    assert f"--set particles.arrangement.seed={first}" in out
    assert f"{prefix}/ensemble.csv" in out and f"{prefix}/ensemble/{case}/figures/envelope.png" in out


@pytest.mark.workflow
def test_too_large_jitter_is_refused_before_any_job(tmp_path):
    repo = repo_copy(tmp_path / "repo")
    cfg = yaml.safe_load((repo / "config/config.yaml").read_text())
    cfg["profiles"]["smoke"]["ensembles"]["jitter_cm"] = 0.05
    (repo / "config/config.yaml").write_text(yaml.safe_dump(cfg))
    r = snakemake("-n", "--cores", "2", "--config", "profile=smoke", cwd=repo)
    assert r.returncode != 0
    err = r.stdout + r.stderr
    assert "key 'particles.arrangement.jitter_cm' = 0.05 cm: too large" in err and "allows at most" in err
