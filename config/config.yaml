# Pipeline configuration, validated against config/schema.yaml by the Snakefile.
# Select a profile on the command line:  snakemake --cores 2 --config profile=smoke
profile: full

# case files cases/<name>.yaml
cases: [A, B, C, D, E, F, G, A-duct]

# simulators to run; add cfddem (rules in workflow/rules/cfddem.smk) to run the CFD-DEM reference:
#   snakemake --cores 2 --config 'simulators=[dlm,cfddem]'
simulators: [dlm, cfddem]

# threads given to one simulator run (capped by --cores).  1: two runs at once on 2 cores give 1.48x the
# throughput of one run on 2 threads with dlm's default scheme (docs/benchmarks.md, 2026-12-20)
threads_per_run: 1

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
    description: production runs at each case file's grid and step (h = R/4 = 0.025 cm; E, G R/5) and end time
    results: results
    rescale_events: false
    # none: the case files set dlm's grid (E, G h = 0.02 cm, the others the default 0.025) and CFL
    # number (A, B, C, D, F 0.2, the others the default 0.4): docs/scheme.md, section 12
    set: {}
    # second resolution of each simulator, for Richardson-type bands on the steady slug speed
    # (runs into <results>/<sim>-res2/<case>/; `set` is applied after the profile's own `set`).
    # order: the *assumed* order of the error in the grid spacing (two levels cannot observe it):
    #   dlm 2 (second-order central differences in space, thesis ch. 4); cfddem 1 (unresolved
    #   coupling: void fraction and drag are averaged over a cell, no formal order -- 1 is cautious).
    # cfddem cells must stay at least one particle volume (0.2 cm) and split the 1.8 x 0.8 x 3.6 cm
    # box into near-cubic cells: 0.3 cm gives 6 x 3 x 12 cells (0.3 x 0.267 x 0.3 cm).
    second_resolution:
      # A, B, C, D are left out: at h = 0.05 cm their spheres overlap by more than R/2 under the thesis's
      # soft repulsion (dlm stops them as runaways; measured with the former grid scheme B, C, D at
      # t = 0.32-0.56 s, A at t = 0.869 s; with the surface markers A at t = 0.28 s, and F at t = 0.695 s at CFL 0.4),
      # so no second level of the same physics exists for them (F: since the markers became the default)
      cases: [A-duct, E, G]
      dlm: {order: 2, set: {dlm.h_cm: 0.05, dlm.collision.range_h: 0.75}}
      # cfddem at every case (B, C, D too: their band serves the matched-contact comparison)
      cfddem: {order: 1, set: {cfddem.cell_size_cm: 0.3}, cases: [A, A-duct, B, C, D, E, F, G]}
    # dlm with the CFD-DEM reference's contact law (Hertz + restitution damping + Coulomb friction from the
    # case's contact: section) in place of the thesis's repulsion; runs into <results>/dlm-hertz/<case>/,
    # compared with cfddem in <results>/compare-hertz/<case>/; second_resolution_cases also run with it at
    # second_resolution.dlm (<results>/dlm-hertz-res2/<case>/) for the band of the matched-contact runs:
    # with the Hertz law B, C, D run at h = 0.05 cm too (no runaway overlaps), so every case gets a band
    matched_contact:
      cases: [A, A-duct, B, C, D, E, F, G]
      set: {dlm.collision.model: hertz}
      second_resolution_cases: [A, A-duct, B, C, D, E, F, G]
    # initial-condition ensembles (docs/ensembles.md): each member is the case with every centre component
    # displaced uniformly in [-jitter_cm, jitter_cm] (particles.arrangement.jitter_cm, seed = first_seed ..
    # first_seed + members - 1), run by each simulator into <results>/<sim>-ens/<case>/s<seed>/; statistics in
    # <results>/ensemble.csv and the report. `set` (after the profile's own) applies to both simulators' members
    # and to their unperturbed twin <sim>-ens/<case>/lattice/ (with no `set` the production run is the twin);
    # case_set adds per-case keys. Level: dlm at h = 0.05 cm (5-10x cheaper than h = 0.025) with the matched Hertz
    # law: with the thesis repulsion at h = 0.05 cm a jittered A runs away (overlap > R/2 at t = 0.40 s, seed 1),
    # as the lattice of B does (see second_resolution). Twins: dlm-hertz-res2 and the production cfddem runs.
    # jitter 0.01 cm = R/10, below the bound of every case run (A, E 0.033 cm, B 0.02 cm with the Hertz law).
    ensembles:
      cases: [A, B, E]
      members: 5
      first_seed: 1
      jitter_cm: 0.01
      set: {dlm.h_cm: 0.05, dlm.collision.range_h: 0.75, dlm.collision.model: hertz}
    # the regime map's resolution (the "regime profile"; workflow/rules/regime.smk), replacing this
    # profile's `set` for the sweep: dlm at h = R/2 = 0.05 cm (36 x 16 x 72 cells) with the matched Hertz
    # contact (at this grid the thesis's repulsion lets the G = 200-400 spheres overlap past R/2: B, C, D
    # above; measured for g98_G400_mu1 in docs/regime.md), cfddem at its case-file mesh (0.2 cm cells),
    # 1 s simulated.  Sized from run.json ms/step and timing runs: 17 min (quiet) to 31 min (loaded) elapsed
    # on 2 cores, both methods, every point (docs/regime.md).  Not in the default target (make figures'
    # time budget): `snakemake --cores 2 regime_map`, after which the report and the index include it.
    # second_resolution: a finer dlm grid and a coarser cfddem mesh at a few points, for Richardson bands there (runs into <results>/regime/<sim>-res2/<point>/).
    regime:
      set:
        dlm.h_cm: 0.05
        dlm.collision.model: hertz
        # CFL 0.4 with the Hertz law (case A with it: -0.57 % from CFL 0.4 to 0.2, docs/scheme.md section 9);
        # cases/A.yaml's 0.2 is for the thesis repulsion
        dlm.cfl: 0.4
        run.end_time_s: 1.0
        run.output_interval_s: 0.01
        run.field_output_interval_s: 1.0
        run.snapshot_times_s: [0.0, 0.5, 1.0]
      second_resolution:
        points: [g981_G100_mu1, g162_G100_mu5]
        dlm: {order: 2, set: {dlm.h_cm: 0.025}}
        cfddem: {order: 1, set: {cfddem.cell_size_cm: 0.3}}
    # convergence levels (docs/convergence.md): per simulator and axis the run directories of its levels;
    # a level with `set` runs into <results>/<name>/<case>/ (rule level_run), one without is a run made by
    # another rule (production <sim>, <sim>-res2). formal_order: the order assumed with two levels
    # and the cap on an observed one. Not in the default target (make figures' time budget): `make
    # convergence` (time in docs/convergence.md); until then the claims, the dlm-cfddem comparisons and the
    # report use the committed docs/results/bands.csv where its production values are the runs' (within 0.1 %).
    convergence:
      default_target: false
      dlm:
        # d/h = 4, 8 (E, G 10), 12, 16; the repulsion range stays 0.0375 cm (range_h = 0.0375 cm / h); A, B,
        # C, D and F cannot run at d/h = 4 under the thesis's repulsion (second_resolution above), so they
        # have d/h = 8, 12, 16. The estimate uses the finest three (docs/convergence.md). A, B, C, D hold
        # their production step on the finer grids (case_set: CFL x h = 0.2 x 0.025 cm, so that the levels
        # differ in h alone; their steps are CFL-limited); F, whose spheres ran away at CFL 0.4 on d/h 8,
        # and the cases at CFL 0.4 keep their CFL number. B, C, D at d/h 16 take 2.4-2.7 h each on 2
        # threads: a sitting of their own (docs/results-next)
        space:
          formal_order: 2
          levels:
            - {name: dlm-res2, cases: [A-duct, E, G]}
            - {name: dlm}
            - {name: dlm-h12, set: {dlm.h_cm: 0.016666666666666666, dlm.collision.range_h: 2.25},
               case_set: {A: {dlm.cfl: 0.3}, B: {dlm.cfl: 0.3}, C: {dlm.cfl: 0.3}, D: {dlm.cfl: 0.3}}}
            - {name: dlm-h16, set: {dlm.h_cm: 0.0125, dlm.collision.range_h: 3.0},
               case_set: {A: {dlm.cfl: 0.4}, B: {dlm.cfl: 0.4}, C: {dlm.cfl: 0.4}, D: {dlm.cfl: 0.4}}}
        # dt_max and CFL / 1, / 2, / 4 (Marchuk-Yanenko operator splitting, thesis section 4.6: order 1).
        # A, B, C, D and F run at CFL 0.2 already (their case files), so the dt / 2 settings would barely
        # change their step: they have dt / 1, / 4 and / 8 (their own step / 1, / 2, / 4)
        time:
          formal_order: 1
          levels:
            - {name: dlm}
            - {name: dlm-dt2, set: {dlm.dt_max_s: 5.0e-4, dlm.cfl: 0.2}, cases: [A-duct, E, G]}
            - {name: dlm-dt4, set: {dlm.dt_max_s: 2.5e-4, dlm.cfl: 0.1}}
            - {name: dlm-dt8, set: {dlm.dt_max_s: 1.25e-4, dlm.cfl: 0.05}, cases: [A, B, C, D, F]}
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
        # model form, apart from the numerical band: Beetstra et al. (2007) drag against the production Di Felice
        # (1994) law, production mesh. G (10 P) with Beetstra is unstable at the production CFD step: the drag,
        # held fixed over a coupling interval, is too stiff for its particles ("Lost atoms"); it runs at
        # half the CFD step (same DEM step), which changes the Di Felice speeds by <= 0.06 % (docs/convergence.md)
        model_form:
          levels:
            - {name: cfddem}
            - {name: cfddem-beetstra, set: {cfddem.drag: beetstra}, cases: [A, A-duct, B, C, D, E, F]}
            - {name: cfddem-beetstra-dt2, set: {cfddem.drag: beetstra, cfddem.dt_s: 1.0e-4, cfddem.coupling_interval: 10},
               cases: [G]}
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
    matched_contact:
      cases: [A]
      set: {dlm.collision.model: hertz}
      second_resolution_cases: [A]
    # 3 members of case A at the profile's own settings (the smoke run of A is their lattice twin)
    ensembles:
      cases: [A]
      members: 3
      jitter_cm: 0.01
    # a two-point regime sweep at the smoke grid (h = R/2, 0.03 s), band at one point; run with the
    # default target so that CI exercises it
    regime:
      default_target: true
      points: [g981_G100_mu1, g162_G400_mu5]
      set:
        dlm.h_cm: 0.05
        dlm.collision.model: hertz
        dlm.cfl: 0.4
        run.end_time_s: 0.03
        run.output_interval_s: 0.005
        run.field_output_interval_s: 0.03
        run.snapshot_times_s: [0.0, 0.03]
      second_resolution:
        points: [g981_G100_mu1]
        dlm: {order: 2, set: {dlm.h_cm: 0.1}}
        cfddem: {order: 1, set: {cfddem.cell_size_cm: 0.3}}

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
            - {name: dlm-dt2, set: {dlm.dt_max_s: 5.0e-4, dlm.cfl: 0.2}}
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
        model_form:
          cases: [A]
          levels:
            - {name: cfddem}
            - {name: cfddem-beetstra, set: {cfddem.drag: beetstra}}

# regime map (workflow/rules/regime.smk, analysis/regime.py): the base case swept over gravity x
# gradient x viscosity, every point run by each simulator of `simulators` with `--set` overrides of
# the base case file (no copy of it).  A point is named g<gravity>_G<gradient>_mu<viscosity>
# (e.g. g371_G200_mu5); its runs go to <results>/regime/<sim>/<point>/ at the resolution of the
# profile's `regime` block; one point alone:
#   snakemake --cores 2 results/regime/dlm/g371_G200_mu5/metrics.json
# the whole map (every point, both simulators, regime.csv and figures): snakemake --cores 2 regime_map
regime:
  base: A
  gravity_cm_s2: [981, 371, 162, 98]      # Earth, Mars, Moon, the thesis's case C
  gradient_dyn_cm3: [50, 100, 200, 400]
  viscosity_P: [1, 5]
