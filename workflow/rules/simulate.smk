# simulate: one dlm run per case.  dlm writes its files atomically and exits non-zero on failure;
# Snakemake then deletes whatever outputs exist, so a failed run never counts as done.  A dlm run
# whose Snakemake process is killed checkpoints and stops (SLUGFLOW_WATCH_PID, dlm/guards.py).
# One rule for every level: {dlmdir} is dlm (the profile's grid), dlm-res2 (its second_resolution),
# dlm-hertz (its matched_contact) or dlm-hertz-res2 (matched contact at the second resolution); the
# convergence levels (dlm-dt2, dlm-h12, ...) are rule level_run's (convergence.smk).


rule dlm_run:
    input:
        case="cases/{case}.yaml",
    output:
        slug=f"{RES}/{{dlmdir}}/{{case}}/slug.csv",
        particles=f"{RES}/{{dlmdir}}/{{case}}/particles.parquet",
        info=f"{RES}/{{dlmdir}}/{{case}}/run.json",
    params:
        outdir=lambda wildcards, output: str(Path(output.info).parent),
        overrides=lambda wildcards: set_args(wildcards.case) + level_args("dlm", wildcards.dlmdir, wildcards.case),
        resume=lambda wildcards, output: resume_arg(Path(output.info).parent),
        dlm=DLM,
    wildcard_constraints:
        dlmdir="dlm|dlm-res2|dlm-hertz|dlm-hertz-res2",
    priority: lambda wildcards: run_priority(f"{wildcards.dlmdir}/{wildcards.case}")
    threads: THREADS
    conda:
        "../envs/slugflow.yaml"
    log:
        f"logs/{PROFILE}/{{dlmdir}}/{{case}}.log",
    benchmark:
        f"benchmarks/{PROFILE}/{{dlmdir}}/{{case}}.tsv"
    shell:
        # SLUGFLOW_WATCH_PID: the run checkpoints and stops if this Snakemake process dies (dlm/guards.py)
        "SLUGFLOW_WATCH_PID=$PPID {params.dlm} run {input.case} --out {params.outdir} {params.overrides}"
        " --set dlm.threads={threads} {params.resume} > {log} 2>&1"
