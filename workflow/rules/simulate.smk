# simulate: one dlm run per case.  dlm writes its files atomically and exits non-zero on failure;
# Snakemake then deletes whatever outputs exist, so a failed run never counts as done.


rule dlm_run:
    input:
        case="cases/{case}.yaml",
    output:
        slug=f"{RES}/dlm/{{case}}/slug.csv",
        particles=f"{RES}/dlm/{{case}}/particles.parquet",
        info=f"{RES}/dlm/{{case}}/run.json",
    params:
        outdir=lambda wildcards, output: str(Path(output.info).parent),
        overrides=lambda wildcards: set_args(wildcards.case),
        resume=lambda wildcards, output: resume_arg(Path(output.info).parent),
        dlm=DLM,
    threads: THREADS
    conda:
        "../envs/slugflow.yaml"
    log:
        f"logs/{PROFILE}/dlm/{{case}}.log",
    benchmark:
        f"benchmarks/{PROFILE}/dlm/{{case}}.tsv"
    shell:
        "{params.dlm} run {input.case} --out {params.outdir} {params.overrides}"
        " --set dlm.threads={threads} {params.resume} > {log} 2>&1"
