# The convergence study that fits one working session on 2 cores (make convergence-budget), laid over
# config/config.yaml with `--configfile`. cfddem keeps all its levels (cells 0.3 / 0.2 / 0.14 / 0.1 cm, CFD
# step / 2, coupling interval x 2, and the Beetstra drag as model form). dlm keeps the levels make figures
# runs (dlm-res2 / dlm in space, dlm / dlm-dt2 in time) and adds the third time step (dt / 4) for every
# case but B, C, D (dt / 2 only), and d/h = 16 for A-duct, E and G. A and F at d/h = 16 and B, C, D at dt / 4 are left to
# make convergence (the longest runs, docs/convergence.md). Cases with two levels of an axis get the
# assumed formal order (rows say "two levels: assumed order"). docs/convergence.md says which of the two
# targets made the committed docs/results/bands.csv and how long each level took.
profiles:
  full:
    convergence:
      dlm:
        space:
          cases: [A-duct, E, F, G]
          levels:
            - {name: dlm-res2}
            - {name: dlm}
            - {name: dlm-h16, set: {dlm.h_cm: 0.0125, dlm.collision.range_h: 3.0}, cases: [A-duct, E, G]}
        time:
          levels:
            - {name: dlm}
            - {name: dlm-dt2}
            - {name: dlm-dt4, set: {dlm.dt_max_s: 2.5e-4, dlm.cfl: 0.1}, cases: [A, A-duct, E, F, G]}
