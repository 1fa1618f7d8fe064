"""Analysis of slug runs (thesis ch. 5-6): loading run directories of either simulator, slug metrics,
thesis-style figures, the thesis-claims table, summary tables and the figure index.

Modules: ``runs`` (load a run directory), ``metrics`` (slug velocity, spin-up time, centre-of-mass
rise, per-layer velocities), ``claims`` (chapter 6 conclusions as computed checks), ``figures``,
``tables`` (summary, claims, side-wall comparison), ``convergence`` (Celik et al. 2008 GCI: observed
order, classification, bands), ``levels`` (the convergence study of a profile: convergence.csv, bands.csv,
trajectory bands), ``verdicts`` (claim verdicts under bands), ``cost`` (time estimate of the levels), ``index`` (figure index page), ``profiles``
(resolution profiles -> ``--set`` overrides), ``publish`` (small outputs -> docs/results), ``synthetic`` (run directories with known answers,
for tests), ``cli`` (the commands the Snakemake rules call).
"""
