"""scripts/sitting.sh: one sitting of a rerun at a fixed revision. In a scratch repository with a
stand-in for Snakemake (it writes a completed dlm run, then waits): the deadline stops it with SIGINT,
the completed run is saved for the next sitting, and bad arguments fail with one line."""
import json
import shutil
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

STAND_IN = """#!/usr/bin/env bash
echo "$@" > args.txt
d=results/dlm/A; mkdir -p $d
printf '{"status": "completed", "git_revision": "%s", "wall_time_s": 600}' "$(git rev-parse --short=12 HEAD)" > $d/run.json
touch $d/slug.csv $d/particles.parquet
trap 'kill $!; echo SIGINT > interrupted.txt; exit 130' INT
sleep 60 & wait
"""


def scratch_repo(root):
    """A git repository with the two scripts and the stand-in as its .venv's snakemake."""
    root.mkdir()
    (root / "scripts").mkdir()
    for name in ("sitting.sh", "carry_runs.sh"):
        shutil.copy(ROOT / "scripts" / name, root / "scripts")
    venv = root / ".venv" / "bin"
    venv.mkdir(parents=True)
    (venv / "snakemake").write_text(STAND_IN)
    (venv / "snakemake").chmod(0o755)
    (root / ".gitignore").write_text(".venv/\ndocs/results-next/\n")
    for cmd in (["init", "-q"], ["add", "-A"],
                ["-c", "user.name=t", "-c", "user.email=t@t", "commit", "-q", "-m", "scratch"]):
        subprocess.run(["git", *cmd], cwd=root, check=True)
    return root, subprocess.run(["git", "rev-parse", "--short=7", "HEAD"], cwd=root, check=True,
                                capture_output=True, text=True).stdout.strip()


def sitting(repo, tree, *args, timeout=120):
    return subprocess.run(["bash", "scripts/sitting.sh", *args], cwd=repo, capture_output=True, text=True,
                          env={"PATH": "/usr/bin:/bin", "WORKTREE": str(tree)}, timeout=timeout)


def test_deadline_stops_snakemake_and_the_completed_run_is_saved(tmp_path):
    repo, rev = scratch_repo(tmp_path / "repo")
    tree = tmp_path / "tree"
    p = sitting(repo, tree, rev, "+4 sec", "results/dlm/A/slug.csv")
    assert p.returncode == 124, p.stdout + p.stderr                 # stopped at the deadline
    assert (tree / "interrupted.txt").read_text().strip() == "SIGINT"
    assert (tree / "args.txt").read_text().split() == ["--cores", "2", "--keep-going",
                                                        "results/dlm/A/slug.csv"]
    stored = repo / "docs/results-next" / rev / "results/dlm/A/run.json"
    assert json.loads(stored.read_text())["status"] == "completed"
    stored.unlink()                                  # REV spelt otherwise: the same folder
    p = sitting(repo, tree, "HEAD", "+4 sec", "results/dlm/A/slug.csv")
    assert p.returncode == 124 and json.loads(stored.read_text())["status"] == "completed", p.stderr


def test_bad_arguments_fail_with_one_line_and_run_nothing(tmp_path):
    repo, rev = scratch_repo(tmp_path / "repo")
    tree = tmp_path / "tree"
    for deadline, message in (("-1 min", "has passed"), ("tea time", "cannot read the deadline")):
        p = sitting(repo, tree, rev, deadline)
        assert p.returncode == 2 and p.stderr.strip().count("\n") == 0 and message in p.stderr, p.stderr
    p = sitting(repo, tree, "0123abc", "+1 min")
    assert p.returncode == 2 and p.stderr.strip().count("\n") == 0 and "no revision" in p.stderr, p.stderr
    assert not tree.exists()                                        # nothing made on bad input
    subprocess.run(["git", "worktree", "add", "-q", "--detach", str(tree), rev], cwd=repo, check=True)
    (repo / "b.txt").write_text("b\n")                               # the worktree at another revision
    subprocess.run(["git", "add", "b.txt"], cwd=repo, check=True)
    subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-q", "-m", "b"],
                   cwd=repo, check=True)
    p = sitting(repo, tree, "HEAD", "+1 min")
    assert p.returncode == 2 and p.stderr.strip().count("\n") == 0 and "is not at HEAD" in p.stderr
    assert not (tree / "args.txt").exists() and not (repo / "docs/results-next").exists()


def test_a_bare_clock_time_already_past_is_tomorrows(tmp_path):
    repo, rev = scratch_repo(tmp_path / "repo")
    (repo / ".venv/bin/snakemake").write_text("#!/usr/bin/env bash\nexit 0\n")   # ends at once
    past = subprocess.run(["date", "-d", "-2 min", "+%H:%M"], capture_output=True, text=True, check=True,
                          env={"PATH": "/usr/bin:/bin"}).stdout.strip()     # the sitting's clock
    p = sitting(repo, tmp_path / "tree", rev, past)
    assert p.returncode == 0, p.stderr
    seconds = int(p.stdout.split(" s):")[0].rsplit("(", 1)[1])
    assert 24 * 3600 - 240 < seconds < 24 * 3600, p.stdout          # the same time, a day later
