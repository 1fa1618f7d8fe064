# regime map: the base case (config regime.base) swept over gravity x gradient x viscosity, each point
# run by every simulator at the resolution of the profile's `regime` block, then one table and three
# figures (analysis/regime.py).  Uses RES, PROFILE, PROF, PYTHON, DLM, THREADS, SIMULATORS, resume_arg
# and CFDDEM_STAMP (cfddem.smk) from the other rule files.
#   {RES}/regime/{rdir}/{point}/   rdir: dlm, cfddem, or dlm-res2 / cfddem-res2 (the block's
#                                  second_resolution, at its points only, for a band there)
#   {RES}/regime.csv, regime.md    one row per point and simulator (metrics, regime, band where known)
#   {RES}/regime/*.png             regime maps, mobility U/G against gravity, disagreement map
# One point alone (full profile):  snakemake --cores 2 results/regime/dlm/g371_G200_mu5/metrics.json
# The whole map:                   snakemake --cores 2 regime_map
# regime point folders look like case folders to the per-case rules: theirs, not those
ruleorder: regime_metrics > metrics


rule regime_dlm_run:
    input:
        case=RBASE or [],
    output:
        slug=f"{RDIR}/{{rdir}}/{{point}}/slug.csv",
        particles=f"{RDIR}/{{rdir}}/{{point}}/particles.parquet",
        info=f"{RDIR}/{{rdir}}/{{point}}/run.json",
    params:
        outdir=lambda wildcards, output: str(Path(output.info).parent),
        overrides=lambda wildcards: regime_args("dlm", wildcards.rdir, wildcards.point),
        resume=lambda wildcards, output: resume_arg(Path(output.info).parent),
        dlm=DLM,
    wildcard_constraints:
        rdir="dlm|dlm-res2",
        point=POINT_PATTERN,
    priority: lambda wildcards: run_priority(f"regime/{wildcards.rdir}/{wildcards.point}")
    threads: THREADS
    conda:
        "../envs/slugflow.yaml"
    log:
        f"logs/{PROFILE}/regime/{{rdir}}/{{point}}.log",
    benchmark:
        f"benchmarks/{PROFILE}/regime/{{rdir}}/{{point}}.tsv"
    shell:
        "{params.dlm} run {input.case} --out {params.outdir} {params.overrides}"
        " --set dlm.threads={threads} {params.resume} > {log} 2>&1"


rule regime_cfddem_run:
    input:
        case=RBASE or [],
        build=CFDDEM_STAMP if "cfddem" in SIMULATORS else [],
    output:
        slug=f"{RDIR}/{{rdir}}/{{point}}/slug.csv",
        particles=f"{RDIR}/{{rdir}}/{{point}}/particles.parquet",
        info=f"{RDIR}/{{rdir}}/{{point}}/run.json",
    params:
        outdir=lambda wildcards, output: str(Path(output.info).parent),
        overrides=lambda wildcards: regime_args("cfddem", wildcards.rdir, wildcards.point),
        python=PYTHON,
    wildcard_constraints:
        rdir="cfddem|cfddem-res2",
        point=POINT_PATTERN,
    priority: lambda wildcards: run_priority(f"regime/{wildcards.rdir}/{wildcards.point}")
    threads: 1
    conda:
        "../envs/slugflow.yaml"
    log:
        f"logs/{PROFILE}/regime/{{rdir}}/{{point}}.log",
    benchmark:
        f"benchmarks/{PROFILE}/regime/{{rdir}}/{{point}}.tsv"
    shell:
        "{params.python} -m cfddem run {input.case} --out {params.outdir} {params.overrides} > {log} 2>&1"


rule regime_metrics:
    input:
        f"{RDIR}/{{rdir}}/{{point}}/slug.csv",
        f"{RDIR}/{{rdir}}/{{point}}/particles.parquet",
        f"{RDIR}/{{rdir}}/{{point}}/run.json",
    output:
        f"{RDIR}/{{rdir}}/{{point}}/metrics.json",
    params:
        python=PYTHON,
        rundir=lambda wildcards: f"{RDIR}/{wildcards.rdir}/{wildcards.point}",
    wildcard_constraints:
        rdir="dlm|cfddem|dlm-res2|cfddem-res2",
        point=POINT_PATTERN,
    conda:
        "../envs/slugflow.yaml"
    log:
        f"logs/{PROFILE}/regime/{{rdir}}/{{point}}.metrics.log",
    benchmark:
        f"benchmarks/{PROFILE}/regime/{{rdir}}/{{point}}.metrics.tsv"
    shell:
        "{params.python} -m analysis.regime metrics {params.rundir} {output} --point {wildcards.point} > {log} 2>&1"


rule regime_table:
    input:
        metrics=regime_metrics(),
        bands=regime_band_metrics(),
    output:
        csv=f"{RES}/regime.csv",
        md=f"{RES}/regime.md",
    params:
        python=PYTHON,
        bands=regime_band_args(),
    conda:
        "../envs/slugflow.yaml"
    log:
        f"logs/{PROFILE}/regime/table.log",
    benchmark:
        f"benchmarks/{PROFILE}/regime/table.tsv"
    shell:
        "{params.python} -m analysis.regime table --csv {output.csv} --md {output.md} {params.bands}"
        " {input.metrics} > {log} 2>&1"


rule regime_figures:
    input:
        f"{RES}/regime.csv",
    output:
        [f"{RDIR}/{name}.png" for name in REGIME_FIGURES],
    params:
        python=PYTHON,
        outdir=lambda wildcards, output: str(Path(output[0]).parent),
    conda:
        "../envs/slugflow.yaml"
    log:
        f"logs/{PROFILE}/regime/figures.log",
    benchmark:
        f"benchmarks/{PROFILE}/regime/figures.tsv"
    shell:
        "{params.python} -m analysis.regime figures --csv {input} --outdir {params.outdir} > {log} 2>&1"


rule regime_map:
    # target: every point of the profile's sweep, its table and figures
    input:
        regime_outputs(),
