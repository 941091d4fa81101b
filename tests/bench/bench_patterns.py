"""Speed and quality of the pattern generators on the SNHM domain (prints a table).

    python tests/bench/bench_patterns.py [--quick]

Targets (cw-grid and cw-mesh): structured grids of 100k nodes < 2 s; springs or
CVT to the quality targets with 10,000 points < 10 s and 100,000 points < 120 s; clipped
Voronoi of 100,000 points < 5 s. The thesis's own pain points are shown beside them:
circle packing was 'quite slow' and the curve-union packing ran out of memory; the
attract-and-repel agents needed the point count from trial runs.
"""

from __future__ import annotations

import argparse
import resource
import sys
import time

import numpy as np

from cellwall.tools.patterns import sizefield as sf
from cellwall.tools.patterns.domain import default_domain
from cellwall.tools.patterns.graph import delaunay, triangle_edges
from cellwall.tools.patterns.hexagons import hexagons
from cellwall.tools.patterns.quality import report
from cellwall.tools.patterns.structured import brick_grid, rect_grid, tri_grid
from cellwall.tools.patterns.unstructured import packing, springs
from cellwall.tools.patterns.voronoi import cvt, voronoi_mesh

ROWS: list[tuple] = []


class Seconds(float):
    """Wall-clock seconds that also carry the CPU seconds of this process."""

    cpu: float = 0.0

    def __add__(self, other):
        out = Seconds(float(self) + float(other))
        out.cpu = self.cpu + getattr(other, "cpu", 0.0)
        return out


def timed(fn, *a, **k):
    t, c = time.perf_counter(), time.process_time()
    out = fn(*a, **k)
    s = Seconds(time.perf_counter() - t)
    s.cpu = time.process_time() - c
    return out, s


def row(name, n, seconds, target, quality=""):
    # on a shared machine the wall clock includes waiting for the cores; the CPU time of
    # this (single-threaded) process is what an idle machine would take
    ok = "" if target is None else ("ok" if seconds.cpu < target else "SLOW")
    tgt = "-" if target is None else f"< {target:g} s"
    ROWS.append((name, n, f"{seconds:.2f}", f"{seconds.cpu:.2f}", tgt, ok, quality))
    print(
        f"  {name}: {n} in {seconds:.2f} s ({seconds.cpu:.2f} s CPU) {quality}",
        file=sys.stderr,
        flush=True,
    )


def smooth_field(dom, hmin):
    """A smooth 3:1 size field along the length."""
    u0, _, u1, _ = dom.bounds

    def raw(xy):
        return hmin * (2 - np.cos(np.pi * (xy[:, 0] - u0) / (u1 - u0)))

    return sf.build(dom, raw)


def size_for(dom, n):
    """Grid size L of a triangular grid with about n points."""
    return float(np.sqrt(2 * dom.area / (np.sqrt(3) * n)))


def hmin_for(dom, n):
    """Smallest size of the smooth 3:1 field that gives about n points."""
    f = smooth_field(dom, 1.0)
    return float(np.sqrt(f.count_estimate(dom) / n))


def quality_of(dom, x, fixed, field):
    t = delaunay(x, dom)
    off = np.arange(0, 3 * len(t) + 1, 3)
    rd = report(x, triangle_edges(t), off, t.ravel(), fixed, node_size=field(x))
    vm = voronoi_mesh(x, dom)
    onb = dom.boundary_distance(vm.xy) <= 1e-7 * dom.scale
    rv = report(vm.xy, vm.lines, vm.offsets, vm.cells, onb, cell_size=field(x[vm.site]))
    return (
        f"q2r/R {rd['tri_quality_mean']:.3f}, min angle {rd['min_angle_interior']:.1f} deg, "
        f"hex {rv['hex_fraction']:.0%}, 5-7 {rv['sides_5to7_fraction']:.2%}, "
        f"fidelity {rv['fidelity_mean']:.3f}/{rv['fidelity_p95']:.3f}"
    )


def scaling(dom, sizes=(1_000, 3_000, 10_000, 30_000, 100_000)) -> None:
    """CPU seconds of springs and of 30 CVT steps against the point count, the Qhull
    runs of the CVT (the other steps repair the triangulation by flips) and their CPU
    share, and the fitted exponent t ~ n^p."""
    from cellwall.tools.patterns import voronoi

    qhull = voronoi.triangulate
    runs: list[float] = []

    def counted(p):
        out, s = timed(qhull, p)
        runs.append(s.cpu)
        return out

    voronoi.triangulate = counted
    rows = []
    for n in sizes:
        field = smooth_field(dom, hmin_for(dom, n))
        (x, fixed, _), s_sp = timed(springs, dom, field, 1)
        runs.clear()
        (y, _, it), s_cvt = timed(cvt, x, fixed, dom, field, iterations=30)
        q = sum(runs) / max(s_cvt.cpu, 1e-9)
        rows.append((len(y), s_sp.cpu, s_cvt.cpu, s_sp.cpu + s_cvt.cpu, it, len(runs), q))
        print(f"  scaling: {len(y)} points done", file=sys.stderr, flush=True)
    voronoi.triangulate = qhull
    print("| points | springs CPU s | cvt CPU s | both | cvt steps | Qhull runs | their share |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    for n, a, b, ab, it, nq, q in rows:
        print(f"| {n} | {a:.2f} | {b:.2f} | {ab:.2f} | {it} | {nq} | {q:.0%} |")
    n = np.log([r[0] for r in rows])
    for k, what in ((1, "springs"), (2, "cvt"), (3, "springs + cvt")):
        t = np.log([r[k] for r in rows])
        p_all = np.polyfit(n, t, 1)[0]
        p_top = (t[-1] - t[-2]) / (n[-1] - n[-2])
        print(
            f"{what}: exponent {p_all:.2f} over {rows[0][0]}-{rows[-1][0]} points, "
            f"{p_top:.2f} over the last step"
        )


def size_u_option(dom, hmin, knots: int = 17) -> str:
    """The smooth 3:1 field as a ``--size-u`` option (piecewise linear through knots)."""
    u0, _, u1, _ = dom.bounds
    u = np.linspace(u0, u1, knots)
    h = hmin * (2 - np.cos(np.pi * (u - u0) / (u1 - u0)))
    return ",".join(f"{a:.4f}:{b:.6f}" for a, b in zip(u, h, strict=True))


def shell_route(dom, n: int, workdir: str, carrier: str = "txt", profile: bool = False):
    """The 100k route as a user runs it: ``cw-grid springs ... | cw-mesh cvt -o OUT``, two
    processes of a shell pipe. Returns (output path, wall s, CPU s of all processes)."""
    import os
    import shlex
    import subprocess

    hmin = hmin_for(dom, n)
    out = os.path.join(workdir, f"cvt_{n}.txt")
    grid = ["cw-grid", "springs", "--size-u", size_u_option(dom, hmin), "--iterations", "10"]
    grid += ["--seed", "1"]
    mesh = ["cw-mesh", "cvt", "-o", out]
    if carrier != "txt":  # the intermediate model as a file of that carrier
        mid = os.path.join(workdir, f"grid_{n}.{carrier}")
        grid += ["-o", mid]
        mesh[2:2] = [mid]
        cmd = f"{shlex.join(grid)} && {shlex.join(mesh)}"
    else:
        cmd = f"{shlex.join(grid)} | {shlex.join(mesh)}"
    if profile:  # one cProfile file per command
        for name in ("grid", "mesh"):
            prof = f"python -m cProfile -o {workdir}/{name}.prof $(which cw-{name}) "
            cmd = cmd.replace(f"cw-{name} ", prof)
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    subprocess.run(["bash", "-o", "pipefail", "-c", cmd], check=True, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - t
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return out, wall, cpu


def shell_quality(dom, path: str, hmin: float) -> str:
    """The quality measures of the route's output (its cells' sites)."""
    from cellwall.formats.io import read_model

    m = read_model(path)
    x = np.column_stack([m.cells["site_x"], m.cells["site_y"]]).astype(float)
    fixed = dom.boundary_distance(x) <= 1e-7 * dom.scale
    return quality_of(dom, x, fixed, smooth_field(dom, hmin))


def shell(dom, sizes, carrier: str = "txt", profile: bool = False, as_json: bool = False) -> None:
    """Wall and CPU seconds (all processes) of the shell route at each point count."""
    import os
    import tempfile

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in sizes:
            out, wall, cpu = shell_route(dom, n, tmp, carrier, profile)
            q = shell_quality(dom, out, hmin_for(dom, n))
            load = os.getloadavg()[0]
            rows.append((n, wall, cpu, load, q))
            print(f"  shell {n}: {wall:.1f} s wall, {cpu:.1f} s CPU; {q}", file=sys.stderr)
            if profile:
                import pstats

                for name in ("grid", "mesh"):
                    print(f"--- {name} ---")
                    pstats.Stats(f"{tmp}/{name}.prof").sort_stats("cumulative").print_stats(25)
    from machine import describe

    print(describe())
    print("| route | points (target) | wall s | CPU s (all processes) | load | quality |")
    print("|---|---:|---:|---:|---:|---|")
    joint = "\\|" if carrier == "txt" else f"-> .{carrier} ->"
    for n, wall, cpu, load, q in rows:
        print(
            f"| cw-grid springs --iterations 10 {joint} cw-mesh cvt | {n} | {wall:.1f} | "
            f"{cpu:.1f} | {load:.1f} | {q} |"
        )
    p = float("nan")
    if len(rows) > 1:
        p = np.polyfit(np.log([r[0] for r in rows]), np.log([r[2] for r in rows]), 1)[0]
        print(f"CPU exponent {p:.2f} over {rows[0][0]}-{rows[-1][0]} points")
    if as_json:  # the largest run and the exponent, for bench_goals.py
        import json

        n, wall, cpu = rows[-1][:3]
        print(json.dumps(dict(points=n, wall=wall, cpu=cpu, exponent=float(p), first=rows[0][0])))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="skip the 100k unstructured runs")
    ap.add_argument("--scaling", action="store_true", help="only the 1k-100k scaling table")
    ap.add_argument(
        "--shell",
        metavar="N,N",
        help="only the shell route (cw-grid springs | cw-mesh cvt) at these point counts",
    )
    ap.add_argument("--carrier", default="txt", help="with --shell: txt (a pipe) or cwz (a file)")
    ap.add_argument("--profile", action="store_true", help="with --shell: cProfile each command")
    ap.add_argument("--json", action="store_true", help="with --shell: a last JSON line too")
    args = ap.parse_args()
    dom = default_domain()
    if args.shell:
        shell(dom, [int(v) for v in args.shell.split(",")], args.carrier, args.profile, args.json)
        return
    if args.scaling:
        scaling(dom)
        return
    print(f"domain {dom.source}: area {dom.area:.1f} m2", file=sys.stderr)

    tri_grid(dom, 20.0)  # warm up: imports and caches outside the timings
    L = size_for(dom, 100_000)
    g, s = timed(tri_grid, dom, L, 0.1, 1)
    row("tri grid + edge solution + RSc 0.1", len(g.xy), s, 2.0)
    g = tri_grid(dom, size_for(dom, 17_000))
    hm, s = timed(hexagons, g.xy, g.cells.reshape(-1, 3))
    row("hex from a tri grid", len(hm.xy), s, 2.0)
    a = float(np.sqrt(dom.area / 100_000))
    g, s = timed(rect_grid, dom, a, a)
    row("rect grid", len(g.xy), s, 2.0)
    g, s = timed(brick_grid, dom, 2 * a, a)
    row("brick grid", len(g.xy), s, 2.0)

    sizes = [10_000] if args.quick else [10_000, 100_000]
    for n in sizes:
        target = 10.0 if n <= 10_000 else 120.0
        field = smooth_field(dom, hmin_for(dom, n))
        pts, s = timed(packing, dom, field, 1)
        row("circle packing 2 (interior points)", len(pts), s, None)
        (x, fixed, info), s_sp = timed(springs, dom, field, 1)
        row(
            f"springs ({info['iterations']} steps, count estimated)",
            len(x),
            s_sp,
            target,
            quality_of(dom, x, fixed, field),
        )
        # the recommended route: pressure springs, then a few CVT steps
        (x, fixed, info), s_sp = timed(springs, dom, field, 1, iterations=40, pressure=0.15)
        (y, fy, it), s_cvt = timed(cvt, x, fixed, dom, field, iterations=10)
        row(
            f"springs --pressure 0.15 (40 steps) + cvt {it} steps",
            len(y),
            s_sp + s_cvt,
            target,
            quality_of(dom, y, fy, field),
        )
        # the thesis's springs as a short start of a full CVT
        (x, fixed, info), s_sp = timed(springs, dom, field, 1, iterations=10)
        (y, fy, it), s_cvt = timed(cvt, x, fixed, dom, field)
        row(
            f"springs 10 steps + cvt {it} Lloyd steps",
            len(y),
            s_sp + s_cvt,
            target,
            quality_of(dom, y, fy, field),
        )
        if n == 100_000:
            _, s = timed(voronoi_mesh, y, dom)
            row("clipped Voronoi mesh", len(y), s, 5.0)

    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    from machine import describe  # tests/bench/machine.py, beside this script

    print(describe())
    print()
    print("| pattern | points | wall s | CPU s | target | | quality |")
    print("|---|---:|---:|---:|---|---|---|")
    for r in ROWS:
        print("| " + " | ".join(map(str, r)) + " |")
    print()
    import os

    print(
        f"peak memory of the whole run: {peak:.0f} MiB; load average {os.getloadavg()[0]:.1f}"
        f" on {os.cpu_count()} cores (timings grow with the load)"
    )
    print(
        "thesis pain points: circle packing was 'quite slow' and the curve-union packing "
        "hit the memory limit of GenerativeComponents; here circle packing 2 runs as above "
        "within the memory shown. The attract-and-repel count came from estimation and trial "
        "runs; here it is estimated from the size field (no trial runs)."
    )


if __name__ == "__main__":
    main()
