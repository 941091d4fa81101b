"""SLURM's overhead per variant in a cellwall sweep, against the local executor (a table).

    python tests/bench/bench_slurm.py [--variants N]

Starts the single-node cluster of pipelines/sweep/slurm-local.sh (root, Debian's
slurm-wlm and munge, the `slurm` extra), runs the same N small variants (tri grid, hex,
map, loads, solve without buckling: 5 jobs each, plus the shared surface) with
pipelines/sweep.sh on 2 cores, once with Snakemake's local executor and once through
SLURM (profile slurm-local), then each again with nothing to do (the fixed start-up and
summary). The difference per variant is the scheduler's cost: sbatch, the queue, the
plugin's status polling and the two Snakemake start-ups inside every job (the job-step
executor, then the step itself under srun). The cluster is stopped at the end.

CPU seconds: `here` is this process's children (Snakemake, the commands of the local
run, sbatch/squeue); the SLURM jobs run under slurmd, so `machine` (all CPU time spent on
the host during the run, from /proc/stat, including other users' load) is shown too.
"""

from __future__ import annotations

import argparse
import csv
import os
import resource
import subprocess
import sys
import tempfile
import time
from datetime import datetime
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SWEEP = ROOT / "pipelines" / "sweep.sh"
CLUSTER = ROOT / "pipelines" / "sweep" / "slurm-local.sh"
PROFILE = ROOT / "pipelines" / "sweep" / "profiles" / "slurm-local"


def machine_cpu() -> float:
    """CPU seconds spent on this host so far (user + nice + system + irq + softirq)."""
    fields = Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]
    busy = sum(int(fields[i]) for i in (0, 1, 2, 5, 6))
    return busy / os.sysconf("SC_CLK_TCK")


def run(cmd: list[str], env=None, ok=(0,)) -> tuple[float, float, float]:
    """Wall seconds, children CPU seconds and machine CPU seconds of one command."""
    c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    m0, t0 = machine_cpu(), time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True, env=env)
    wall, m1 = time.perf_counter() - t0, machine_cpu()
    c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode not in ok:
        sys.exit(f"bench: {' '.join(cmd)}\n{r.stderr}")
    cpu = (c1.ru_utime - c0.ru_utime) + (c1.ru_stime - c0.ru_stime)
    return wall, cpu, m1 - m0


def job_seconds(env, ids: set[str]) -> list[float]:
    """Start to end of each of the given SLURM jobs, in seconds."""
    r = subprocess.run(
        ["squeue", "--states=all", "--noheader", "--format=%i|%S|%e"],
        capture_output=True,
        text=True,
        env=env,
        check=True,
    )
    out = []
    for line in r.stdout.split():
        i, s, e = line.split("|")
        if i in ids:
            out.append((datetime.fromisoformat(e) - datetime.fromisoformat(s)).total_seconds())
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--variants", type=int, default=6)
    a = ap.parse_args()
    n = a.variants
    state = Path(tempfile.mkdtemp(prefix="cellwall-slurm-"))
    r = subprocess.run(["bash", str(CLUSTER), "start", str(state)], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"bench: the local cluster did not start:\n{r.stderr}")
    env = dict(os.environ, SLURM_CONF=str(state / "slurm.conf"))
    try:
        with tempfile.TemporaryDirectory() as tmp:
            d = Path(tmp)
            params = d / "params.csv"
            with params.open("w", newline="") as f:
                w = csv.writer(f)
                w.writerow(
                    ["variant", "grid", "mesh", "grid.size", "grid.rsc", "grid.seed"]
                    + ["solve.buckling"]
                )
                for k in range(n):
                    w.writerow([f"v{k}", "tri", "hex", 20 + 2 * k, 0.1, k + 1, "none"])
            local = ["bash", str(SWEEP), str(params), str(d / "local"), "2"]
            slurm = ["bash", str(SWEEP), str(params), str(d / "slurm")]
            slurm += ["--executor", "slurm", "--profile", str(PROFILE)]
            t_local = run(local)
            t_local_again = run(local)
            t_slurm = run(slurm, env)
            t_slurm_again = run(slurm, env)
            jobs = list(csv.DictReader((d / "slurm" / "jobs.csv").open()))
            in_job = job_seconds(env, {j["job"] for j in jobs})
    finally:
        subprocess.run(["bash", str(CLUSTER), "stop", str(state)], capture_output=True)
    steps = len(jobs)
    print(
        f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}; "
        f"{n} variants, {steps} jobs, 2 cores (one SLURM node with 2 cpus)"
    )
    print()
    print(f"{'run':<44} {'wall s':>8} {'CPU s here':>11} {'CPU s machine':>14}")
    for name, t in [
        ("local executor", t_local),
        ("local executor, nothing to do", t_local_again),
        ("SLURM", t_slurm),
        ("SLURM, nothing to do", t_slurm_again),
    ]:
        print(f"{name:<44} {t[0]:8.2f} {t[1]:11.2f} {t[2]:14.2f}")
    print()
    work_local = t_local[0] - t_local_again[0]
    work_slurm = t_slurm[0] - t_slurm_again[0]
    per_variant = (work_slurm - work_local) / n
    print(
        f"SLURM / local (work beyond start-up): {work_slurm / work_local:.2f}; "
        f"overhead per variant {per_variant:.2f} s ({per_variant * n / steps:.2f} s a job)"
    )
    if in_job:
        print(
            f"a SLURM job from its start to its end: mean {sum(in_job) / len(in_job):.2f} s, "
            f"max {max(in_job):.2f} s ({len(in_job)} jobs; the queue and the status polling "
            "come on top)"
        )


if __name__ == "__main__":
    main()
