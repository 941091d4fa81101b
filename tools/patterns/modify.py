"""Modifications of a 2-D pattern on a selection (thesis 6.3, 8.1.3) and cleaning.

- :func:`insert_triangles`: cut out the selected vertices of a hexagon grid; each becomes
  a triangle (a k-gon at a k-valent node) with corners at ``cut`` of the way along its
  lines (6.3.1).
- :func:`double_up`: subdivide the selected cells into smaller hexagons (the fractal
  feature of 6.3.2): the cell is fanned from its centroid and hexagons are built at the
  thirds of the fan triangles, so a regular hexagon of edge a gets hexagons of edge a/3.
- :func:`combine`: the selected part of the Delaunay triangulation of the Voronoi sites
  added to the Voronoi pattern (8.1.3); every Delaunay segment is split where it crosses
  its dual Voronoi edge, so no lines cross.
- :func:`collapse_short`: collapse lines shorter than a fraction of the local size.

All take and return plain arrays (points (n, d), lines (m, 2) rows); the cells are traced
again from the lines (:func:`cellwall.tools.patterns.graph.faces`). The first two columns
of the points are the plan of the pattern (the domain's u, v), which orders and orients;
further columns (the mapped x, y, z) are carried along: every new point is an affine
combination of points of one planar face (a point on a line, a cell centroid, thirds of
fan triangles, a site in its cell's plane), so a mapped wall whose cells are planar keeps
them planar.

:func:`added_length_insert`, :func:`added_length_double` and :func:`select_by_budget`
size a selection by the member length it adds (the equal-weight wall thickness follows
from it: t_eq ~ t x L / (L + added), thesis 7.5.2).
"""

from __future__ import annotations

import numpy as np

from .graph import cell_edges, merge_points, unique_edges


def _merge(xy: np.ndarray, lines: np.ndarray, tol: float):
    keep, inv = merge_points(xy, tol)
    return xy[keep], unique_edges(inv[lines])


def insert_triangles(xy, lines, selected: np.ndarray, cut: float = 1.0 / 3.0):
    """Replace each selected node by a polygon with corners at ``cut`` along its lines."""
    lines = np.asarray(lines, np.int64)
    sel = np.zeros(len(xy), bool)
    sel[selected] = True
    ends = np.concatenate([lines[:, 0], lines[:, 1]])
    other = np.concatenate([lines[:, 1], lines[:, 0]])
    lid = np.concatenate([np.arange(len(lines))] * 2)
    hit = sel[ends]
    s, o, li = ends[hit], other[hit], lid[hit]
    newp = xy[s] + cut * (xy[o] - xy[s])
    nid = len(xy) + np.arange(len(s))
    # each line: its selected ends move to the new points
    repl = np.column_stack([lines[:, 0], lines[:, 1]]).copy()
    side = np.concatenate([np.zeros(len(lines), int), np.ones(len(lines), int)])[hit]
    repl[li, side] = nid
    # the polygon around each selected node, in angle order
    d = newp - xy[s]
    ang = np.arctan2(d[:, 1], d[:, 0])
    order = np.lexsort((ang, s))
    ss = s[order]
    first = np.r_[True, ss[1:] != ss[:-1]]
    start = np.maximum.accumulate(np.where(first, np.arange(len(ss)), 0))
    last = np.r_[ss[1:] != ss[:-1], True]
    nxt = np.where(last, start, np.arange(len(ss)) + 1)
    ring = np.column_stack([nid[order], nid[order][nxt]])
    counts = np.bincount(ss, minlength=len(xy))
    ring = ring[counts[ss] >= 3]
    allxy = np.vstack([xy, newp])
    keep_nodes = np.ones(len(allxy), bool)
    keep_nodes[selected] = False
    e = unique_edges(np.vstack([repl, ring]))
    return _compact(allxy, e, keep_nodes)


def _member(rows: np.ndarray, pool: np.ndarray) -> np.ndarray:
    """Mask of the (i, j) rows that occur in ``pool`` (both sorted i < j)."""
    if len(rows) == 0 or len(pool) == 0:
        return np.zeros(len(rows), bool)
    big = int(max(rows.max(), pool.max())) + 1
    return np.isin(rows[:, 0] * big + rows[:, 1], pool[:, 0] * big + pool[:, 1])


def _compact(xy, lines, keep):
    used = np.zeros(len(xy), bool)
    used[lines.ravel()] = True
    used &= keep
    remap = np.cumsum(used) - 1
    ok = used[lines].all(axis=1)
    return xy[used], remap[lines[ok]]


def double_up(xy, lines, offsets, cells, selected: np.ndarray, tol: float):
    """Subdivide the selected cells (rows of ``offsets``) into hexagons of a third size.

    In the plan (2 columns) the fans of neighbouring selected cells are one triangle mesh,
    so a hexagon closes around a vertex the cells share. With mapped columns (more than 2)
    every cell is subdivided on its own (its corners close in its own plane), so a planar
    cell gives planar pieces.
    """
    from .graph import select_rows
    from .hexagons import hexagons

    keep = np.zeros(len(offsets) - 1, bool)
    keep[selected] = True
    off, vals = select_rows(offsets, cells, keep)
    ab, row = cell_edges(off, vals)
    counts = np.diff(off)
    sums = np.column_stack(
        [np.bincount(row, weights=xy[vals, k], minlength=len(counts)) for k in range(xy.shape[1])]
    )
    cen = sums / counts[:, None]
    if xy.shape[1] > 2:  # each cell with its own copies of its vertices
        own, _ = cell_edges(off, np.arange(len(vals)))
        base = len(vals)
        pts = np.vstack([xy[vals], cen])
        tris = np.column_stack([base + row, own[:, 0], own[:, 1]])
    else:
        base = len(xy)
        pts = np.vstack([xy, cen])
        tris = np.column_stack([base + row, ab[:, 0], ab[:, 1]])
    # counter-clockwise fans in the plan
    p0, p1, p2 = pts[tris[:, 0]], pts[tris[:, 1]], pts[tris[:, 2]]
    cr = (p1[:, 0] - p0[:, 0]) * (p2[:, 1] - p0[:, 1]) - (p1[:, 1] - p0[:, 1]) * (
        p2[:, 0] - p0[:, 0]
    )
    tris[cr < 0] = tris[cr < 0][:, [0, 2, 1]]
    hm = hexagons(pts, tris)
    # drop the outlines of the selected cells; they come back cut in thirds
    drop = _member(np.sort(lines, axis=1), np.sort(ab, axis=1))
    allxy = np.vstack([xy, hm.xy])
    e = np.vstack([lines[~drop], len(xy) + hm.lines])
    return _merge(allxy, e, tol)


def combine(xy, lines, offsets, cells, sites: np.ndarray, selected: np.ndarray, on_boundary):
    """Add the Delaunay segments between adjacent selected cells' ``sites`` (k, d: the
    plan u, v first, as ``xy``), each split at its crossing with the shared Voronoi edge
    (the crossing found in the plan, placed on the edge). Returns (xy, lines, skipped)."""
    keep = np.zeros(len(offsets) - 1, bool)
    keep[selected] = True
    keep &= ~on_boundary
    ab, row = cell_edges(offsets, cells)
    m = keep[row]
    ab, row = ab[m], row[m]
    key = np.sort(ab, axis=1)
    o = np.lexsort((key[:, 1], key[:, 0]))
    key, row = key[o], row[o]
    pair = np.flatnonzero((key[1:] == key[:-1]).all(axis=1))
    e = key[pair]
    ra, rb = row[pair], row[pair + 1]
    sa, sb = sites[ra, :2], sites[rb, :2]
    p, q = xy[e[:, 0], :2], xy[e[:, 1], :2]
    r, s = sb - sa, q - p
    den = r[:, 0] * s[:, 1] - r[:, 1] * s[:, 0]
    qp = p - sa
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (qp[:, 0] * s[:, 1] - qp[:, 1] * s[:, 0]) / den
        w = (qp[:, 0] * r[:, 1] - qp[:, 1] * r[:, 0]) / den
    ok = (np.abs(den) > 1e-15) & (t > 1e-9) & (t < 1 - 1e-9) & (w > 1e-9) & (w < 1 - 1e-9)
    e, ra, rb, w = e[ok], ra[ok], rb[ok], w[ok]
    # on the shared edge (a line of both cells; the same point as on the site segment in
    # the plan)
    x = xy[e[:, 0]] + w[:, None] * (xy[e[:, 1]] - xy[e[:, 0]])
    n = len(xy)
    used_sites = np.unique(np.concatenate([ra, rb]))
    site_node = np.full(len(offsets) - 1, -1, np.int64)
    site_node[used_sites] = n + np.arange(len(used_sites))
    xnode = n + len(used_sites) + np.arange(len(x))
    allxy = np.vstack([xy, sites[used_sites], x])
    drop = _member(np.sort(lines, axis=1), e)
    new = np.vstack(
        [
            lines[~drop],
            np.column_stack([e[:, 0], xnode]),
            np.column_stack([xnode, e[:, 1]]),
            np.column_stack([site_node[ra], xnode]),
            np.column_stack([xnode, site_node[rb]]),
        ]
    )
    return allxy, unique_edges(new), int((~ok).sum())


def sites_in_cell_planes(
    xyz: np.ndarray, uv: np.ndarray, offsets, cells, site_uv: np.ndarray
) -> np.ndarray:
    """3-D positions (k, 3) of the cells' sites given in the plan (k, 2): the affine map
    from the cell's vertex plan coordinates to their 3-D positions (least squares) applied
    to the site, then projected onto the cell's plane (through its vertex mean, normal its
    vector area), so a site lies in the plane of a planar cell."""
    from .graph import cell_edges

    counts = np.diff(offsets)
    row = np.repeat(np.arange(len(counts)), counts)
    a = np.column_stack([uv[cells], np.ones(len(cells))])  # (v, 3)
    ata = np.zeros((len(counts), 3, 3))
    atx = np.zeros((len(counts), 3, 3))
    np.add.at(ata, row, a[:, :, None] * a[:, None, :])
    np.add.at(atx, row, a[:, :, None] * xyz[cells][:, None, :])
    ata += 1e-12 * np.trace(ata, axis1=1, axis2=2)[:, None, None] * np.eye(3)
    coef = np.linalg.solve(ata, atx)  # (c, 3, 3): [u v 1] -> xyz
    s = np.column_stack([site_uv, np.ones(len(site_uv))])
    p = np.einsum("ck,ckj->cj", s, coef)
    mean = np.zeros((len(counts), 3))
    np.add.at(mean, row, xyz[cells])
    mean /= counts[:, None]
    ab, erow = cell_edges(offsets, cells)
    va = np.zeros((len(counts), 3))
    np.add.at(va, erow, np.cross(xyz[ab[:, 0]], xyz[ab[:, 1]]))
    n = va / np.maximum(np.linalg.norm(va, axis=1, keepdims=True), 1e-300)
    return p - ((p - mean) * n).sum(axis=1, keepdims=True) * n


def added_length_insert(xy, lines, nodes: np.ndarray, cut: float = 1.0 / 3.0) -> np.ndarray:
    """Member length (m) that cutting out each of ``nodes`` adds: the polygon of points
    ``cut`` along its lines (in angle order in the plan) less ``cut`` of every line."""
    lines = np.asarray(lines, np.int64)
    ends = np.concatenate([lines[:, 0], lines[:, 1]])
    other = np.concatenate([lines[:, 1], lines[:, 0]])
    pos = np.full(len(xy), -1)
    pos[nodes] = np.arange(len(nodes))
    hit = pos[ends] >= 0
    s, o = ends[hit], other[hit]
    d = xy[o] - xy[s]
    cutlen = cut * np.linalg.norm(d, axis=1)
    ang = np.arctan2(d[:, 1], d[:, 0])
    order = np.lexsort((ang, s))
    ss, pts = s[order], (xy[s] + cut * d)[order]
    first = np.r_[True, ss[1:] != ss[:-1]]
    start = np.maximum.accumulate(np.where(first, np.arange(len(ss)), 0))
    last = np.r_[ss[1:] != ss[:-1], True]
    nxt = np.where(last, start, np.arange(len(ss)) + 1)
    side = np.linalg.norm(pts[nxt] - pts, axis=1)
    counts = np.bincount(ss, minlength=len(xy))
    side[counts[ss] < 3] = 0.0
    out = np.bincount(pos[ss], weights=side, minlength=len(nodes))
    out -= np.bincount(pos[s], weights=cutlen, minlength=len(nodes))
    return out


def added_length_double(xy, offsets, cells, selected: np.ndarray) -> np.ndarray:
    """Member length (m) that doubling up each selected cell adds: a third of its outline
    (the corner cuts of the fan triangles) plus the spokes from its centroid to its
    vertices (their middle thirds and the cuts beside them); 8 a for a regular hexagon of
    edge a."""
    from .graph import cell_edges, select_rows

    keep = np.zeros(len(offsets) - 1, bool)
    keep[selected] = True
    off, vals = select_rows(offsets, cells, keep)
    counts = np.diff(off)
    row = np.repeat(np.arange(len(counts)), counts)
    cen = (
        np.column_stack(
            [
                np.bincount(row, weights=xy[vals, k], minlength=len(counts))
                for k in range(xy.shape[1])
            ]
        )
        / counts[:, None]
    )
    ab, erow = cell_edges(off, vals)
    outline = np.bincount(erow, np.linalg.norm(xy[ab[:, 1]] - xy[ab[:, 0]], axis=1), len(counts))
    spokes = np.bincount(row, np.linalg.norm(xy[vals] - cen[row], axis=1), len(counts))
    return outline / 3.0 + spokes


def select_by_budget(score: np.ndarray, added: np.ndarray, budget: float) -> np.ndarray:
    """Mask of the items of highest ``score`` whose ``added`` lengths (m) sum to
    ``budget`` (m): in order of score, items are taken while the sum stays within the
    budget or is nearer to it with the item than without."""
    order = np.argsort(-score, kind="stable")
    total = np.cumsum(added[order])
    before = total - added[order]
    take = (total <= budget) | (np.abs(total - budget) < np.abs(before - budget))
    # a prefix: stop at the first item not taken
    n = int(np.argmin(take)) if not take.all() else len(take)
    mask = np.zeros(len(score), bool)
    mask[order[:n]] = True
    return mask


def collapse_short(
    xy,
    lines,
    offsets,
    cells,
    local: np.ndarray,
    frac: float,
    rank: np.ndarray,
    passes: int = 20,
):
    """Collapse lines shorter than ``frac`` x ``local`` (per node, m) onto one node.

    In each pass a set of short lines without shared nodes is collapsed (each the
    shortest at both its ends); the kept node is the one of higher ``rank`` (boundary
    corners > boundary > interior) at its place, or the midpoint of equals. Lines and
    cells are renumbered; zero-length, repeated lines and cells with fewer than 3
    vertices dropped. Returns (xy, lines, offsets, cells, node map old->new, collapsed).
    """
    xy = xy.copy()
    n0 = len(xy)
    total_map = np.arange(n0)
    collapsed = 0
    for _ in range(passes):
        a, b = lines[:, 0], lines[:, 1]
        L = np.hypot(*(xy[a] - xy[b]).T)
        loc = np.minimum(local[a], local[b])
        short = np.flatnonzero(L < frac * loc)
        if len(short) == 0:
            break
        # a matching: each short line that is the shortest short line at both its ends
        # (ties to the lower index), so no node takes part in two collapses
        ends = np.concatenate([a[short], b[short]])
        lid = np.concatenate([short, short])
        o = np.lexsort((lid, L[lid], ends))
        first = np.r_[True, ends[o][1:] != ends[o][:-1]]
        best = np.full(len(xy), -1)
        best[ends[o][first]] = lid[o][first]
        cand = short[(best[a[short]] == short) & (best[b[short]] == short)]
        i, j = a[cand], b[cand]
        swap = rank[j] > rank[i]
        i, j = np.where(swap, j, i), np.where(swap, i, j)
        mid = rank[i] == rank[j]
        xy[i[mid]] = 0.5 * (xy[i[mid]] + xy[j[mid]])
        mp = np.arange(len(xy))
        mp[j] = i
        lines = mp[lines]
        lines = unique_edges(lines)
        cells = mp[cells]
        total_map = mp[total_map]
        collapsed += len(cand)
        offsets, cells = _dedupe_cells(offsets, cells)
    return xy, lines, offsets, cells, total_map, collapsed


def _dedupe_cells(offsets, cells):
    from .graph import select_rows

    counts = np.diff(offsets)
    row = np.repeat(np.arange(len(counts)), counts)
    idx = np.arange(len(cells))
    pos = idx - offsets[row]
    prev = np.where(pos == 0, offsets[row + 1] - 1, idx - 1)
    dup = (cells == cells[prev]) & (counts[row] > 1)
    vals = cells[~dup]
    c2 = np.bincount(row[~dup], minlength=len(counts))
    off = np.zeros(len(counts) + 1, np.int64)
    np.cumsum(c2, out=off[1:])
    return select_rows(off, vals, c2 >= 3)
