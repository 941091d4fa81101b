"""Sparse factorisation of the free-DOF stiffness matrix.

Backends: ``"multifrontal"`` (the supernodal Cholesky of
:mod:`cellwall.fe.multifrontal` on the blocks of a nested dissection; numpy
and scipy's LAPACK only, always installed), ``"superlu"`` (scipy ``splu`` in
symmetric mode: MMD on A+A^T, diagonal pivoting, SymmetricMode),
``"cholmod"`` (scikit-sparse, if importable), ``"pardiso"`` (pypardiso, if
importable). ``"auto"`` takes CHOLMOD if installed, else the multifrontal
Cholesky when the DOFs come in nested-dissection blocks, else SuperLU (see
docs/solvers.md for the measurements behind this choice). The multifrontal
Cholesky needs a positive definite matrix: when a pivot is not positive
(a mechanism, or K + Kg past a critical load) the matrix is factorised
again with SuperLU, which also factors indefinite matrices, and
``Factorization.fallback`` says why. With ``pivots=True`` SuperLU and
CHOLMOD also return the pivots as ``pivot_ratio`` = diag(K)_i / pivot_i
(Nastran MAXRATIO style); this copies the factor and costs time. The
multifrontal Cholesky always returns them (they cost nothing there).
"""

from __future__ import annotations

import importlib.util

import numpy as np

from .errors import SolverMemoryError

__all__ = ["Factorization", "factorize", "available_backends"]


BACKENDS = ("multifrontal", "superlu", "cholmod", "pardiso")


def available_backends() -> list[str]:
    """Installed backends, the one ``"auto"`` takes first (SuperLU stands in for
    the multifrontal Cholesky when no nested-dissection blocks are given)."""
    out = []
    if importlib.util.find_spec("sksparse") is not None:
        out.append("cholmod")
    out.append("multifrontal")
    if importlib.util.find_spec("pypardiso") is not None:
        out.append("pardiso")
    out.append("superlu")
    return out


class Factorization:
    """A factorised symmetric stiffness matrix K (nf x nf).

    ``solve(b)`` for b (nf,) or (nf, k); ``backend`` names what ran;
    ``pivot_ratio`` (nf,) diag(K)/pivot per DOF (NaN if not available);
    ``singular`` is True when the factorisation itself reported singularity;
    ``fallback`` says why another backend than the one asked for ran (else "");
    ``symbolic``: the multifrontal block structure, reusable for a matrix of the
    same pattern (``factorize(..., symbolic=fac.symbolic)``); ``cholesky``: the
    multifrontal factor K = L L^T (``solve_lower``, ``solve_upper``), else None.
    """

    def __init__(self, K, backend: str):
        self.K = K
        self.backend = backend
        self.pivot_ratio = np.full(K.shape[0], np.nan)
        self.singular = False
        self.fallback = ""
        self.symbolic = None
        self.cholesky = None  # the multifrontal factor: L^-1 and L^-T apart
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


def _multifrontal(K, fac: Factorization, blocks, symbolic) -> bool:
    """Factorise with the multifrontal Cholesky; False if a pivot is not positive."""
    from .multifrontal import Cholesky, NotPositiveDefiniteError, analyse

    K = K.tocsc()
    if not K.has_sorted_indices:
        K.sort_indices()
    if symbolic is None or not symbolic.matches(K):
        symbolic = analyse(K, blocks)
    fac.symbolic = symbolic
    try:
        ch = Cholesky(K, symbolic)
    except NotPositiveDefiniteError as exc:
        fac.fallback = f"not positive definite (pivot at DOF {exc.dof})"
        return False
    fac._solve = ch.solve
    fac.cholesky = ch
    d = np.abs(K.diagonal())
    fac.pivot_ratio = d / np.maximum(ch.pivots, np.finfo(float).tiny)
    return True


def _pardiso(K, fac: Factorization, pivots: bool, preordered: bool) -> None:
    import pypardiso

    solver = pypardiso.PyPardisoSolver(mtype=11)
    Kc = K.tocsr()
    solver.factorize(Kc)

    def solve(b):
        return solver.solve(Kc, np.asarray(b))

    fac._solve = solve


def factorize(
    K,
    backend: str = "auto",
    pivots: bool = False,
    preordered: bool = False,
    blocks: np.ndarray | None = None,
    symbolic=None,
) -> Factorization:
    """Factorise the free-DOF stiffness K (scipy sparse, symmetric).

    blocks: boundaries (b+1,) of the nested-dissection blocks of the DOF
    numbering (:func:`cellwall.fe.ordering.dissection_blocks`, in DOFs) for
    the multifrontal Cholesky, which "auto" takes when they are given (and
    CHOLMOD is not installed); symbolic: a block structure from an earlier
    factorisation of the same pattern, reused when it matches.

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
        if backend == "multifrontal" and blocks is None and symbolic is None:
            backend = "superlu"
    if backend == "multifrontal" and blocks is None and symbolic is None:
        raise ValueError("backend 'multifrontal' needs the DOF blocks of a nested dissection")
    impl = {"superlu": _superlu, "cholmod": _cholmod, "pardiso": _pardiso}.get(backend)
    if impl is None and backend != "multifrontal":
        raise ValueError(f"unknown backend {backend!r}; use auto, {', '.join(BACKENDS)}")
    fac = Factorization(K, backend)
    try:
        if backend == "multifrontal":
            if _multifrontal(K, fac, blocks, symbolic):
                return fac
            # not positive definite: SuperLU factors it (indefinite or singular) and the
            # stability checks name the DOFs
            fac.backend = "superlu"
            impl = _superlu
        impl(K, fac, pivots, preordered)
    except MemoryError as exc:
        raise SolverMemoryError(
            f"out of memory factorising a {K.shape[0]}-DOF stiffness matrix "
            f"({K.nnz} nonzeros) with backend {backend!r}; try backend='cholmod' "
            "(scikit-sparse) or a machine with more memory"
        ) from exc
    return fac
