"""1M-node models through the carriers: prints a table of seconds and peak memory.

(run: python tests/bench/bench_million.py [--nodes N]). A triangulated grid of N nodes
(default 1,000,000: about 3M lines and 2M triangular cells, formats/_samples.grid_model)
is written by one process and read back by another, so each peak resident memory is that
of one step alone (the written model's own arrays included). Target: every carrier within
4 GiB; xlsx writes a table longer than Excel's 1,048,576 rows a sheet (its lines and cells
here) over several sheets and reads them back as one. The DXF rows are in bench_dxf.py;
``--only xlsx`` (or native, cwz, vtu) runs one carrier.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

from machine import cpu_name

CHILD = r"""
import json, resource, sys, time
from cellwall.formats._samples import grid_model
from cellwall.formats.io import read_model, write_model
step, path, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
c0, t0 = time.process_time(), time.perf_counter()
if step == "write":
    side = int(round(n ** 0.5))
    m = grid_model(side, side)
    c0, t0 = time.process_time(), time.perf_counter()
    write_model(m, path)
else:
    m = read_model(path)
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20
print(json.dumps(dict(wall=time.perf_counter() - t0, cpu=time.process_time() - c0,
                      peak=peak, nodes=len(m.nodes), lines=len(m.lines))))
"""


def step(kind: str, path: str, n: int) -> dict | str:
    r = subprocess.run(
        [sys.executable, "-c", CHILD, kind, path, str(n)], capture_output=True, text=True
    )
    if r.returncode:
        return (r.stderr.strip().splitlines() or ["failed"])[-1][:70]
    return json.loads(r.stdout.splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nodes", type=int, default=1_000_000)
    ap.add_argument("--only", choices=["native", "cwz", "vtu", "xlsx"], help="one carrier")
    args = ap.parse_args()
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    print(f"machine: {cpu_name()}, {os.cpu_count()} cores; load {load}")
    print(
        f"{'carrier':<8} {'step':<6} {'nodes':>9} {'lines':>9} {'wall s':>8} {'CPU s':>8}"
        f" {'peak GiB':>9} {'file MiB':>9}"
    )
    with tempfile.TemporaryDirectory() as d:
        carriers = (("native", "txt"), ("cwz", "cwz"), ("vtu", "vtu"), ("xlsx", "xlsx"))
        for name, ext in carriers:
            if args.only and name != args.only:
                continue
            path = os.path.join(d, f"m.{ext}")
            for kind in ("write", "read"):
                if kind == "read" and not os.path.exists(path):
                    continue
                r = step(kind, path, args.nodes)
                if isinstance(r, str):
                    print(f"{name:<8} {kind:<6} refused: {r}")
                    continue
                size = os.path.getsize(path) / 2**20
                print(
                    f"{name:<8} {kind:<6} {r['nodes']:>9} {r['lines']:>9} {r['wall']:8.1f}"
                    f" {r['cpu']:8.1f} {r['peak']:9.2f} {size:9.0f}"
                )
            if os.path.exists(path):
                os.remove(path)
        time.sleep(0)


if __name__ == "__main__":
    main()
