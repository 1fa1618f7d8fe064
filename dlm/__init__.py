"""dlm: a compact DLM/FD (distributed Lagrange multiplier / fictitious domain) solver for rigid
spheres in a pressure-driven duct, after the thesis's chapter 4 (Glowinski et al. 1998 scheme with
Marchuk-Yanenko splitting), on a uniform MAC grid with fast direct solves.  The modules and the
reasons behind the scheme: docs/design.md."""
__version__ = "0.1.0"
