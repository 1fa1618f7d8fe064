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
    # second resolution of each simulator, for Richardson-type bands on the steady slug speed
    # (runs into <results>/<sim>-res2/<case>/; `set` is applied after the profile's own `set`).
    # order: the *assumed* order of the error in the grid spacing (two levels cannot observe it):
    #   dlm 2 (second-order central differences in space, thesis ch. 4); cfddem 1 (unresolved
    #   coupling: void fraction and drag are averaged over a cell, no formal order -- 1 is cautious).
    # cfddem cells must stay at least one particle volume (0.2 cm) and split the 1.8 x 0.8 x 3.6 cm
    # box into near-cubic cells: 0.3 cm gives 6 x 3 x 12 cells (0.3 x 0.267 x 0.3 cm).
    second_resolution:
      # B, C, D (G = 200-400 dyn/cm^3) are left out: at h = 0.05 cm their spheres overlap by more than
      # R/2 under the thesis's soft repulsion (dlm stops them as runaways at t = 0.32-0.56 s), so no
      # second level of the same physics exists for them
      cases: [A, A-duct, E, F, G]
      dlm: {order: 2, set: {dlm.h_cm: 0.05, dlm.collision.range_h: 0.75}}
      # cfddem at every case (B, C, D too: their band serves the matched-contact comparison)
      cfddem: {order: 1, set: {cfddem.cell_size_cm: 0.3}, cases: [A, A-duct, B, C, D, E, F, G]}
    # a second time-step limit of dlm (dt_max and CFL halved) at the profile's grid, for a band in time
    # added to the band in space (runs into <results>/dlm-dt2/<case>/); order: assumed order in dt, 1
    # (Marchuk-Yanenko operator splitting, thesis §4.6)
    second_time_step:
      cases: [A, A-duct, E, F, G]
      order: 1
      set: {dlm.dt_max_s: 5.0e-4, dlm.cfl: 0.2}
    # dlm with the CFD-DEM reference's contact law (Hertz + restitution damping + Coulomb friction from the
    # case's contact: section) in place of the thesis's repulsion; runs into <results>/dlm-hertz/<case>/,
    # compared with cfddem in <results>/compare-hertz/<case>/; second_resolution_cases also run with it at
    # second_resolution.dlm (<results>/dlm-hertz-res2/<case>/) for the band of the matched-contact runs:
    # with the Hertz law B, C, D run at h = 0.05 cm too (no runaway overlaps), so every case gets a band
    matched_contact:
      cases: [A, A-duct, B, C, D, E, F, G]
      set: {dlm.collision.model: hertz}
      second_resolution_cases: [A, A-duct, B, C, D, E, F, G]
    # convergence levels (docs/convergence.md): per simulator and axis the run directories of its levels;
    # a level with `set` runs into <results>/<name>/<case>/ (rule level_run), one without is a run made by
    # another rule (production <sim>, <sim>-res2, dlm-dt2). formal_order: the order assumed with two levels
    # and the cap on an observed one. Not in the default target: `make convergence` (time in
    # docs/convergence.md); until then the claims and report use the committed docs/results/bands.csv.
    convergence:
      default_target: false
      dlm:
        # d/h = 4, 8, 16; the repulsion range stays 0.0375 cm (range_h = 1.5 x 0.025 cm / h); B, C, D
        # cannot run at d/h = 4 under the thesis's repulsion (second_resolution above)
        space:
          formal_order: 2
          cases: [A, A-duct, E, F, G]
          levels:
            - {name: dlm-res2}
            - {name: dlm}
            - {name: dlm-h16, set: {dlm.h_cm: 0.0125, dlm.collision.range_h: 3.0}}
        # dt_max and CFL / 1, / 2, / 4
        time:
          formal_order: 1
          cases: [A, A-duct, E, F, G]
          levels:
            - {name: dlm}
            - {name: dlm-dt2}
            - {name: dlm-dt4, set: {dlm.dt_max_s: 2.5e-4, dlm.cfl: 0.1}}
      cfddem:
        # cells 0.3, 0.2, 0.14, 0.1 cm at the fixed smoothing length cfddem.smoothing_length_cm (0.5 cm);
        # cells below the particle volume need the cfddem sub-particle-cell change (issue 10, item 1)
        space:
          formal_order: 1
          levels:
            - {name: cfddem-res2}
            - {name: cfddem}
            - {name: cfddem-c014, set: {cfddem.cell_size_cm: 0.14}}
            - {name: cfddem-c010, set: {cfddem.cell_size_cm: 0.1}}
        # CFD step / 2 at a fixed DEM step (coupling interval / 2 with it)
        time:
          formal_order: 1
          levels:
            - {name: cfddem}
            - {name: cfddem-dt2, set: {cfddem.dt_s: 1.0e-4, cfddem.coupling_interval: 10}}
        # DEM step / 2 at a fixed CFD step (twice the DEM sub-steps per coupling interval)
        coupling:
          formal_order: 1
          levels:
            - {name: cfddem}
            - {name: cfddem-ci40, set: {cfddem.coupling_interval: 40}}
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
    # tiny second level, one case only, to keep CI fast (range 0.0375 cm kept in cm)
    second_resolution:
      cases: [A]
      dlm: {order: 2, set: {dlm.h_cm: 0.1, dlm.collision.range_h: 0.375}}
      cfddem: {order: 1, set: {cfddem.cell_size_cm: 0.3}}
    second_time_step:
      cases: [A]
      order: 1
      set: {dlm.dt_max_s: 5.0e-4, dlm.cfl: 0.2}
    matched_contact:
      cases: [A]
      set: {dlm.collision.model: hertz}
      second_resolution_cases: [A]
    # a tiny three-level set for case A, run with the default target so that CI exercises it
    convergence:
      default_target: true
      dlm:
        space:
          formal_order: 2
          cases: [A]
          levels:
            - {name: dlm-res2}
            - {name: dlm}
            - {name: dlm-h8, set: {dlm.h_cm: 0.025, dlm.collision.range_h: 1.5}}
        time:
          formal_order: 1
          cases: [A]
          levels:
            - {name: dlm}
            - {name: dlm-dt2}
            - {name: dlm-dt4, set: {dlm.dt_max_s: 2.5e-4, dlm.cfl: 0.1}}
      cfddem:
        space:
          formal_order: 1
          cases: [A]
          levels:
            - {name: cfddem-c04, set: {cfddem.cell_size_cm: 0.4}}
            - {name: cfddem-res2}
            - {name: cfddem}
        time:
          formal_order: 1
          cases: [A]
          levels:
            - {name: cfddem}
            - {name: cfddem-dt2, set: {cfddem.dt_s: 1.0e-4, cfddem.coupling_interval: 10}}
