#!/usr/bin/env bash
# Idempotent set-up of a fresh machine: the Python environment (.venv, pinned packages, this
# package in editable mode) and, unless --python-only, the CFD-DEM reference (Debian packages
# openfoam, liggghts, libliggghts-dev, libopenmpi-dev + our OpenFOAM application, cfddem/build.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
stamp=.venv/.slugflow-setup
if [[ ! -f $stamp || requirements.txt -nt $stamp || pyproject.toml -nt $stamp || requirements-slurm.txt -nt $stamp ]]; then
  echo "[setup] Python environment in .venv"
  [[ -x .venv/bin/python ]] || "$PY" -m venv .venv
  .venv/bin/python -m pip install -q --upgrade pip
  .venv/bin/python -m pip install -q -r requirements.txt
  .venv/bin/python -m pip install -q --no-deps -r requirements-slurm.txt   # why --no-deps: in the file
  .venv/bin/python -m pip install -q --no-deps -e .
  touch "$stamp"
else
  echo "[setup] Python environment up to date"
fi
if [[ "${1:-}" != "--python-only" ]]; then
  bash cfddem/build.sh
  # Debian's slurm-wlm and munge for the local cluster of tests/workflow/test_slurm.py (root; skipped there if absent)
  bash scripts/slurm_local.sh install || echo "[setup] SLURM not installed: tests/workflow/test_slurm.py will be skipped"
fi
