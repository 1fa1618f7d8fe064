# Configuration-derived names and helper functions shared by the rules (no rules here).
import re
import shlex
import sys
from pathlib import Path

from analysis.figures import FIGURES
from analysis.profiles import case_overrides

PROFILE = config["profile"]
if PROFILE not in config["profiles"]:
    raise ValueError(f"config: key 'profile' = {PROFILE!r}: not one of {', '.join(config['profiles'])}")
PROF = config["profiles"][PROFILE]
RES = PROF["results"]
CASES = list(config["cases"])
SIMULATORS = list(config["simulators"])
THREADS = int(config.get("threads_per_run", 2))
PYTHON = shlex.quote(sys.executable)
# where `snakemake publish` copies the small outputs for committing
PUBLISH = "docs/results" if PROFILE == "full" else f"docs/results-{PROFILE}"
WALLS = config.get("walls_comparison") or {}
DO_WALLS = bool(WALLS) and WALLS["plane"] in CASES and WALLS["duct"] in CASES

for _c in CASES:
    if not Path(f"cases/{_c}.yaml").exists():
        raise ValueError(f"config: key 'cases' = {_c!r}: no file cases/{_c}.yaml")


def _dlm_command():
    if config.get("dlm_command"):
        return config["dlm_command"]
    script = Path(sys.executable).parent / "dlm"
    return shlex.quote(str(script)) if script.exists() else f"{PYTHON} -m dlm.cli"


DLM = _dlm_command()


def set_args(case):
    """The profile's overrides of one case as shell-quoted `--set key=value` arguments."""
    return " ".join(f"--set {shlex.quote(o)}" for o in case_overrides(f"cases/{case}.yaml", PROF))


def resume_arg(outdir):
    """`--resume` when resume_runs is on and a checkpoint of a killed run exists."""
    return "--resume" if config.get("resume_runs") and Path(outdir, "checkpoint.npz").exists() else ""


def run_files(sim, case):
    return [f"{RES}/{sim}/{case}/{f}" for f in ("slug.csv", "particles.parquet", "run.json")]


def figure_files(sim, case):
    return [f"{RES}/{sim}/{case}/figures/{name}.png" for name in FIGURES]


def all_metrics():
    return [f"{RES}/{s}/{c}/metrics.json" for s in SIMULATORS for c in CASES]


def all_figures():
    figs = [f for s in SIMULATORS for c in CASES for f in figure_files(s, c)]
    if DO_WALLS:
        figs += [f"{RES}/{s}/walls/walls.png" for s in SIMULATORS]
    return figs


def walls_tables():
    return [f"{RES}/{s}/walls/walls.csv" for s in SIMULATORS] if DO_WALLS else []


# second resolution (profile key second_resolution): run directories <sim>-res2, one per case listed
RES2 = PROF.get("second_resolution") or {}
RES2_SIMS = [s for s in SIMULATORS if s in RES2]
RES2_CASES = [c for c in (RES2.get("cases") or CASES) if c in CASES]
for _c in RES2.get("cases") or []:
    if _c not in CASES:
        raise ValueError(f"config: key 'profiles.{PROFILE}.second_resolution.cases' = {_c!r}: not in 'cases'")


def level_args(sim, rundir, case):
    """Extra `--set` arguments of a run directory: the second resolution's for <sim>-res2."""
    if rundir == sim:
        return ""
    return " " + " ".join(f"--set {shlex.quote(o)}" for o in case_overrides(f"cases/{case}.yaml", RES2[sim]))


def res2_dir(sim, case):
    """The second-resolution run directory of (sim, case), or None when it is not run."""
    return f"{RES}/{sim}-res2/{case}" if sim in RES2_SIMS and case in RES2_CASES else None


def compare_inputs(case):
    files = run_files("dlm", case) + run_files("cfddem", case)
    for sim in ("dlm", "cfddem"):
        d = res2_dir(sim, case)
        if d:
            files += [f"{d}/{f}" for f in ("slug.csv", "particles.parquet", "run.json")]
    return files


def compare_args(case):
    args = [f"{RES}/dlm/{case}", f"{RES}/cfddem/{case}", f"{RES}/compare/{case}"]
    for role, sim in (("test", "dlm"), ("ref", "cfddem")):
        d = res2_dir(sim, case)
        if d:
            args += [f"--{role}2", d, f"--order-{role}", str(RES2[sim]["order"])]
    return " ".join(shlex.quote(a) for a in args)


COMPARE = "dlm" in SIMULATORS and "cfddem" in SIMULATORS
COMPARE_FILES = ["overlay.png", "snapshots.png", "compare.json", "compare.csv"]


def all_compare_csv():
    return [f"{RES}/compare/{c}/compare.csv" for c in CASES] if COMPARE else []


def all_compare_figures():
    return [f"{RES}/compare/{c}/{f}" for c in CASES for f in ("overlay.png", "snapshots.png")] if COMPARE else []
