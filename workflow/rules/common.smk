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
