"""The pipeline on a real single-node SLURM (scripts/slurm_local.sh: munged, slurmctld, slurmd of Debian's
slurm-wlm) through Snakemake's SLURM executor plugin and the profile workflow/profiles/slurm: one smoke
case and one regime point, simulated by the real dlm, each job submitted with sbatch and seen finished by
squeue (no accounting, so no sacct)."""
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from test_workflow import repo_copy

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "slurm_local.sh"
TARGETS = ["results/smoke/dlm/A/metrics.json", "results/smoke/regime/dlm/g981_G100_mu1/metrics.json"]


@pytest.fixture
def slurm(tmp_path):
    """A running single-node SLURM; skipped only where it cannot be installed or started."""
    if shutil.which("bash") is None:
        pytest.skip("no bash")
    r = subprocess.run(["bash", str(SCRIPT), "install"], capture_output=True, text=True, timeout=900)
    if r.returncode != 0:
        pytest.skip(f"SLURM (Debian slurm-wlm, munge) cannot be installed here: {r.stderr.strip()[-300:]}")
    if os.geteuid() != 0:
        pytest.skip("starting slurmctld/slurmd/munged for a local cluster needs root")
    if Path("/etc/slurm/slurm.conf").exists() or Path("/etc/slurm/slurm.conf").is_symlink():
        pytest.skip("/etc/slurm/slurm.conf exists: a SLURM is configured on this machine already")
    d = tmp_path / "slurm"
    r = subprocess.run(["bash", str(SCRIPT), "start", str(d)], capture_output=True, text=True, timeout=120)
    try:
        assert r.returncode == 0, r.stderr + "".join(p.read_text()[-1500:] for p in d.glob("*.log"))
        yield d
    finally:
        subprocess.run(["bash", str(SCRIPT), "stop", str(d)], capture_output=True, text=True, timeout=60)
        assert not Path("/etc/slurm/slurm.conf").is_symlink()


@pytest.mark.workflow
@pytest.mark.slow
def test_smoke_case_and_regime_point_through_slurm(slurm, tmp_path):
    repo = repo_copy(tmp_path / "repo")
    cmd = [sys.executable, "-m", "snakemake", *TARGETS, "--profile", "workflow/profiles/slurm",
           "--slurm-status-command", "squeue", "--slurm-no-account", "--slurm-keep-successful-logs",
           "--slurm-init-seconds-before-status-checks", "5", "--latency-wait", "10",
           "--config", "profile=smoke", "simulators=[dlm]"]
    r = subprocess.run(cmd, cwd=repo, capture_output=True, text=True, timeout=1500)
    logs = "\n".join(p.read_text()[-1500:] for p in (repo / "logs").rglob("*.log")) if r.returncode else ""
    assert r.returncode == 0, r.stderr[-3000:] + logs
    for t in TARGETS:
        assert (repo / t).stat().st_size > 0
    # two simulations and two metrics, each a SLURM job: submitted by the plugin, run by slurmd, and
    # reported COMPLETED by squeue (MinJobAge keeps finished jobs there)
    assert r.stderr.count("has been submitted with SLURM jobid") == 4, r.stderr[-3000:]
    q = subprocess.run(["squeue", "--noheader", "-a", "-t", "all", "-o", "%i|%T"], capture_output=True,
                       text=True, check=True).stdout.split()
    assert len(q) == 4 and all(line.endswith("|COMPLETED") for line in q), q
    ctld = (slurm / "slurmctld.log").read_text()
    # started by the main scheduler or, when it comes first, by the backfill scheduler (both log it)
    started = re.findall(r"(?:sched: Allocate|sched/backfill: _start_job: Started) JobId=(\d+)", ctld)
    assert len(started) == len(set(started)) == 4, started
    job_logs = list((repo / ".snakemake" / "slurm_logs").rglob("*.log"))
    assert {p.parts[-3] for p in job_logs} == {"rule_dlm_run", "rule_metrics", "rule_regime_dlm_run",
                                              "rule_regime_metrics"}
    # the dlm run inside the job: the smoke grid and the regime point's overrides
    import json
    info = json.loads((repo / "results/smoke/regime/dlm/g981_G100_mu1/run.json").read_text())
    assert info["case"]["dlm"]["collision"]["model"] == "hertz" and info["case"]["dlm"]["h_cm"] == 0.05
    m = json.loads((repo / TARGETS[1]).read_text())
    assert m["point"] == "g981_G100_mu1" and m["slug_speed_cm_s"] > 0
