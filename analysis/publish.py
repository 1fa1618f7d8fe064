"""Copy a profile's small outputs (tables, slug CSVs, metrics, figures, index) into a folder meant to be
committed (docs/results), keeping their relative paths, plus a README.md naming the git revision(s) and
wall times that produced them.  Large files (particles.parquet, VTK fields, checkpoints) are left out.

Only results of one clean git revision are published (``check_revisions``): a run from a revision with
uncommitted changes (``-dirty``), of an unknown revision, or a mix of revisions is refused with one line, and
nothing is copied."""
from __future__ import annotations

import json
import shutil
import subprocess
import time
from pathlib import Path

from slugflow.runio import git_revision

SMALL = ("*.csv", "*.md", "*.html", "*.json", "*.png")
SKIP_NAMES = {"checkpoint.npz"}


# the convergence study's outputs (make convergence): kept from the previous dest when results has none,
# so that publishing a run without the (hours-long) levels keeps the committed bands the report uses
CONVERGENCE_OUTPUTS = ("convergence.csv", "bands.csv", "convergence")


def _keep_convergence(results: Path, dest: Path):
    """A temporary folder with dest's convergence outputs, where results has none of its own; else None."""
    if not dest.exists() or (results / "bands.csv").exists():
        return None
    import tempfile
    keep = Path(tempfile.mkdtemp(prefix="publish-keep-"))
    for name in CONVERGENCE_OUTPUTS:
        src = dest / name
        if src.is_dir():
            shutil.copytree(src, keep / name)
        elif src.exists():
            shutil.copy2(src, keep / name)
    return keep


# the code that makes a run's numbers: when only other code changed between the runs' revision and the
# analysis', the runs are what the analysis revision would make
SIMULATOR_CODE = ("dlm", "cfddem", "slugflow")


def _git(cwd, *args):
    return subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True)


def analysis_line(revision: str, dest: Path, repo: Path | None = None) -> str:
    """README line naming the revision of the analysis (this checkout; -dirty for uncommitted changes
    outside dest, which publish replaces) beside the runs' `revision`, and whether the simulators' code
    differs between the two (git diff of SIMULATOR_CODE)."""
    cwd = repo or Path(__file__).parent
    here = git_revision(cwd, exclude=[dest])
    rev = here.removesuffix("-dirty")
    what = "The analysis (metrics, figures, comparisons, bands, claims, report)"
    if here == revision:
        return f"{what} ran at the same revision.\n"
    diff = _git(cwd, "diff", "--quiet", revision, rev, "--", *SIMULATOR_CODE)
    same = {0: "the same as", 1: "not the same as"}.get(diff.returncode, "not comparable with")
    return (f"{what} ran at git revision `{here}`; the simulators' code ({', '.join(f'{d}/' for d in SIMULATOR_CODE)}) "
            f"there is {same} at `{revision}`.\n")


class PublishError(ValueError):
    """The results may not be published (one line)."""


def _run_infos(results: Path, profile: str = "") -> list[Path]:
    """Every run.json below ``results`` at any depth (<sim>/<case>, <sim>-ens/<case>/s<seed>,
    regime/<sim>/<point>), except inside a simulator's own working folders and, for the full profile,
    the smoke profile's results/smoke."""
    out = []
    for p in sorted(Path(results).rglob("run.json")):
        parts = p.relative_to(results).parts
        if "case" not in parts[2:-1] and not (profile == "full" and parts[0] == "smoke"):
            out.append(p)
    return out


def run_revisions(results: Path, profile: str = "") -> dict:
    """git revision -> run directories (relative) of every run.json below ``results``."""
    out = {}
    for info_path in _run_infos(results, profile):
        try:
            rev = json.loads(info_path.read_text()).get("git_revision")
        except ValueError:
            rev = None
        out.setdefault(str(rev), []).append(str(info_path.parent.relative_to(results)))
    return out


def check_revisions(results: Path, profile: str = "") -> str:
    """The one clean revision of all runs, or PublishError."""
    revs = run_revisions(results, profile)
    if not revs:
        raise PublishError(f"publish: no run.json below {results}")
    bad = {r: ds for r, ds in revs.items() if r.endswith("-dirty") or r in ("None", "unknown")}
    if bad:
        r, ds = next(iter(bad.items()))
        raise PublishError(f"publish: {sum(map(len, bad.values()))} runs come from a revision with "
                           f"uncommitted changes or none ({r}: {', '.join(ds[:3])}...); commit, rerun "
                           "from the clean checkout, then publish")
    if len(revs) > 1:
        raise PublishError(f"publish: the runs come from {len(revs)} git revisions ({', '.join(sorted(revs))}); "
                           "rerun the profile from one clean revision, then publish")
    return next(iter(revs))


def publish(results: Path, dest: Path, profile: str) -> list[Path]:
    results, dest = Path(results), Path(dest)
    revision = check_revisions(results, profile)
    analysis = analysis_line(revision, dest)
    keep = _keep_convergence(results, dest)
    if dest.exists():
        shutil.rmtree(dest)
    copied = []
    for pattern in SMALL:
        for src in sorted(results.rglob(pattern)):
            rel = src.relative_to(results)
            if src.name in SKIP_NAMES or (profile == "full" and rel.parts[0] == "smoke"):
                continue
            if "case" in rel.parts[2:-1] or "vtk" in rel.parts:
                continue      # a simulator's own working folders (cfddem's OpenFOAM case, VTK): not small
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / rel)
            copied.append(dest / rel)
    kept = []
    if keep:
        for src in sorted(keep.iterdir()):
            (dest / src.name).parent.mkdir(parents=True, exist_ok=True)
            (shutil.copytree if src.is_dir() else shutil.copy2)(src, dest / src.name)
            kept.append(src.name)
        shutil.rmtree(keep)
    runs = []
    for info_path in _run_infos(results, profile):
        info = json.loads(info_path.read_text())
        where = info_path.parent.relative_to(results).parts
        runs.append((where[0], "/".join(where[1:]), info.get("git_revision"),
                     info.get("wall_time_s"), info.get("steps"), info.get("ms_per_step"),
                     bool(info.get("synthetic"))))
    total = sum(r[3] or 0 for r in runs)
    lines = [f"# Results of the `{profile}` profile\n",
             f"Every run below comes from git revision `{revision}` (clean).\n",
             analysis,
             f"Published {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} from `{results}` by "
             "`snakemake --cores 2 publish`. The report: [report.md](report.md) (or [report.html](report.html)); "
             "[index.html](index.html) (or [index.md](index.md)) shows every figure with the summary and claims "
             "tables.\n",
             f"Total simulator wall time: {total:.0f} s ({total / 3600:.2f} h).\n",
             *([f"Kept from the previous docs/results (this run has no convergence levels; `make convergence`, "
                f"docs/convergence.md): {', '.join(kept)}.\n"] if kept else []),
             "| simulator | case | git revision | wall time (s) | steps | ms/step | synthetic |",
             "|---|---|---|---|---|---|---|"]
    for sim, case, rev, wall, steps, ms, syn in runs:
        f = lambda v, fmt: format(v, fmt) if isinstance(v, (int, float)) else str(v)
        lines.append(f"| {sim} | {case} | {rev} | {f(wall, '.0f')} | {steps} | {f(ms, '.1f')} | {syn} |")
    (dest / "README.md").parent.mkdir(parents=True, exist_ok=True)
    (dest / "README.md").write_text("\n".join(lines) + "\n")
    return copied
