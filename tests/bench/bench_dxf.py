"""Peak memory and time of the DXF carrier on large walls: prints a table.

Run (above 3 GiB on a shared machine, so under the lock):
``flock /tmp/cellwall-big.lock python tests/bench/bench_dxf.py --nodes 1000000``.

The model is a quad grid of ``--nodes`` nodes (1000 x 1000: 1M nodes, 2M lines, 1M
quad cells), tags on the perimeter. Each step runs in a child process, whose peak
resident memory (``ru_maxrss``) and CPU seconds come from ``os.wait4``:

- ``write``: build the model and write the DXF;
- ``read``: read it back (the fast reader of untouched cellwall files) and check it
  against the model;

``--baseline DIR`` times the same steps with the cellwall checkout in ``DIR`` (e.g.
the main branch) in the same run, for a ratio on a shared machine.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CHILD = r"""
import sys, numpy as np
from cellwall.formats.model import Model
from cellwall.formats.io import read_model, write_model

def quad_model(side):
    k = np.arange(side * side).reshape(side, side)
    ii, jj = np.meshgrid(np.arange(side), np.arange(side))
    xyz = np.column_stack([ii.ravel() * 0.75, 0.3 * np.sin(ii.ravel() / 7.0), jj.ravel() * 0.65])
    h = np.column_stack([k[:, :-1].ravel(), k[:, 1:].ravel()])
    v = np.column_stack([k[:-1, :].ravel(), k[1:, :].ravel()])
    q = np.column_stack(
        [k[:-1, :-1].ravel(), k[:-1, 1:].ravel(), k[1:, 1:].ravel(), k[1:, :-1].ravel()]
    )
    ids = np.arange(1, side * side + 1)
    m = Model.from_arrays(ids, xyz, lines=np.concatenate([h, v]) + 1, cells=q + 1)
    tags = np.full(side * side, "", dtype=object)
    tags[jj.ravel() == 0] = "bottom"
    tags[jj.ravel() == side - 1] = "top"
    m.nodes["tags"] = tags.astype(str)
    return m

step, side, path = sys.argv[1], int(sys.argv[2]), sys.argv[3]
if step == "write":
    write_model(quad_model(side), path)
else:
    import resource
    back = read_model(path)
    print("PEAK", resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, flush=True)
    m = quad_model(side)
    assert np.array_equal(back.xyz, m.xyz) and np.array_equal(back.lines["i"], m.lines["i"])
    assert back.cells["nodes"] == m.cells["nodes"]
    assert (back.nodes["tags"] == m.nodes["tags"]).all()
"""


def run_step(step: str, side: int, path: str, root: str | None) -> tuple[float, float, float]:
    """Wall seconds, CPU seconds, peak RSS (GiB) of one step in a child process."""
    env = dict(os.environ)
    if root:  # a 'cellwall' package pointing at another checkout, found first
        shim = Path(tempfile.mkdtemp(prefix="cw-shim-"))
        (shim / "cellwall").symlink_to(Path(root).resolve())
        env["PYTHONPATH"] = str(shim)
    t = time.perf_counter()
    p = subprocess.Popen(
        [sys.executable, "-c", CHILD, step, str(side), path], env=env, stdout=subprocess.PIPE
    )
    out = p.stdout.read().decode()
    _, status, ru = os.wait4(p.pid, 0)
    p.returncode = os.waitstatus_to_exitcode(status)
    wall = time.perf_counter() - t
    if p.returncode != 0:
        raise SystemExit(f"{step} failed ({p.returncode})")
    peak = ru.ru_maxrss  # KiB; a read step reports its peak before the check model is built
    for line in out.splitlines():
        if line.startswith("PEAK "):
            peak = int(line.split()[1])
    return wall, ru.ru_utime + ru.ru_stime, peak / 2**20


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--nodes", type=int, default=1_000_000)
    ap.add_argument("--baseline", help="another cellwall checkout, timed in the same run")
    ap.add_argument("--dir", default=None, help="folder for the DXF files (default: temp)")
    a = ap.parse_args()
    side = int(round(a.nodes**0.5))
    folder = Path(a.dir or tempfile.mkdtemp(prefix="cw-bench-dxf-"))
    print(
        f"quad grid {side} x {side}: {side * side} nodes, {2 * side * (side - 1)} lines, "
        f"{(side - 1) ** 2} cells; load {os.getloadavg()[0]:.2f}"
    )
    print(f"{'code':<10} {'step':<6} {'wall s':>8} {'CPU s':>8} {'peak GiB':>9} {'file MiB':>9}")
    for name, root in (("baseline", a.baseline), ("this", None)):
        if name == "baseline" and not root:
            continue
        path = str(folder / f"{name}.dxf")
        for step in ("write", "read"):
            wall, cpu, rss = run_step(step, side, path, root)
            size = Path(path).stat().st_size / 2**20
            print(f"{name:<10} {step:<6} {wall:8.1f} {cpu:8.1f} {rss:9.2f} {size:9.0f}", flush=True)
        Path(path).unlink()


if __name__ == "__main__":
    main()
