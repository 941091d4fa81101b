"""Sparse direct solvers on the lattice-wall stiffness matrices (prints a table).

    python tests/bench/bench_solvers.py                 # 28.6k and 117k DOF
    python tests/bench/bench_solvers.py --nodes 170000  # ~1.01M DOF (run under the big lock)

Every (matrix, solver) pair runs in a fresh subprocess: it loads the free-DOF stiffness K
(symmetric positive definite, saved once per size), factorises it and solves the three
right-hand sides of the benchmark (L1, L2, ULS). Reported: factor and solve wall seconds,
CPU seconds of the whole factor + solve, peak RSS of the process (ru_maxrss) and the peak
above the RSS with K loaded, and the relative residual max|K u - b| / max|b|.
Solvers that are not importable are reported as such. ``--pardiso-path`` adds a directory
(a ``pip install --target`` of pypardiso and mkl) to the child's path for the MKL row; or
run the script with the Python of a venv that has pypardiso (``--solvers pardiso``).
The multifrontal row factorises K in its own numbering (leaf size of LinearStatic).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

SOLVERS = (
    "superlu-mmd",
    "superlu-nd",
    "superlu-metis",
    "cholespy",
    "qdldl",
    "feral",
    "feral-metis",
    "feral-amd",
    "pardiso",
    "multifrontal",
)


def _status_mib(key: str) -> float:
    try:
        for ln in Path("/proc/self/status").read_text().splitlines():
            if ln.startswith(key + ":"):
                return float(ln.split()[1]) / 1024.0
    except OSError:
        pass
    return float("nan")


def rss_mib() -> float:
    """Peak RSS of this process [MiB] (VmHWM: unlike ru_maxrss, not inherited over exec)."""
    v = _status_mib("VmHWM")
    return v if v == v else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def current_rss_mib() -> float:
    return _status_mib("VmRSS")


def build(nodes: int, path: Path) -> None:
    """Assemble the lattice's K in the project's nested-dissection order and save it."""
    import numpy as np
    import scipy.sparse as sp
    from fe_lattice import lattice_wall

    from cellwall.fe import LinearStatic

    fr = lattice_wall(nodes)
    st = LinearStatic(fr, backend="superlu", ordering="nd", check=False)
    loads = {name: st._case_loads(c) for name, c in fr.load_cases.items()}
    B = np.stack([ld[3][st.dm.dofs] for ld in loads.values()], axis=1)
    B = np.c_[B, B @ np.array([1.2, 1.35])]
    # node graph in DOF numbering order, for METIS
    e = fr.elements
    r = st.dm.node_rank
    g = sp.coo_matrix((np.ones(len(e)), (r[e[:, 0]], r[e[:, 1]])), shape=(fr.n_nodes,) * 2)
    g = (g + g.T).tocsr()
    K = st.K
    np.savez(
        path,
        data=K.data,
        indices=K.indices,
        indptr=K.indptr,
        n=K.shape[0],
        B=B,
        g_indptr=g.indptr,
        g_indices=g.indices,
        node_of_dof=np.argsort(np.argsort(r))[st.dm.dofs // 6],
        nodes=fr.n_nodes,
    )


def build_multifrontal(nodes: int, path: Path) -> None:
    """K in the multifrontal backend's numbering (nested dissection, its leaf size) and
    the DOF blocks, as LinearStatic makes them."""
    import numpy as np
    from fe_lattice import lattice_wall

    from cellwall.fe import LinearStatic

    st = LinearStatic(lattice_wall(nodes), backend="multifrontal", check=False)
    loads = {name: st._case_loads(c) for name, c in st.frame.load_cases.items()}
    B = np.stack([ld[3][st.dm.dofs] for ld in loads.values()], axis=1)
    B = np.c_[B, B @ np.array([1.2, 1.35])]
    K = st.K
    np.savez(
        path, data=K.data, indices=K.indices, indptr=K.indptr, n=K.shape[0], B=B, blocks=st.blocks
    )


def child(solver: str, path: Path, pardiso_path: str | None) -> dict:
    import numpy as np
    import scipy.sparse as sp

    if solver == "multifrontal":
        path = path.with_name(path.stem + "_mf.npz")
    z = np.load(path)
    n = int(z["n"])
    K = sp.csc_matrix((z["data"], z["indices"], z["indptr"]), shape=(n, n))
    B = np.ascontiguousarray(z["B"])
    base = current_rss_mib()
    t0, c0 = time.perf_counter(), time.process_time()
    if solver.startswith("superlu"):
        from scipy.sparse.linalg import splu

        perm = None
        spec = "NATURAL"
        if solver == "superlu-mmd":
            spec = "MMD_AT_PLUS_A"
        elif solver == "superlu-metis":
            import pymetis

            # METIS nested dissection of the node graph, expanded to the DOFs of each node
            order = np.asarray(
                pymetis.nested_dissection(xadj=z["g_indptr"], adjncy=z["g_indices"])[0]
            )
            rank = np.empty_like(order)
            rank[order] = np.arange(len(order))
            perm = np.argsort(rank[z["node_of_dof"]], kind="stable")
            K = K[perm][:, perm].tocsc()
        lu = splu(K, permc_spec=spec, diag_pivot_thresh=0.0, options=dict(SymmetricMode=True))
        t1 = time.perf_counter()
        if perm is not None:
            U = np.empty_like(B)
            U[perm] = lu.solve(B[perm])
        else:
            U = lu.solve(B)
    elif solver == "cholespy":
        from cholespy import CholeskySolverD, MatrixType

        s = CholeskySolverD(
            n, K.indptr.astype(np.int32), K.indices.astype(np.int32), K.data, MatrixType.CSC
        )
        t1 = time.perf_counter()
        U = np.empty_like(B)
        s.solve(B, U)
    elif solver.startswith("feral"):
        import feral

        Kl = sp.tril(K, format="coo")
        A = feral.CscMatrix.from_triplet(
            n, Kl.row.astype(np.int64), Kl.col.astype(np.int64), Kl.data
        )
        del Kl
        # "feral": its automatic ordering; "feral-metis": METIS
        kw = {} if solver == "feral" else {"ordering": solver.split("-")[1]}
        s = feral.Solver(**kw)
        s.factor(A)
        t1 = time.perf_counter()
        U = s.solve(B)
    elif solver == "qdldl":
        import qdldl

        s = qdldl.Solver(K)
        t1 = time.perf_counter()
        U = np.column_stack([s.solve(B[:, j]) for j in range(B.shape[1])])
    elif solver == "pardiso":
        if pardiso_path:
            sys.path[:0] = pardiso_path.split(os.pathsep)
        import pypardiso

        ps = pypardiso.PyPardisoSolver(mtype=2)  # real SPD: upper triangle
        Ku = sp.triu(K, format="csr")
        ps.factorize(Ku)
        t1 = time.perf_counter()
        U = ps.solve(Ku, B)
    elif solver == "multifrontal":
        from cellwall.fe.solvers import factorize

        f = factorize(K, backend="multifrontal", blocks=z["blocks"])
        t1 = time.perf_counter()
        U = f.solve(B)
    else:
        raise ValueError(solver)
    t2, c2 = time.perf_counter(), time.process_time()
    U = np.asarray(U).reshape(B.shape)
    res = float(np.abs(K @ U - B).max() / np.abs(B).max()) if "metis" not in solver else None
    if res is None:
        Kn = sp.csc_matrix((z["data"], z["indices"], z["indptr"]), shape=(n, n))
        res = float(np.abs(Kn @ U - B).max() / np.abs(B).max())
    return dict(
        solver=solver,
        dof=n,
        factor=t1 - t0,
        solve=t2 - t1,
        cpu=c2 - c0,
        rss=rss_mib(),
        rss_above=rss_mib() - base,
        residual=res,
        u_max=float(np.abs(U).max()),
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nodes", type=int, nargs="*", default=[5000, 20000])
    ap.add_argument("--solvers", nargs="*", default=list(SOLVERS))
    ap.add_argument("--threads", type=int, default=1, help="BLAS threads (env), default 1")
    ap.add_argument("--cache", default="/tmp/cellwall-bench-K")
    ap.add_argument("--pardiso-path", default=None)
    ap.add_argument("--timeout", type=float, default=900)
    ap.add_argument("--child", default=None)
    ap.add_argument("--matrix", default=None)
    a = ap.parse_args()
    if a.child:
        try:
            out = child(a.child, Path(a.matrix), a.pardiso_path)
        except ImportError as exc:
            out = {"error": f"not importable: {exc}"}
        except MemoryError as exc:
            out = {"error": f"MemoryError: {exc}"}
        print(json.dumps(out))
        return
    from machine import describe

    print(describe())
    print(f"BLAS threads: {a.threads}; each row a fresh process; 3 right-hand sides")
    cache = Path(a.cache)
    cache.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ)
    for v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        env[v] = str(a.threads)
    print(
        f"{'solver':<16s} {'DOF':>9s} {'factor s':>9s} {'solve s':>8s} {'cpu s':>7s} "
        f"{'peak MiB':>9s} {'above K':>8s} {'residual':>9s}"
    )
    for nodes in a.nodes:
        path = cache / f"lattice_{nodes}.npz"
        if not path.exists():
            build(nodes, path)
        mf = path.with_name(path.stem + "_mf.npz")
        if "multifrontal" in a.solvers and not mf.exists():
            build_multifrontal(nodes, mf)
        for s in a.solvers:
            cmd = [sys.executable, __file__, "--child", s, "--matrix", str(path)]
            if a.pardiso_path:
                cmd += ["--pardiso-path", a.pardiso_path]
            try:
                p = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=a.timeout)
                lines = [ln for ln in p.stdout.splitlines() if ln.startswith("{")]
                r = json.loads(lines[-1]) if lines else {"error": p.stderr.strip()[-200:]}
            except subprocess.TimeoutExpired:
                r = {"error": f"timeout {a.timeout:g} s"}
            if "error" in r:
                print(f"{s:<16s} {nodes:>9d} nodes: {r['error']}")
                continue
            print(
                f"{r['solver']:<16s} {r['dof']:9d} {r['factor']:9.2f} {r['solve']:8.2f} "
                f"{r['cpu']:7.2f} {r['rss']:9.0f} {r['rss_above']:8.0f} {r['residual']:9.1e}",
                flush=True,
            )


if __name__ == "__main__":
    main()
