# Pipeline configuration, validated against config/schema.yaml by the Snakefile.
# Select a profile on the command line:  snakemake --cores 2 --config profile=smoke
profile: full

# case files cases/<name>.yaml
cases: [A, B, C, D, E, F, G, A-duct]

# simulators to run; add cfddem (rules in workflow/rules/cfddem.smk) to run the CFD-DEM reference:
#   snakemake --cores 2 --config 'simulators=[dlm,cfddem]'
simulators: [dlm, cfddem]

# threads given to one simulator run (capped by --cores)
threads_per_run: 2

# command that implements `dlm run CASE --out DIR [--set k=v ...]`; empty = the `dlm` script next to
# the Python running Snakemake if there is one, else `<python> -m dlm.cli`
dlm_command: ""

# continue a killed run from its DIR/checkpoint.npz (`dlm run --resume`) instead of restarting it;
# only safe when the case file and profile are unchanged since that checkpoint was written
resume_runs: false          # on the command line: --config resume_runs=True

# the plane-channel case and its duct twin compared for the effect of side walls
walls_comparison: {plane: A, duct: A-duct}

# resolution profiles: 'set' entries become `--set key=value` overrides of every case
profiles:
  full:
    description: production runs, h = R/4 = 0.025 cm, each case's own end time
    results: results
    rescale_events: false
    set:
      dlm.h_cm: 0.025
  smoke:
    description: pipeline check, h = R/2 = 0.05 cm, 0.03 s; event times scaled into the short run
    results: results/smoke
    rescale_events: true
    set:
      dlm.h_cm: 0.05
      # keep the thesis's repulsion range 1.5 h(full) = 0.0375 cm in cm at the coarser grid
      dlm.collision.range_h: 0.75
      run.end_time_s: 0.03
      run.output_interval_s: 0.005
      run.field_output_interval_s: 0.01
