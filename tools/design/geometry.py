"""Geometric quantities the loads need: cell areas, spans, tributary shares, edge order."""

from __future__ import annotations

import numpy as np

from cellwall.formats.model import Model, Ragged


def cell_vector_areas(xyz: np.ndarray, cells: Ragged, node_row: np.ndarray) -> np.ndarray:
    """Vector area (m2) of every cell; its norm is the area of a planar polygon.

    ``node_row`` maps the cells' vertex ids to rows of ``xyz`` (same length as
    ``cells.values``). Uses the shoelace sum 1/2 sum p_k x p_{k+1}, exact for planar cells.
    """
    p = xyz[node_row]
    nxt = np.arange(len(p)) + 1
    last = cells.offsets[1:] - 1
    nxt[last] = cells.offsets[:-1]
    cross = np.cross(p, p[nxt])
    out = np.zeros((len(cells), 3))
    np.add.at(out, cells.row_ids(), cross)
    return 0.5 * out


def cell_edge_spans(xyz: np.ndarray, cells: Ragged, node_row: np.ndarray) -> np.ndarray:
    """Longest edge (m) of every cell: the largest distance between adjacent supports."""
    p = xyz[node_row]
    nxt = np.arange(len(p)) + 1
    nxt[cells.offsets[1:] - 1] = cells.offsets[:-1]
    d = np.linalg.norm(p[nxt] - p, axis=1)
    out = np.zeros(len(cells))
    np.maximum.at(out, cells.row_ids(), d)
    return out


def cell_diameters(xyz: np.ndarray, cells: Ragged, node_row: np.ndarray) -> np.ndarray:
    """Largest vertex-to-vertex distance (m) of every cell."""
    out = np.zeros(len(cells))
    p = xyz[node_row]
    for k in range(len(cells)):
        q = p[cells.offsets[k] : cells.offsets[k + 1]]
        out[k] = np.sqrt(((q[:, None, :] - q[None, :, :]) ** 2).sum(-1)).max()
    return out


def node_facade_areas(model: Model) -> np.ndarray:
    """Facade area per node (m2): each cell's area shared equally among its vertices."""
    cells: Ragged = model.cells["nodes"]
    rows = model.node_index(cells.values)
    area = np.linalg.norm(cell_vector_areas(model.xyz, cells, rows), axis=1)
    share = np.repeat(area / cells.counts, cells.counts)
    out = np.zeros(len(model.nodes))
    np.add.at(out, rows, share)
    return out


def node_mean_line_length(model: Model) -> np.ndarray:
    """Mean length (m) of the lines meeting at each node (0 for a node with none)."""
    ends = model.line_nodes()
    n = len(model.nodes)
    tot = np.bincount(ends.ravel(), np.repeat(model.line_lengths(), 2), minlength=n)
    cnt = np.bincount(ends.ravel(), minlength=n)
    return np.divide(tot, cnt, out=np.zeros_like(tot), where=cnt > 0)


def consistent_cell_signs(cells: Ragged, rows: np.ndarray) -> np.ndarray:
    """+1/-1 per cell so that neighbouring cells run their shared edge in opposite senses.

    Walks the cell adjacency (cells sharing an edge) breadth first from each part's
    first cell; the first cell of each part keeps its orientation.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import breadth_first_order

    nxt = np.arange(len(rows)) + 1
    nxt[cells.offsets[1:] - 1] = cells.offsets[:-1]
    a, b = rows, rows[nxt]
    cell = cells.row_ids()
    key = np.minimum(a, b) * (rows.max() + 1) + np.maximum(a, b)
    order = np.argsort(key, kind="stable")
    k = key[order]
    same = np.flatnonzero(k[1:] == k[:-1])  # pairs of half-edges on one edge
    e1, e2 = order[same], order[same + 1]
    c1, c2 = cell[e1], cell[e2]
    agree = a[e1] != a[e2]  # opposite senses: consistently oriented already
    n = len(cells)
    sign = np.zeros(n, np.int8)
    if not len(same):
        return np.ones(n, np.int8)
    w = np.where(agree, 1, 2)
    g = coo_matrix(
        (np.concatenate([w, w]), (np.concatenate([c1, c2]), np.concatenate([c2, c1]))), shape=(n, n)
    ).tocsr()
    for start in range(n):
        if sign[start]:
            continue
        nodes, pred = breadth_first_order(g, start, directed=False)
        sign[start] = 1
        for v in nodes[1:]:
            p = pred[v]
            sign[v] = sign[p] if g[p, v] == 1 else -sign[p]
    return sign


def node_normals_from_cells(model: Model) -> np.ndarray:
    """Unit normals at nodes: the sum of the vector areas of the cells around each node,
    the cells first oriented consistently (see :func:`consistent_cell_signs`)."""
    cells: Ragged = model.cells["nodes"]
    rows = model.node_index(cells.values)
    va = cell_vector_areas(model.xyz, cells, rows)
    va *= consistent_cell_signs(cells, rows)[:, None]
    # outward: away from the wall's middle, in plan (no preference for a flat wall)
    centre = np.zeros((len(cells), 3))
    np.add.at(centre, cells.row_ids(), model.xyz[rows])
    centre /= cells.counts[:, None]
    away = centre - model.xyz.mean(axis=0)
    away[:, 2] = 0
    if np.sum(va * away) < 0:
        va = -va
    acc = np.zeros((len(model.nodes), 3))
    np.add.at(acc, rows, np.repeat(va, cells.counts, axis=0))
    n = np.linalg.norm(acc, axis=1, keepdims=True)
    return np.divide(acc, n, out=np.zeros_like(acc), where=n > 0)


def order_along_edge(model: Model, mask: np.ndarray) -> np.ndarray:
    """Row indices of the masked nodes in sequence along their edge.

    Uses the unfolded length ``u`` when the nodes carry it (or x in a 2-D domain model);
    otherwise walks the minimum spanning tree of the nodes from one end to the other.
    """
    rows = np.flatnonzero(mask)
    if len(rows) < 3:
        key = model.nodes["u"][rows] if "u" in model.nodes else model.nodes["x"][rows]
        return rows[np.argsort(key, kind="stable")]
    if "u" in model.nodes:
        return rows[np.argsort(model.nodes["u"][rows], kind="stable")]
    if model.meta.get("space") == "domain":
        return rows[np.argsort(model.nodes["x"][rows], kind="stable")]
    from scipy.sparse.csgraph import breadth_first_order, minimum_spanning_tree
    from scipy.spatial import distance_matrix

    p = model.xyz[rows]
    tree = minimum_spanning_tree(distance_matrix(p, p))
    tree = tree + tree.T
    order, _ = breadth_first_order(tree, 0, directed=False)
    far = order[-1]
    order, _ = breadth_first_order(tree, far, directed=False)
    # start at the end nearest the lowest x (left) for a stable direction
    if p[order[-1], 0] < p[order[0], 0]:
        order = order[::-1]
    return rows[order]


def tributary_lengths(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Along an ordered chain: cumulative length at each point and its tributary length.

    The tributary length of a point is half of each neighbouring segment (m).
    """
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    trib = np.zeros(len(points))
    trib[:-1] += seg / 2
    trib[1:] += seg / 2
    return s, trib
