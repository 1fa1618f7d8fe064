# Two commands do everything (README.md):  make figures   and   make test
.PHONY: setup setup-python figures smoke smoke-dlm test test-fast bench lint convergence convergence-budget convergence-cost
SNAKE := .venv/bin/snakemake

setup:                 ## Python env + CFD-DEM build (Debian packages, OpenFOAM app)
	bash scripts/setup.sh

setup-python:
	bash scripts/setup.sh --python-only

figures: setup         ## full profile: every case, every figure, summary + claims tables
	$(SNAKE) --cores 2

convergence: setup    ## convergence levels of the full profile (about 30 h of simulator time, 15-30 h on 2 cores: make convergence-cost scales the committed runs of docs/results), then the report with their bands
	$(SNAKE) --cores 2 convergence
	$(SNAKE) --cores 2

convergence-budget: setup  ## every convergence level but dlm's dt/4 of B, C, D (config/convergence-budget.yaml; docs/convergence.md gives its time), then the report with their bands
	$(SNAKE) --cores 2 --configfile config/convergence-budget.yaml -- convergence
	$(SNAKE) --cores 2 --configfile config/convergence-budget.yaml

convergence-cost: setup-python   ## estimated wall time of each convergence level, from the committed runs' run.json, and the default target's committed walls
	.venv/bin/python -m analysis.cost --runs docs/results

smoke: setup           ## the small smoke profile of the whole workflow (results/smoke)
	$(SNAKE) --cores 2 --config profile=smoke

smoke-dlm: setup-python  ## the smoke profile with dlm only: no root, no Debian packages (results/smoke)
	$(SNAKE) --cores 2 --config profile=smoke 'simulators=[dlm]'

test: setup            ## the whole test suite (incl. slow verification and the smoke workflow)
	.venv/bin/python -m pytest -ra

test-fast: setup-python
	.venv/bin/python -m pytest -ra -m "not slow and not cfddem and not workflow"

bench: setup-python    ## DLM/FD step vs bare fast solves on case A's production grid
	.venv/bin/python bench/dlm_bench.py

lint:
	$(SNAKE) --lint
