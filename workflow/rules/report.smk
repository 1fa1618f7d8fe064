# cross-validation per case (dlm against cfddem, with Richardson bands where a second resolution
# was run) and the single report of a profile.  Uses the helpers of common.smk.


# {cmp}: compare (dlm with the thesis's repulsion) or compare-hertz (dlm with the matched contact law)
rule compare:
    input:
        lambda wildcards: compare_inputs(wildcards.cmp, wildcards.case),
        lambda wildcards: conv_compare_inputs(wildcards.cmp, wildcards.case),   # trajectory bands
    output:
        [f"{RES}/{{cmp}}/{{case}}/{f}" for f in COMPARE_FILES],
    params:
        python=PYTHON,
        args=lambda wildcards: compare_args(wildcards.cmp, wildcards.case) + " "
        + conv_compare_args(wildcards.cmp, wildcards.case),
    wildcard_constraints:
        cmp="compare|compare-hertz",
    conda:
        "../envs/slugflow.yaml"
    log:
        f"logs/{PROFILE}/{{cmp}}/{{case}}.log",
    benchmark:
        f"benchmarks/{PROFILE}/{{cmp}}/{{case}}.tsv"
    shell:
        "{params.python} -m analysis.cli compare {params.args} > {log} 2>&1"


rule bands:
    # steady slug speeds of every case with the Richardson bands (analysis/bands.py)
    input:
        all_compare_csv(),
    output:
        f"{RES}/compare/bands.png",
    params:
        python=PYTHON,
    conda:
        "../envs/slugflow.yaml"
    log:
        f"logs/{PROFILE}/bands.log",
    benchmark:
        f"benchmarks/{PROFILE}/bands.tsv"
    shell:
        "{params.python} -m analysis.cli bands --out {output} {input} > {log} 2>&1"


rule report:
    input:
        figures=all_figures(),
        compare_figures=all_compare_figures(),
        bands_figure=[f"{RES}/compare/bands.png"] if COMPARE else [],
        compare=all_compare_csv(),
        claims=f"{RES}/claims.csv",
        summary=f"{RES}/summary.csv",
        walls=walls_tables(),
        runs=[f for s in SIMULATORS for c in CASES for f in run_files(s, c)],
        ensemble=ENS_OUTPUTS,
        readme="README.md",
        regime=lambda wildcards: regime_report_outputs(),
        bands=lambda wildcards: conv_bands_input(),
    output:
        md=f"{RES}/report.md",
        html=f"{RES}/report.html",
    params:
        python=PYTHON,
        profile=PROFILE,
        results=lambda wildcards, output: str(Path(output.md).parent),
        bands=lambda wildcards: conv_bands_args(),
    conda:
        "../envs/slugflow.yaml"
    log:
        f"logs/{PROFILE}/report.log",
    benchmark:
        f"benchmarks/{PROFILE}/report.tsv"
    shell:
        "{params.python} -m analysis.cli report --out {output.md} --results {params.results}"
        " --profile {params.profile} --readme {input.readme} --claims {input.claims} {params.bands}"
        " --compare {input.compare} -- {input.figures} {input.compare_figures} > {log} 2>&1"
