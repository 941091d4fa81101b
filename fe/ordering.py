"""Fill-reducing node ordering by geometric nested dissection.

For lattices on a surface (essentially two-dimensional graphs) nested
dissection keeps the factor of K small: nodes are split recursively at the
median of the longest coordinate extent, the nodes of one half adjacent to
the other half form the separator, and separators are ordered last.
"""

from __future__ import annotations

import numpy as np

__all__ = ["nested_dissection", "dissection_blocks", "dof_blocks"]


def nested_dissection(xyz: np.ndarray, edges: np.ndarray, leaf: int = 48) -> np.ndarray:
    """Node order (n,) for nodes xyz (n,3) connected by edges (m,2)."""
    return dissection_blocks(xyz, edges, leaf)[0]


def dissection_blocks(
    xyz: np.ndarray, edges: np.ndarray, leaf: int = 48
) -> tuple[np.ndarray, np.ndarray]:
    """Node order (n,) and the sorted positions in it where a leaf or a separator
    starts (the blocks of :mod:`cellwall.fe.multifrontal`)."""
    xyz = np.asarray(xyz, dtype=float)
    n = len(xyz)
    edges = np.asarray(edges, dtype=np.int64)
    edges = edges[edges[:, 0] != edges[:, 1]]
    out = np.empty(n, dtype=np.int64)
    # stack items: (nodes, edges within nodes, slot start); each part fills
    # out[start : start + len(nodes)] with its own order
    stack = [(np.arange(n), edges, 0)]
    in_a = np.zeros(n, dtype=bool)
    in_sep = np.zeros(n, dtype=bool)
    starts = []
    while stack:
        nodes, e, start = stack.pop()
        k = len(nodes)
        starts.append(start)
        if k <= leaf or len(e) == 0:
            out[start : start + k] = nodes
            continue
        c = xyz[nodes]
        axis = int(np.argmax(c.max(axis=0) - c.min(axis=0)))
        med = np.median(c[:, axis])
        a_mask = c[:, axis] <= med
        if a_mask.all() or not a_mask.any():
            out[start : start + k] = nodes
            continue
        starts.pop()  # an interior part: its own block is the separator
        in_a[nodes] = a_mask
        ea, eb = in_a[e[:, 0]], in_a[e[:, 1]]
        cross = ea != eb
        sep_nodes = np.unique(np.where(ea[cross], e[cross, 0], e[cross, 1]))
        in_sep[sep_nodes] = True
        a_nodes = nodes[a_mask & ~in_sep[nodes]]
        b_nodes = nodes[~a_mask]
        keep_a = ea & eb & ~in_sep[e[:, 0]] & ~in_sep[e[:, 1]]
        keep_b = ~ea & ~eb
        in_a[nodes] = False
        in_sep[sep_nodes] = False
        s0 = start + len(a_nodes) + len(b_nodes)
        out[s0 : start + k] = sep_nodes
        starts.append(s0)
        stack.append((b_nodes, e[keep_b], start + len(a_nodes)))
        stack.append((a_nodes, e[keep_a], start))
    return out, np.unique(np.asarray(starts, dtype=np.int64))


def dof_blocks(free: np.ndarray, order: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """Block boundaries in free-DOF numbers (b+1,) of node blocks ``starts`` (positions
    in the node ``order``), for DOFs numbered node by node in that order; ``free``
    (6n,) or (n, 6) marks the free DOFs. Blocks without a free DOF vanish."""
    count = np.asarray(free, dtype=bool).reshape(-1, 6)[order].sum(axis=1)
    first = np.concatenate([[0], np.cumsum(count)])
    return np.unique(np.concatenate([first[starts], [0, first[-1]]]))
