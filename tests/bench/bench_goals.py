"""The speed goals of cellwall at the sizes users grow to, each beside its peer or floor
measured in the same run (prints one markdown table; CPU seconds of all processes).

    python tests/bench/bench_goals.py            # every row (about 15-25 min on 2 cores)
    python tests/bench/bench_goals.py --skip-1m --skip-patterns   # the quicker rows

Rows:

* static analysis of the 28.6k and 117k DOF lattice walls against every OpenSeesPy
  system in one process (``bench_fe.py``'s comparison child), ratio to the fastest;
* the 1.01M DOF static analysis: CPU time and peak memory of its own process, beside
  CHOLMOD (scikit-sparse) on the same model when an interpreter with it is given
  (``--cholmod-python``);
* ``cw-solve`` of the L = 1.25 m SNHM wall as the pipeline runs it (``--report --vtu
  --dxf``) against the same command with text in and out only: the extras' share;
* reading and writing that solved model: native text and ``.cwz`` against a bare
  numpy ``.npz`` of its numbers;
* the main job on that wall (``L=1.25 pipelines/snhm.sh``) as it runs by default (its
  models as ``.cwz`` after a grid of that size), and with native text forced
  (``MODEL_EXT=txt``) for comparison;
* the 100k-point pattern route from the shell (``bench_patterns.py --shell``);
* ``pipelines/snhm.sh`` on the built-in 359-node wall.

Each command runs as a subprocess; its CPU time is its own and its children's
(``RUSAGE_CHILDREN``), so a row is the work a user waits for. The machine and the load
average at the start and the end are printed with the table.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from machine import describe

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
ROWS: list[tuple[str, str, str, str, str]] = []  # measure, peer/floor, cellwall, goal, met


def children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run(cmd, cwd=None, env=None, shell=False) -> tuple[float, float, str]:
    """(wall s, CPU s of the command and its children, stdout)."""
    c, t = children_cpu(), time.perf_counter()
    p = subprocess.run(
        cmd, cwd=cwd, env=env, shell=shell, capture_output=True, text=True, check=False
    )
    if p.returncode != 0:
        tail = " | ".join((p.stderr or p.stdout).strip().splitlines()[-3:])
        raise RuntimeError(f"{cmd if isinstance(cmd, str) else ' '.join(cmd)}: {tail}")
    return time.perf_counter() - t, children_cpu() - c, p.stdout


def child_json(args: list[str], python: str = sys.executable) -> dict:
    # the analysis children run as the cw-* commands do (tools/runtime.py): numpy without
    # huge-page advice unless the environment sets NUMPY_MADVISE_HUGEPAGE
    env = dict(os.environ)
    env.setdefault("NUMPY_MADVISE_HUGEPAGE", "0")
    out = run([python, str(HERE / "bench_fe.py"), *args], env=env)[2]
    return json.loads([ln for ln in out.splitlines() if ln.startswith("{")][-1])


TOUCH = (
    "import numpy as np, resource\n"
    "keep = []\n"
    "for _ in range(3):\n"
    "    r = resource.getrusage(resource.RUSAGE_SELF).ru_stime\n"
    "    keep.append(np.ones(1 << 27))\n"  # one more GiB of fresh pages
    "    print(resource.getrusage(resource.RUSAGE_SELF).ru_stime - r)\n"
)


def fresh_memory() -> str:
    """The kernel's CPU time for each of three fresh GiB (numpy without huge-page
    advice): how dear new memory is on this machine at the moment. On a virtual machine
    whose host takes back the guest's free memory, the first GiB or two may come cheap
    and the next ones dear."""
    env = dict(os.environ, NUMPY_MADVISE_HUGEPAGE="0")
    p = subprocess.run([sys.executable, "-c", TOUCH], env=env, capture_output=True, text=True)
    each = " / ".join(f"{float(x):.2f}" for x in p.stdout.split())
    return f"fresh memory: {each} s/GiB of system time for the 1st / 2nd / 3rd GiB"


def mark(ok: bool) -> str:
    return "yes" if ok else "no"


def static_rows(repeat: int) -> None:
    for nodes, goal in ((5000, 0.4), (20000, 0.35)):
        r = child_json(["--child", "opensees", "--nodes", str(nodes), "--repeat", str(repeat)])
        ok = {k: v for k, v in r["others"].items() if "error" not in v}
        fastest = min(ok, key=lambda k: ok[k]["cpu"])
        ratio = r["cellwall_cpu"] / ok[fastest]["cpu"]
        ROWS.append(
            (
                f"static, {r['dof']:,} DOF lattice wall",
                f"OpenSees {fastest} {ok[fastest]['cpu']:.2f} s (fastest of {len(ok)})",
                f"{r['cellwall_cpu']:.2f} s ({ratio:.2f}x)",
                f"<= {goal}x",
                mark(ratio <= goal),
            )
        )


def million_row(cholmod_python: str | None) -> None:
    r = child_json(["--child", "cellwall", "--nodes", "170000", "--repeat", "1"])
    cpu, gib = r["timings"]["cpu"], r["rss_static"] / 1024
    peer = "CHOLMOD 47.5 s, 3.9 GB (an earlier run)"
    if cholmod_python:
        # the same model with scikit-sparse's CHOLMOD, its own process and ordering
        c = child_json(
            ["--child", "cellwall", "--nodes", "170000", "--repeat", "1", "--backend", "cholmod"],
            python=cholmod_python,
        )
        ccpu = c["timings"]["cpu"]
        peer = (
            f"CHOLMOD {ccpu:.1f} s, {c['rss_static'] / 1024:.2f} GiB in this run "
            f"({cpu / ccpu:.2f}x); 47.5 s, 3.9 GB in an earlier one"
        )
    ROWS.append(
        (
            f"static, {r['dof']:,} DOF",
            peer,
            f"{cpu:.1f} s, {gib:.2f} GiB peak",
            "< 45 s, < 4 GiB",
            mark(cpu < 45 and gib < 4),
        )
    )


def cholmod_python(given: str | None) -> str | None:
    """An interpreter with scikit-sparse (``--cholmod-python``, else this one if it has
    it); None if there is none."""
    py = given or sys.executable
    if subprocess.run([py, "-c", "import sksparse.cholmod"], capture_output=True).returncode == 0:
        return py
    if given:
        raise SystemExit(f"{given}: no scikit-sparse (import sksparse.cholmod failed)")
    return None


def big_wall(cache: Path) -> Path:
    """The loaded L = 1.25 m SNHM wall of the main job (built once in ``cache``)."""
    out = cache / "loaded_L1.25.txt"
    if out.exists():
        return out
    cache.mkdir(parents=True, exist_ok=True)
    for cmd in (
        "cw-loft -o s.txt",
        "cw-grid tri s.txt -L 1.25 --rsc 0.2 --seed 1 -o g.txt",
        "cw-uvmap g.txt --surface s.txt -o t.txt",
        "cw-mesh hex t.txt -o w.txt",
        f"cw-loads w.txt -o {out.name}",
    ):
        run(cmd, cwd=cache, shell=True)
    return out


def best_cpu(fn, repeat: int = 2) -> float:
    """Least CPU seconds of ``repeat`` calls of ``fn``."""
    out = float("inf")
    for _ in range(repeat):
        c = time.process_time()
        fn()
        out = min(out, time.process_time() - c)
    return out


def read_write(path: Path, tmp: Path) -> dict[str, tuple[float, float]]:
    """(write, read) CPU seconds of the model at ``path`` as native text and ``.cwz``, and
    of its numeric columns as a bare numpy ``.npz`` (the floor)."""
    import numpy as np

    from cellwall.formats.io import read_model, write_model

    m = read_model(str(path))
    out = {}
    for ext in ("txt", "cwz"):
        p = str(tmp / f"rw.{ext}")
        out[ext] = (best_cpu(lambda p=p: write_model(m, p)), best_cpu(lambda p=p: read_model(p)))
    cols = {
        f"{t}.{c}": m.tables[t][c]
        for t in m.tables
        for c in m.tables[t].names
        if isinstance(m.tables[t][c], np.ndarray) and m.tables[t][c].dtype.kind in "if"
    }
    p = str(tmp / "rw.npz")
    out["npz"] = (best_cpu(lambda: np.savez(p, **cols)), best_cpu(lambda: dict(np.load(p))))
    return out


def solve_rows(cache: Path, tmp: Path) -> None:
    loaded = big_wall(cache)
    # best of 2 of each, alternating: the share is a difference of two long runs
    plain = full = float("inf")
    for _ in range(2):
        plain = min(plain, run(["cw-solve", str(loaded), "-o", str(tmp / "plain.txt"), "-q"])[1])
        full = min(
            full,
            run(
                ["cw-solve", str(loaded), "-o", str(tmp / "solved.txt"), "-q"]
                + ["--report", str(tmp / "r.xlsx"), "--vtu", str(tmp / "w.vtu")]
                + ["--dxf", str(tmp / "w.dxf")]
            )[1],
        )
    share = (full - plain) / full
    ROWS.append(
        (
            "`cw-solve` of the L = 1.25 m wall with `--report --vtu --dxf`, best of 2",
            f"text in/out only: {plain:.1f} s",
            f"{full:.1f} s; extras {100 * share:.0f} %",
            "extras <= 30 %",
            mark(share <= 0.30),
        )
    )
    times = read_write(tmp / "solved.txt", tmp)
    floor = times["npz"]
    for name, ext in (("native text", "txt"), (".cwz", "cwz")):
        w, r = times[ext]
        ROWS.append(
            (
                f"write / read the solved model, {name}",
                f"numpy .npz {floor[0]:.2f} / {floor[1]:.2f} s",
                f"{w:.2f} / {r:.2f} s",
                "<= 1 s each",
                mark(w <= 1 and r <= 1),
            )
        )


def main_job_rows(tmp: Path) -> None:
    # the default (MODEL_EXT=auto: .cwz after a grid of this size), then text forced
    for ext, what in (("auto", "as it runs by default (.cwz)"), ("txt", "models as .txt")):
        env = dict(os.environ, L="1.25", MODEL_EXT=ext)
        out = tmp / f"main_{ext}"
        wall, cpu, _ = run(["bash", str(ROOT / "pipelines" / "snhm.sh"), str(out)], env=env)
        ROWS.append(
            (
                f"main job, L = 1.25 m wall, {what}",
                "-",
                f"{cpu:.1f} s ({wall:.0f} s wall)",
                "< 45 s" if ext == "auto" else "-",
                mark(cpu < 45) if ext == "auto" else "-",
            )
        )
        shutil.rmtree(out, ignore_errors=True)


def pattern_row() -> None:
    out = run(
        [sys.executable, str(HERE / "bench_patterns.py"), "--shell", "1000,10000,100000", "--json"]
    )[2]
    r = json.loads([ln for ln in out.splitlines() if ln.startswith("{")][-1])
    ROWS.append(
        (
            f"{r['points']:,}-point springs + cvt from the shell",
            "its old target 120 s",
            f"{r['cpu']:.1f} s ({r['wall']:.0f} s wall); exponent {r['exponent']:.2f} "
            f"over {r['first']:,}-{r['points']:,}",
            "< 60 s, exponent <= 1.2",
            mark(r["cpu"] < 60 and r["exponent"] <= 1.2),
        )
    )


def startup_row(tmp: Path) -> None:
    out = tmp / "snhm"
    runs = [run(["bash", str(ROOT / "pipelines" / "snhm.sh"), str(out)])[:2] for _ in range(3)]
    wall, cpu = min(runs, key=lambda r: r[1])
    ROWS.append(
        (
            "`pipelines/snhm.sh` (359 nodes, 11 processes), best of 3",
            "-",
            f"{cpu:.1f} s ({wall:.1f} s wall)",
            "< 8 s",
            mark(cpu < 8),
        )
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="best of N for the static rows")
    ap.add_argument("--skip-1m", action="store_true", help="leave out the 1.01M DOF row")
    ap.add_argument("--skip-patterns", action="store_true", help="leave out the 100k route")
    ap.add_argument("--skip-main", action="store_true", help="leave out the L = 1.25 main job")
    ap.add_argument(
        "--cholmod-python",
        metavar="PYTHON",
        help="an interpreter with cellwall and scikit-sparse (pip install '.[fast]' in another "
        "venv): the 1.01M DOF row also runs CHOLMOD on the same model; default this "
        "interpreter if it has scikit-sparse",
    )
    args = ap.parse_args()
    head = describe()
    memory = fresh_memory()
    cache = Path(os.environ.get("CELLWALL_BENCH_CACHE", Path(tempfile.gettempdir()) / "cw-bench"))
    with tempfile.TemporaryDirectory() as t:
        tmp = Path(t)
        static_rows(args.repeat)
        if not args.skip_1m:
            million_row(cholmod_python(args.cholmod_python))
        solve_rows(cache, tmp)
        if not args.skip_main:
            main_job_rows(tmp)
        if not args.skip_patterns:
            pattern_row()
        startup_row(tmp)
    print(head)
    print(f"load average at the end {os.getloadavg()[0]:.2f}")
    print(f"{memory} (start); {fresh_memory()} (end)\n")
    print("| measure | peer / floor | cellwall | goal | met |")
    print("|---|---|---|---|---|")
    for row in ROWS:
        print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
