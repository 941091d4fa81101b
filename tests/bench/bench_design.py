"""Benchmark of loads, analysis and member design from the shell (prints a table).

    python tests/bench/bench_design.py [--quick]

Targets (cw-loads, cw-solve, cw-members):
  loads + ULS statics + 6 buckling modes of the SNHM default wall at L = 11 m  < 3 s
  the same for a wall of about 20,000 nodes (L = 1.25 m)                       < 60 s
  cw-members on the default wall, converging within 10 iterations              < 30 s
Times are wall-clock seconds of the commands as a user runs them (process start-up and
file I/O included), the best of REPEAT runs; the pattern is built once beforehand.
The last rows time one cw-members re-analysis (statics, stresses, 2 buckling modes with
thicker walls) in this process, on the default wall (best of REPEAT) and on the large one
(one run): fresh, and reusing the previous analysis's DOF numbering and symbolic
factorisation as the sizing loop does (wall and CPU seconds).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from machine import describe


def sh(cmd: str, cwd: Path) -> float:
    t = time.perf_counter()
    r = subprocess.run(cmd, shell=True, cwd=cwd, capture_output=True, text=True)
    dt = time.perf_counter() - t
    if r.returncode != 0:
        sys.exit(f"bench: '{cmd}' failed:\n{r.stderr}")
    return dt


def best(cmd: str, cwd: Path, repeat: int) -> float:
    return min(sh(cmd, cwd) for _ in range(repeat))


def wall(cwd: Path, name: str, L: float, rsc: float) -> int:
    sh(f"cw-grid tri surface.txt -L {L} --rsc {rsc} --seed 1 -o {name}_grid.txt", cwd)
    sh(f"cw-mesh hex {name}_grid.txt -o {name}_pattern.txt", cwd)
    sh(f"cw-uvmap {name}_pattern.txt --surface surface.txt -o {name}_wall.txt", cwd)
    text = (cwd / f"{name}_wall.txt").read_text()
    k = text.index("[nodes] ")
    return int(text[k + 8 : text.index("\n", k)])


def reanalysis(path: Path, repeat: int) -> list[tuple[str, float, float]]:
    """One sizing re-analysis of the loaded wall: fresh vs reusing the previous one."""
    import numpy as np

    from cellwall.formats.io import read_model
    from cellwall.formats.sections import rhs
    from cellwall.tools.design import analysis as A
    from cellwall.tools.design import members as M

    model = read_model(str(path))
    A.prepare_supports(model, None)  # as cw-members: supports from the domain tags
    s = M.SizingSettings()
    start = A.build_frame(model, rhs(0.6, 0.02, 0.6))  # cw-members' default section
    an0 = M.analyse(model, start.specs, start.section_index, s)
    t = np.array([an0.specs[k].t for k in an0.section_index]) * 1.25
    specs, index = M.specs_for(an0, t)
    rows = []
    for label, prev in (("fresh", None), ("reusing the previous", an0)):
        best = (float("inf"), 0.0)
        for _ in range(repeat):
            t0, c0 = time.perf_counter(), time.process_time()
            M.analyse(model, specs, index, s, previous=prev)
            best = min(best, (time.perf_counter() - t0, time.process_time() - c0))
        rows.append((f"cw-members re-analysis, {label}", best[0], best[1]))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="small wall instead of 20k nodes")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as d:
        cwd = Path(d)
        sh("cw-loft -o surface.txt", cwd)
        n_default = wall(cwd, "snhm", 11, 0.2)
        big_L = 3.0 if a.quick else 1.25
        n_big = wall(cwd, "big", big_L, 0.1)
        chain = "cw-loads {0}_wall.txt | cw-solve - --buckling ULS --modes 6 -o {0}_solved.txt"
        t = best(chain.format("snhm"), cwd, a.repeat)
        rows.append(("loads + statics + 6 buckling, SNHM L=11", n_default, t, 3.0))
        t = best(chain.format("big"), cwd, 1)
        rows.append((f"loads + statics + 6 buckling, L={big_L}", n_big, t, 60.0))
        sh("cw-loads snhm_wall.txt -o snhm_loaded.txt", cwd)
        t0 = time.perf_counter()
        r = subprocess.run(
            "cw-members snhm_loaded.txt -o designed.txt",
            shell=True,
            cwd=cwd,
            capture_output=True,
            text=True,
        )
        t = time.perf_counter() - t0
        if r.returncode != 0:
            sys.exit(r.stderr)
        line = next(x for x in r.stderr.splitlines() if "member design" in x)
        rows.append(("cw-members (stress groups), SNHM L=11", n_default, t, 30.0))
        re_rows = {"SNHM L=11": reanalysis(cwd / "snhm_loaded.txt", a.repeat)}
        sh("cw-loads big_wall.txt -o big_loaded.txt", cwd)
        re_rows[f"L={big_L}, {n_big:,} nodes"] = reanalysis(cwd / "big_loaded.txt", 1)
    print(describe())
    print(f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}")
    print()
    print(f"{'run':<44} {'nodes':>7} {'seconds':>8} {'target':>7}  ok")
    for name, n, t, target in rows:
        print(f"{name:<44} {n:7d} {t:8.2f} {target:7.0f}  {'yes' if t < target else 'NO'}")
    print()
    print("cw-members:", line.split("cw-members: ", 1)[-1])
    print()
    for wall_name, rr in re_rows.items():
        head = f"one re-analysis per sizing iteration, {wall_name}"
        print(f"{head:<60} {'wall s':>7} {'cpu s':>7}")
        for name, w, c in rr:
            print(f"{name:<60} {w:7.3f} {c:7.3f}")
        print(f"speed-up (cpu): {rr[0][2] / rr[1][2]:.2f}x")
        print()


if __name__ == "__main__":
    main()
