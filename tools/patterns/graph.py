"""Planar graph helpers on arrays: merging coincident points, unique edges, the faces
(cells) of a planar line graph, and clipped Delaunay triangles."""

from __future__ import annotations

import numpy as np


def merge_points(xy: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Merge points closer than ``tol``: returns (kept row indices, inverse map) with each
    cluster represented by its first row."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    n = len(xy)
    if n == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    pairs = cKDTree(xy).query_pairs(tol, output_type="ndarray")
    if len(pairs) == 0:
        return np.arange(n), np.arange(n)
    g = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, lab = connected_components(g, directed=False)
    first = np.full(lab.max() + 1, n, dtype=np.int64)
    np.minimum.at(first, lab, np.arange(n))
    # renumber clusters by their first row so the kept order follows the input
    order = np.argsort(first, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return first[order], rank[lab]


def merge_rounded(xy: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Merge points that round to the same ``tol`` grid cell (fast; meant for copies of
    one computed point, which agree to far better than ``tol``). Returns (kept rows,
    inverse map) like :func:`merge_points`."""
    if len(xy) == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    q = np.round((xy - xy.min(axis=0)) / tol).astype(np.int64)
    key = q[:, 0] * (int(q[:, 1].max()) + 1) + q[:, 1]
    _, first, inv = np.unique(key, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return first[order], rank[inv.ravel()]


def unique_edges(edges: np.ndarray) -> np.ndarray:
    """Undirected edges without repeats or loops, sorted (i < j), in first-seen order."""
    e = np.sort(np.asarray(edges, np.int64).reshape(-1, 2), axis=1)
    e = e[e[:, 0] != e[:, 1]]
    if len(e) == 0:
        return e
    _, first = np.unique(e[:, 0] * (int(e.max()) + 1) + e[:, 1], return_index=True)
    return e[np.sort(first)]


def cell_edges(offsets: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The closed-polygon edges (a, b) of ragged cells and the cell of each edge."""
    counts = np.diff(offsets)
    row = np.repeat(np.arange(len(counts)), counts)
    pos = np.arange(len(values)) - offsets[row]
    nxt = np.where(pos + 1 < counts[row], np.arange(len(values)) + 1, offsets[row])
    return np.column_stack([values, values[nxt]]), row


def triangle_edges(tris: np.ndarray) -> np.ndarray:
    return unique_edges(np.vstack([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]))


def faces(xy: np.ndarray, edges: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The bounded faces of a planar straight-line graph, counter-clockwise.

    Returns ragged (offsets, vertex rows). Each face is traced with the face on the left
    of its half-edges; faces of zero or negative area (the outer boundary of each
    connected part) are dropped.
    """
    e = unique_edges(edges)
    m = len(e)
    if m == 0:
        return np.zeros(1, np.int64), np.zeros(0, np.int64)
    src = np.concatenate([e[:, 0], e[:, 1]])
    dst = np.concatenate([e[:, 1], e[:, 0]])
    twin = np.concatenate([np.arange(m, 2 * m), np.arange(m)])
    d = xy[dst] - xy[src]
    ang = np.arctan2(d[:, 1], d[:, 0])
    order = np.lexsort((ang, src))
    pos = np.empty(2 * m, np.int64)
    pos[order] = np.arange(2 * m)
    s_sorted = src[order]
    gstart = np.searchsorted(s_sorted, s_sorted, side="left")
    gend = np.searchsorted(s_sorted, s_sorted, side="right")
    # clockwise predecessor of the twin around the head vertex
    p = pos[twin]
    pp = np.where(p - 1 >= gstart[p], p - 1, gend[p] - 1)
    nxt = order[pp]
    offsets, seq = cycles(nxt)
    verts = src[seq]
    area = polygon_areas(xy, offsets, verts)
    keep = area > 1e-12 * max(float(np.ptp(xy, axis=0).max()), 1e-300) ** 2
    return select_rows(offsets, verts, keep)


def cycles(nxt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The cycles of the permutation ``nxt`` as ragged (offsets, members in order), each
    starting at its smallest member (list ranking by pointer doubling, no Python loop per
    element)."""
    h = len(nxt)
    # smallest member of each element's cycle by pointer doubling: after k rounds the
    # minimum over the next 2^k members, so the whole cycle once 2^k >= h
    low, jump = np.arange(h), np.asarray(nxt)
    for _ in range(max(int(h - 1).bit_length(), 0)):
        low = np.minimum(low, low[jump])
        jump = jump[jump]
    head, lab = np.unique(low, return_inverse=True)  # cycles numbered by smallest member
    lab = lab.ravel()
    ncyc = len(head)
    last = nxt == head[lab]
    succ = np.where(last, np.arange(h), nxt)
    dist = (~last).astype(np.int64)
    while True:
        ns = succ[succ]
        dist = dist + dist[succ]
        if np.array_equal(ns, succ):
            break
        succ = ns
    length = np.bincount(lab, minlength=ncyc)
    rank = length[lab] - 1 - dist
    seq = np.lexsort((rank, lab))
    offsets = np.zeros(ncyc + 1, np.int64)
    np.cumsum(length, out=offsets[1:])
    return offsets, seq


def select_rows(offsets: np.ndarray, values: np.ndarray, keep: np.ndarray):
    """The ragged rows where ``keep`` is True."""
    counts = np.diff(offsets)
    row = np.repeat(np.arange(len(counts)), counts)
    vals = values[keep[row]]
    off = np.zeros(int(keep.sum()) + 1, np.int64)
    np.cumsum(counts[keep], out=off[1:])
    return off, vals


def polygon_areas(xy: np.ndarray, offsets: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Signed shoelace area of each ragged polygon (m2)."""
    ab, row = cell_edges(offsets, values)
    a, b = ab[:, 0], ab[:, 1]
    cross = xy[a, 0] * xy[b, 1] - xy[b, 0] * xy[a, 1]
    return 0.5 * np.bincount(row, weights=cross, minlength=len(offsets) - 1)


def polygon_centroids(xy: np.ndarray, offsets: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Area centroid of each ragged polygon (falls back to the vertex mean if degenerate)."""
    ab, row = cell_edges(offsets, values)
    a, b = ab[:, 0], ab[:, 1]
    n = len(offsets) - 1
    cross = xy[a, 0] * xy[b, 1] - xy[b, 0] * xy[a, 1]
    area = 0.5 * np.bincount(row, weights=cross, minlength=n)
    cx = np.bincount(row, weights=(xy[a, 0] + xy[b, 0]) * cross, minlength=n)
    cy = np.bincount(row, weights=(xy[a, 1] + xy[b, 1]) * cross, minlength=n)
    counts = np.maximum(np.diff(offsets), 1)
    mean = (
        np.column_stack(
            [
                np.bincount(row, weights=xy[a, 0], minlength=n),
                np.bincount(row, weights=xy[a, 1], minlength=n),
            ]
        )
        / counts[:, None]
    )
    ok = np.abs(area) > 1e-14
    out = mean.copy()
    out[ok] = np.column_stack([cx[ok], cy[ok]]) / (6.0 * area[ok, None])
    return out


def delaunay(xy: np.ndarray, domain=None) -> np.ndarray:
    """Counter-clockwise Delaunay triangles (Qhull) whose centroid lies in ``domain``."""
    from scipy.spatial import Delaunay

    if len(xy) < 3:
        return np.zeros((0, 3), np.int64)
    return kept_triangles(xy, Delaunay(xy).simplices.astype(np.int64), domain)


def kept_triangles(xy: np.ndarray, t: np.ndarray, domain=None) -> np.ndarray:
    """Triangles ``t`` turned counter-clockwise, without the flat ones and those whose
    centroid is outside ``domain``."""
    t = t.copy()
    p0, p1, p2 = xy[t[:, 0]], xy[t[:, 1]], xy[t[:, 2]]
    cr = (p1[:, 0] - p0[:, 0]) * (p2[:, 1] - p0[:, 1]) - (p1[:, 1] - p0[:, 1]) * (
        p2[:, 0] - p0[:, 0]
    )
    t[cr < 0] = t[cr < 0][:, [0, 2, 1]]
    scale = float(np.ptp(xy, axis=0).max())
    keep = np.abs(cr) > 1e-10 * scale**2 / max(len(xy), 1)
    if domain is not None:
        c = (p0 + p1 + p2) / 3.0
        keep &= domain.contains(c)
    return t[keep]
