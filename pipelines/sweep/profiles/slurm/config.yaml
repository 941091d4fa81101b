# Snakemake profile: the sweep on a SLURM cluster (snakemake-executor-plugin-slurm).
#   pipelines/sweep.sh params.csv /scratch/sweep --executor slurm \
#       --default-resources slurm_account=MYACCOUNT slurm_partition=short
# Every step of every variant is one SLURM job; what a job asks for (cpus, memory,
# time) is declared per rule in the Snakefile (threads, mem_mb, runtime).
executor: slurm
# jobs queued or running at once
jobs: 200
keep-going: true
rerun-incomplete: true
# results written on a compute node may take a while to show on the login node's
# view of a network file system
latency-wait: 60
# job state from squeue (MinJobAge keeps finished jobs there, 300 s by default);
# the plugin switches to sacct by itself where MinJobAge is too short for it
slurm-status-command: squeue
# keep the scheduler's log of every job, failed or not, under .snakemake/slurm_logs
slurm-keep-successful-logs: true
