"""Model validity checks before analysis (thesis 7.5 'model validity checking')."""

from __future__ import annotations

import numpy as np

from cellwall.formats.errors import InputError
from cellwall.formats.model import Model

# up to this many nodes, a projection screen spares the k-d tree (beyond, chance gaps
# below the tolerance become likely: some (n^2 tol / size) of them)
SCREEN_NODES = 20_000
# a direction of irrational slopes: no two points of a regular lattice share a projection
_DIRECTION = np.array([1.0, 2.0**0.5, 3.0**0.5]) / 6.0**0.5


def may_coincide(xyz: np.ndarray, tol: float) -> bool:
    """False when no two points (n, 3) can be within ``tol``: their projections on one
    generic direction, sorted, are all more than ``tol`` apart (two points within ``tol``
    project within ``tol``). True when some might be; a k-d tree then finds the pairs."""
    s = np.sort(xyz @ _DIRECTION)
    margin = tol + 1e-9 * max(1.0, float(np.abs(s).max(initial=0.0)))  # round-off
    return not bool((np.diff(s) > margin).all())


def check_model(
    model: Model,
    tol: float = 1e-6,
    short: float = 0.1,
    long: float = 10.0,
    source: str | None = None,
):
    """Refuse what would make the analysis meaningless; return warnings for the rest.

    Refused: what :func:`cellwall.formats.validate.check_analysis` finds (named
    ``source: [table] row N``), coincident nodes (closer than ``tol`` m), repeated lines,
    nodes with no line, parts of the lattice without any support. Warned: lines shorter
    than ``short`` or longer than ``long`` times the median line length.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    from cellwall.formats.validate import require_analysable

    require_analysable(model, source)
    ids = model.nodes["id"]
    xyz = model.xyz
    warnings: list[str] = []
    pairs = []
    if len(xyz) > 1 and (len(xyz) > SCREEN_NODES or may_coincide(xyz, tol)):
        from scipy.spatial import cKDTree

        pairs = cKDTree(xyz).query_pairs(tol, output_type="ndarray")
    if len(pairs):
        a, b = ids[pairs[0]]
        raise InputError(
            f"{len(pairs)} pairs of coincident nodes (e.g. {a} and {b} closer than {tol:g} m); "
            f"merge them with cw-convert --merge {tol:g}",
            source,
        )
    ends = model.line_nodes()
    key = np.sort(ends, axis=1)
    uniq, count = np.unique(key, axis=0, return_counts=True)
    if (count > 1).any():
        i, j = ids[uniq[np.flatnonzero(count > 1)[0]]]
        raise InputError(
            f"{int((count - 1).sum())} repeated lines (e.g. between nodes {i} and {j}); "
            f"drop them with cw-convert --merge",
            source,
        )
    used = np.zeros(len(ids), bool)
    used[ends.ravel()] = True
    if not used.all():
        lone = ids[~used]
        raise InputError(
            f"{len(lone)} nodes have no line (e.g. {', '.join(map(str, lone[:5]))}); "
            f"remove them (cw-mesh clean) before the analysis",
            source,
        )
    length = model.line_lengths()
    med = float(np.median(length))
    for what, mask in (("shorter", length < short * med), ("longer", length > long * med)):
        if mask.any():
            k = int(np.flatnonzero(mask)[0])
            f = short if what == "shorter" else long
            warnings.append(
                f"{int(mask.sum())} lines {what} than {f:g} x the median length {med:.3f} m "
                f"(e.g. line {model.lines['id'][k]}, {length[k]:.3f} m)"
            )
    n = len(ids)
    g = coo_matrix((np.ones(len(ends)), (ends[:, 0], ends[:, 1])), shape=(n, n))
    ncomp, label = connected_components(g, directed=False)
    sup = model.tables.get("supports")
    supported = np.zeros(n, bool)
    if sup is not None and len(sup):
        rows = model.node_index(sup["node"])
        supported[rows] = np.array([c != "000000" for c in sup["dofs"].astype(str).tolist()])
        for c in ("kx", "ky", "kz", "krx", "kry", "krz"):  # springs are supports too
            if c in sup:
                supported[rows] |= np.nan_to_num(np.asarray(sup[c], float)) != 0
    held = np.zeros(ncomp, bool)
    held[label[supported]] = True
    if not held.all():
        free = np.flatnonzero(~held)
        part = np.flatnonzero(label == free[0])
        raise InputError(
            f"{len(free)} part(s) of the lattice have no support (no fixed DOF, no "
            f"spring; e.g. the {len(part)} nodes "
            f"{', '.join(map(str, ids[part][:5]))}{'...' if len(part) > 5 else ''})",
            source,
        )
    return warnings
