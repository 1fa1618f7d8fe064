# slugflow pipeline: simulate -> analyse -> figures per case, then summary, thesis claims, index,
# dlm vs cfddem per case (results/compare/<case>/) and the single report (results/report.md, .html).
#   snakemake --cores 2                          full profile, every case (results/)
#   snakemake --cores 2 --config profile=smoke   smoke profile (results/smoke/)
#   snakemake --cores 2 results/dlm/C/slug.csv   one case, one step (full profile); other per-case targets:
#       results/dlm/C/metrics.json, results/dlm/C/figures/fig5_2b_velocity.png (smoke: results/smoke/dlm/C/...)
#   snakemake --cores 2 publish                  copy the small outputs to docs/results for committing
#   snakemake --cores 2 convergence              the convergence levels and bands (make convergence)
# Configuration: config/config.yaml (schema config/schema.yaml).
import sys
from pathlib import Path

from snakemake.utils import min_version, validate

min_version("9.0")

sys.path.insert(0, workflow.basedir)   # the analysis package and slugflow live beside this file


configfile: "config/config.yaml"


validate(config, "config/schema.yaml")


include: "workflow/rules/common.smk"
include: "workflow/rules/ensemble.smk"   # initial-condition ensembles (profile key ensembles)
include: "workflow/rules/simulate.smk"
include: "workflow/rules/analyse.smk"


if "cfddem" in SIMULATORS:
    # rules of the CFD-DEM reference (owned by its engineer): they produce
    # {RES}/cfddem/{case}/slug.csv, particles.parquet, run.json like dlm_run
    if not Path(workflow.basedir, "workflow/rules/cfddem.smk").exists():
        raise ValueError("config: key 'simulators' contains cfddem but workflow/rules/cfddem.smk is missing")

    include: "workflow/rules/cfddem.smk"


include: "workflow/rules/regime_common.smk"
include: "workflow/rules/regime.smk"
include: "workflow/rules/convergence_levels.smk"
include: "workflow/rules/convergence.smk"
include: "workflow/rules/report.smk"


wildcard_constraints:
    sim="|".join(SIMULATORS),
    case="|".join(re.escape(c) for c in CASES),


rule all:
    default_target: True
    input:
        f"{RES}/index.html",
        f"{RES}/summary.csv",
        f"{RES}/claims.csv",
        f"{RES}/report.md",
        [f"{RES}/bands.csv"] if CONV_DEFAULT and CONV_SIMS else [],    # convergence.smk
