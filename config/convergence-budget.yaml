# The convergence study that fits one working session on 2 cores (make convergence-budget), laid over
# config/config.yaml with `--configfile`: cfddem keeps all its levels (cells 0.3 / 0.2 / 0.14 / 0.1 cm,
# CFD step / 2, coupling interval x 2: about 13 min elapsed on top of make figures); dlm keeps the two
# levels per axis that make figures already runs (dlm-res2 / dlm, dlm / dlm-dt2), with assumed formal
# orders (rows say "two levels: assumed order"), and adds the third time step (dt / 4) for A and E only
# (about 15 min on a quiet machine), which gives their observed order in dt. The full study: make
# convergence (about 2 h). docs/convergence.md says which of the two made the committed docs/results/bands.csv.
profiles:
  full:
    convergence:
      dlm:
        space:
          cases: [A-duct, E, F, G]
          levels:
            - {name: dlm-res2}
            - {name: dlm}
        time:
          levels:
            - {name: dlm}
            - {name: dlm-dt2}
            - {name: dlm-dt4, set: {dlm.dt_max_s: 2.5e-4, dlm.cfl: 0.1}, cases: [A, E]}
