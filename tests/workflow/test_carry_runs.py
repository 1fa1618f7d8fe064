"""scripts/carry_runs.sh keeps only completed dlm runs of the named revision that took long enough,
and restores them byte for byte, newer than the case files, so that Snakemake counts them as done."""
import json
import os
import shutil
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FILES = ("run.json", "slug.csv", "particles.parquet")


def make_run(root, rel, status="completed", revision="abc1234def56", wall_s=600.0):
    d = root / rel
    d.mkdir(parents=True)
    (d / "run.json").write_text(json.dumps({"status": status, "git_revision": revision,
                                            "wall_time_s": wall_s}))
    (d / "slug.csv").write_text(f"t_s\n0\n# {rel}\n")
    (d / "particles.parquet").write_bytes(os.urandom(64))


def carry(tmp_path, *args):
    """The script from a copy of the repository's layout, so nothing is written into the real one."""
    repo = tmp_path / "repo"
    (repo / "scripts").mkdir(parents=True, exist_ok=True)
    shutil.copy(ROOT / "scripts" / "carry_runs.sh", repo / "scripts")
    return subprocess.run(["bash", str(repo / "scripts" / "carry_runs.sh"), *map(str, args)],
                          capture_output=True, text=True), repo


def test_save_keeps_completed_long_runs_of_the_revision_and_restore_gives_them_back(tmp_path):
    results = tmp_path / "results"
    make_run(results, "dlm/A")
    make_run(results, "dlm-ens/B/s2")
    make_run(results, "dlm/B", status="running")               # not finished
    make_run(results, "dlm/C", revision="0000000aaaaa")        # another revision
    make_run(results, "dlm-res2/E", wall_s=20.0)               # cheaper to rerun
    make_run(results, "cfddem/A")                              # cfddem: always rerun
    done, repo = carry(tmp_path, "save", results, "abc1234", 240)
    assert done.returncode == 0, done.stderr
    store = repo / "docs/results-next/abc1234/results"
    saved = sorted(str(p.parent.relative_to(store)) for p in store.rglob("run.json"))
    assert saved == ["dlm-ens/B/s2", "dlm/A"]

    fresh = tmp_path / "fresh"
    fresh.mkdir()
    case_file = tmp_path / "A.yaml"
    case_file.write_text("case: A\n")
    back, _ = carry(tmp_path, "restore", fresh, "abc1234")
    assert back.returncode == 0, back.stderr
    for rel in saved:
        for f in FILES:
            assert (fresh / rel / f).read_bytes() == (results / rel / f).read_bytes()
            assert (fresh / rel / f).stat().st_mtime >= case_file.stat().st_mtime


def test_restore_without_a_store_fails_with_one_line(tmp_path):
    back, _ = carry(tmp_path, "restore", tmp_path, "fffffff")
    assert back.returncode != 0
    assert back.stderr.strip().count("\n") == 0 and "fffffff" in back.stderr
