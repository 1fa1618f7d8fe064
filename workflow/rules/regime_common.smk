# Helpers of the regime map's rules (workflow/rules/regime.smk; no rules here): the sweep's points
# under the selected profile, the `--set` arguments of one point run, its table's band arguments.
from analysis.regime import FIGURES as REGIME_FIGURES
from analysis.regime import parse_point, point_overrides, sweep_points
from slugflow.case import load_case

REGIME = config.get("regime") or {}
RPROF = PROF.get("regime") or {}
RDIR = f"{RES}/regime"
RPOINTS, R2, R2_POINTS, RBASE = [], {}, [], None
if REGIME and RPROF:
    RBASE = f"cases/{REGIME['base']}.yaml"
    if not Path(RBASE).exists():
        raise ValueError(f"config: key 'regime.base' = {REGIME['base']!r}: no file {RBASE}")
    _all = sweep_points(REGIME)
    RPOINTS = list(RPROF.get("points") or _all)
    for _p in RPOINTS:
        if _p not in _all:
            raise ValueError(f"config: key 'profiles.{PROFILE}.regime.points' = {_p!r}: not a point of the axes "
                             f"(regime.gravity_cm_s2, gradient_dyn_cm3, viscosity_P)")
    R2 = RPROF.get("second_resolution") or {}
    R2_POINTS = list(R2.get("points") or [])
    for _p in R2_POINTS:
        if _p not in RPOINTS:
            raise ValueError(f"config: key 'profiles.{PROFILE}.regime.second_resolution.points' = {_p!r}: "
                             "not one of the profile's regime points")
R2_SIMS = [s for s in SIMULATORS if s in R2]
POINT_PATTERN = r"g[0-9p]+_G[0-9p]+_mu[0-9p]+"


def regime_args(sim, rdir, point):
    """`--set` arguments of one point run: the point's axes values, the regime block's set, and for a
    <sim>-res2 directory the second resolution's set."""
    sets = point_overrides(load_case(RBASE), point)
    sets += [f"{k}={_yaml_value(v)}" for k, v in (RPROF.get("set") or {}).items()]
    if rdir == f"{sim}-res2":
        sets += [f"{k}={_yaml_value(v)}" for k, v in R2[sim]["set"].items()]
    return " ".join(f"--set {shlex.quote(s)}" for s in sets)


def _yaml_value(v):
    import yaml
    return yaml.safe_dump(v, default_flow_style=True, width=10 ** 6).strip().removesuffix("...").strip()


def regime_metrics():
    return [f"{RDIR}/{s}/{p}/metrics.json" for s in SIMULATORS for p in RPOINTS]


def regime_band_args():
    """--band MAIN=SECOND:ORDER for each point with a second resolution."""
    out = []
    for s in R2_SIMS:
        for p in R2_POINTS:
            out.append(f"--band {RDIR}/{s}/{p}/metrics.json={RDIR}/{s}-res2/{p}/metrics.json:{R2[s]['order']}")
    return " ".join(out)


def regime_band_metrics():
    return [f"{RDIR}/{s}-res2/{p}/metrics.json" for s in R2_SIMS for p in R2_POINTS]


def regime_outputs():
    """The map's table and figures (empty when the profile has no regime block)."""
    if not RPOINTS:
        return []
    return [f"{RES}/regime.csv"] + [f"{RDIR}/{name}.png" for name in REGIME_FIGURES]


def regime_report_outputs():
    """The map's outputs that the report and the index wait for: all of them when the profile's regime
    block has default_target (the smoke profile), else only when the map was run (`regime_map`), so
    that `make figures` keeps its time budget without the sweep."""
    if RPROF.get("default_target") or Path(f"{RES}/regime.csv").exists():
        return regime_outputs()
    return []


def regime_figure_files():
    return regime_report_outputs()[1:]
