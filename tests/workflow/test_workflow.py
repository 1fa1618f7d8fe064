"""The Snakemake pipeline: lint, dry runs, a failed simulation leaving nothing behind, and the whole
smoke workflow (synthetic stand-in simulator, then the real dlm) run in a temporary copy of the repo."""
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from slugflow.runio import PARTICLE_COLUMNS, SLUG_COLUMNS

ROOT = Path(__file__).resolve().parents[2]
CONFIG = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
CASES = CONFIG["cases"]
SIMULATORS = CONFIG["simulators"]
REPORT_SECTIONS = ["Cross-validation: dlm vs cfddem", "Thesis claims for both methods", "Summary", "Verification",
                   "Settings and versions", "Wall time of each run", "Figures"]
FIGURES = ["fig5_1_snapshots", "fig5_2a_com", "fig5_2b_velocity", "fig5_3_x"]
SNAKEMAKE = [sys.executable, "-m", "snakemake"]


def snakemake(*args, cwd=ROOT, timeout=3000):
    return subprocess.run(SNAKEMAKE + list(args), cwd=cwd, capture_output=True, text=True, timeout=timeout)


def repo_copy(dest: Path) -> Path:
    """The files a fresh clone would have (tracked + untracked not ignored), without results."""
    files = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z"], cwd=ROOT,
                           capture_output=True, text=True, check=True).stdout.split("\0")
    for f in filter(None, files):
        src = ROOT / f
        if src.is_file() and not f.startswith(("docs/results/", "results/")):
            (dest / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / f)
    return dest


@pytest.mark.workflow
def test_lint_clean():
    r = snakemake("--lint")
    assert r.returncode == 0, r.stdout + r.stderr


@pytest.mark.workflow
@pytest.mark.parametrize("profile, prefix", [("full", "results"), ("smoke", "results/smoke")])
def test_dry_run_plans_every_step(profile, prefix, tmp_path):
    # in a copy: results (complete or being made) in the working tree must not matter
    repo = repo_copy(tmp_path / "repo")
    r = snakemake("-n", "--cores", "2", "--config", f"profile={profile}", cwd=repo)
    assert r.returncode == 0, r.stderr
    out = r.stdout + r.stderr
    n, ns = len(CASES), len(SIMULATORS)
    res2 = CONFIG["profiles"][profile].get("second_resolution", {})
    prof = CONFIG["profiles"][profile]
    n_hz = len(prof["matched_contact"].get("cases", CASES)) if "matched_contact" in prof else 0
    n_hz2 = len(prof["matched_contact"].get("second_resolution_cases", [])) if "matched_contact" in prof else 0
    planned = [("metrics", n * ns), ("figures", n * ns), ("summary", 1), ("claims", 1), ("walls", ns),
               ("index", 1), ("report", 1)]
    level_n = {s: len(res2[s].get("cases", res2.get("cases", CASES))) for s in SIMULATORS if s in res2}
    planned += [(f"{s}_run", n + level_n.get(s, 0) + (n_hz + n_hz2 if s == "dlm" else 0))
                for s in SIMULATORS]
    if {"dlm", "cfddem"} <= set(SIMULATORS):
        planned.append(("compare", n + n_hz))
    conv = prof.get("convergence") or {}
    if conv.get("default_target"):       # convergence levels in the default target (smoke)
        n_set = len({lv["name"] + "/" + c for s in SIMULATORS for a in (conv.get(s) or {}).values()
                     for lv in a["levels"] if "set" in lv for c in a.get("cases", CASES)})
        planned += [("level_run", n_set), ("convergence_tables", 1)]
    for rule, count in planned:
        assert any(line.split()[:2] == [rule, str(count)] for line in out.splitlines()), (rule, out[-2000:])
    assert f"{prefix}/dlm/C/slug.csv" in out and f"{prefix}/index.html" in out
    assert f"{prefix}/report.md" in out
    if "dlm" in res2:
        assert f"{prefix}/dlm-res2/{res2.get('cases', CASES)[0]}/slug.csv" in out
    # the time levels are convergence levels: in the default target only where those are (smoke)
    assert (f"{prefix}/dlm-dt2/A/slug.csv" in out) == bool(conv.get("default_target"))
    if n_hz:
        case = prof["matched_contact"].get("cases", CASES)[0]
        assert f"{prefix}/dlm-hertz/{case}/slug.csv" in out and f"{prefix}/compare-hertz/{case}/compare.csv" in out


@pytest.mark.workflow
def test_bad_profile_is_refused():
    r = snakemake("-n", "--config", "profile=nope")
    assert r.returncode != 0 and "'profile' = 'nope'" in r.stdout + r.stderr


@pytest.mark.workflow
def test_failed_simulation_leaves_no_output(tmp_path):
    repo = repo_copy(tmp_path / "repo")
    # a simulator that writes its outputs, then fails
    fake = tmp_path / "failing_sim.py"
    fake.write_text("import sys, pathlib\n"
                    "out = pathlib.Path(sys.argv[sys.argv.index('--out') + 1]); out.mkdir(parents=True)\n"
                    "for f in ('slug.csv', 'particles.parquet', 'run.json'): (out / f).write_text('x')\n"
                    "sys.exit(3)\n")
    r = snakemake("--cores", "1", "--config", "profile=smoke", f"dlm_command={sys.executable} {fake}",
                  "results/smoke/dlm/A/slug.csv", cwd=repo, timeout=600)
    assert r.returncode != 0
    for f in ("slug.csv", "particles.parquet", "run.json"):
        assert not (repo / "results/smoke/dlm/A" / f).exists()


def check_smoke_outputs(repo: Path, simulator_label: str):
    res = repo / "results" / "smoke"
    for case in CASES:
        d = res / "dlm" / case
        slug = pd.read_csv(d / "slug.csv")
        assert list(slug.columns) == SLUG_COLUMNS
        t = slug["t_s"].to_numpy()
        assert t[0] == pytest.approx(0.0, abs=1e-12) and t[-1] == pytest.approx(0.03, abs=1e-9)
        assert np.all(np.diff(t) > 0) and np.isfinite(slug.to_numpy()).all()
        parts = pd.read_parquet(d / "particles.parquet")
        assert list(parts.columns) == PARTICLE_COLUMNS
        assert parts.groupby("t_s").size().eq(72).all()
        info = json.loads((d / "run.json").read_text())
        assert info["case"]["name"] == case and info["case"]["dlm"]["h_cm"] == 0.05
        assert {"git_revision", "versions", "wall_time_s", "steps", "ms_per_step"} <= set(info)
        # slugs start at rest and move with the flow (-z) under the pressure gradient
        assert abs(slug["vel_z_cm_s"].iloc[0]) < 1e-9 and slug["vel_z_cm_s"].iloc[-1] < 0
        m = json.loads((d / "metrics.json").read_text())
        assert m["case"] == case and m["slug_speed_steady_cm_s"] > 0
        for name in FIGURES:
            png = d / "figures" / f"{name}.png"
            assert png.read_bytes()[:4] == b"\x89PNG" and png.stat().st_size > 10_000
    for case in ("C", "D"):
        info = json.loads((res / "dlm" / case / "run.json").read_text())
        full = yaml.safe_load((repo / "cases" / f"{case}.yaml").read_text())
        scale = 0.03 / full["run"]["end_time_s"]    # the smoke profile squeezes the events into 0.03 s
        assert [e["time_s"] for e in info["case"]["events"]] == pytest.approx([0.402 * scale])
    summary = pd.read_csv(res / "summary.csv")
    labels = {simulator_label} | ({"cfddem"} if "cfddem" in SIMULATORS else set())
    assert sorted(summary["case"]) == sorted(CASES * len(labels))
    assert set(summary["simulator"]) == labels
    claims = pd.read_csv(res / "claims.csv", keep_default_na=False)   # keep "n/a" as text
    assert len(claims) == 18 * len(labels) and set(claims["holds"]) <= {"yes", "no", "n/a"}
    assert (res / "claims.md").read_text().count("\n|") >= len(claims)
    html = (res / "index.html").read_text()
    for case in CASES:
        for name in FIGURES:
            assert f"dlm/{case}/figures/{name}.png" in html
    assert "dlm/walls/walls.png" in html
    report = (res / "report.md").read_text()
    for heading in REPORT_SECTIONS:
        assert f"\n## {heading}\n" in report, heading
    assert (res / "report.html").read_text().count("<h2") >= len(REPORT_SECTIONS)
    for case in CASES:
        assert f"dlm/{case}/figures/fig5_2a_com.png" in report
    if {"dlm", "cfddem"} <= set(SIMULATORS):
        for case in CASES:
            for f in ("overlay.png", "snapshots.png", "compare.json", "compare.csv"):
                assert (res / "compare" / case / f).stat().st_size > 0
            assert f"compare/{case}/overlay.png" in report
        table = pd.read_csv(res / "compare" / "A" / "compare.csv", keep_default_na=False)
        assert table["agree_within_band"].iloc[0] in ("yes", "no")    # case A has bands of both methods
        assert table["contact"].iloc[0] == "thesis vs liggghts"
        shaded = json.loads((res / "compare" / "A" / "compare.json").read_text())["trajectory_bands"]
        assert set(shaded) == {"test", "ref"}        # overlay.png shades both methods' bands
        # matched contact (smoke: case A): dlm with the Hertz law against cfddem, and the split of the
        # difference into contact and coupling parts in the report
        hz = pd.read_csv(res / "compare-hertz" / "A" / "compare.csv", keep_default_na=False)
        assert hz["contact"].iloc[0] == "hertz vs liggghts"
        assert hz["agree_within_band"].iloc[0] in ("yes", "no")    # dlm-hertz-res2 and cfddem-res2 of A
        assert (repo / "results" / "smoke" / "dlm-hertz" / "A" / "run.json").exists()
        assert "### Matched contact: dlm with the Hertz law vs cfddem" in report
        assert "compare-hertz/A/overlay.png" in report and "coupling: hertz - cfddem" in report
    # convergence levels of case A (smoke profile: three levels in space and time for dlm, and cfddem)
    conv = pd.read_csv(res / "convergence.csv")
    bands = pd.read_csv(res / "bands.csv", keep_default_na=False, na_values=[""])
    a = conv[(conv["simulator"] == "dlm") & (conv["case"] == "A") & (conv["quantity"] == "slug_speed_steady_cm_s")]
    assert sorted(a.groupby("axis")["level"].nunique().items()) == [("space", 3), ("time", 3)]
    comb = bands[(bands["axis"] == "combined") & (bands["case"] == "A") & (bands["quantity"] == "slug_speed_steady_cm_s")]
    assert set(comb["simulator"]) == {"dlm"} | ({"cfddem"} if "cfddem" in SIMULATORS else set())
    assert (comb["band_abs"] >= 0).all() and set(bands["convergence"]) <= {
        "monotone", "oscillatory", "divergent", "unobserved", "single level", "alternatives"}
    if {"dlm", "cfddem"} <= set(SIMULATORS):
        # case A's comparison takes each run's combined band from bands.csv where it holds the run; the
        # synthetic stand-in's run is not the one bands.csv has (simulator "dlm"): it keeps a two-level band
        cb = json.loads((res / "compare" / "A" / "compare.json").read_text())["bands"]
        for sim, b in cb.items():
            row = comb[comb["simulator"] == sim]
            if row.empty:
                assert b["order_source"] == "assumed"
            else:
                assert b["source"] == "convergence levels" and b["band"] == float(row["band_abs"].iloc[0])
        assert cb["cfddem"].get("source") == "convergence levels"
        assert (simulator_label == "dlm") == (cb[simulator_label].get("source") == "convergence levels")
    if "cfddem" in SIMULATORS:     # model form (smoke: Beetstra drag for case A), beside the band
        mf = bands[(bands["axis"] == "model_form") & (bands["case"] == "A")
                   & (bands["quantity"] == "slug_speed_steady_cm_s")]
        assert list(mf["simulator"]) == ["cfddem"] and mf["band_abs"].iloc[0] > 0
    assert (res / "convergence" / "dlm" / "A.csv").exists()
    assert {"band", "verdict", "verdict_cfddem"} <= set(claims.columns) or "cfddem" not in SIMULATORS
    assert set(claims["verdict"]) <= {"holds", "fails", "undecided"}
    assert report.split("\n## ")[0].count("**Conclusion.**") == 1
    assert "### Numerical bands from the convergence levels" in report
    for rule_log in ("summary", "claims", "index", "report"):
        assert (repo / "logs" / "smoke" / f"{rule_log}.log").exists()
        assert (repo / "benchmarks" / "smoke" / f"{rule_log}.tsv").exists()


@pytest.mark.workflow
@pytest.mark.slow
def test_smoke_workflow_with_synthetic_simulator(tmp_path):
    """The pipeline's plumbing, independent of the solver: analysis.synthetic stands in for dlm."""
    repo = repo_copy(tmp_path / "repo")
    r = snakemake("--cores", "2", "--config", "profile=smoke",
                  f"dlm_command={sys.executable} -m analysis.synthetic", cwd=repo, timeout=1200)
    assert r.returncode == 0, r.stderr[-3000:]
    check_smoke_outputs(repo, "synthetic")
    # nothing left to do
    r = snakemake("-n", "--cores", "2", "--config", "profile=smoke",
                  f"dlm_command={sys.executable} -m analysis.synthetic", cwd=repo)
    assert "Nothing to be done" in r.stdout + r.stderr


@pytest.mark.workflow
@pytest.mark.slow
def test_smoke_workflow(tmp_path):
    """`snakemake --cores 2 --config profile=smoke` with the real dlm: every case, every output."""
    repo = repo_copy(tmp_path / "repo")
    r = snakemake("--cores", "2", "--config", "profile=smoke", cwd=repo, timeout=5400)
    logs = "\n".join(p.read_text()[-1500:] for p in (repo / "logs").rglob("*.log")) if r.returncode else ""
    assert r.returncode == 0, r.stderr[-3000:] + logs
    check_smoke_outputs(repo, "dlm")
