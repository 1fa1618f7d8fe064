#!/usr/bin/env bash
# Carry completed dlm runs of a rerun at a fixed revision from one machine (or session) to the next,
# so that a rerun longer than one sitting still comes from one clean revision (docs/results-next).
#   scripts/carry_runs.sh save RESULTS REV [MIN_WALL_S]
#       copy each completed dlm run under RESULTS that took at least MIN_WALL_S (default 0) into
#       docs/results-next/REV/ (run.json, slug.csv, particles.parquet; ~1 MB a run)
#   scripts/carry_runs.sh restore RESULTS REV
#       copy them back into RESULTS and make them newer than their inputs, so that Snakemake counts
#       them as done
# Only runs whose run.json says "completed" at revision REV are saved; cfddem runs are cheap and rerun.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:?save or restore}; results=${2:?results folder}; rev=${3:?revision}; min_wall=${4:-0}
store=docs/results-next/$rev/results
files=(run.json slug.csv particles.parquet)
case $mode in
  save)
    n=0
    while IFS= read -r info; do
      dir=$(dirname "$info"); rel=${dir#"$results"/}
      [[ $rel == dlm* || $rel == regime/dlm* ]] || continue
      python3 - "$info" "$rev" "$min_wall" <<'EOF' || continue
import json, sys
d = json.load(open(sys.argv[1]))
sys.exit(0 if d.get("status") == "completed" and d.get("git_revision", "").startswith(sys.argv[2])
         and d.get("wall_time_s", 0) >= float(sys.argv[3]) else 1)
EOF
      mkdir -p "$store/$rel"
      for f in "${files[@]}"; do cp "$dir/$f" "$store/$rel/$f"; done
      n=$((n + 1))
    done < <(find "$results" -name run.json | sort)
    echo "[carry] saved $n completed dlm runs of $rev (at least ${min_wall} s each) under $store"
    ;;
  restore)
    [[ -d $store ]] || { echo "[carry] nothing stored under $store" >&2; exit 1; }
    cp -r "$store/." "$results/"        # without -p: the copies get today's time, newer than their inputs
    echo "[carry] restored $(find "$store" -name run.json | wc -l) runs of $rev into $results"
    ;;
  *) echo "[carry] unknown mode '$mode' (save or restore)" >&2; exit 2 ;;
esac
