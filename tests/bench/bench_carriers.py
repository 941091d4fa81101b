"""Speed of the file carriers: prints a table (run: python tests/bench/bench_carriers.py).

Targets: native text read and write of a 200k-node / 600k-line model within 2 s each;
``cw-convert --help`` start-up under 0.25 s (median of 5 runs). Every other carrier is
timed at 100k nodes (about 300k lines and 200k triangular cells).

xlsx of a solved wall: the 19,682-node model of ``pipelines/snhm.sh``'s steps at
``cw-grid tri -L 1.25`` (built once, kept in ``$CELLWALL_BENCH_CACHE`` or the temporary
folder), written by ``formats.workbook`` and by the openpyxl writer it replaced
(``old_xlsx_writer.py``, in the same run), and read back. ``--xlsx-only`` runs just that.
The same wall in native text, in the binary ``.cwz`` carrier and as a bare numpy ``.npz``:
``--solved-only``.
"""

from __future__ import annotations

import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from machine import cpu_name

from cellwall.formats._samples import grid_model
from cellwall.formats.io import read_model, write_model
from cellwall.formats.model import Model


def machine() -> list[str]:
    cpu = cpu_name()
    mem = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    import ezdxf
    import meshio
    import openpyxl

    return [
        f"machine: {platform.machine()} {cpu}, {os.cpu_count()} cores, {mem:.1f} GiB",
        f"load average (1, 5, 15 min): {load}",
        f"python {platform.python_version()}, numpy {np.__version__}, ezdxf {ezdxf.__version__}, "
        f"openpyxl {openpyxl.__version__}, meshio {meshio.__version__}",
    ]


def timed(fn, repeat: int = 1) -> str:
    """Best wall-clock time of ``repeat`` runs, and its CPU time (the machine is shared)."""
    best = (float("inf"), 0.0)
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        fn()
        best = min(best, (time.perf_counter() - t, time.process_time() - c))
    return f"{best[0]:.2f} ({best[1]:.2f})"


def cw_convert_help(runs: int = 5) -> float:
    exe = Path(sys.executable).with_name("cw-convert")
    cmd = [str(exe), "--help"] if exe.exists() else [sys.executable, "-m", "cellwall.tools.convert"]
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        subprocess.run(cmd, capture_output=True, check=True)
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def solved_wall(cache: Path) -> Path:
    """The solved 19,682-node wall (snhm.sh's steps at L = 1.25 m), built once."""
    out = cache / "solved_L1.25.txt"
    if out.exists():
        return out
    cache.mkdir(parents=True, exist_ok=True)
    steps = [
        "cw-loft -o s.txt",
        "cw-grid tri s.txt -L 1.25 --rsc 0.1 --seed 1 -o g.txt",
        "cw-uvmap g.txt --surface s.txt -o t.txt",
        "cw-mesh hex t.txt -o w.txt",
        "cw-loads w.txt -o l.txt",
        f"cw-solve l.txt -o {out.name}",
    ]
    for cmd in steps:
        subprocess.run(cmd, shell=True, cwd=cache, check=True, capture_output=True)
    return out


def xlsx_rows(tmp: str) -> list[tuple[str, str, str, str, str]]:
    """Write/read of the solved wall: this writer against the openpyxl one it replaced."""
    from old_xlsx_writer import write_xlsx as old_write

    from cellwall.formats.xlsx import read_xlsx, write_xlsx

    cache = Path(os.environ.get("CELLWALL_BENCH_CACHE", Path(tempfile.gettempdir()) / "cw-bench"))
    m = read_model(str(solved_wall(cache)))
    cells = sum(len(t) * len(t.names) for t in m.tables.values())
    what = f"{len(m.nodes):,} nodes solved, {cells / 1e6:.1f}M cells"
    rows = []
    for name, write in (
        ("xlsx (formats.workbook)", write_xlsx),
        ("xlsx (old openpyxl)", old_write),
    ):
        p = os.path.join(tmp, "solved.xlsx")
        w = timed(lambda p=p, write=write: write(m, p))
        r = timed(lambda p=p: read_xlsx(p))
        rows.append((name, what, w, r, f"{os.path.getsize(p) / 2**20:.0f} MiB"))
    return rows


def solved_rows(tmp: str) -> list[tuple[str, str, str, str, str]]:
    """The solved wall in native text, in the binary .cwz carrier and as a bare numpy
    .npz of its numeric columns (the floor), timed in the same run."""
    cache = Path(os.environ.get("CELLWALL_BENCH_CACHE", Path(tempfile.gettempdir()) / "cw-bench"))
    m = read_model(str(solved_wall(cache)))
    what = f"{len(m.nodes):,} nodes solved"
    rows = []
    for name, ext in (("native .txt (target 1 s)", "txt"), ("binary .cwz", "cwz")):
        p = os.path.join(tmp, f"solved.{ext}")
        w = timed(lambda p=p: write_model(m, p), 2)
        r = timed(lambda p=p: read_model(p), 2)
        rows.append((name, what, w, r, f"{os.path.getsize(p) / 2**20:.0f} MiB"))
    cols = {
        f"{t}.{c}": m.tables[t][c]
        for t in m.tables
        for c in m.tables[t].names
        if isinstance(m.tables[t][c], np.ndarray) and m.tables[t][c].dtype.kind in "if"
    }
    p = os.path.join(tmp, "solved.npz")
    w = timed(lambda: np.savez(p, **cols), 2)
    r = timed(lambda: dict(np.load(p)), 2)
    rows.append(("numpy .npz (numbers only)", what, w, r, f"{os.path.getsize(p) / 2**20:.0f} MiB"))
    return rows


def main() -> None:
    rows: list[tuple[str, str, str, str, str]] = []
    if "--solved-only" in sys.argv:
        with tempfile.TemporaryDirectory() as tmp:
            rows += solved_rows(tmp)
        print_table(rows)
        return
    if "--xlsx-only" in sys.argv:
        with tempfile.TemporaryDirectory() as tmp:
            rows += xlsx_rows(tmp)
        print_table(rows)
        return
    with tempfile.TemporaryDirectory() as tmp:
        big = grid_model(400, 500)  # 200k nodes, 598k lines
        big = Model({"nodes": big.nodes, "lines": big.lines})
        p = os.path.join(tmp, "big.txt")
        w = timed(lambda: write_model(big, p), 3)
        r = timed(lambda: read_model(p), 3)
        size = f"{os.path.getsize(p) / 2**20:.0f} MiB"
        what = f"{len(big.nodes) // 1000}k nodes, {len(big.lines) // 1000}k lines"
        rows.append(("native .txt (target 2 s)", what, w, r, size))
        m = grid_model(250, 400)
        what = f"{len(m.nodes) // 1000}k n, {len(m.lines) // 1000}k l, {len(m.cells) // 1000}k c"
        for ext in ("txt", "nodes", "vtu", "vtk", "dxf", "xlsx"):
            p = os.path.join(tmp, f"m.{ext}")
            w = timed(lambda p=p: write_model(m, p))
            r = timed(lambda p=p: read_model(p))
            size = sum(
                os.path.getsize(os.path.join(tmp, f))
                for f in os.listdir(tmp)
                if f.startswith("m.")
                and f.split(".")[1] in ({ext, "conn"} if ext == "nodes" else {ext})
            )
            name = {"nodes": "pair .nodes/.conn"}.get(ext, f".{ext}")
            rows.append((name, what, w, r, f"{size / 2**20:.0f} MiB"))
        rows += xlsx_rows(tmp)
        rows += solved_rows(tmp)
    start = cw_convert_help()
    print_table(rows)
    print(f"cw-convert --help start-up, median of 5: {start:.3f} s (target 0.25 s)")


def print_table(rows) -> None:
    for ln in machine():
        print(ln)
    print()
    head = ("carrier", "model", "write s (cpu)", "read s (cpu)", "size")
    widths = [max(len(str(x[k])) for x in [head, *rows]) for k in range(5)]
    line = "  ".join(f"{{:<{w}}}" for w in widths)
    print(line.format(*head))
    print(line.format(*("-" * w for w in widths)))
    for row in rows:
        print(line.format(*row))
    print()
    print("times: best wall-clock seconds, in brackets the CPU seconds of this process")


if __name__ == "__main__":
    main()
