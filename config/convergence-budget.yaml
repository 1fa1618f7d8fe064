# The convergence study that fits one working session on 2 cores (make convergence-budget), laid over
# config/config.yaml with `--configfile`: every level of make convergence but dlm's dt / 8 for B, C, D
# (which keep dt / 1, 4: their own step / 1, 2), d/h 16 for B, C, D and d/h 12. cfddem: cells 0.3 / 0.2 /
# 0.14 / 0.1 cm, CFD step / 2, coupling interval x 2 and the Beetstra drag as model form. dlm: d/h = 4 /
# 8 (E, G 10) / 16 (A, F: 8 / 16, they run away at 4) and each case's own step / 1, 2, 4.
# Cases with two levels of an axis get the assumed formal order (rows say "two levels: assumed order").
# docs/convergence.md says how long each level took and which target made docs/results/bands.csv.
profiles:
  full:
    convergence:
      dlm:
        space:
          cases: [A, A-duct, E, F, G]
          levels:
            - {name: dlm-res2, cases: [A-duct, E, G]}
            - {name: dlm}
            - {name: dlm-h16, set: {dlm.h_cm: 0.0125, dlm.collision.range_h: 3.0}, case_set: {A: {dlm.cfl: 0.4}}}
        time:
          levels:
            - {name: dlm}
            - {name: dlm-dt2, set: {dlm.dt_max_s: 5.0e-4, dlm.cfl: 0.2}, cases: [A-duct, E, G]}
            - {name: dlm-dt4, set: {dlm.dt_max_s: 2.5e-4, dlm.cfl: 0.1}}
            - {name: dlm-dt8, set: {dlm.dt_max_s: 1.25e-4, dlm.cfl: 0.05}, cases: [A, F]}
