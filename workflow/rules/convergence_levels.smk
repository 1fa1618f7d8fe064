# Configuration-derived names and helpers of the convergence levels (no rules here; the rules are in
# convergence.smk).  Reads the profile key `convergence`; uses the helpers of common.smk.
import json
import os

from analysis.levels import MODEL        # the model-form axis: alternatives, not refinements
from analysis.profiles import keys_of

CONV = PROF.get("convergence") or {}
CONV_DEFAULT = bool(CONV.get("default_target", False))
CONV_SIMS = [s for s in SIMULATORS if s in CONV]
CONV_COMMITTED = "docs/results"      # committed results of the full profile (bands.csv, convergence/)


def _conv_error(key, value, why):
    raise ValueError(f"config: key 'profiles.{PROFILE}.convergence.{key}' = {value!r}: {why}")


def _other_rule_dirs(sim, case):
    """Run directories of (sim, case) that other rules make in this profile."""
    dirs = {sim}
    if res2_dir(sim, case):
        dirs.add(f"{sim}-res2")
    if sim == "dlm":
        dirs |= {d for d, cs in (("dlm-hertz", HERTZ_CASES), ("dlm-hertz-res2", HERTZ2_CASES)) if case in cs}
    return dirs


RESERVED_DIRS = {"dlm", "cfddem", "dlm-res2", "cfddem-res2", "dlm-hertz", "dlm-hertz-res2"}
LEVEL_SETS = {}      # run directory name -> its `set`
LEVEL_CASE_SETS = {}  # run directory name -> case -> keys added to its `set` (`case_set`)
CONV_AXES = {}       # sim -> axis -> {"formal_order", "cases", "levels"[, "level_cases"]}
for _sim in CONV_SIMS:
    for _axis, _a in CONV[_sim].items():
        _cases = list(_a.get("cases") or CASES)
        for _c in _cases:
            if _c not in CASES:
                _conv_error(f"{_sim}.{_axis}.cases", _c, "not in 'cases'")
        _names, _only = [], {}
        for _lv in _a["levels"]:
            _n = _lv["name"]
            _lcases = list(_lv.get("cases") or _cases)
            if "cases" in _lv:
                if _n == _sim:
                    _conv_error(f"{_sim}.{_axis}.levels", _n, "the production run belongs to every case: no `cases`")
                for _c in _lcases:
                    if _c not in _cases:
                        _conv_error(f"{_sim}.{_axis}.levels.{_n}.cases", _c, f"not a case of this axis ({', '.join(_cases)})")
                _only[_n] = _lcases
            if "set" in _lv:
                if _n in RESERVED_DIRS or not _n.startswith(f"{_sim}-"):
                    _conv_error(f"{_sim}.{_axis}.levels", _n, f"a level with `set` needs a name '{_sim}-<suffix>' "
                                f"other than {', '.join(sorted(RESERVED_DIRS))}")
                _cs = _lv.get("case_set") or {}
                for _c in _cs:
                    if _c not in _lcases:
                        _conv_error(f"{_sim}.{_axis}.levels.{_n}.case_set", _c, f"not a case of this level ({', '.join(_lcases)})")
                if (LEVEL_SETS.get(_n, _lv["set"]), LEVEL_CASE_SETS.get(_n, _cs)) != (_lv["set"], _cs):
                    _conv_error(f"{_sim}.{_axis}.levels", _n, "defined twice with different `set` or `case_set`")
                LEVEL_SETS[_n] = _lv["set"]
                LEVEL_CASE_SETS[_n] = _cs
            elif "case_set" in _lv:
                _conv_error(f"{_sim}.{_axis}.levels.{_n}.case_set", _lv["case_set"], "belongs to a level with `set`")
            else:
                for _c in _lcases:
                    if _n not in _other_rule_dirs(_sim, _c):
                        _conv_error(f"{_sim}.{_axis}.levels", _n, f"no rule of this profile makes {_n}/{_c} "
                                    "(give the level a `set`, or run that case there)")
            _names.append(_n)
        if _sim not in _names:
            _conv_error(f"{_sim}.{_axis}.levels", _names, f"the production run {_sim} must be one of the levels")
        for _c in _cases:
            if sum(_c in _only.get(_n, [_c]) for _n in _names) < 2:
                _conv_error(f"{_sim}.{_axis}.cases", _c, "has fewer than two levels of this axis")
        if (_axis == MODEL) != ("formal_order" not in _a):
            _conv_error(f"{_sim}.{_axis}", _a.get("formal_order"), "formal_order belongs to the numerical axes "
                        f"(space, time, coupling) and to them all; {MODEL} compares alternatives")
        CONV_AXES.setdefault(_sim, {})[_axis] = {"formal_order": float(_a.get("formal_order", "nan")), "cases": _cases,
                                                 "levels": _names, **({"level_cases": _only} if _only else {})}


def conv_specs():
    return [{"simulator": s, "production": s, "cases": CASES, "axes": CONV_AXES[s]} for s in CONV_SIMS]


def conv_run_files():
    out = []
    for s, axes in CONV_AXES.items():
        for a in axes.values():
            out += [f for c in a["cases"] for n in a["levels"] if c in a.get("level_cases", {}).get(n, [c])
                    for f in (f"{RES}/{n}/{c}/slug.csv", f"{RES}/{n}/{c}/run.json")]
    return sorted(set(out))


def conv_trajectory_files():
    return sorted({f"{RES}/convergence/{s}/{c}.csv" for s, axes in CONV_AXES.items()
                   for x, a in axes.items() if x != MODEL for c in a["cases"]})


def conv_bands_input():
    """<results>/bands.csv as an input where this run makes it or an earlier `make convergence` did with
    the configured levels (all their runs are there)."""
    if not CONV_SIMS:
        return []
    if CONV_DEFAULT or (Path(f"{RES}/bands.csv").exists() and all(map(os.path.exists, conv_run_files()))):
        return [f"{RES}/bands.csv"]
    return []


def conv_bands():
    """(path, source) of the bands.csv that the claims, the comparisons and the report use, or (None, "")."""
    if conv_bands_input():
        return f"{RES}/bands.csv", f"{RES}/bands.csv (convergence levels of this profile)"
    if CONV_SIMS and Path(f"{RES}/bands.csv").exists():
        # made with other levels (config/convergence-budget.yaml): used as it is, never rebuilt from here
        return (f"{RES}/bands.csv",
                f"{RES}/bands.csv (an earlier convergence run with fewer levels than configured; its rows name them)")
    committed = f"{CONV_COMMITTED}/bands.csv"
    if PROFILE == "full" and Path(workflow.basedir, committed).exists():
        return committed, (f"committed {committed} (the convergence levels were not run here: `make convergence`; "
                           "its README and notes say which runs and scheme they come from)")
    return None, ""


def conv_bands_args():
    """--bands and --bands-source for the claims and report commands."""
    path, src = conv_bands()
    return f"--bands {shlex.quote(path)} --bands-source {shlex.quote(src)}" if path else ""


def conv_trajectory(sim, case):
    """(path, is_input) of the trajectory bands of (sim, case), or (None, False)."""
    p = f"{RES}/convergence/{sim}/{case}.csv"
    if conv_bands_input() and p in conv_trajectory_files():
        return p, True
    if CONV_SIMS and Path(f"{RES}/bands.csv").exists() and Path(p).exists():
        return p, False       # an earlier convergence run with fewer levels (conv_bands_args)
    committed = f"{CONV_COMMITTED}/convergence/{sim}/{case}.csv"
    if PROFILE == "full" and Path(workflow.basedir, committed).exists():
        return committed, False
    return None, False


def conv_compare_inputs(cmp, case):
    if cmp != "compare":
        return []
    return conv_bands_input() + [p for p, is_input in (conv_trajectory(s, case) for s in ("dlm", "cfddem")) if is_input]


def conv_compare_args(cmp, case):
    """bands.csv (each run's steady-speed band where it has the run) and the trajectory bands of dlm vs
    cfddem; the matched-contact comparison has neither (bands.csv has no dlm-hertz rows)."""
    if cmp != "compare":
        return ""
    path, _ = conv_bands()
    args = ["--bands", shlex.quote(path)] if path else []
    for role, s in (("test", "dlm"), ("ref", "cfddem")):
        p, _ = conv_trajectory(s, case)
        if p:
            args += [f"--bands-{role}", shlex.quote(p)]
    return " ".join(args)


def level_sim(name):
    return name.split("-", 1)[0]


def level_threads_flag(name):
    """The option that takes the job's thread count (shell: flag + {threads}; not a param, so that
    --cores does not invalidate finished levels): dlm's threads, cfddem's MPI ranks (1)."""
    return "--set dlm.threads=" if level_sim(name) == "dlm" else "--np "


def level_command(name, case):
    sim = level_sim(name)
    keys = keys_of({"set": LEVEL_SETS[name], "case_set": LEVEL_CASE_SETS[name]}, case)
    extra = " ".join(f"--set {shlex.quote(o)}" for o in case_overrides(f"cases/{case}.yaml", {"set": keys}))
    outdir = shlex.quote(f"{RES}/{name}/{case}")
    if sim == "dlm":
        return f"{DLM} run cases/{case}.yaml --out {outdir} {set_args(case)} {extra} {resume_arg(f'{RES}/{name}/{case}')}"
    cell = (f" --set cfddem.cell_size_cm={float(PROF['cfddem_cell_size_cm'])!r}"
            if PROF.get("cfddem_cell_size_cm") is not None else "")
    return f"{PYTHON} -m cfddem run cases/{case}.yaml --out {outdir} {set_args(case)}{cell} {extra}"
