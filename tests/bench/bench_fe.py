"""Benchmark of cellwall.fe on lattice walls; prints a table.

    python tests/bench/bench_fe.py            # 5k and 20k nodes, OpenSees, PyNite, 1M DOF
    python tests/bench/bench_fe.py --quick    # small smoke run (seconds)
    python tests/bench/bench_fe.py --stability-only   # the two stability rows below
    python tests/bench/bench_fe.py --opensees-only    # cellwall vs every OpenSeesPy system

Stability rows (targets): buckling with the full geometric stiffness, 6 modes,
~120k DOF, within 1.3x of the axial-only time in the same run; second-order ULS
of the SNHM default wall with the mode-1 imperfection from the shell < 10 s.

Each measurement runs in a fresh subprocess so that its peak memory
(resource.getrusage ru_maxrss) is its own. BLAS threads are limited with
threadpoolctl (``--threads``, default 1: on the shared 2-core machine two
threads were slower). Times are the best of
``--repeat`` runs. Optional tools (OpenSeesPy, PyNite, scikit-sparse) are
skipped when not importable.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))


def size_row(fr, res, st) -> dict:
    """The size columns of a result row: nodes, elements, free DOFs, the backend."""
    return dict(nodes=fr.n_nodes, elements=fr.n_elements, dof=res.n_free, backend=st.backend)


def peak_rss_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def limit_threads(n: int) -> str:
    try:
        from threadpoolctl import threadpool_info, threadpool_limits
    except ImportError:
        return "threadpoolctl not installed"
    # load scipy's own OpenBLAS (and CHOLMOD's system BLAS) first: threadpoolctl limits
    # only the libraries already loaded, and the Cholesky's blocks run in scipy's
    import scipy.linalg  # noqa: F401
    import scipy.sparse.linalg  # noqa: F401

    try:
        import sksparse.cholmod  # noqa: F401
    except ImportError:
        pass
    threadpool_limits(limits=n)
    libs = sorted((Path(i["filepath"]).name, i["num_threads"]) for i in threadpool_info())
    return ", ".join(f"{a}: {t}" for a, t in libs) or "no BLAS pools"


# ---------------------------------------------------------------- children


def child_cellwall(args) -> dict:
    import numpy as np
    from fe_lattice import lattice_wall

    from cellwall.fe import LinearStatic, linear_buckling

    fr = lattice_wall(args.nodes)
    times = []
    for r in range(args.repeat):
        if r:
            del st, res  # noqa: F821  (free the previous run first)
        t0, c0 = time.perf_counter(), time.process_time()
        st = LinearStatic(fr, backend=args.backend, ordering=args.ordering)
        res = st.run()
        times.append((time.perf_counter() - t0, dict(res.timings, cpu=time.process_time() - c0)))
        if r == 0:
            rss_static = peak_rss_mib()  # one model in memory
    total, timings = min(times, key=lambda x: x[0])
    out = dict(size_row(fr, res, st), total=total, timings=timings, rss_static=rss_static)
    out["equilibrium"] = max(res[n].equilibrium()["relative_error"] for n in res.names())
    out["max_disp"] = float(np.abs(res["ULS"].displacements[:, :3]).max())
    if args.buckling:
        t0, c0 = time.perf_counter(), time.process_time()
        b = linear_buckling(fr, res["ULS"], n_modes=args.buckling, static=st)
        out["buckling_time"] = time.perf_counter() - t0
        out["buckling_cpu"] = time.process_time() - c0
        out["buckling_factors"] = b.factors.tolist()
        out["rss_buckling"] = peak_rss_mib()
    return out


def child_compare(args) -> dict:
    """cellwall and another program on the same model in the same process; for
    OpenSeesPy every linear-equation system of ``fe_others.OPENSEES_SYSTEMS``."""
    import fe_others
    import numpy as np
    from fe_lattice import lattice_wall

    from cellwall.fe import LinearStatic

    fr = lattice_wall(args.nodes)
    LinearStatic(fr, backend=args.backend).run()  # warm-up (imports, first touch)
    best_cw, cpu_cw = float("inf"), 0.0
    for _ in range(args.repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        st = LinearStatic(fr, backend=args.backend)
        res = st.run()
        if time.perf_counter() - t0 < best_cw:
            best_cw, cpu_cw = time.perf_counter() - t0, time.process_time() - c0

    def diff(o):
        return max(
            float(
                np.abs(o["disp"][n] - res[n].displacements).max()
                / np.abs(res[n].displacements).max()
            )
            for n in res.names()
        )

    others = {}
    if args.child == "opensees":
        fe_others.run_opensees(fr)  # warm-up
        for system in fe_others.OPENSEES_SYSTEMS:
            best = None
            try:
                for _ in range(args.repeat):
                    c0 = time.process_time()
                    o = fe_others.run_opensees(fr, system)
                    o["cpu"] = time.process_time() - c0
                    if best is None or o["total"] < best["total"]:
                        best = o
            except Exception as exc:  # a system this build lacks
                others[system] = {"error": f"{type(exc).__name__}: {exc}"[:120]}
                continue
            others[system] = {k: v for k, v in best.items() if k != "disp"}
            others[system]["max_rel_diff"] = diff(best)
    else:
        c0 = time.process_time()
        o = fe_others.run_pynite(fr)
        o["cpu"] = time.process_time() - c0
        others["PyNite"] = {k: v for k, v in o.items() if k != "disp"}
        others["PyNite"]["max_rel_diff"] = diff(o)
    return dict(size_row(fr, res, st), cellwall=best_cw, cellwall_cpu=cpu_cw, others=others)


def child_euler(args) -> dict:
    """Euler column convergence with subdivision (Timoshenko & Gere)."""
    import numpy as np

    from cellwall.fe import Frame, LoadCase, linear_buckling, rhs, subdivide

    sec = rhs(0.3, 0.008, 0.2)
    L = 5.0
    kfac = {
        "pinned-pinned": 1.0,
        "fixed-free": 2.0,
        "fixed-fixed": 0.5,
        "fixed-pinned": np.pi / 4.493409457909064,
    }
    table = {}
    for cond, K in kfac.items():
        fixed = np.zeros((2, 6), bool)
        fixed[0] = True
        if cond == "pinned-pinned":
            fixed[0, [3, 4]] = False
            fixed[1, [0, 1]] = True
        elif cond == "fixed-fixed":
            fixed[1, [0, 1, 3, 4, 5]] = True
        elif cond == "fixed-pinned":
            fixed[1, [0, 1]] = True
        P = np.zeros((2, 6))
        P[1, 2] = -1.0
        base = Frame(
            [[0, 0, 0], [0, 0, L]], [[0, 1]], sec, fixed=fixed, load_cases={"P": LoadCase(nodal=P)}
        )
        exact = np.pi**2 * 210e6 * sec.Iz / (K * L) ** 2
        row = {}
        for k in (2, 4, 8, 16):
            lam = linear_buckling(subdivide(base, k).frame, "P", n_modes=2).factors[0]
            row[k] = (lam - exact) / exact
        table[cond] = row
    return table


def child_stability(args) -> dict:
    """Full vs axial-only geometric stiffness, 6 buckling modes, same static model."""
    from fe_lattice import lattice_wall

    from cellwall.fe import LinearStatic, linear_buckling
    from cellwall.fe.assembly import assemble
    from cellwall.fe.buckling import element_geometric_stiffness

    fr = lattice_wall(args.nodes)
    st = LinearStatic(fr, backend=args.backend)
    res = st.run()["ULS"]
    out: dict = {"dof": st.dm.n_free, "nodes": fr.n_nodes, "elements": fr.n_elements}
    for _ in range(args.repeat):
        for g in ("axial", "full"):
            t0 = time.perf_counter()
            Kg = assemble(st.es, st.dm, k_local=element_geometric_stiffness(st.es, res, g))
            tk = time.perf_counter() - t0
            del Kg
            t0, c0 = time.perf_counter(), time.process_time()
            b = linear_buckling(fr, res, n_modes=6, static=st, geometric=g)
            t, c = time.perf_counter() - t0, time.process_time() - c0
            best = out.get(g)
            if best is None or t < best["time"]:
                out[g] = dict(time=t, cpu=c, kg=tk, factors=b.factors.tolist())
    return out


def sh(cmd: str, cwd: Path) -> tuple[float, float, str]:
    """Run a shell command; wall seconds, children's CPU seconds, stderr."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    p = subprocess.run(cmd, shell=True, cwd=cwd, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        raise RuntimeError(f"'{cmd}' failed: {p.stderr.strip()[-300:]}")
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return dt, cpu, p.stderr


def child_second_order(args) -> dict:
    """SNHM default wall from the shell: linear + ULS buckling vs the same with
    --second-order ULS --imperfection 1:L/300 (best of --repeat each)."""
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        cwd = Path(d)
        sh("cw-loft -o surface.txt", cwd)
        sh("cw-grid tri surface.txt -L 11 --rsc 0.2 --seed 1 -o grid.txt", cwd)
        sh("cw-mesh hex grid.txt -o pattern.txt", cwd)
        sh("cw-uvmap pattern.txt --surface surface.txt -o wall.txt", cwd)
        sh("cw-loads wall.txt -o loaded.txt", cwd)
        runs = {
            "linear": "cw-solve loaded.txt --buckling ULS -o lin.txt",
            "second": "cw-solve loaded.txt --buckling ULS --second-order ULS "
            "--imperfection 1:L/300 -o so.txt",
        }
        out: dict = {}
        for _ in range(args.repeat):
            for k, cmd in runs.items():
                t, c, err = sh(cmd, cwd)
                if k not in out or t < out[k]["time"]:
                    out[k] = dict(time=t, cpu=c)
                if k == "second":
                    out["note"] = next(
                        (ln.split(": ", 1)[-1] for ln in err.splitlines() if "second order" in ln),
                        "",
                    )
        text = (cwd / "wall.txt").read_text()
        k = text.index("[nodes] ")
        out["nodes"] = int(text[k + 8 : text.index("\n", k)])
    return out


def stability_rows(args) -> None:
    rep = 1 if args.quick else args.repeat
    n = 800 if args.quick else args.stability_nodes
    print(f"Buckling, 6 modes, full vs axial-only geometric stiffness, best of {rep} each")
    r = run_child("stability", args, nodes=n, repeat=rep)
    if "error" in r:
        print("  ", r["error"])
    else:
        print(
            f"  {'stiffness':10s} {'DOF':>8s} {'Kg s':>6s} {'total s':>8s} {'cpu s':>7s} "
            f"{'ratio':>6s} {'target':>7s}  factors 1..3"
        )
        base = r["axial"]["time"]
        for g in ("axial", "full"):
            x = r[g]
            ratio = x["time"] / base
            ok = "" if g == "axial" else ("  ok" if ratio <= 1.3 else "  NO")
            f = ", ".join(f"{v:.2f}" for v in x["factors"][:3])
            print(
                f"  {g:10s} {r['dof']:8d} {x['kg']:6.2f} {x['time']:8.2f} {x['cpu']:7.2f} "
                f"{ratio:6.2f} {'<= 1.3' if g == 'full' else '':>7s}{ok}  {f}"
            )
    print()
    print(f"cw-solve from the shell, SNHM default wall (L = 11 m), best of {rep}")
    r = run_child("second_order", args, repeat=rep)
    if "error" in r:
        print("  ", r["error"])
        return
    lin, so = r["linear"], r["second"]
    print(f"  {'run':46s} {'nodes':>6s} {'wall s':>7s} {'cpu s':>6s} {'target':>7s}")
    print(f"  {'linear + ULS buckling':46s} {r['nodes']:6d} {lin['time']:7.2f} {lin['cpu']:6.2f}")
    ok = "ok" if so["time"] < 10 else "NO"
    print(
        f"  {'+ --second-order ULS --imperfection 1:L/300':46s} {r['nodes']:6d} "
        f"{so['time']:7.2f} {so['cpu']:6.2f} {'< 10':>7s}  {ok}"
    )
    print(f"  {r['note']}")
    print()


def opensees_rows(args, sizes: list[int], rep: int) -> None:
    """cellwall's default backend against every OpenSeesPy system, one table."""
    print(
        "OpenSeesPy (RCM, Linear; every system) vs cellwall (default backend), same model, "
        f"same process, best of {rep}; ratio = cellwall / fastest OpenSees system"
    )
    print(
        f"  {'nodes':>7s} {'DOF':>8s} {'program':>22s} {'wall s':>7s} {'cpu s':>7s} "
        f"{'analyse s':>9s} {'max rel. diff':>13s}"
    )
    for n in sizes:
        r = run_child("opensees", args, nodes=n, repeat=rep)
        if "error" in r:
            print(f"  {n}: {r['error']}")
            continue
        pre = f"  {r['nodes']:7d} {r['dof']:8d}"
        cw = "cellwall " + r["backend"]
        print(f"{pre} {cw:>22s} {r['cellwall']:7.2f} {r['cellwall_cpu']:7.2f}")
        ok = {k: v for k, v in r["others"].items() if "error" not in v}
        for system, o in r["others"].items():
            if "error" in o:
                print(f"{pre} {'OpenSees ' + system:>22s}  unavailable: {o['error']}")
                continue
            print(
                f"{pre} {'OpenSees ' + system:>22s} {o['total']:7.2f} {o['cpu']:7.2f} "
                f"{o['analyze']:9.2f} {o['max_rel_diff']:13.1e}"
            )
        if ok:
            fw = min(ok, key=lambda k: ok[k]["total"])
            fc = min(ok, key=lambda k: ok[k]["cpu"])
            print(
                f"{pre} ratio wall {r['cellwall'] / ok[fw]['total']:.2f} (fastest {fw}), "
                f"cpu {r['cellwall_cpu'] / ok[fc]['cpu']:.2f} (fastest {fc})"
            )
    print()


def run_child(kind: str, args, **extra) -> dict | None:
    cmd = [
        sys.executable,
        __file__,
        "--child",
        kind,
        "--threads",
        str(args.threads),
        "--repeat",
        str(extra.pop("repeat", args.repeat)),
    ]
    for k, v in extra.items():
        cmd += [f"--{k.replace('_', '-')}", str(v)]
    # every BLAS of the child (numpy's, scipy's, OpenSees's own) starts with the thread
    # count asked for: threadpoolctl reaches only the libraries loaded when it is called
    threads = str(args.threads)
    env = dict(os.environ, OPENBLAS_NUM_THREADS=threads, OMP_NUM_THREADS=threads)
    # and, as the cw-* commands run (tools/runtime.py), numpy without huge-page advice
    env.setdefault("NUMPY_MADVISE_HUGEPAGE", "0")
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=args.timeout, env=env)
    except subprocess.TimeoutExpired:
        return {"error": f"timeout after {args.timeout} s"}
    lines = [ln for ln in p.stdout.splitlines() if ln.startswith("{")]
    if p.returncode != 0 or not lines:
        tail = (p.stderr or p.stdout).strip().splitlines()[-3:]
        return {"error": f"exit {p.returncode}: " + " | ".join(tail)}
    return json.loads(lines[-1])


# ---------------------------------------------------------------- report


def machine() -> dict:
    import numpy
    import scipy

    from cellwall.fe import available_backends

    cpu = platform.processor()
    try:
        for ln in Path("/proc/cpuinfo").read_text().splitlines():
            if ln.startswith("model name"):
                cpu = ln.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem = ""
    try:
        import psutil

        mem = f"{psutil.virtual_memory().total / 2**30:.1f} GiB"
    except ImportError:
        pass
    return dict(
        cpu=cpu,
        cores=os.cpu_count(),
        memory=mem,
        python=platform.python_version(),
        numpy=numpy.__version__,
        scipy=scipy.__version__,
        backends=",".join(available_backends()),
    )


def fmt(x, spec=".2f"):
    return "-" if x is None else format(x, spec)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small smoke run")
    ap.add_argument(
        "--threads", type=int, default=1, help="BLAS threads (threadpoolctl), default 1"
    )
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--timeout", type=float, default=1800.0)
    ap.add_argument("--no-opensees", action="store_true")
    ap.add_argument("--no-pynite", action="store_true")
    ap.add_argument("--no-scale", action="store_true", help="skip the ~1M DOF run")
    ap.add_argument("--scale-nodes", type=int, default=170_000)
    ap.add_argument("--stability-only", action="store_true", help="only the stability rows")
    ap.add_argument(
        "--opensees-only", action="store_true", help="only the OpenSeesPy comparison table"
    )
    ap.add_argument(
        "--stability-nodes", type=int, default=20_000, help="lattice size (~6 DOF per node)"
    )
    ap.add_argument(
        "--mem-limit-gib",
        type=float,
        default=20.0,
        help="address-space limit of the scale run (MemoryError instead of OOM)",
    )
    # child-only options
    ap.add_argument("--child", default=None)
    ap.add_argument("--nodes", type=int, default=5000)
    ap.add_argument("--backend", default="auto")
    ap.add_argument("--ordering", default="auto")
    ap.add_argument("--buckling", type=int, default=0)
    ap.add_argument("--as-limit", type=float, default=0.0)
    args = ap.parse_args()

    if args.child:
        if args.as_limit:
            lim = int(args.as_limit * 2**30)
            resource.setrlimit(resource.RLIMIT_AS, (lim, lim))
        limit_threads(args.threads)
        fn = {
            "cellwall": child_cellwall,
            "opensees": child_compare,
            "pynite": child_compare,
            "euler": child_euler,
            "stability": child_stability,
            "second_order": child_second_order,
        }[args.child]
        try:
            out = fn(args)
        except MemoryError as exc:
            out = {"error": f"{type(exc).__name__}: {exc}"}
        print(json.dumps(out))
        return

    info = machine()
    threads = limit_threads(args.threads)
    print("cellwall.fe benchmark")
    print(f"machine : {info['cpu']}, {info['cores']} cores, {info['memory']}")
    print(f"python {info['python']}, numpy {info['numpy']}, scipy {info['scipy']}")
    print(f"BLAS threads (threadpoolctl): {args.threads} -> {threads}")
    print(f"load average at start: {os.getloadavg()[0]:.2f} (other processes share the cores)")
    print(f"factorisation backends available: {info['backends']}")
    print()

    if args.stability_only:
        stability_rows(args)
        return
    if args.opensees_only:
        opensees_rows(
            args, [800] if args.quick else [5000, 20000], 1 if args.quick else args.repeat
        )
        return

    sizes = [800] if args.quick else [5000, 20000]
    rep = 1 if args.quick else args.repeat

    print("Euler column, relative error of the first factor vs k elements per member")
    eu = run_child("euler", args, repeat=1)
    if "error" in eu:
        print("  ", eu["error"])
    else:
        print(f"  {'end conditions':16s}" + "".join(f"{'k=' + str(k):>11s}" for k in (2, 4, 8, 16)))
        for cond, row in eu.items():
            print(f"  {cond:16s}" + "".join(f"{v:11.2e}" for v in row.values()))
    print()

    print(
        "Linear static, lattice wall, 2 load cases + 1 combination "
        "(assembly + factorisation + solve + element forces + reactions), best of "
        f"{rep}"
    )
    hdr = (
        f"  {'nodes':>7s} {'elements':>8s} {'DOF':>8s} {'backend':>8s} {'order':>7s} "
        f"{'assemble':>8s} {'factor':>7s} {'solve':>6s} {'total s':>7s} {'peak MiB':>8s} "
        f"{'cpu s':>6s} {'equil.':>8s}"
    )
    print(hdr)
    backends = ["superlu"] + [b for b in info["backends"].split(",") if b != "superlu"]
    results = {}
    for n in sizes:
        for b in backends:
            # the multifrontal Cholesky orders by nested dissection either way
            for order in ("nd",) if b == "multifrontal" else ("nd", "backend"):
                default = "backend" if b == "cholmod" else "nd"  # ordering="auto"
                buck = 6 if (n == sizes[-1] and order == default) else 0
                r = run_child(
                    "cellwall", args, nodes=n, backend=b, ordering=order, buckling=buck, repeat=rep
                )
                results[(n, b, order)] = r
                oname = "nd" if order == "nd" else ("mmd" if b == "superlu" else "default")
                if "error" in r:
                    print(f"  {n:7d} {b:>8s} {oname:>7s} ERROR {r['error']}")
                    continue
                t = r["timings"]
                print(
                    f"  {r['nodes']:7d} {r['elements']:8d} {r['dof']:8d} {r['backend']:>8s} "
                    f"{oname:>7s} {t['assemble']:8.2f} {t['factorize']:7.2f} "
                    f"{t['solve']:6.2f} {r['total']:7.2f} {r['rss_static']:8.0f} "
                    f"{t['cpu']:6.2f} {r['equilibrium']:8.1e}"
                )
    print()
    for (_n, b, _o), r in results.items():
        if "buckling_time" in r:
            f = ", ".join(f"{x:.2f}" for x in r["buckling_factors"])
            print(
                f"Buckling, {r['dof']} DOF, {b}: 6 factors in {r['buckling_time']:.2f} s "
                f"(cpu {r['buckling_cpu']:.2f} s; reuses the static factorisation), "
                f"peak {r['rss_buckling']:.0f} MiB"
            )
            print(f"  factors: {f}")
    print()
    stability_rows(args)

    if not args.no_opensees:
        opensees_rows(args, sizes, rep)
    if not args.no_pynite:
        n = sizes[0]
        print("PyNite (analyze_linear, sparse) vs cellwall (default backend), same model")
        r = run_child("pynite", args, nodes=n, repeat=1)
        if "error" in r:
            print(f"  {n}: {r['error']}")
        else:
            o = r["others"]["PyNite"]
            print(
                f"  {r['nodes']:7d} nodes {r['dof']:7d} DOF: cellwall ({r['backend']}) "
                f"{r['cellwall']:.2f} s (cpu {r['cellwall_cpu']:.2f}) | PyNite {o['total']:.1f} s "
                f"(cpu {o['cpu']:.1f}; build {o['build']:.1f}, analyse {o['analyze']:.1f}) | "
                f"speed-up {o['total'] / r['cellwall']:.0f}x | "
                f"max rel. diff {o['max_rel_diff']:.1e}"
            )
        print()
    if not args.no_scale and not args.quick:
        print(
            f"Scale: ~{6 * args.scale_nodes:,} DOF linear static (address space limited to "
            f"{args.mem_limit_gib:g} GiB)"
        )
        runs = [("superlu", "nd")] + [
            (b, o)
            for b in backends
            if b != "superlu"
            for o in (("nd",) if b == "multifrontal" else ("backend", "nd"))
        ]
        for b, order in runs:
            t0 = time.perf_counter()
            r = run_child(
                "cellwall",
                args,
                nodes=args.scale_nodes,
                backend=b,
                ordering=order,
                repeat=1,
                as_limit=args.mem_limit_gib,
            )
            wall = time.perf_counter() - t0
            b = f"{b}/{'nd' if order == 'nd' else 'own'}"
            if "error" in r:
                print(f"  {b:12s}: after {wall:.0f} s (incl. model generation): {r['error']}")
                continue
            t = r["timings"]
            print(
                f"  {b:12s}: {r['dof']:,} DOF, {r['elements']:,} elements: total "
                f"{r['total']:.1f} s (assemble {t['assemble']:.1f}, factor "
                f"{t['factorize']:.1f}, solve {t['solve']:.1f}; cpu {t['cpu']:.1f} s), "
                f"peak {r['rss_static']:.0f} MiB"
            )


if __name__ == "__main__":
    main()
