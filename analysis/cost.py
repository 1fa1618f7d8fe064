"""Wall-time estimate of the convergence levels from the production runs' run.json (ms/step, steps), and
the committed walls of the default target's runs (make figures).

Per level with `set` (and `case_set`; config convergence), scaled from the production run of the same
case, laid over the case file's grid and time step as they read now (case_file_steps):
  dlm   cells x (h0/h)^3 per step (the FFT solves and the advection are linear in the cells up to the
        log of the FFT), steps x the time-step ratio: h0/h on the CFL-limited steps (run.json
        dt_s.steps_limited_by), max(dt_max0/dt_max, cfl0/cfl) for a time level.
  cfddem  the CFD part (timings_s.cfd_s + coupling_s) x cells ratio (cfddem.casegen.mesh_counts) x CFD
        steps ratio, the DEM part (dem_s) x DEM steps ratio.
Upper-ish bounds for a quiet machine; the runs behind them were timed on a loaded one.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

from .profiles import keys_of


# elapsed time / summed run walls of a sitting on 2 cores, one thread per run, analysis included: 166 runs
# (6552 s of walls) in 59 min on 2026-12-22 (docs/results-next/README.md)
ELAPSED_PER_RUN_S = 0.54


def committed_wall(runs_dir, run) -> int:
    """Wall seconds of the committed run ``runs_dir/run/run.json`` (0 where there is none or it cannot
    be read): the workflow's priority of that run's job, so that the longest runs start first and the
    short ones fill the end (longest processing time first; docs/pipeline.md)."""
    try:
        return max(0, int(json.loads((Path(runs_dir) / run / "run.json").read_text())["wall_time_s"]))
    except (OSError, ValueError, KeyError, TypeError):
        return 0


def _apply(case, sets):
    import copy
    c = copy.deepcopy(case)
    for key, v in sets.items():
        d = c
        *head, last = key.split(".")
        for k in head:
            d = d.setdefault(k, {})
        d[last] = v
    return c


def level_seconds(info: dict, sets: dict) -> float:
    """Estimated wall time [s] of a level with overrides `sets` from the production run's run.json."""
    case = info["case"]
    new = _apply(case, sets)
    if info.get("simulator") == "cfddem":
        from cfddem.casegen import mesh_counts
        t = info.get("timings_s") or {}
        n0, n1 = mesh_counts(case), mesh_counts(new)
        cells = math.prod(n1) / math.prod(n0)
        cfd = case["cfddem"]["dt_s"] / new["cfddem"]["dt_s"]
        dem = (case["cfddem"]["dt_s"] / case["cfddem"]["coupling_interval"]) / (
            new["cfddem"]["dt_s"] / new["cfddem"]["coupling_interval"])
        if not t:
            return float(info["wall_time_s"]) * cells * max(cfd, dem)
        return (t["cfd_s"] + t["coupling_s"]) * cells * cfd + t["dem_s"] * dem
    d0, d1 = case["dlm"], new["dlm"]
    r_h = d0["h_cm"] / d1["h_cm"]
    limited = (info.get("dt_s") or {}).get("steps_limited_by") or {}
    n = max(1, sum(limited.values())) if limited else 1
    cfl_share = limited.get("cfl", n) / n
    r_dt = max(d0["dt_max_s"] / d1["dt_max_s"], d0["cfl"] / d1["cfl"])
    steps = info["steps"] * r_dt * (cfl_share * r_h + (1 - cfl_share))
    return steps * info["ms_per_step"] * 1e-3 * r_h ** 3


STEP_KEYS = ("h_cm", "cfl", "dt_max_s")


def case_file_steps(case_name, prof: dict, cases_dir="cases") -> dict:
    """dlm's grid and time-step keys of a case file as it reads now, the profile's `set` applied (dotted
    keys): laid under a level's own keys, they scale a committed run made before the case file changed."""
    from slugflow.case import load_case
    d = load_case(Path(cases_dir) / f"{case_name}.yaml")["dlm"]
    steps = {f"dlm.{k}": d[k] for k in STEP_KEYS}
    steps.update({k: v for k, v in (prof.get("set") or {}).items() if k in steps})
    return steps


def estimate(config: dict, profile: str, runs_dir, cases_dir="cases") -> list[dict]:
    """One row per level run: simulator, level, case, estimated seconds."""
    prof = config["profiles"][profile]
    conv = prof.get("convergence") or {}
    rows = []
    for sim in config["simulators"]:
        seen = set()
        for axis, a in (conv.get(sim) or {}).items():
            for lv in a["levels"]:
                if "set" not in lv or lv["name"] in seen:
                    continue
                seen.add(lv["name"])
                for case in lv.get("cases") or a.get("cases") or config["cases"]:
                    p = Path(runs_dir) / sim / case / "run.json"
                    if not p.exists():
                        rows.append({"simulator": sim, "level": lv["name"], "case": case, "seconds": math.nan})
                        continue
                    info = json.loads(p.read_text())
                    try:
                        base = case_file_steps(case, prof, cases_dir) if sim == "dlm" else {}
                        s = level_seconds(info, {**base, **keys_of(lv, case)})
                    except Exception as exc:      # e.g. a mesh cfddem cannot make yet
                        s, note = math.nan, f"{type(exc).__name__}: {exc}"
                    else:
                        note = ""
                    rows.append({"simulator": sim, "level": lv["name"], "case": case, "seconds": s, "note": note})
    return rows


def default_target_seconds(config: dict, profile: str, runs_dir) -> dict:
    """Committed wall time [s] per run folder of the default target (make figures): every run below
    runs_dir but those of the convergence levels with `set` (make convergence) and of the regime map."""
    conv = (config["profiles"][profile].get("convergence") or {})
    if conv.get("default_target"):
        return {}                    # the levels are in the default target: estimate() has them apart
    levels = {lv["name"] for sim in config["simulators"] for a in (conv.get(sim) or {}).values()
              for lv in a["levels"] if "set" in lv}
    out = {}
    for p in sorted(Path(runs_dir).rglob("run.json")):
        top = p.relative_to(runs_dir).parts[0]
        if top in levels or top == "regime":
            continue
        out[top] = out.get(top, 0.0) + float(json.loads(p.read_text()).get("wall_time_s") or 0.0)
    return out


def main(argv=None):
    import argparse

    import pandas as pd
    import yaml
    ap = argparse.ArgumentParser(prog="python -m analysis.cost", description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="config/config.yaml")
    ap.add_argument("--profile", default="full")
    ap.add_argument("--runs", default="docs/results", help="folder with <sim>/<case>/run.json of the production runs")
    a = ap.parse_args(argv)
    cfg = yaml.safe_load(Path(a.config).read_text())
    df = pd.DataFrame(estimate(cfg, a.profile, a.runs))
    pd.set_option("display.width", 200)
    print(df.to_string(index=False, float_format=lambda v: f"{v:.0f}"))
    tot = df.groupby("level")["seconds"].sum()
    print("\nper level (s):\n" + tot.to_string(float_format=lambda v: f"{v:.0f}"))
    total = df["seconds"].sum()
    print(f"\ntotal {total:.0f} s = {total / 3600:.1f} h of simulator time (each run's own wall time, at the "
          f"threads it ran with); on 2 cores the elapsed time is about that for runs on 2 threads and about "
          f"half of it for runs on 1 (two at once, each some 10 % slower: docs/benchmarks.md)")
    default = default_target_seconds(cfg, a.profile, a.runs)
    if default:
        run = sum(default.values())
        print("\ndefault target (make figures), the committed walls of its runs (s): "
              + ", ".join(f"{k} {v:.0f}" for k, v in default.items())
              + f"\ntotal {run:.0f} s = {run / 3600:.1f} h of run time; elapsed on 2 cores, one thread per run, about "
              f"{ELAPSED_PER_RUN_S} of it: {ELAPSED_PER_RUN_S * run / 3600:.1f} h (docs/convergence.md)")


if __name__ == "__main__":
    main()
