# Snakemake profile: the sweep on the single-node test cluster of
# pipelines/sweep/slurm-local.sh (no accounting database, so no account and no sacct).
#   eval "$(pipelines/sweep/slurm-local.sh start)"
#   pipelines/sweep.sh params.csv sweep --executor slurm --profile pipelines/sweep/profiles/slurm-local
executor: slurm
# jobs queued at once: the node has 2 cores, the rest wait in SLURM's queue
jobs: 20
keep-going: true
rerun-incomplete: true
latency-wait: 5
slurm-status-command: squeue
slurm-no-account: true
slurm-keep-successful-logs: true
# the jobs take seconds: look at the queue after 1 s, not 40
slurm-init-seconds-before-status-checks: 1
