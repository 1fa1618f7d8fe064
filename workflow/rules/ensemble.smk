# Initial-condition ensembles (profile key `ensembles`; docs/ensembles.md).  Included by the Snakefile after
# common.smk.  Each member is an ordinary run directory {RES}/{sim}-ens/{case}/s{seed}/ of the case with
# particles.arrangement.jitter_cm and seed set; {RES}/{sim}-ens/{case}/lattice/ is its unperturbed twin at the
# same settings (only when the ensemble adds settings; otherwise the production run {RES}/{sim}/{case} is).
#   ensemble_run  one member (or the twin) of one simulator: the dlm or cfddem command of simulate.smk /
#                 cfddem.smk with the ensemble's extra --set arguments
#   ensemble      statistics of every ensemble (analysis.ensemble): {RES}/ensemble.csv,
#                 {RES}/ensemble/ensemble.json, {RES}/ensemble/{case}/figures/{envelope,decorrelation}.png
include: "ensemble_common.smk"


rule ensemble_run:
    input:
        case="cases/{case}.yaml",
        build=lambda wildcards: [CFDDEM_STAMP] if wildcards.sim == "cfddem" else [],
    output:
        slug=f"{RES}/{{sim}}-ens/{{case}}/{{member}}/slug.csv",
        particles=f"{RES}/{{sim}}-ens/{{case}}/{{member}}/particles.parquet",
        info=f"{RES}/{{sim}}-ens/{{case}}/{{member}}/run.json",
    params:
        command=lambda wildcards, output, threads: ens_command(
            wildcards.sim, wildcards.case, wildcards.member, str(Path(output.info).parent), threads),
    wildcard_constraints:
        member="s[0-9]+|lattice",
    priority: lambda wildcards: run_priority(f"{wildcards.sim}-ens/{wildcards.case}/{wildcards.member}")
    threads: lambda wildcards: THREADS if wildcards.sim == "dlm" else 1
    conda:
        "../envs/slugflow.yaml"
    log:
        f"logs/{PROFILE}/{{sim}}-ens/{{case}}/{{member}}.log",
    benchmark:
        f"benchmarks/{PROFILE}/{{sim}}-ens/{{case}}/{{member}}.tsv"
    shell:
        "{params.command} > {log} 2>&1"


rule ensemble:
    input:
        ens_inputs(),
    output:
        csv=f"{RES}/ensemble.csv",
        json=f"{RES}/ensemble/ensemble.json",
        figures=ENS_FIGURES,
    params:
        python=PYTHON,
        spec=shlex.quote(json.dumps(ens_spec())),
        figdir=lambda wildcards, output: str(Path(output.json).parent),
    conda:
        "../envs/slugflow.yaml"
    log:
        f"logs/{PROFILE}/ensemble.log",
    benchmark:
        f"benchmarks/{PROFILE}/ensemble.tsv"
    shell:
        "{params.python} -m analysis.ensemble --spec {params.spec} --csv {output.csv} --json {output.json}"
        " --figdir {params.figdir} > {log} 2>&1"
