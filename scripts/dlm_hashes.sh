#!/usr/bin/env bash
# Bit-identity check for restructuring work on dlm/: short runs of cases A and B with each contact
# model (thesis repulsion and Hertz), then one SHA-256 line per output file.
#   scripts/dlm_hashes.sh [OUT_DIR]        (default /tmp/dlm-hashes; single-threaded, deterministic)
# Particles are made heavier (2.5 g/cm^3) so that they reach the wall and each other within the run
# and the contact forces act; the last column names the smallest gap reached (negative: overlap).
# run.json is compared by its step count, dt statistics and contact statistics (it also holds wall times).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-/tmp/dlm-hashes}
py=${PYTHON:-.venv/bin/python}
export PYTHONPATH=$PWD NUMBA_NUM_THREADS=1 OMP_NUM_THREADS=1
common=(--set dlm.h_cm=0.05 --set run.end_time_s=0.06 --set run.output_interval_s=0.002
        --set particles.density_g_cm3=2.5 --threads 1 --quiet)
run() {   # name case extra-sets...
  local name=$1 case=$2; shift 2
  rm -rf "$out/$name"
  "$py" -m dlm.cli run "cases/$case.yaml" --out "$out/$name" "${common[@]}" "$@" >/dev/null 2>"$out/$name.log" \
    || { echo "$name: run failed (see $out/$name.log)"; exit 1; }
}
mkdir -p "$out"
run A-thesis A --set dlm.collision.range_h=0.75
run B-thesis-eq31 B --set dlm.collision.range_h=1.0 --set dlm.collision.position_update=thesis
run A-hertz A --set dlm.collision.model=hertz --set run.end_time_s=0.08
run B-hertz B --set dlm.collision.model=hertz
"$py" - "$out" <<'PY'
import hashlib, json, sys
from pathlib import Path
import numpy as np, pandas as pd
out = Path(sys.argv[1])
for d in sorted(p for p in out.iterdir() if p.is_dir()):
    csv = hashlib.sha256((d / "slug.csv").read_bytes()).hexdigest()[:16]
    df = pd.read_parquet(d / "particles.parquet")
    h = hashlib.sha256(",".join(df.columns).encode())
    for c in df.columns:
        h.update(np.ascontiguousarray(df[c].to_numpy()).tobytes())
    gap = pd.read_csv(d / "slug.csv").filter(like="gap").min().min()
    info = json.loads((d / "run.json").read_text())
    stats = json.dumps([info["steps"], info["dt_s"], info["contacts"]], sort_keys=True)
    print(f"{d.name:15s} slug.csv {csv}  particles.parquet(data) {h.hexdigest()[:16]}  "
          f"run.json(steps, dt, contacts) {hashlib.sha256(stats.encode()).hexdigest()[:8]}  "
          f"rows {len(df)}  min gap {gap:.3g} cm")
PY
