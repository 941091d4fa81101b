"""Benchmark of the domain -> surface mapping on the built-in SNHM surface.

Run: python tests/bench/bench_uvmap.py [--max 1000000]
Prints a table: nodes, seconds for to_3d (thesis), normals with it, the inverse to_2d,
and the round-trip error. Target: 1,000,000 nodes mapped in under 5 s.
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max", type=int, default=1_000_000, help="largest node count")
    ap.add_argument("--repeat", type=int, default=3, help="best of N runs")
    args = ap.parse_args()
    from cellwall.tools.surface import snhm_surface

    t0 = time.perf_counter()
    s = snhm_surface()
    s.ruled  # noqa: B018 - build the cut-length tables
    setup = time.perf_counter() - t0
    print(f"SNHM surface load + tables: {setup:.3f} s")
    print(f"{'nodes':>10} {'to_3d s':>9} {'+normals s':>11} {'to_2d s':>9} {'max |uv err| m':>15}")
    n = 1000
    rng = np.random.default_rng(0)
    while n <= args.max:
        u = rng.uniform(0, s.L_inner, n)
        uv = np.column_stack([u, rng.uniform(0, 1, n) * s.top_height(u)])
        best = [np.inf, np.inf, np.inf]
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            xyz = s.to_3d(uv)
            t1 = time.perf_counter()
            s.map_points(uv)
            t2 = time.perf_counter()
            back = s.to_2d(xyz) if n <= 100_000 else None
            t3 = time.perf_counter()
            best = [min(best[0], t1 - t0), min(best[1], t2 - t1), min(best[2], t3 - t2)]
        err = f"{np.abs(back - uv).max():.2e}" if back is not None else "-"
        inv = f"{best[2]:9.3f}" if back is not None else f"{'-':>9}"
        print(f"{n:>10} {best[0]:9.3f} {best[1]:11.3f} {inv} {err:>15}")
        n *= 10
    print("target: 1,000,000 nodes to_3d < 5 s")


if __name__ == "__main__":
    main()
