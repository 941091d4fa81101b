"""Linear (eigenvalue) buckling analysis.

Solves (K + lambda Kg) phi = 0 for the smallest positive load factors
lambda, with Kg the consistent geometric stiffness of a chosen load case or
combination: by default from the axial forces, bending moments and torsion
(flexural, lateral-torsional and torsional modes), optionally from the axial
forces only (``geometric="axial"``). The problem is posed as
-Kg phi = mu K phi, mu = 1/lambda, and the largest mu are found with
``scipy.sparse.linalg.eigsh`` using the factorised K as the inverse
operator (shift-invert about lambda^-1 = 0, reusing the static factor).
"""

from __future__ import annotations

import contextlib
import warnings
from dataclasses import dataclass

import numpy as np

from .assembly import assemble
from .elements import apply_condensation, geometric_stiffness, geometric_stiffness_full
from .errors import BucklingError
from .model import Frame
from .refine import RefinedFrame, subdivide
from .static import CaseResult, LinearStatic

__all__ = [
    "BucklingResult",
    "linear_buckling",
    "RepeatedFactorWarning",
    "GEOMETRIC",
    "element_geometric_stiffness",
]

GEOMETRIC = ("full", "axial")


@contextlib.contextmanager
def _blas_limit(n: int | None):
    if n is None:
        yield
        return
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        yield
        return
    with threadpool_limits(limits=n, user_api="blas"):
        yield


class RepeatedFactorWarning(UserWarning):
    """Two buckling factors agree to a relative gap below 1e-6."""


@dataclass
class BucklingResult:
    """factors (k,): load factors ascending; modes (k, n, 6): global mode
    shapes scaled to a largest translation of 1; axial_forces (m,) [kN,
    tension +] used for Kg; backend of the factorisation. With
    ``subdivisions > 1`` the modes and axial forces refer to ``refined.frame``
    (its first nodes are the original nodes; ``refined.element_line`` maps
    elements back to the original lines)."""

    factors: np.ndarray
    modes: np.ndarray
    axial_forces: np.ndarray
    backend: str
    refined: RefinedFrame | None = None


def element_geometric_stiffness(es, res: CaseResult, geometric: str = "full") -> np.ndarray:
    """Local geometric stiffness (m,12,12) of all elements from a case result,
    condensed for end releases with the elastic condensation maps.

    geometric: "full" (axial force, end moments, torsion:
    :func:`cellwall.fe.elements.geometric_stiffness_full`) or "axial" (the
    mean axial force only, :func:`cellwall.fe.elements.geometric_stiffness`,
    as GSA-like programs do).
    """
    p = es.props
    f = res.end_forces
    if geometric == "full":
        kg = geometric_stiffness_full(es.L, f, p["A"], p["Iy"], p["Iz"], res.member_loads)
    elif geometric == "axial":
        kg = geometric_stiffness(es.L, 0.5 * (f[:, 6] - f[:, 0]), p["A"], p["Iy"], p["Iz"])
    else:
        raise ValueError(f"geometric must be one of {GEOMETRIC}, got {geometric!r}")
    if es.C is not None:
        kg[es.released_idx] = apply_condensation(es.C, kg[es.released_idx])
    return kg


def _eigs(Kg, st, k: int, tol: float, blas_threads: int | None):
    """Largest k eigenvalues mu of -Kg phi = mu K phi, with retries.

    ARPACK can fail (no convergence, or error -9 for a start vector in the
    null space of the operator); it is retried with two other seeded random start
    vectors and more Lanczos vectors before BucklingError.
    """
    from scipy.sparse.linalg import ArpackError, ArpackNoConvergence, LinearOperator, eigsh

    nf = Kg.shape[0]
    chol = getattr(st.fac, "cholesky", None)
    if chol is not None:
        # K = L L^T: the standard symmetric problem L^-1 (-Kg) L^-T psi = mu psi, phi =
        # L^-T psi (one sweep each way and one Kg product a step; no K products)
        negKg = -Kg

        def op(v):
            return chol.solve_lower(negKg @ chol.solve_upper(np.asarray(v).ravel()))

        problem = dict(A=LinearOperator((nf, nf), matvec=op, dtype=float))
    else:
        Minv = LinearOperator(
            (nf, nf), matvec=lambda v: st.fac.solve(np.asarray(v).ravel()), dtype=float
        )
        problem = dict(A=-Kg, M=st.K, Minv=Minv)
    ncv0 = min(nf, max(2 * k + 1, k + 14))
    # seeded start vectors: the same model gives the same modes and factors, to the
    # last digit, run after run (ARPACK's own start vector is random)
    attempts = [(2, ncv0), (0, min(nf, 2 * ncv0)), (1, min(nf, max(4 * ncv0, 60)))]
    last = None
    for seed, ncv in attempts:
        v0 = np.random.default_rng(seed).standard_normal(nf)
        try:
            with _blas_limit(blas_threads):
                mu, vec = eigsh(
                    **problem,
                    k=k,
                    which="LA",
                    tol=tol,
                    ncv=ncv,
                    v0=v0,
                    maxiter=max(1000, 10 * nf),
                )
            return mu, (chol.solve_upper(vec) if chol is not None else vec)
        except (ArpackError, ArpackNoConvergence) as exc:
            last = exc
    raise BucklingError(
        f"the buckling eigensolver failed after {len(attempts)} attempts (start vectors, "
        f"up to {attempts[-1][1]} Lanczos vectors): {last}"
    )


def linear_buckling(
    frame: Frame,
    load: str | CaseResult,
    n_modes: int = 6,
    static: LinearStatic | None = None,
    tol: float = 1e-8,
    backend: str = "auto",
    subdivisions: int = 1,
    blas_threads: int | None = 1,
    geometric: str = "full",
) -> BucklingResult:
    """The ``n_modes`` smallest positive buckling factors of ``frame``.

    load: a load case / combination name of ``frame`` or a CaseResult;
    static: a LinearStatic of the same frame to reuse its factorisation.
    tol: ARPACK's relative accuracy of the eigenvalues; the factors' error is at most
    this and in practice near round-off (a Ritz value's error falls with the square of
    its residual). For 2 modes of the 16,811-node wall 1e-8 takes 72 operator steps
    where 1e-10 took 86; its 6 factors agree with 1e-10's to 1e-15.
    subdivisions: split every element into this many for member buckling
    (``load`` must then be a name). blas_threads: BLAS threads during the
    eigensolver iterations (via threadpoolctl when installed; None leaves
    the setting alone). One thread is fastest for the many small
    triangular solves and was 2x faster than two on the benchmark machine.
    geometric: "full" (default) uses the consistent geometric stiffness of
    axial force, bending moments and torsion, so lateral-torsional and
    torsional modes are found and members in bending are not overestimated;
    "axial" uses the axial force only (comparison with GSA-like results).
    Elements with end releases use the geometric stiffness condensed with
    the elastic condensation map.
    Warns RepeatedFactorWarning on near-repeated factors (relative gap < 1e-6).
    Raises BucklingError when the case has no compression and no bending
    (a zero geometric stiffness), when no factor is positive, or when the
    eigensolver fails after its retries.
    """
    if geometric not in GEOMETRIC:
        raise ValueError(f"geometric must be one of {GEOMETRIC}, got {geometric!r}")
    if subdivisions > 1:
        if not isinstance(load, str):
            raise TypeError("with subdivisions > 1, give the load case or combination by name")
        rf = subdivide(frame, subdivisions)
        out = linear_buckling(
            rf.frame,
            load,
            n_modes,
            tol=tol,
            backend=backend,
            blas_threads=blas_threads,
            geometric=geometric,
        )
        out.refined = rf
        return out

    st = static if static is not None else LinearStatic(frame, backend=backend)
    if isinstance(load, str):
        if load in frame.load_cases:
            res = st.solve_case(frame.load_cases[load], load)
        else:
            res = st.run()[load]
    else:
        res = load
    es = st.es
    f = res.end_forces
    N = 0.5 * (f[:, 6] - f[:, 0])
    kg = element_geometric_stiffness(es, res, geometric)
    Kg = assemble(es, st.dm, k_local=kg)
    nf = st.dm.n_free
    k = min(n_modes, nf - 1)
    if k < 1:
        raise ValueError("model too small for buckling analysis")
    scale = np.abs(st.K.data).max() if st.K.nnz else 0.0
    if Kg.nnz == 0 or np.abs(Kg.data).max() <= 1e-14 * scale:
        what = "compression" if geometric == "axial" else "compression, bending or torsion"
        raise BucklingError(
            f"no buckling: the load case {res.name!r} puts no {what} into the members "
            "(zero geometric stiffness)"
        )
    mu, vec = _eigs(Kg, st, k, tol, blas_threads)
    order = np.argsort(-mu)
    mu, vec = mu[order], vec[:, order]
    pos = mu > 0
    if not pos.any():
        raise BucklingError(
            f"no positive buckling factor for {res.name!r}: the load case does not "
            "destabilise the structure"
        )
    lam = 1.0 / mu[pos]
    vec = vec[:, pos]
    n = frame.n_nodes
    modes = np.zeros((len(lam), 6 * n))
    modes[:, st.dm.dofs] = vec.T
    modes = modes.reshape(len(lam), n, 6)
    for i in range(len(lam)):
        a = np.abs(modes[i, :, :3])
        j = np.unravel_index(np.argmax(a), a.shape)
        s = modes[i, j[0], j[1]]
        if s != 0:
            modes[i] /= s
    if len(lam) > 1:
        gap = np.diff(lam) / lam[1:]
        rep = np.flatnonzero(gap < 1e-6)
        if rep.size:
            warnings.warn(
                "near-repeated buckling factors at mode index pairs "
                f"{[(int(i), int(i) + 1) for i in rep]}; mode shapes are not unique",
                RepeatedFactorWarning,
                stacklevel=2,
            )
    return BucklingResult(factors=lam, modes=modes, axial_forces=N, backend=st.backend)
