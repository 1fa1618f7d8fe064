# cfddem: the CFD-DEM reference (OpenFOAM VANS + LIGGGHTS).  Included by the Snakefile when
# config["simulators"] contains cfddem.  Uses RES, PROFILE, PROF, PYTHON and set_args from common.smk.
#   cfddem_build  once per checkout: bash cfddem/build.sh (apt packages, headers, compile); its
#                 stamp results/cfddem_build.stamp is written only after a successful build
#   cfddem_run    per case: python -m cfddem run; the solver writes slug.csv only on success and
#                 Snakemake removes the outputs of a failed job, so a failure never counts as done
# Profile key (optional): profiles.<name>.cfddem_cell_size_cm (cm) -> --set cfddem.cell_size_cm=...
# (default: the case file's cfddem.cell_size_cm, 0.2 cm = one particle diameter).

CFDDEM_STAMP = "results/cfddem_build.stamp"


def cfddem_set_args(case):
    args = set_args(case)
    h = PROF.get("cfddem_cell_size_cm")
    if h is not None:
        args += f" --set cfddem.cell_size_cm={float(h)!r}"
    return args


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
    shell:
        "bash cfddem/build.sh -j {threads} > {log} 2>&1 && cp cfddem/build/BUILD_OK {output}"


rule cfddem_run:
    input:
        case="cases/{case}.yaml",
        build=CFDDEM_STAMP,
    output:
        slug=f"{RES}/cfddem/{{case}}/slug.csv",
        particles=f"{RES}/cfddem/{{case}}/particles.parquet",
        info=f"{RES}/cfddem/{{case}}/run.json",
    params:
        outdir=lambda wildcards, output: str(Path(output.info).parent),
        overrides=lambda wildcards: cfddem_set_args(wildcards.case),
    threads: 1
    log:
        f"logs/{PROFILE}/cfddem/{{case}}.log",
    benchmark:
        f"benchmarks/{PROFILE}/cfddem/{{case}}.tsv"
    shell:
        "{PYTHON} -m cfddem run {input.case} --out {params.outdir} {params.overrides} > {log} 2>&1"
