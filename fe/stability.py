"""Detection of unstable models before and after factorisation.

Checks, in order:
1. nodes with free DOFs but no element and no spring;
2. connected parts (scipy.sparse.csgraph.connected_components over the
   elements) with no restraint at all (no fixed DOF and no spring);
3. free DOFs with a zero diagonal stiffness (e.g. the rotation of a node
   whose members are all released there);
4. after factorisation, two steps of inverse iteration on the diagonally
   scaled matrix estimate its condition number (a mechanism gives ~1e15 and
   more; the test threshold is 1e12) and give the mechanism shape; with
   ``pivots=True`` the pivot-ratio test diag(K)_i / pivot_i > max_ratio (as
   Nastran MAXRATIO) is added. A factorisation that reports exact
   singularity is repeated on a slightly regularised matrix to find the
   moving DOFs;
5. near-mechanisms (Nastran's grid-point singularity table and MAXRATIO):
   when the condition estimate exceeds ``PIVOT_TRIGGER`` (1e6) and the
   backend gives pivots (SuperLU, CHOLMOD), the matrix is factorised again
   with pivots; a pivot ratio diag(K)_i / pivot_i above ``DEFAULT_WARN_RATIO``
   (1e7, Nastran's default MAXRATIO) warns NearMechanismWarning (an error
   with ``strict``), above ``DEFAULT_MAX_RATIO`` (1e9) it is an error; without
   pivots a condition estimate above ``DEFAULT_WARN_CONDITION`` (1e10) warns.
   A long slender cantilever of 64 elements has a condition estimate of
   3e7 but pivot ratios of order 10; a hinge braced by a 1e-3 kN/m spring
   has pivot ratios of ~1e8.
After the solve, :func:`check_displacements` flags translations above
``DISPLACEMENT_BOUND`` (0.1) times the model size (the diagonal of its
bounding box) with LargeDisplacementWarning (an error with ``strict``).
Every message names nodes by id (``Frame.node_ids``, default the 0-based
indices) and DOFs by name (``node 11 rx``).
"""

from __future__ import annotations

import warnings

import numpy as np

from .assembly import DofMap
from .errors import (
    LargeDisplacementWarning,
    NearMechanismWarning,
    UnstableModelError,
    describe_dofs,
)
from .model import Frame
from .solvers import Factorization, factorize

__all__ = [
    "check_before_factorization",
    "check_factorization",
    "inverse_iteration",
    "check_displacements",
    "DEFAULT_MAX_RATIO",
    "DEFAULT_MAX_CONDITION",
    "DEFAULT_WARN_RATIO",
    "DEFAULT_WARN_CONDITION",
    "PIVOT_TRIGGER",
    "DISPLACEMENT_BOUND",
]

DEFAULT_MAX_RATIO = 1e9
DEFAULT_MAX_CONDITION = 1e12
DEFAULT_WARN_RATIO = 1e7
DEFAULT_WARN_CONDITION = 1e10
PIVOT_TRIGGER = 1e6
DISPLACEMENT_BOUND = 0.1


def _free_to_node_dof(dm: DofMap, free_idx: np.ndarray) -> list[tuple[int, int]]:
    g = dm.dofs[free_idx]
    return [(int(a // 6), int(a % 6)) for a in g]


def check_before_factorization(frame: Frame, dm: DofMap, K) -> None:
    """Graph and diagonal checks; raise UnstableModelError on failure."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components

    n = frame.n_nodes
    e = frame.elements
    restrained = frame.fixed.any(axis=1)
    if frame.springs is not None:
        restrained |= (frame.springs != 0).any(axis=1)
    used = np.zeros(n, dtype=bool)
    used[e.ravel()] = True
    lonely = np.flatnonzero(~used & ~frame.fixed.all(axis=1))
    if frame.springs is not None:
        sprung_all = ((frame.springs != 0) | frame.fixed).all(axis=1)
        lonely = lonely[~sprung_all[lonely]]
    ids = frame.ids
    if lonely.size:
        raise UnstableModelError(
            f"unstable model: {lonely.size} node(s) without elements have free DOFs: "
            f"nodes {ids[lonely[:20]].tolist()}",
            nodes=lonely.tolist(),
            node_ids=ids[lonely].tolist(),
        )
    g = sp.coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n))
    ncomp, label = connected_components(g, directed=False)
    if ncomp > 1 or not restrained.any():
        has = np.zeros(ncomp, dtype=bool)
        has[label[restrained & used]] = True
        comp_used = np.unique(label[used])
        bad = [c for c in comp_used if not has[c]]
        if bad:
            parts = []
            nodes_all = []
            for c in bad[:5]:
                nodes = np.flatnonzero(label == c)
                nodes_all.extend(nodes.tolist())
                parts.append(
                    f"nodes {ids[nodes[:10]].tolist()}" + (" ..." if nodes.size > 10 else "")
                )
            raise UnstableModelError(
                f"unstable model: {len(bad)} part(s) have no support (no fixed DOF, no "
                "spring): " + "; ".join(parts),
                nodes=nodes_all,
                node_ids=ids[nodes_all].tolist(),
            )
    d = K.diagonal()
    scale = np.abs(d).max() if d.size else 0.0
    zero = np.flatnonzero(~(np.abs(d) > 1e-14 * scale))
    if zero.size:
        dofs = _free_to_node_dof(dm, zero)
        raise _unstable(
            "unstable model: free DOF(s) with zero stiffness: " + describe_dofs(dofs, ids=ids),
            dofs,
            ids,
        )


def _unstable(message: str, dofs, ids) -> UnstableModelError:
    nodes = sorted({a for a, _ in dofs})
    return UnstableModelError(message, nodes=nodes, dofs=dofs, node_ids=ids[nodes].tolist())


def inverse_iteration(fac: Factorization, steps: int = 2) -> tuple[np.ndarray, float]:
    """Approximate lowest mode of the diagonally scaled matrix S K S (S = diag(K)^-1/2).

    Returns the iterate in scaled DOF space (normalised to max 1, so that
    translations and rotations compare by stiffness-weighted size) and the
    growth factor of the last step, which approximates 1 / lambda_min of the
    scaled matrix (its condition number, as its largest eigenvalue is O(1)).
    """
    s = np.sqrt(np.abs(fac.K.diagonal()))
    x = np.random.default_rng(0).standard_normal(fac.K.shape[0])
    growth = 1.0
    for _ in range(steps):
        y = np.asarray(fac.solve(x * s)).ravel() * s
        growth = float(np.abs(y).max() / np.abs(x).max())
        x = y / np.abs(y).max()
    return x, growth


def _mechanism_dofs(fac: Factorization) -> np.ndarray:
    """Free DOFs moving in the mechanism (entries above 10 % of the largest)."""
    x, _ = inverse_iteration(fac)
    moving = np.flatnonzero(np.abs(x) > 0.1)
    return moving[np.argsort(-np.abs(x[moving]))]


def check_factorization(
    fac: Factorization,
    dm: DofMap,
    max_ratio: float = DEFAULT_MAX_RATIO,
    max_condition: float = DEFAULT_MAX_CONDITION,
    ids: np.ndarray | None = None,
    strict: bool = False,
    warn_ratio: float = DEFAULT_WARN_RATIO,
    preordered: bool = False,
) -> None:
    """Mechanism test after factorisation; raise UnstableModelError naming DOFs.

    Always: two steps of inverse iteration on the diagonally scaled matrix; a
    growth above ``max_condition`` (scaled condition number) means a
    mechanism. Pivot ratios diag(K)_i / pivot_i (from ``fac`` if it has
    them, else from a second factorisation with pivots when the growth
    exceeds PIVOT_TRIGGER) above ``max_ratio`` are an error, above
    ``warn_ratio`` a NearMechanismWarning (an error with ``strict``). The
    DOFs named are those that move in the weakest mode (the
    inverse-iteration vector), nodes by ``ids`` (default the indices).
    """
    ids = np.arange(len(dm.node_rank)) if ids is None else np.asarray(ids)
    if fac.singular:
        import scipy.sparse as sp

        K = fac.K
        reg = K + sp.diags(1e-10 * np.abs(K.diagonal())).tocsc()
        f2 = factorize(reg.tocsc(), backend="superlu", pivots=False)
        dofs = _free_to_node_dof(dm, _mechanism_dofs(f2))
        raise _unstable(
            "unstable model: singular stiffness matrix, mechanism moving "
            + (describe_dofs(dofs, ids=ids) if dofs else "unidentified DOFs"),
            dofs,
            ids,
        )
    x, growth = inverse_iteration(fac)
    ratio = fac.pivot_ratio
    if np.all(np.isnan(ratio)) and growth > PIVOT_TRIGGER and fac.backend != "pardiso":
        ratio = factorize(
            fac.K, backend=fac.backend, pivots=True, preordered=preordered
        ).pivot_ratio
    worst = float(np.nanmax(ratio)) if not np.all(np.isnan(ratio)) else 0.0

    def moving():
        m = np.flatnonzero(np.abs(x) > 0.1)
        return _free_to_node_dof(dm, m[np.argsort(-np.abs(x[m]))])

    if growth > max_condition or worst > max_ratio:
        dofs = moving()
        raise _unstable(
            f"unstable model: mechanism (scaled condition ~{growth:.2g}"
            + (f", pivot ratio {worst:.2g}" if worst else "")
            + ") moving "
            + describe_dofs(dofs, ids=ids),
            dofs,
            ids,
        )
    near = worst > warn_ratio if worst else growth > DEFAULT_WARN_CONDITION
    if near:
        dofs = moving()
        msg = (
            f"near-mechanism (scaled condition ~{growth:.2g}"
            + (f", pivot ratio {worst:.2g} > {warn_ratio:.0g}" if worst else "")
            + "): the weakest DOFs are "
            + describe_dofs(dofs, limit=10, ids=ids)
            + "; check supports, releases and weak springs"
        )
        if strict:
            raise _unstable("unstable model: " + msg, dofs, ids)
        warnings.warn(msg, NearMechanismWarning, stacklevel=3)


def weakest_dofs(fac: Factorization, dm: DofMap, ids: np.ndarray, limit: int = 10) -> str:
    """'node 11 uy, node 12 uz' of the weakest mode of a factorised matrix."""
    x, _ = inverse_iteration(fac)
    m = np.flatnonzero(np.abs(x) > 0.1)
    return describe_dofs(_free_to_node_dof(dm, m[np.argsort(-np.abs(x[m]))]), limit, ids)


def check_displacements(
    frame: Frame, name: str, u: np.ndarray, strict: bool = False, bound: float = DISPLACEMENT_BOUND
) -> None:
    """Flag a translation above ``bound`` times the model size (bounding-box
    diagonal): LargeDisplacementWarning, or UnstableModelError with ``strict``."""
    x = frame.nodes
    size = float(np.linalg.norm(x.max(axis=0) - x.min(axis=0))) if len(x) else 0.0
    t = np.linalg.norm(np.asarray(u).reshape(-1, 6)[:, :3], axis=1)
    if not t.size or size <= 0:
        return
    k = int(np.argmax(t))
    if t[k] > bound * size:
        node = int(frame.ids[k])
        msg = (
            f"{name}: node {node} moves {t[k]:.3g} m, more than {bound:g} x the model size "
            f"{size:.3g} m; a linear analysis is not valid there (a near-mechanism, weak "
            "springs or too large loads?)"
        )
        if strict:
            raise UnstableModelError("unstable model: " + msg, nodes=[k], dofs=[], node_ids=[node])
        warnings.warn(msg, LargeDisplacementWarning, stacklevel=3)
