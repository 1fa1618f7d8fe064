# Configuration-derived names and helper functions shared by the rules (no rules here).
import re
import shlex
import sys
from pathlib import Path

from analysis.cost import committed_wall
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


# job priorities: a run's committed wall (analysis.cost.committed_wall), and above any two of them
# the cfddem build, which needs both cores and which every cfddem run waits for
BUILD_FIRST = 10**6


def run_priority(run):
    return committed_wall(PUBLISH, run)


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
# a level may list its own cases (e.g. cfddem at every case, dlm only where its repulsion allows)
RES2_LEVEL_CASES = {s: [c for c in (RES2[s].get("cases") or RES2_CASES) if c in CASES] for s in RES2_SIMS}
for _c in RES2.get("cases") or []:
    if _c not in CASES:
        raise ValueError(f"config: key 'profiles.{PROFILE}.second_resolution.cases' = {_c!r}: not in 'cases'")


# dlm variants of the profile, each a run directory of its own beside dlm/:
#   dlm-hertz  matched_contact: the CFD-DEM reference's contact law instead of the thesis's repulsion,
#              compared with cfddem in compare-hertz/<case>
#   dlm-hertz-res2  the same at dlm's second resolution (matched_contact.second_resolution_cases), for
#              the band of the matched-contact runs
HERTZ = PROF.get("matched_contact") or {}


def _variant_cases(key, spec):
    listed = spec.get("cases") or CASES
    for c in listed:
        if c not in CASES:
            raise ValueError(f"config: key 'profiles.{PROFILE}.{key}.cases' = {c!r}: not in 'cases'")
    return list(listed) if spec else []


HERTZ_CASES = _variant_cases("matched_contact", HERTZ) if "dlm" in SIMULATORS else []
HERTZ2_CASES = [c for c in HERTZ.get("second_resolution_cases") or [] if c in HERTZ_CASES]
for _c in HERTZ.get("second_resolution_cases") or []:
    if _c not in HERTZ_CASES or "dlm" not in RES2:
        raise ValueError(f"config: key 'profiles.{PROFILE}.matched_contact.second_resolution_cases' = {_c!r}: "
                         "needs the case in matched_contact.cases and a second_resolution.dlm level")
DLM_VARIANTS = {"dlm-hertz": HERTZ}
if HERTZ2_CASES:
    DLM_VARIANTS["dlm-hertz-res2"] = {"set": dict(HERTZ["set"], **RES2["dlm"]["set"])}


def level_args(sim, rundir, case):
    """Extra `--set` arguments of a run directory: the second resolution's for <sim>-res2, the
    variant's for dlm-hertz and dlm-hertz-res2."""
    if rundir == sim:
        return ""
    spec = RES2[sim] if rundir == f"{sim}-res2" else DLM_VARIANTS[rundir]
    return " " + " ".join(f"--set {shlex.quote(o)}" for o in case_overrides(f"cases/{case}.yaml", spec))


def res2_dir(sim, case):
    """The second-resolution run directory of (sim, case), or None when it is not run."""
    return f"{RES}/{sim}-res2/{case}" if sim in RES2_SIMS and case in RES2_LEVEL_CASES[sim] else None


def _run_dirs(cmp, case):
    """(test run dir, its second resolution or None, reference run dir, its second resolution or None)
    of the comparison directory cmp (compare | compare-hertz)."""
    ref, ref2 = f"{RES}/cfddem/{case}", res2_dir("cfddem", case)
    if cmp == "compare-hertz":
        test2 = f"{RES}/dlm-hertz-res2/{case}" if case in HERTZ2_CASES else None
        return f"{RES}/dlm-hertz/{case}", test2, ref, ref2
    return f"{RES}/dlm/{case}", res2_dir("dlm", case), ref, ref2


def compare_inputs(cmp, case):
    return [f"{d}/{f}" for d in _run_dirs(cmp, case) if d for f in ("slug.csv", "particles.parquet", "run.json")]


def compare_args(cmp, case):
    test, test2, ref, ref2 = _run_dirs(cmp, case)
    args = [test, ref, f"{RES}/{cmp}/{case}"]
    if test2:
        args += ["--test2", test2, "--order-test", str(RES2["dlm"]["order"])]
    if ref2:
        args += ["--ref2", ref2, "--order-ref", str(RES2["cfddem"]["order"])]
    return " ".join(shlex.quote(a) for a in args)


COMPARE = "dlm" in SIMULATORS and "cfddem" in SIMULATORS
COMPARE_FILES = ["overlay.png", "snapshots.png", "compare.json", "compare.csv"]


def compare_dirs():
    """(cmp, case) of every comparison: dlm (thesis repulsion) and, for matched_contact's cases,
    dlm-hertz, each against cfddem."""
    if not COMPARE:
        return []
    return [("compare", c) for c in CASES] + [("compare-hertz", c) for c in HERTZ_CASES]


def all_compare_csv():
    return [f"{RES}/{m}/{c}/compare.csv" for m, c in compare_dirs()]


def all_compare_figures():
    return [f"{RES}/{m}/{c}/{f}" for m, c in compare_dirs() for f in ("overlay.png", "snapshots.png")]
