#!/usr/bin/env bash
# One sitting of a rerun at a fixed revision (docs/results-next/README.md): the worktree of REV
# (WORKTREE, default /work/rerun; made if missing), the runs carried so far restored into it,
# Snakemake on the given targets until DEADLINE, then SIGINT (running dlm runs checkpoint and stop),
# and the completed dlm runs of at least 240 s saved under docs/results-next/REV for the next sitting.
#   scripts/sitting.sh REV DEADLINE [snakemake arguments and targets ...]
#   scripts/sitting.sh e7ec9cf 21:50 results/dlm-h12/C/slug.csv results/dlm-h12/D/slug.csv
#   scripts/sitting.sh e7ec9cf '+150 min' --config threads_per_run=2 -- results/dlm-h16/B/slug.csv
#   scripts/sitting.sh e7ec9cf 21:50 --rerun-incomplete --config resume_runs=True -- TARGETS
#       (within one sitting: runs stopped earlier continue from their checkpoints)
# DEADLINE is anything `date -d` reads (a bare HH:MM already past is tomorrow's). Run it from the
# main checkout (its .venv), after `make setup`.
set -euo pipefail
cd "$(dirname "$0")/.."
rev=${1:?revision}; deadline=${2:?deadline, e.g. 21:50 or "+150 min"}; shift 2
tree=${WORKTREE:-/work/rerun}
main=$PWD
now=$(date +%s)
end=$(date -d "$deadline" +%s 2>/dev/null) || { echo "[sitting] cannot read the deadline '$deadline'" >&2; exit 2; }
if [[ $deadline =~ ^[0-9]{1,2}:[0-9]{2}$ ]] && (( end <= now )); then
  end=$(date -d "tomorrow $deadline" +%s)          # a bare clock time means the next one (past midnight)
fi
seconds=$(( end - now ))
(( seconds > 0 )) || { echo "[sitting] the deadline $deadline has passed" >&2; exit 2; }
commit=$(git rev-parse -q --verify "$rev^{commit}") || { echo "[sitting] no revision $rev" >&2; exit 2; }
store=$(git rev-parse --short=7 "$commit")        # the carried runs' folder, however REV is spelt
[[ -d $tree ]] || git worktree add -q --detach "$tree" "$commit" 2>/dev/null
if [[ $(git -C "$tree" rev-parse HEAD) != "$commit" ]]; then
  echo "[sitting] $tree is not at $rev" >&2; exit 2
fi
if [[ -d docs/results-next/$store ]]; then scripts/carry_runs.sh restore "$tree/results" "$store"; fi
echo "[sitting] Snakemake in $tree until $(date -u -d "@$end" +%H:%M) UTC ($seconds s): $*"
rc=0
(cd "$tree" && PYTHONPATH=$tree timeout --signal=INT --kill-after=300 "$seconds" \
  "$main/.venv/bin/snakemake" --cores 2 --keep-going "$@") || rc=$?
scripts/carry_runs.sh save "$tree/results" "$store" 240
echo "[sitting] Snakemake exited $rc (124: stopped at the deadline); commit docs/results-next/$store"
exit "$rc"
