# Convergence levels and bands (analysis/convergence.py, analysis/levels.py; docs/convergence.md).
# The profile key `convergence` lists, per simulator and axis (space | time | coupling), the run
# directories of its levels.  A level with `set` is run by rule level_run into <results>/<name>/<case>/
# (name = <simulator>-<suffix>; its `set` is applied after the profile's own); a level without names a
# run directory another rule makes (the production run <simulator>, <simulator>-res2, dlm-hertz).
#   level_run            one rule for every level of both simulators (the run directory {lvdir} as wildcard)
#   convergence_tables   <results>/convergence.csv, <results>/bands.csv and the trajectory bands
#                        <results>/convergence/<simulator>/<case>.csv of every simulator
#   convergence          target: `snakemake --cores 2 convergence` (make convergence)
# With convergence.default_target (smoke) the levels belong to the default target and the claims,
# comparisons and report use their bands.  Without (full: the levels take hours), the claims and the
# report use <results>/bands.csv if `make convergence` made it, else the committed docs/results/bands.csv,
# and say which.
# Helpers: convergence_levels.smk.


if LEVEL_SETS:

    rule level_run:
        input:
            case="cases/{case}.yaml",
            build=lambda wildcards: [CFDDEM_STAMP] if level_sim(wildcards.lvdir) == "cfddem" else [],
        output:
            slug=f"{RES}/{{lvdir}}/{{case}}/slug.csv",
            particles=f"{RES}/{{lvdir}}/{{case}}/particles.parquet",
            info=f"{RES}/{{lvdir}}/{{case}}/run.json",
        params:
            command=lambda wildcards: level_command(wildcards.lvdir, wildcards.case),
            threads_flag=lambda wildcards: level_threads_flag(wildcards.lvdir),
        wildcard_constraints:
            lvdir="|".join(re.escape(x) for x in sorted(LEVEL_SETS)),
            case="|".join(re.escape(c) for c in CASES),
        priority: lambda wildcards: run_priority(f"{wildcards.lvdir}/{wildcards.case}")
        threads: lambda wildcards: THREADS if level_sim(wildcards.lvdir) == "dlm" else 1
        conda:
            "../envs/slugflow.yaml"
        log:
            f"logs/{PROFILE}/{{lvdir}}/{{case}}.log",
        benchmark:
            f"benchmarks/{PROFILE}/{{lvdir}}/{{case}}.tsv"
        shell:
            "{params.command} {params.threads_flag}{threads} > {log} 2>&1"


if CONV_SIMS:

    rule convergence_tables:
        input:
            runs=conv_run_files(),
            metrics=[f"{RES}/{s}/{c}/metrics.json" for s in CONV_SIMS for c in CASES],
        output:
            convergence=f"{RES}/convergence.csv",
            bands=f"{RES}/bands.csv",
            trajectories=conv_trajectory_files(),
        params:
            python=PYTHON,
            spec=shlex.quote(json.dumps(conv_specs())),
            results=lambda wildcards, output: str(Path(output.bands).parent),
            trajdir=lambda wildcards, output: str(Path(output.bands).parent / "convergence"),
        conda:
            "../envs/slugflow.yaml"
        log:
            f"logs/{PROFILE}/convergence.log",
        benchmark:
            f"benchmarks/{PROFILE}/convergence.tsv"
        shell:
            "{params.python} -m analysis.cli convergence --results {params.results} --spec {params.spec}"
            " --convergence-csv {output.convergence} --bands-csv {output.bands}"
            " --trajectories {params.trajdir} > {log} 2>&1"

    rule convergence:
        # target (not in the default one unless convergence.default_target): make convergence
        input:
            f"{RES}/convergence.csv",
            f"{RES}/bands.csv",
