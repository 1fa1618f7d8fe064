"""Analysis of slug runs (thesis ch. 5-6): loading run directories of either simulator, slug metrics,
thesis-style figures, the thesis-claims table, summary tables and the figure index.

Modules: ``runs`` (load a run directory), ``metrics`` (slug velocity, spin-up time, centre-of-mass
rise, per-layer velocities), ``claims`` (chapter 6 conclusions as computed checks), ``figures``,
``tables`` (summary, claims, side-wall comparison), ``index`` (figure index page), ``profiles``
(resolution profiles -> ``--set`` overrides), ``publish`` (small outputs -> docs/results), ``synthetic`` (run directories with known answers,
for tests), ``cli`` (the commands the Snakemake rules call).
"""
