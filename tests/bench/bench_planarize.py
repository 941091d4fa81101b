"""Benchmark of cw-mesh planarize on mapped Voronoi walls.

Run: python tests/bench/bench_planarize.py
Prints a table: the wall, nodes, cells, flatness before and after (max and 95th
percentile, mm), surface distance and length change after, CPU and wall seconds of
planarize, and the seconds of building the wall (springs, cvt, clean, map) in the same
run as the baseline. Target: the unstructured pipeline's Voronoi 6-8 m SNHM wall in
under 30 s.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path[:0] = [str(ROOT), str(ROOT / "tests" / "bench")]

from machine import describe  # noqa: E402

from cellwall.tools.patterns.planarize import planarize  # noqa: E402
from cellwall.tools.surface import snhm_surface  # noqa: E402
from tests.tools.voronoi_walls import cylinder, voronoi_wall  # noqa: E402

CENTRE = str(ROOT / "pipelines" / "data" / "centre.txt")


def walls():
    s = snhm_surface()
    yield "SNHM Voronoi D = 6-8 m (unstructured p1)", s, dict(size=8, region=(CENTRE, 6))
    yield "SNHM Voronoi D = 5-7 m (unstructured p2)", s, dict(size=7, region=(CENTRE, 5))
    yield "SNHM CVT 6.35 m (adaptive it0)", s, dict(size=6.35)
    yield "SNHM patch 12 x 6 m, 1.5 m", s, dict(size=1.5, patch=(20.0, 32.0, 2.0, 8.0))
    c = cylinder(40.0, 6.0, math.pi / 6)
    yield "cylinder R 40 m, 30 deg, 1.5 m", c, dict(size=1.5)


def main() -> None:
    print(describe())
    head = (
        f"{'wall':<42} {'nodes':>6} {'cells':>6} {'flat0 max/p95':>15} {'flat max/p95':>13} "
        f"{'surf mm':>8} {'dL %':>6} {'CPU s':>7} {'wall s':>7} {'build s':>8}"
    )
    print(head)
    print("-" * len(head))
    for name, surface, kw in walls():
        t0 = time.perf_counter()
        m = voronoi_wall(surface, seed=1, **kw)
        build = time.perf_counter() - t0
        c0, t0 = time.process_time(), time.perf_counter()
        _, r = planarize(m, surface)
        cpu, wall = time.process_time() - c0, time.perf_counter() - t0
        b, a = r.before, r.after
        print(
            f"{name:<42} {len(m.nodes):>6} {len(m.cells):>6} "
            f"{1e3 * b.flat_max:>7.1f}/{1e3 * b.flat_p95:<7.1f} "
            f"{1e3 * a.flat_max:>6.1f}/{1e3 * a.flat_p95:<6.1f} {1e3 * a.surface_max:>8.1f} "
            f"{100 * a.length_max:>6.2f} {cpu:>7.1f} {wall:>7.1f} {build:>8.1f}",
            flush=True,
        )


if __name__ == "__main__":
    main()
