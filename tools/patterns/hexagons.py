"""Hexagons from triangles at the thirds of the triangle edges (thesis 6.2.2).

In every triangle the six points at the thirds of its edges form a hexagon (the 'PtoH'
feature): three middle thirds and three corner cuts, edge L/3 for an equilateral
triangle of side L, and planar because its vertices lie in the triangle's plane (so build
it on the mapped 3-D triangle grid for glass panels). Around every grid point the corner
cuts close a second family of cells; at a boundary point that cell is closed by the two
outer thirds of the boundary edges and the point itself (the half-hexagon 'Ptohalf_H'
and 'Pto2H' of the boundary). Works in 2-D or 3-D coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .graph import cycles, unique_edges


@dataclass
class HexMesh:
    xy: np.ndarray  # (n, d) node coordinates
    parent: np.ndarray  # (n, 2) the triangle-grid points a node lies between (-1: itself)
    lines: np.ndarray  # (m, 2) node rows
    offsets: np.ndarray
    cells: np.ndarray
    kind: np.ndarray  # per cell: 'tri' (built on a triangle) or 'vertex'


def hexagons(xy: np.ndarray, tris: np.ndarray) -> HexMesh:
    """Hexagon pattern on the triangles ``tris`` (t, 3) (counter-clockwise in the plane of
    the pattern) over points ``xy`` (n, 2 or 3)."""
    xy = np.asarray(xy, float)
    tris = np.asarray(tris, np.int64).reshape(-1, 3)
    t = len(tris)
    half = np.stack([tris, np.roll(tris, -1, axis=1)], axis=-1).reshape(-1, 2)  # (3t, 2)
    key = np.sort(half, axis=1)
    big = int(key.max()) + 1 if len(key) else 1
    ukey, einv = np.unique(key[:, 0] * big + key[:, 1], return_inverse=True)
    edges = np.column_stack([ukey // big, ukey % big])
    einv = einv.ravel()
    m = len(edges)
    uses = np.bincount(einv, minlength=m)
    bnd = uses == 1
    a, b = xy[edges[:, 0]], xy[edges[:, 1]]
    thirds = np.vstack([a + (b - a) / 3.0, a + 2.0 * (b - a) / 3.0])  # rows e and m+e

    # the third of edge e next to grid point p: e if p is the edge's first point else m+e
    def near(p, e):
        return np.where(edges[e, 0] == p, e, m + e)

    e3 = einv.reshape(t, 3)  # edge k of a triangle runs corner k -> corner k+1
    c = tris
    hexv = np.column_stack(
        [
            near(c[:, 0], e3[:, 0]),
            near(c[:, 1], e3[:, 0]),
            near(c[:, 1], e3[:, 1]),
            near(c[:, 2], e3[:, 1]),
            near(c[:, 2], e3[:, 2]),
            near(c[:, 0], e3[:, 2]),
        ]
    )
    # grid points on the boundary become nodes
    bpts = np.unique(edges[bnd].ravel())
    vnode = np.full(len(xy), -1, np.int64)
    vnode[bpts] = 2 * m + np.arange(len(bpts))
    nodes = np.vstack([thirds, xy[bpts]])
    parent = np.vstack([np.vstack([edges, edges]), np.column_stack([bpts, np.full(len(bpts), -1)])])
    # lines: middle thirds, corner cuts, outer thirds of boundary edges
    mid = np.column_stack([np.arange(m), m + np.arange(m)])
    cuts = hexv[:, [1, 2, 3, 4, 5, 0]].reshape(-1, 2)
    be = np.flatnonzero(bnd)
    outer = np.vstack(
        [
            np.column_stack([vnode[edges[be, 0]], be]),
            np.column_stack([m + be, vnode[edges[be, 1]]]),
        ]
    )
    lines = unique_edges(np.vstack([mid, cuts, outer]))
    # vertex cells: directed edges (next-edge third -> previous-edge third) at each corner
    frm = np.concatenate([hexv[:, 2], hexv[:, 4], hexv[:, 0]])  # corners 1, 2, 0
    to = np.concatenate([hexv[:, 1], hexv[:, 3], hexv[:, 5]])
    # boundary edges oriented with the interior on the left: (p -> q) as in its triangle
    hb = half[bnd[einv]]
    eb = einv[bnd[einv]]
    frm = np.concatenate([frm, near(hb[:, 1], eb), vnode[hb[:, 0]]])
    to = np.concatenate([to, vnode[hb[:, 1]], near(hb[:, 0], eb)])
    # (third near q -> q) closes q's cell, (p -> third near p) closes p's cell
    by_from = np.full(len(nodes), -1, np.int64)
    by_from[frm] = np.arange(len(frm))
    nxt = by_from[to]
    ok = nxt >= 0
    if not ok.all():  # a non-manifold fan: drop the open chains
        nxt = np.where(ok, nxt, np.arange(len(frm)))
    off, seq = cycles(nxt)
    vcells = frm[seq]
    counts = np.diff(off)
    good = counts >= 3
    from .graph import select_rows

    off, vcells = select_rows(off, vcells, good)
    offsets = np.concatenate([np.arange(0, 6 * t, 6), 6 * t + off]).astype(np.int64)
    cells = np.concatenate([hexv.ravel(), vcells])
    kind = np.array(["tri"] * t + ["vertex"] * (len(off) - 1), dtype=str)
    # drop nodes no line uses (none in a proper triangulation)
    return HexMesh(nodes, parent, lines, offsets, cells, kind)


def carried_node_columns(model, parent: np.ndarray) -> dict[str, np.ndarray]:
    """The domain coordinates u v and the surface normals nx ny nz of a mapped model,
    carried to the hexagon nodes: rows of ``parent`` (a, b) in the first two thirds of the
    rows lie at 1/3 and 2/3 of the way from a to b, the rest (a, -1) at grid point a."""
    cols = [c for c in ("u", "v", "nx", "ny", "nz") if c in model.nodes]
    if not cols:
        return {}
    n_edge = int((parent[:, 1] >= 0).sum()) // 2
    f = np.zeros(len(parent))
    f[:n_edge] = 1 / 3
    f[n_edge : 2 * n_edge] = 2 / 3
    a = parent[:, 0]
    b = np.where(parent[:, 1] >= 0, parent[:, 1], parent[:, 0])
    out = {}
    for c in cols:
        col = np.asarray(model.nodes[c], float)
        out[c] = col[a] + f * (col[b] - col[a])
    if "nx" in out:
        n = np.column_stack([out["nx"], out["ny"], out["nz"]])
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        out["nx"], out["ny"], out["nz"] = n[:, 0], n[:, 1], n[:, 2]
    return out


def plan_coordinates(model, xyz: np.ndarray) -> np.ndarray:
    """Plan coordinates to orient the triangles of a 3-D model: the domain coordinates
    u v that cw-uvmap keeps, else the principal plane of the nodes."""
    if "u" in model.nodes and "v" in model.nodes:
        return np.column_stack([model.nodes["u"], model.nodes["v"]]).astype(float)
    c = xyz - xyz.mean(axis=0)
    _, _, vt = np.linalg.svd(c, full_matrices=False)
    return c @ vt[:2].T


def inherit_tags(tags: np.ndarray, parent: np.ndarray) -> np.ndarray:
    """Tags of the hex nodes: a grid point keeps its own; a third of an edge gets the
    tags both edge ends share (interior if none)."""
    a, b = parent[:, 0], parent[:, 1]
    out = np.empty(len(parent), dtype=object)
    own = b < 0
    out[own] = tags[a[own]]
    pa, pb = tags[a[~own]], tags[b[~own]]
    pairs, inv = np.unique(np.char.add(np.char.add(pa, "|"), pb), return_inverse=True)
    lab = []
    for pr in pairs.tolist():
        x, y = pr.split("|")
        sx, sy = x.split(","), set(y.split(","))
        common = [t for t in sx if t in sy and t not in ("", "interior")]
        lab.append(",".join(common) or "interior")
    out[~own] = np.asarray(lab, dtype=object)[inv.ravel()]
    return out.astype(str)


def carried_line_vectors(
    parent: np.ndarray,
    lines: np.ndarray,
    xyz: np.ndarray,
    source_lines: np.ndarray,
    source_vectors: np.ndarray,
) -> np.ndarray:
    """Member orientation vectors (m, 3) of the hexagon ``lines``, from those of the
    triangle grid they were cut from.

    ``parent`` is :attr:`HexMesh.parent`, ``source_lines`` (k, 2) the grid's line rows
    and ``source_vectors`` (k, 3) their ``vx vy vz``. A line on a grid edge (a middle
    third, an outer third) takes that edge's vector; a corner cut, between two edges of
    one triangle, the mean of theirs; each made perpendicular to the line and of unit
    length. A line whose edges have no vector gets NaN.
    """
    parent = np.asarray(parent, np.int64)
    lines = np.asarray(lines, np.int64).reshape(-1, 2)
    src = np.sort(np.asarray(source_lines, np.int64).reshape(-1, 2), axis=1)
    big = int(max(parent.max(initial=0), src.max(initial=0))) + 2
    order = np.argsort(src[:, 0] * big + src[:, 1])
    skeys = (src[:, 0] * big + src[:, 1])[order]

    def edge_vectors(nodes: np.ndarray) -> np.ndarray:
        """The vector of the grid edge each node lies on (NaN at a grid point)."""
        pa = np.sort(parent[nodes], axis=1)
        on_edge = pa[:, 0] >= 0
        key = pa[:, 0] * big + pa[:, 1]
        k = np.clip(np.searchsorted(skeys, key), 0, max(len(skeys) - 1, 0))
        found = on_edge & (len(skeys) > 0) & (skeys[k] == key if len(skeys) else False)
        out = np.full((len(nodes), 3), np.nan)
        out[found] = np.asarray(source_vectors, float)[order[k[found]]]
        return out

    va, vb = edge_vectors(lines[:, 0]), edge_vectors(lines[:, 1])
    # the second end's vector turned to the first one's side before the mean
    flip = np.sum(np.nan_to_num(va) * np.nan_to_num(vb), axis=1) < 0
    vb[flip] *= -1
    v = np.nanmean(np.stack([va, vb]), axis=0) if len(lines) else np.zeros((0, 3))
    e = xyz[lines[:, 1]] - xyz[lines[:, 0]]
    e = e / np.linalg.norm(e, axis=1, keepdims=True)
    v = v - np.sum(v * e, axis=1, keepdims=True) * e
    return v / np.linalg.norm(v, axis=1, keepdims=True)
