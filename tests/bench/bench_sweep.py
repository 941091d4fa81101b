"""Snakemake's overhead per variant in a cellwall sweep (prints a table).

    python tests/bench/bench_sweep.py [--variants N]

Runs the same N small variants (tri grid, hex, map, loads, solve without buckling) twice
on one core: as a plain shell loop of the commands, and through pipelines/sweep.sh
(Snakemake). The difference per variant is the engine's overhead: job scheduling,
bookkeeping and the shell of each rule. Its fixed start-up is measured with an empty
(already complete) second run.
"""

from __future__ import annotations

import argparse
import csv
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
STEPS = [
    "cw-grid tri {s} --size {L} --rsc 0.1 --seed {seed} -o {d}/grid.txt",
    "cw-mesh hex {d}/grid.txt -o {d}/pattern.txt",
    "cw-uvmap {d}/pattern.txt --surface {s} -o {d}/wall.txt",
    "cw-loads {d}/wall.txt -o {d}/loaded.txt",
    "cw-solve {d}/loaded.txt --buckling none -o {d}/solved.txt",
]


def run(cmd: str, cwd: Path) -> float:
    t = time.perf_counter()
    r = subprocess.run(cmd, shell=True, cwd=cwd, capture_output=True, text=True)
    if r.returncode not in (0,):
        sys.exit(f"bench: {cmd}\n{r.stderr}")
    return time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--variants", type=int, default=6)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        variants = [(f"v{k}", 20 + 2 * k, k + 1) for k in range(a.variants)]
        params = d / "params.csv"
        with params.open("w", newline="") as f:
            w = csv.writer(f)
            w.writerow(
                ["variant", "grid", "mesh", "grid.size", "grid.rsc", "grid.seed", "solve.buckling"]
            )
            for name, L, seed in variants:
                w.writerow([name, "tri", "hex", L, 0.1, seed, "none"])
        shell = d / "shell"
        shell.mkdir()
        t_shell = run("cw-loft -o surface.txt", shell)
        for name, L, seed in variants:
            (shell / name).mkdir()
            for s in STEPS:
                t_shell += run(
                    s.format(s=shell / "surface.txt", L=L, seed=seed, d=shell / name), shell
                )
        sweep = ROOT / "pipelines" / "sweep.sh"
        t_snake = run(f"bash {sweep} {params} {d / 'snake'} 1", d)
        t_again = run(f"bash {sweep} {params} {d / 'snake'} 1", d)
    n = a.variants
    jobs = n * len(STEPS) + 1
    print(
        f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}; "
        f"{n} variants, {jobs} jobs, 1 core"
    )
    print()
    print(f"{'run':<46} {'seconds':>8}")
    print(f"{'shell loop of the same commands':<46} {t_shell:8.2f}")
    print(f"{'pipelines/sweep.sh (Snakemake) incl. summary':<46} {t_snake:8.2f}")
    print(f"{'second run, nothing to do (fixed start-up)':<46} {t_again:8.2f}")
    print()
    per_variant = (t_snake - t_again - t_shell) / n
    print(
        f"overhead per variant: {per_variant:.2f} s ({per_variant / len(STEPS):.2f} s a job), "
        f"fixed start-up and summary {t_again:.2f} s"
    )


if __name__ == "__main__":
    main()
