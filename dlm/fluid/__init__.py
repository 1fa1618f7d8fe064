"""The fluid sub-steps of the Marchuk-Yanenko cycle (thesis §4.6) on the MAC grid.

    grid.py       the staggered grid and its array layout
    operators.py  advection + body force (step 1, explicit AB2), divergence and gradient (step 3)
    fastsolve.py  fast direct Helmholtz (step 2, implicit viscous) and Poisson (step 3) solves
"""
