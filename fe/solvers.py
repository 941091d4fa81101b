"""Sparse factorisation of the free-DOF stiffness matrix.

Backends: ``"superlu"`` (scipy ``splu`` in symmetric mode: MMD on A+A^T,
diagonal pivoting, SymmetricMode), ``"cholmod"`` (scikit-sparse, if
importable), ``"pardiso"`` (pypardiso, if importable). ``"auto"`` takes
CHOLMOD, then PARDISO, then SuperLU. With ``pivots=True`` SuperLU and
CHOLMOD also return the pivots as ``pivot_ratio`` = diag(K)_i / pivot_i
(Nastran MAXRATIO style); this copies the factor and costs time.
"""

from __future__ import annotations

import importlib.util

import numpy as np

from .errors import SolverMemoryError

__all__ = ["Factorization", "factorize", "available_backends"]


def available_backends() -> list[str]:
    out = []
    if importlib.util.find_spec("sksparse") is not None:
        out.append("cholmod")
    if importlib.util.find_spec("pypardiso") is not None:
        out.append("pardiso")
    out.append("superlu")
    return out


class Factorization:
    """A factorised symmetric stiffness matrix K (nf x nf).

    ``solve(b)`` for b (nf,) or (nf, k); ``backend`` names what ran;
    ``pivot_ratio`` (nf,) diag(K)/pivot per DOF (NaN if not available);
    ``singular`` is True when the factorisation itself reported singularity.
    """

    def __init__(self, K, backend: str):
        self.K = K
        self.backend = backend
        self.pivot_ratio = np.full(K.shape[0], np.nan)
        self.singular = False
        self._solve = None

    def solve(self, b: np.ndarray) -> np.ndarray:
        return self._solve(b)


def _superlu(K, fac: Factorization, pivots: bool, preordered: bool) -> None:
    from scipy.sparse.linalg import splu

    try:
        lu = splu(
            K,
            permc_spec="NATURAL" if preordered else "MMD_AT_PLUS_A",
            diag_pivot_thresh=0.0,
            options=dict(SymmetricMode=True),
        )
    except RuntimeError as exc:  # "Factor is exactly singular"
        if "singular" not in str(exc).lower():
            raise
        fac.singular = True
        return
    except SystemError as exc:
        # SuperLU reports a failed allocation of its work arrays this way
        raise MemoryError(f"SuperLU could not allocate its factor ({exc})") from exc
    fac._solve = lu.solve
    if pivots:
        # With diagonal pivoting and SymmetricMode, pivot k is taken on DOF perm_c[k].
        u = lu.U
        piv = np.abs(u.diagonal())
        del u
        d = K.diagonal()
        ratio = np.empty_like(d)
        ratio[lu.perm_c] = np.abs(d[lu.perm_c]) / np.maximum(piv, np.finfo(float).tiny)
        fac.pivot_ratio = ratio


def _cholmod(K, fac: Factorization, pivots: bool, preordered: bool) -> None:
    from sksparse.cholmod import CholmodNotPositiveDefiniteError, cholesky

    try:
        f = cholesky(K.tocsc(), mode="auto", ordering_method="natural" if preordered else "default")
    except CholmodNotPositiveDefiniteError:
        fac.singular = True
        return
    fac._solve = f.solve_A
    if pivots:
        try:
            L = f.L()
        except CholmodNotPositiveDefiniteError:
            fac.singular = True
            return
        piv = L.diagonal() ** 2
        del L
        p = f.P()
        d = K.diagonal()
        ratio = np.empty_like(d)
        ratio[p] = np.abs(d[p]) / np.maximum(piv, np.finfo(float).tiny)
        fac.pivot_ratio = ratio


def _pardiso(K, fac: Factorization, pivots: bool, preordered: bool) -> None:
    import pypardiso

    solver = pypardiso.PyPardisoSolver(mtype=11)
    Kc = K.tocsr()
    solver.factorize(Kc)

    def solve(b):
        return solver.solve(Kc, np.asarray(b))

    fac._solve = solve


def factorize(
    K, backend: str = "auto", pivots: bool = False, preordered: bool = False
) -> Factorization:
    """Factorise the free-DOF stiffness K (scipy sparse, symmetric).

    preordered: K is already numbered in a fill-reducing order (see
    :mod:`cellwall.fe.ordering`), so SuperLU and CHOLMOD keep it
    (``permc_spec="NATURAL"`` / ``ordering_method="natural"``); otherwise
    SuperLU orders with MMD on A^T + A and CHOLMOD with its default.
    SuperLU always runs in symmetric mode (diag_pivot_thresh=0,
    SymmetricMode=True).

    Raises SolverMemoryError (a MemoryError) with a clear message if memory
    runs out during factorisation.
    """
    if backend == "auto":
        backend = available_backends()[0]
    impl = {"superlu": _superlu, "cholmod": _cholmod, "pardiso": _pardiso}.get(backend)
    if impl is None:
        raise ValueError(f"unknown backend {backend!r}; use auto, superlu, cholmod or pardiso")
    fac = Factorization(K, backend)
    try:
        impl(K, fac, pivots, preordered)
    except MemoryError as exc:
        raise SolverMemoryError(
            f"out of memory factorising a {K.shape[0]}-DOF stiffness matrix "
            f"({K.nnz} nonzeros) with backend {backend!r}; try backend='cholmod' "
            "(scikit-sparse) or a machine with more memory"
        ) from exc
    return fac
