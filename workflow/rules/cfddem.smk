# cfddem: the CFD-DEM reference (OpenFOAM VANS + LIGGGHTS).  Included by the Snakefile when
# config["simulators"] contains cfddem.  Uses RES, PROFILE, PROF, PYTHON and set_args from common.smk.
#   cfddem_build  once per checkout: bash cfddem/build.sh (apt packages, headers, compile); its
#                 stamp results/cfddem_build.stamp is written only after a successful build
#   cfddem_run    per case into {cfddir} = cfddem (or cfddem-res2: the profile's second_resolution):
#                 python -m cfddem run; the solver writes slug.csv only on success and
#                 Snakemake removes the outputs of a failed job, so a failure never counts as done
# Mesh: the profile's `set: {cfddem.cell_size_cm: ...}` reaches cfddem like any case key; an optional
# profile key cfddem_cell_size_cm (cm) does the same (needs config/schema.yaml to allow it).
# Default: the case file's cfddem.cell_size_cm, 0.2 cm = one particle diameter.
# cfddem_build installs Debian packages (apt) and compiles: its software environment is a Debian
# bookworm system (the container directive documents it; it is used only with --use-singularity).

CFDDEM_STAMP = "results/cfddem_build.stamp"


rule cfddem_build:
    input:
        "cfddem/build.sh",
        sorted(str(p) for p in Path(workflow.basedir, "cfddem/src").glob("*.[CH]")),
    output:
        CFDDEM_STAMP,
    log:
        "logs/cfddem/build.log",
    benchmark:
        "benchmarks/cfddem/build.tsv"
    threads: 2
    priority: BUILD_FIRST
    container:
        "docker://debian:bookworm"
    shell:
        "bash cfddem/build.sh -j {threads} > {log} 2>&1 && cp cfddem/build/BUILD_OK {output}"


rule cfddem_run:
    input:
        case="cases/{case}.yaml",
        build=CFDDEM_STAMP,
    output:
        slug=f"{RES}/{{cfddir}}/{{case}}/slug.csv",
        particles=f"{RES}/{{cfddir}}/{{case}}/particles.parquet",
        info=f"{RES}/{{cfddir}}/{{case}}/run.json",
    params:
        outdir=lambda wildcards, output: str(Path(output.info).parent),
        overrides=lambda wildcards: set_args(wildcards.case)
        + (f" --set cfddem.cell_size_cm={float(PROF['cfddem_cell_size_cm'])!r}"
           if PROF.get("cfddem_cell_size_cm") is not None else "")
        + level_args("cfddem", wildcards.cfddir, wildcards.case),
        python=PYTHON,
    wildcard_constraints:
        cfddir="cfddem|cfddem-res2",
    priority: lambda wildcards: run_priority(f"{wildcards.cfddir}/{wildcards.case}")
    threads: 1
    conda:
        "../envs/slugflow.yaml"
    log:
        f"logs/{PROFILE}/{{cfddir}}/{{case}}.log",
    benchmark:
        f"benchmarks/{PROFILE}/{{cfddir}}/{{case}}.tsv"
    shell:
        "{params.python} -m cfddem run {input.case} --out {params.outdir} {params.overrides} > {log} 2>&1"
