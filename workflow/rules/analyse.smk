# analyse -> figures per (simulator, case); then the summary, claims, side-wall and index pages.


rule metrics:
    input:
        lambda wildcards: run_files(wildcards.sim, wildcards.case),
    output:
        f"{RES}/{{sim}}/{{case}}/metrics.json",
    params:
        python=PYTHON,
        rundir=lambda wildcards: f"{RES}/{wildcards.sim}/{wildcards.case}",
    conda:
        "../envs/slugflow.yaml"
    log:
        f"logs/{PROFILE}/{{sim}}/{{case}}.metrics.log",
    benchmark:
        f"benchmarks/{PROFILE}/{{sim}}/{{case}}.metrics.tsv"
    shell:
        "{params.python} -m analysis.cli metrics {params.rundir} {output} > {log} 2>&1"


rule figures:
    input:
        lambda wildcards: run_files(wildcards.sim, wildcards.case),
    output:
        [f"{RES}/{{sim}}/{{case}}/figures/{name}.png" for name in FIGURES],
    params:
        python=PYTHON,
        rundir=lambda wildcards: f"{RES}/{wildcards.sim}/{wildcards.case}",
        outdir=lambda wildcards: f"{RES}/{wildcards.sim}/{wildcards.case}/figures",
    conda:
        "../envs/slugflow.yaml"
    log:
        f"logs/{PROFILE}/{{sim}}/{{case}}.figures.log",
    benchmark:
        f"benchmarks/{PROFILE}/{{sim}}/{{case}}.figures.tsv"
    shell:
        "{params.python} -m analysis.cli figures {params.rundir} {params.outdir} > {log} 2>&1"


rule summary:
    input:
        all_metrics(),
    output:
        csv=f"{RES}/summary.csv",
        md=f"{RES}/summary.md",
    params:
        python=PYTHON,
        profile=PROFILE,
    conda:
        "../envs/slugflow.yaml"
    log:
        f"logs/{PROFILE}/summary.log",
    benchmark:
        f"benchmarks/{PROFILE}/summary.tsv"
    shell:
        "{params.python} -m analysis.cli summary --profile {params.profile} --csv {output.csv} --md {output.md}"
        " {input} > {log} 2>&1"


rule claims:
    input:
        metrics=all_metrics(),
        bands=lambda wildcards: conv_bands_input(),     # convergence.smk: verdicts under the bands
    output:
        csv=f"{RES}/claims.csv",
        md=f"{RES}/claims.md",
    params:
        python=PYTHON,
        profile=PROFILE,
        bands=lambda wildcards: conv_bands_args(),
    conda:
        "../envs/slugflow.yaml"
    log:
        f"logs/{PROFILE}/claims.log",
    benchmark:
        f"benchmarks/{PROFILE}/claims.tsv"
    shell:
        "{params.python} -m analysis.cli claims --profile {params.profile} --csv {output.csv} --md {output.md}"
        " {params.bands} {input.metrics} > {log} 2>&1"


rule walls:
    input:
        plane=lambda wildcards: run_files(wildcards.sim, WALLS["plane"]),
        duct=lambda wildcards: run_files(wildcards.sim, WALLS["duct"]),
    output:
        png=f"{RES}/{{sim}}/walls/walls.png",
        csv=f"{RES}/{{sim}}/walls/walls.csv",
        md=f"{RES}/{{sim}}/walls/walls.md",
    params:
        python=PYTHON,
        plane=lambda wildcards: f"{RES}/{wildcards.sim}/{WALLS['plane']}",
        duct=lambda wildcards: f"{RES}/{wildcards.sim}/{WALLS['duct']}",
    conda:
        "../envs/slugflow.yaml"
    log:
        f"logs/{PROFILE}/{{sim}}/walls.log",
    benchmark:
        f"benchmarks/{PROFILE}/{{sim}}/walls.tsv"
    shell:
        "{params.python} -m analysis.cli walls {params.plane} {params.duct} --png {output.png}"
        " --csv {output.csv} --md {output.md} > {log} 2>&1"


rule index:
    input:
        figures=all_figures() + ENS_FIGURES + all_compare_figures() + ([f"{RES}/compare/bands.png"] if COMPARE else []),
        summary=f"{RES}/summary.csv",
        claims=f"{RES}/claims.csv",
        walls=walls_tables(),
        regime=lambda wildcards: regime_figure_files(),
    output:
        html=f"{RES}/index.html",
        md=f"{RES}/index.md",
    params:
        python=PYTHON,
        walls=lambda wildcards, input: f"--walls {input.walls[0]}" if input.walls else "",
        title=f"slugflow results, profile {PROFILE}",
    conda:
        "../envs/slugflow.yaml"
    log:
        f"logs/{PROFILE}/index.log",
    benchmark:
        f"benchmarks/{PROFILE}/index.tsv"
    shell:
        "{params.python} -m analysis.cli index --out {output.html} --summary {input.summary}"
        " --claims {input.claims} {params.walls} --title '{params.title}' {input.figures} {input.regime}"
        " > {log} 2>&1"


rule publish:
    # not part of the default target: `snakemake --cores 2 publish` after a complete run
    input:
        index=f"{RES}/index.html",
        summary=f"{RES}/summary.csv",
        claims=f"{RES}/claims.csv",
        report=f"{RES}/report.md",
    output:
        # the README, not directory(PUBLISH): Snakemake deletes a job's outputs before it starts, and
        # publish keeps the committed convergence outputs of PUBLISH when this run has none
        f"{PUBLISH}/README.md",
    params:
        python=PYTHON,
        results=lambda wildcards, input: str(Path(input.index).parent),
        dest=lambda wildcards, output: str(Path(output[0]).parent),
        profile=PROFILE,
    conda:
        "../envs/slugflow.yaml"
    log:
        f"logs/{PROFILE}/publish.log",
    benchmark:
        f"benchmarks/{PROFILE}/publish.tsv"
    shell:
        "{params.python} -m analysis.cli publish {params.results} {params.dest} --profile {params.profile} > {log} 2>&1"
