# Snakemake profile for a SLURM cluster through snakemake-executor-plugin-slurm (docs/cluster.md):
#   snakemake --profile workflow/profiles/slurm                       every case, full profile
#   snakemake --profile workflow/profiles/slurm regime_map            the regime sweep (32 points x 2)
#   snakemake --profile workflow/profiles/slurm --config profile=smoke
# Add your site's account and partition, e.g. on the command line
#   --default-resources slurm_account=myproj slurm_partition=compute
# or in a copy of this file; without an account the plugin guesses one (or pass --slurm-no-account).
# Clusters without SLURM accounting (no slurmdbd): add --slurm-status-command squeue.
executor: slurm
jobs: 64
latency-wait: 60
retries: 1
rerun-incomplete: true
printshellcmds: true
# per rule: threads (cpus-per-task), memory (MB) and wall-clock limit (minutes).  Sized from the
# measured runs (docs/results/*/run.json, docs/scaling.md): peak RSS of dlm at h = R/4 (72 x 32 x 144
# cells) about 0.5 GB and at most 1000 s wall for 1 s simulated; cfddem below 0.2 GB and 30 s.
default-resources:
  mem_mb: 1000
  runtime: 15
set-threads:
  dlm_run: 2
  regime_dlm_run: 2
  cfddem_run: 1
  regime_cfddem_run: 1
  cfddem_build: 2
set-resources:
  dlm_run:
    mem_mb: 3000
    runtime: 120
  regime_dlm_run:
    mem_mb: 3000
    runtime: 60
  cfddem_run:
    mem_mb: 1500
    runtime: 30
  regime_cfddem_run:
    mem_mb: 1500
    runtime: 30
  cfddem_build:
    mem_mb: 4000
    runtime: 30
  report:
    mem_mb: 2000
    runtime: 15
