"""Start-up cost of the commands and of the main job (prints a table).

    python tests/bench/bench_startup.py

Runs ``pipelines/snhm.sh`` (359 nodes, L = 11 m: the work is small, the cost is mostly
each command's start) as it is, with the six pictures in one ``cw-plot --batch`` run,
and as before, with one ``cw-plot`` per picture, in the same session; then each command's
``--help`` (interpreter, imports of the command module). CPU seconds are those of all
the processes (user + system), beside the wall clock. Target: the main job < 8 s CPU.
"""

from __future__ import annotations

import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PIPES = Path(__file__).resolve().parents[2] / "pipelines"
COMMANDS = ("loft", "grid", "uvmap", "mesh", "loads", "solve", "members", "plot", "view")


def children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run(cmd: list[str], **kw) -> tuple[float, float]:
    """(wall, CPU) seconds of ``cmd`` and its children."""
    c, t = children_cpu(), time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, **kw)
    return time.perf_counter() - t, children_cpu() - c


def one_plot_per_picture(script: str) -> str:
    """The script with its ``cw-plot --batch`` here-document as one step per picture."""
    m = re.search(r"step (\S+) +cw-plot --batch - <<EOF\n(.*?)\nEOF\n", script, re.S)
    if m is None:
        return script
    steps = "".join(
        f"step plot-{k} cw-plot {line}\n" for k, line in enumerate(m.group(2).splitlines())
    )
    return script[: m.start()] + steps + script[m.end() :]


def main() -> None:
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        shutil.copy(PIPES / "lib.sh", tmp)
        script = (PIPES / "snhm.sh").read_text()
        for what, text in (
            ("snhm.sh, pictures in one cw-plot --batch", script),
            ("snhm.sh, one cw-plot per picture", one_plot_per_picture(script)),
        ):
            path = Path(tmp) / "job.sh"
            path.write_text(text)
            out = Path(tmp) / "out"
            shutil.rmtree(out, ignore_errors=True)
            wall, cpu = run(["bash", str(path), str(out)])
            rows.append((what, wall, cpu))
    for name in COMMANDS:
        exe = shutil.which(f"cw-{name}") or f"cw-{name}"
        wall, cpu = min(run([exe, "--help"]) for _ in range(3))
        rows.append((f"cw-{name} --help (best of 3)", wall, cpu))
    print(f"python {sys.version.split()[0]}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}")
    print()
    print("| run | wall s | CPU s |")
    print("|---|---:|---:|")
    for what, wall, cpu in rows:
        print(f"| {what} | {wall:.2f} | {cpu:.2f} |")
    print()
    print("target: the main job < 8 s CPU (all processes)")


if __name__ == "__main__":
    main()
