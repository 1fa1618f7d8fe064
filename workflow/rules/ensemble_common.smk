# Names and helper functions of the ensemble rules (workflow/rules/ensemble.smk; no rules here).
# Uses PROF, RES, CASES, SIMULATORS, COMPARE, DLM, PYTHON, set_args and resume_arg of common.smk.
import json

from slugflow.case import CaseError, load_case

ENS = PROF.get("ensembles") or {}
ENS_CASES = list(ENS.get("cases") or [])
ENS_SIMS = SIMULATORS if ENS else []
ENS_SEEDS = list(range(int(ENS.get("first_seed", 1)), int(ENS.get("first_seed", 1)) + int(ENS.get("members", 0))))
ENS_FIGURE_NAMES = ["envelope", "decorrelation"]


def ens_sets(case):
    """The ensemble's extra case keys of one case: `set`, then `case_set[case]`."""
    return dict(ENS.get("set") or {}, **(ENS.get("case_set") or {}).get(case, {}))


def ens_level_sets(case):
    """The ensemble's keys that change the run's settings (not the positions' jitter)."""
    return {k: v for k, v in ens_sets(case).items() if not k.startswith("particles.arrangement.")}


def _profile_runs(sim):
    """Run directory name -> (its extra keys, its cases) of the profile's own runs of sim."""
    out = {sim: ({}, CASES)}
    if sim in RES2_SIMS:
        out[f"{sim}-res2"] = (RES2[sim]["set"], RES2_LEVEL_CASES[sim])
    if sim == "dlm":
        for d, cases in (("dlm-hertz", HERTZ_CASES), ("dlm-hertz-res2", HERTZ2_CASES)):
            if cases:
                out[d] = (DLM_VARIANTS[d]["set"], cases)
    return out


def ens_run_dir(sim, case, member):
    """Run directory of a member ('s<seed>') or of the unperturbed twin ('lattice'): a run the profile
    makes anyway when one has the same settings (cfddem ignores dlm.* keys), else <sim>-ens/<case>/lattice."""
    if member == "lattice":
        want = {k: v for k, v in ens_level_sets(case).items() if not (sim == "cfddem" and k.startswith("dlm."))}
        base = dict(PROF.get("set") or {})
        for d, (sets, cases) in _profile_runs(sim).items():
            if case in cases and dict(base, **sets) == dict(base, **want):
                return f"{RES}/{d}/{case}"
    return f"{RES}/{sim}-ens/{case}/{member}"


def ens_overrides(case, member):
    """`key=value` overrides of a member (jitter_cm, seed, then the ensemble's keys: case_set may give a
    case its own jitter_cm) or of the twin (the ensemble's keys without the jitter)."""
    sets = {"particles.arrangement.jitter_cm": float(ENS["jitter_cm"])}
    sets.update(ens_sets(case))
    sets["particles.arrangement.seed"] = int(member[1:]) if member != "lattice" else 0
    if member == "lattice":
        sets = ens_level_sets(case)
    return case_overrides(f"cases/{case}.yaml", {"set": sets})


def ens_args(case, member):
    return " ".join(f"--set {shlex.quote(o)}" for o in ens_overrides(case, member))


for _c in ENS_CASES:
    if _c not in CASES:
        raise ValueError(f"config: key 'profiles.{PROFILE}.ensembles.cases' = {_c!r}: not in 'cases'")
    try:   # refuse a jitter the case cannot take before any job starts (the bound is the same for every seed)
        load_case(f"cases/{_c}.yaml", case_overrides(f"cases/{_c}.yaml", PROF) + ens_overrides(_c, f"s{ENS_SEEDS[0]}"))
    except CaseError as exc:
        raise ValueError(f"config: profiles.{PROFILE}.ensembles: {exc}") from None


def ens_command(sim, case, member, outdir, threads):
    common = f"cases/{case}.yaml --out {shlex.quote(outdir)} {set_args(case)} {ens_args(case, member)}"
    if sim == "dlm":
        return f"{DLM} run {common} --set dlm.threads={threads} {resume_arg(outdir)}"
    cell = (f" --set cfddem.cell_size_cm={float(PROF['cfddem_cell_size_cm'])!r}"
            if PROF.get("cfddem_cell_size_cm") is not None else "")
    return f"{PYTHON} -m cfddem run {common}{cell}"


def ens_spec():
    """What analysis.ensemble reads: per case and simulator the members, the twin, the production run;
    the case's compare.json (numerical bands) where both simulators run."""
    cases = {}
    for c in ENS_CASES:
        entry = {s: {"members": [ens_run_dir(s, c, f"s{k}") for k in ENS_SEEDS],
                     "lattice": ens_run_dir(s, c, "lattice"), "production": f"{RES}/{s}/{c}"} for s in ENS_SIMS}
        entry["compare"] = f"{RES}/compare/{c}/compare.json" if COMPARE else None
        cases[c] = entry
    return {"cases": cases}


def ens_inputs():
    dirs = {d for e in ens_spec()["cases"].values() for s in ENS_SIMS
            for d in e[s]["members"] + [e[s]["lattice"], e[s]["production"]]}
    files = [f"{d}/{f}" for d in sorted(dirs) for f in ("slug.csv", "particles.parquet", "run.json")]
    return files + [e["compare"] for e in ens_spec()["cases"].values() if e["compare"]]


ENS_FIGURES = [f"{RES}/ensemble/{c}/figures/{n}.png" for c in ENS_CASES for n in ENS_FIGURE_NAMES]
# what the report and the index need (empty without ensembles)
ENS_OUTPUTS = ([f"{RES}/ensemble.csv", f"{RES}/ensemble/ensemble.json"] + ENS_FIGURES) if ENS_CASES else []
