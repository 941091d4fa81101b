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
   moving DOFs.
Every failure raises UnstableModelError naming 0-based nodes and DOFs.
"""

from __future__ import annotations

import numpy as np

from .assembly import DofMap
from .errors import UnstableModelError, describe_dofs
from .model import Frame
from .solvers import Factorization, factorize

__all__ = [
    "check_before_factorization",
    "check_factorization",
    "inverse_iteration",
    "DEFAULT_MAX_RATIO",
    "DEFAULT_MAX_CONDITION",
]

DEFAULT_MAX_RATIO = 1e9
DEFAULT_MAX_CONDITION = 1e12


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
    if lonely.size:
        raise UnstableModelError(
            f"unstable model: {lonely.size} node(s) without elements have free DOFs: "
            f"nodes {lonely[:20].tolist()}",
            nodes=lonely.tolist(),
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
                parts.append(f"nodes {nodes[:10].tolist()}" + (" ..." if nodes.size > 10 else ""))
            raise UnstableModelError(
                f"unstable model: {len(bad)} part(s) have no support: " + "; ".join(parts),
                nodes=nodes_all,
            )
    d = K.diagonal()
    scale = np.abs(d).max() if d.size else 0.0
    zero = np.flatnonzero(~(np.abs(d) > 1e-14 * scale))
    if zero.size:
        dofs = _free_to_node_dof(dm, zero)
        raise UnstableModelError(
            "unstable model: free DOF(s) with zero stiffness: " + describe_dofs(dofs),
            nodes=sorted({a for a, _ in dofs}),
            dofs=dofs,
        )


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
) -> None:
    """Mechanism test after factorisation; raise UnstableModelError naming DOFs.

    Always: two steps of inverse iteration on the diagonally scaled matrix; a
    growth above ``max_condition`` (scaled condition number) means a
    mechanism. If the factorisation provided pivots (``pivot_ratio``), also
    the pivot-ratio test diag(K)_i / pivot_i > ``max_ratio``. The DOFs named
    are those that move in the mechanism (the inverse-iteration vector).
    """
    if fac.singular:
        import scipy.sparse as sp

        K = fac.K
        reg = K + sp.diags(1e-10 * np.abs(K.diagonal())).tocsc()
        f2 = factorize(reg.tocsc(), backend="superlu", pivots=False)
        dofs = _free_to_node_dof(dm, _mechanism_dofs(f2))
        raise UnstableModelError(
            "unstable model: singular stiffness matrix, mechanism moving "
            + (describe_dofs(dofs) if dofs else "unidentified DOFs"),
            nodes=sorted({a for a, _ in dofs}),
            dofs=dofs,
        )
    _, growth = inverse_iteration(fac)
    ratio = fac.pivot_ratio
    worst = float(np.nanmax(ratio)) if not np.all(np.isnan(ratio)) else 0.0
    if growth > max_condition or worst > max_ratio:
        dofs = _free_to_node_dof(dm, _mechanism_dofs(fac))
        raise UnstableModelError(
            f"unstable model: mechanism (scaled condition ~{growth:.2g}"
            + (f", pivot ratio {worst:.2g}" if worst else "")
            + ") moving "
            + describe_dofs(dofs),
            nodes=sorted({a for a, _ in dofs}),
            dofs=dofs,
        )
