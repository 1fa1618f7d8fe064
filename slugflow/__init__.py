"""slugflow: what both simulators share: the case files (case.py: schema, validation, derived
quantities) and the run files (runio.py: slug.csv, particles.parquet, run.json)."""
