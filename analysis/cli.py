"""Commands the Snakemake rules call:  python -m analysis.cli <command> ...

  metrics RUN_DIR OUT.json                      slug metrics of one run
  figures RUN_DIR OUTDIR                        the four thesis-style PNGs of one run
  summary --profile P --csv C --md M M1.json..  summary table (with both Reynolds numbers)
  claims  --profile P --csv C --md M [--bands B] M1.json..  thesis claims table (verdicts under bands.csv)
  walls   PLANE_RUN DUCT_RUN --png --csv --md   side-wall effect (A against A-duct)
  publish RESULTS DEST --profile P              copy the small outputs for committing (docs/results)
  compare TEST_RUN REF_RUN OUTDIR [--test2 RUN --order-test P] [--ref2 RUN --order-ref P]
          [--bands BANDS_CSV] [--bands-test CSV] [--bands-ref CSV]
                                                dlm vs cfddem for one case (analysis.crossval)
  convergence --results RES (--spec JSON | --config CFG [--profile P] [--available-only])
              --convergence-csv C --bands-csv B --trajectories DIR
                                                three-level bands of every claim quantity (analysis.levels)
  report  --out report.md --results RES ...     the single report (analysis.report)
  index   --out index.html [--summary C] [--claims C] [--walls C] PNG..
Errors: one line on stderr, exit status 1, no output written.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from slugflow.runio import atomic_write_text


def _metrics(a):
    from .metrics import run_metrics
    from .runs import load_run
    m = run_metrics(load_run(a.run_dir))
    atomic_write_text(a.out, json.dumps(m, indent=1) + "\n")


def _figures(a):
    from .figures import all_figures
    from .runs import load_run
    for p in all_figures(load_run(a.run_dir), a.outdir):
        print(p)


def _summary(a):
    from .tables import load_metrics, write_summary
    write_summary(load_metrics(a.metrics), a.csv, a.md, a.profile, a.cases_dir)


def _claims(a):
    from .tables import load_metrics, write_claims
    bands, source = None, ""
    if a.bands:
        from .levels import load_bands
        if Path(a.bands).exists():
            bands, source = load_bands(a.bands), a.bands_source or a.bands
        else:
            source = f"none ({a.bands} does not exist)"
    write_claims(load_metrics(a.metrics), a.csv, a.md, a.profile, bands=bands, bands_source=source)


def _convergence(a):
    from .levels import run_study, specs_from_config
    if a.spec:
        specs = json.loads(a.spec)
        specs = specs if isinstance(specs, list) else [specs]
    elif a.config:
        import yaml
        specs = specs_from_config(yaml.safe_load(Path(a.config).read_text()), a.profile,
                                  a.results if a.available_only else None)
    else:
        raise ValueError("convergence: give --spec or --config")
    run_study(a.results, specs, a.convergence_csv, a.bands_csv, a.trajectories)


def _walls(a):
    from .figures import fig_walls
    from .metrics import run_metrics
    from .runs import load_run
    from .tables import write_walls
    plane, duct = load_run(a.plane), load_run(a.duct)
    fig_walls(plane, duct, a.png)
    write_walls(run_metrics(plane), run_metrics(duct), a.csv, a.md)


def _index(a):
    from .index import write_index
    write_index(a.out, a.figures, a.summary, a.claims, a.walls, a.title)


def _compare(a):
    from .crossval import write_comparison
    from .levels import load_bands
    from .runs import load_run
    orders = {k: v for k, v in (("test", a.order_test), ("ref", a.order_ref)) if v is not None}
    write_comparison(load_run(a.test), load_run(a.ref), a.outdir,
                     load_run(a.test2) if a.test2 else None, load_run(a.ref2) if a.ref2 else None, orders,
                     load_bands(a.bands) if a.bands else None,
                     trajectory_bands={"test": a.bands_test, "ref": a.bands_ref})


def _report(a):
    from .report import write_report
    write_report(a.out, a.results, a.profile, a.readme, a.compare, a.claims, a.figures,
                 bands_csv=a.bands, bands_source=a.bands_source)


def _bands(a):
    from .bands import fig_bands
    jsons = [Path(p).with_name("compare.json") for p in a.compare]
    fig_bands([j for j in jsons if j.parent.parent.name == "compare"], a.out,
              hertz_jsons=[j for j in jsons if j.parent.parent.name == "compare-hertz"])


def _publish(a):
    from .publish import publish
    publish(a.results, a.dest, a.profile)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m analysis.cli")
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("metrics"); p.add_argument("run_dir"); p.add_argument("out"); p.set_defaults(f=_metrics)
    p = sub.add_parser("figures"); p.add_argument("run_dir"); p.add_argument("outdir"); p.set_defaults(f=_figures)
    for name, f in (("summary", _summary), ("claims", _claims)):
        p = sub.add_parser(name)
        p.add_argument("--profile", required=True)
        p.add_argument("--csv", required=True)
        p.add_argument("--md", required=True)
        p.add_argument("--cases-dir", default="cases")
        p.add_argument("metrics", nargs="+")
        if name == "claims":
            p.add_argument("--bands", help="bands.csv of the convergence study (verdicts under the bands)")
            p.add_argument("--bands-source", default="", help="where the bands come from, for the table's note")
        p.set_defaults(f=f)
    p = sub.add_parser("walls")
    p.add_argument("plane"); p.add_argument("duct")
    p.add_argument("--png", required=True); p.add_argument("--csv", required=True); p.add_argument("--md", required=True)
    p.set_defaults(f=_walls)
    p = sub.add_parser("index")
    p.add_argument("--out", required=True)
    p.add_argument("--summary"); p.add_argument("--claims"); p.add_argument("--walls")
    p.add_argument("--title", default="slugflow results")
    p.add_argument("figures", nargs="*")
    p.set_defaults(f=_index)
    p = sub.add_parser("compare")
    p.add_argument("test"); p.add_argument("ref"); p.add_argument("outdir")
    p.add_argument("--test2"); p.add_argument("--ref2")
    p.add_argument("--order-test", type=float, help="assumed order of the test run's error in h")
    p.add_argument("--order-ref", type=float, help="assumed order of the reference run's error in h")
    p.add_argument("--bands", help="bands.csv of the convergence study: each run's steady-speed band where it has it")
    p.add_argument("--bands-test", help="trajectory bands of the test run (convergence/<sim>/<case>.csv)")
    p.add_argument("--bands-ref", help="trajectory bands of the reference run, shaded in overlay.png")
    p.set_defaults(f=_compare)
    p = sub.add_parser("convergence")
    p.add_argument("--results", required=True, help="results folder holding the level run directories")
    p.add_argument("--spec", help="JSON: one simulator's spec or a list (analysis.levels)")
    p.add_argument("--config", help="instead of --spec: the profile's convergence key of this config file")
    p.add_argument("--profile", default="full")
    p.add_argument("--available-only", action="store_true",
                   help="with --config: only the levels whose run directories exist under --results")
    p.add_argument("--convergence-csv", required=True); p.add_argument("--bands-csv", required=True)
    p.add_argument("--trajectories", required=True, help="folder of the trajectory bands")
    p.set_defaults(f=_convergence)
    p = sub.add_parser("report")
    p.add_argument("--out", required=True); p.add_argument("--results", required=True)
    p.add_argument("--profile", required=True); p.add_argument("--readme", default="README.md")
    p.add_argument("--claims", required=True)
    p.add_argument("--bands", help="bands.csv of the convergence study")
    p.add_argument("--bands-source", default="", help="where the bands come from (stated in the report)")
    p.add_argument("--compare", nargs="*", default=[])
    p.add_argument("figures", nargs="*")
    p.set_defaults(f=_report)
    p = sub.add_parser("bands")
    p.add_argument("--out", required=True); p.add_argument("compare", nargs="+")
    p.set_defaults(f=_bands)
    p = sub.add_parser("publish")
    p.add_argument("results"); p.add_argument("dest"); p.add_argument("--profile", required=True)
    p.set_defaults(f=_publish)
    a = ap.parse_args(argv)
    return run_command(a.f, a)



def run_command(command, *args) -> int:
    """Run one command of analysis/ (this CLI, analysis.regime, analysis.ensemble): a bad input or a
    missing file ends in one line on stderr and exit status 1."""
    try:
        command(*args)
    except (OSError, ValueError, KeyError) as exc:
        print(f"error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
