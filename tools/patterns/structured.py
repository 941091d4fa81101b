"""Structured grids in the unfolded domain (thesis 6.2, 7.7).

- :func:`tri_grid`: the triangular grid of 6.2.1 (grid size rounded to whole divisions,
  rows ("cutting curves") L apart rounded to whole divisions of the height, or
  equilateral rows; alternate rows offset by half a size, optional height increment for
  the wall's lean),
  the edge solution of 6.2.3 and the randomness RSc of 6.2.4.
- :func:`rect_grid`, :func:`brick_grid`: the 'beam-column' and brick-like grids of 7.7
  (the brick-like grid: the beam-column grid with its beams offset between neighbouring
  bays).

All lengths in metres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .domain import Domain
from .graph import faces, merge_points, triangle_edges, unique_edges


@dataclass
class Grid:
    """Points (n, 2), lines (m, 2) and cells (ragged offsets/values) by row index."""

    xy: np.ndarray
    lines: np.ndarray
    offsets: np.ndarray
    cells: np.ndarray
    size: float  # the grid size after rounding (m)
    info: dict


def _tol(domain: Domain) -> float:
    return 1e-7 * domain.scale


def tri_grid(
    domain: Domain,
    size: float = 11.0,
    rsc: float = 0.0,
    seed: int = 0,
    lean: float = 0.0,
    fit_height: bool = False,
    edge_solution: bool = True,
    rows: str = "L",
) -> Grid:
    """Structured triangular grid of size ``size`` (m) over ``domain``.

    The length is divided into round(W/size) equal parts (the size is recalculated from
    them). ``rows`` 'L' (thesis 6.2.1: "the distances between different cutting curves
    were defined by L", rounded to whole divisions of the height): rows H/round(H/size)
    apart, isosceles triangles; 'equilateral': rows s*sqrt(3)/2 apart, or the height
    divided into whole rows of about that with ``fit_height``. ``lean`` (1/m) is the height
    increment: row k gets round(W (1 + lean v_k) / size) divisions. Points within s/3 of
    the upper edge are projected onto it, points between s/3 and s/1.5 are moved down by
    s/3, and the boundary gaps are filled with points about s apart. ``rsc`` moves every
    interior point by a random step in [0, rsc*s] (seeded).
    """
    u0, v0, u1, v1 = domain.bounds
    w, hgt = u1 - u0, v1 - v0
    if not size > 0 or not np.isfinite(size):
        raise ValueError("grid size must be > 0")
    if rows not in ("L", "equilateral"):
        raise ValueError(f"rows must be 'L' or 'equilateral', got {rows!r}")
    row_rule = rows
    s = w / max(1, round(w / size))
    if row_rule == "L":
        h = hgt / max(1, round(hgt / size))
    else:
        h = s * np.sqrt(3.0) / 2.0
        if fit_height:
            h = hgt / max(1, round(hgt / h))
    nrows = int(np.ceil(hgt / h + 1e-9)) + 1
    pts, rowid = [], []
    for k in range(nrows + 1):
        vk = v0 + k * h
        sk = s if lean == 0 else w / max(1, round(w * (1 + lean * (vk - v0)) / size))
        off = 0.5 * sk * (k % 2)
        n = int(np.floor((w - off) / sk + 1e-9)) + 1
        u = u0 + off + sk * np.arange(n)
        pts.append(np.column_stack([u, np.full(n, vk)]))
        rowid.append(np.full(n, k))
    xy = np.vstack(pts)
    rid = np.concatenate(rowid)
    tol = _tol(domain)
    ins = domain.contains(xy, tol)
    xy, rid = xy[ins], rid[ins]
    regular = np.ones(len(xy), bool)
    moved_down = projected = 0
    if edge_solution:
        vt = domain.top_above(xy)
        d = vt - xy[:, 1]
        proj = d < s / 3.0
        down = (d >= s / 3.0) & (d < s / 1.5)
        xy[proj, 1] = vt[proj]
        xy[down, 1] -= s / 3.0
        projected, moved_down = int(proj.sum()), int(down.sum())
        snapped = _snap_to_edges(domain, xy, s / 3.0, tol, skip="top")
        regular &= ~proj & ~down & (snapped == xy).all(axis=1)
        xy = snapped
    inner = ~domain.near_boundary(xy, tol)
    xy = np.vstack([xy, _row_ends(domain, v0 + h * np.arange(nrows + 1))])
    xy = _fill_boundary(domain, xy, s, tol)  # the inner points first, in order
    n_in = int(inner.sum())
    rows = np.full(len(xy), -1)
    rows[:n_in] = rid[inner]
    reg = np.zeros(len(xy), bool)
    reg[:n_in] = regular[inner]
    tris = structured_triangles(xy, rows, reg, s, domain)
    on_b = domain.near_boundary(xy, tol)
    if rsc > 0:
        rng = np.random.default_rng(seed)
        r = rng.uniform(0.0, rsc * s, len(xy))
        t = rng.uniform(0.0, 2 * np.pi, len(xy))
        new = xy + np.column_stack([r * np.cos(t), r * np.sin(t)])
        ok = ~on_b & domain.contains(new)
        xy = np.where(ok[:, None], new, xy)
    off = np.arange(0, 3 * len(tris) + 1, 3, dtype=np.int64)
    lines = triangle_edges(tris)
    mean = float(np.linalg.norm(xy[lines[:, 0]] - xy[lines[:, 1]], axis=1).mean())
    info = {
        "size": s,
        "row_height": h,
        "rows": row_rule,
        "mean_line": mean,
        "projected": projected,
        "moved_down": moved_down,
    }
    return Grid(xy, lines, off, tris.ravel(), s, info)


def structured_triangles(xy, rows, regular, size, domain: Domain) -> np.ndarray:
    """The Delaunay triangulation of a row-structured point set without triangulating
    all of it: the unmodified lattice rows are joined row to row (their triangles are
    the lattice's), the rest (boundary points, points moved by the edge solution and a
    band of lattice points around them) goes through Qhull; every candidate triangle is
    then kept only if its circumcircle is empty (the Delaunay criterion, checked with a
    k-d tree), so the result is the Delaunay triangulation of all points, clipped to the
    domain."""
    from scipy.spatial import Delaunay, cKDTree

    cand = [_zipper_rows(xy, rows, regular)]
    odd = ~regular
    tree = cKDTree(xy)
    if odd.any() and regular.any():
        d, _ = cKDTree(xy[odd]).query(xy, distance_upper_bound=3.0 * size)
        sub = np.flatnonzero(odd | (d < 3.0 * size))
    else:
        sub = np.arange(len(xy))
    if len(sub) >= 3:
        cand.append(sub[Delaunay(xy[sub]).simplices])
    t = np.vstack(cand).astype(np.int64)
    t = _unique_rows(np.sort(t, axis=1))
    p0, p1, p2 = xy[t[:, 0]], xy[t[:, 1]], xy[t[:, 2]]
    cr = (p1[:, 0] - p0[:, 0]) * (p2[:, 1] - p0[:, 1]) - (p1[:, 1] - p0[:, 1]) * (
        p2[:, 0] - p0[:, 0]
    )
    keep = np.abs(cr) > 1e-12 * size * size
    t, cr, p0, p1, p2 = t[keep], cr[keep], p0[keep], p1[keep], p2[keep]
    cc = _circumcentres(p0, p1, p2)
    r = np.hypot(*(cc - p0).T)
    dmin, _ = tree.query(cc)
    keep = dmin >= r * (1 - 1e-9)
    keep &= domain.contains((p0 + p1 + p2) / 3.0)
    t, cr = t[keep], cr[keep]
    t[cr[...] < 0] = t[cr < 0][:, [0, 2, 1]]
    return t


def _unique_rows(t: np.ndarray) -> np.ndarray:
    """Unique rows of a small-int array (vertex triples), via one int64 key."""
    if len(t) == 0:
        return t
    n = int(t.max()) + 1
    key = (t[:, 0] * n + t[:, 1]) * n + t[:, 2]
    _, first = np.unique(key, return_index=True)
    return t[np.sort(first)]


def _circumcentres(a, b, c):
    bx, by = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]
    cx, cy = c[:, 0] - a[:, 0], c[:, 1] - a[:, 1]
    d = 2.0 * (bx * cy - by * cx)
    b2, c2 = bx * bx + by * by, cx * cx + cy * cy
    return a + np.column_stack([(cy * b2 - by * c2) / d, (bx * c2 - cx * b2) / d])


def _zipper_rows(xy, rows, regular) -> np.ndarray:
    """Triangles between consecutive rows of regular points, advancing along the row
    whose next point comes first in u."""
    idx = np.flatnonzero(regular & (rows >= 0))
    if len(idx) == 0:
        return np.zeros((0, 3), np.int64)
    idx = idx[np.lexsort((xy[idx, 0], rows[idx]))]
    r = rows[idx]
    starts = np.searchsorted(r, np.unique(r))
    bounds = dict(
        zip(
            np.unique(r).tolist(),
            zip(starts.tolist(), np.r_[starts[1:], len(r)].tolist(), strict=True),
            strict=True,
        )
    )
    out = []
    for k, (a0, a1) in bounds.items():
        if k + 1 not in bounds:
            continue
        b0, b1 = bounds[k + 1]
        a, b = idx[a0:a1], idx[b0:b1]
        if len(a) < 1 or len(b) < 1 or len(a) + len(b) < 3:
            continue
        nxt = np.concatenate([a[1:], b[1:]])
        lab = np.concatenate([np.zeros(len(a) - 1, bool), np.ones(len(b) - 1, bool)])
        o = np.argsort(xy[nxt, 0], kind="stable")
        nxt, lab = nxt[o], lab[o]
        i = np.cumsum(~lab) - (~lab)  # A steps taken before this one
        j = np.cumsum(lab) - lab
        out.append(np.column_stack([a[i], b[j], nxt]))
    return np.vstack(out) if out else np.zeros((0, 3), np.int64)


def _row_ends(domain: Domain, rows: np.ndarray) -> np.ndarray:
    """Where each row meets an edge other than the top: the ends of the half triangles
    of the odd rows at the left and right edges (thesis Fig. 6.5)."""
    a, b = domain.segments()
    out = []
    for e in np.flatnonzero(np.asarray(domain.edges) != "top"):
        (u0, v0), (u1, v1) = a[e], b[e]
        if abs(v1 - v0) <= 1e-12 * domain.scale:
            continue
        lo, hi = min(v0, v1), max(v0, v1)
        r = rows[(rows >= lo) & (rows <= hi)]
        u = u0 + (r - v0) * (u1 - u0) / (v1 - v0)
        out.append(np.column_stack([u, r]))
    return np.vstack(out) if out else np.zeros((0, 2))


def _snap_to_edges(domain: Domain, xy, reach: float, tol: float, skip: str) -> np.ndarray:
    """Project points within ``reach`` of an edge (other than ``skip`` edges) onto it."""
    near = np.flatnonzero(domain.near_boundary(xy, reach))
    if len(near) == 0:
        return xy
    a, b = domain.segments()
    use = np.asarray(domain.edges) != skip
    if not use.any():
        return xy
    a, b = a[use], b[use]
    p = xy[near]
    dmat = _seg_dist(p, a, b)
    e = dmat.argmin(1)
    dmin = dmat[np.arange(len(p)), e]
    sel = (dmin < reach) & (dmin > tol)
    d = b[e] - a[e]
    t = np.clip(((p - a[e]) * d).sum(1) / np.maximum((d * d).sum(1), 1e-300), 0, 1)
    q = a[e] + t[:, None] * d
    out = xy.copy()
    out[near[sel]] = q[sel]
    return out


def _seg_dist(p, a, b):
    from .domain import segment_distance

    return segment_distance(p, a, b)


def _fill_boundary(domain: Domain, xy: np.ndarray, s: float, tol: float) -> np.ndarray:
    """Thin boundary points closer than s/3 and fill gaps along every edge run so that
    consecutive boundary points are about ``s`` apart; corners are always kept."""
    import shapely

    on_b = domain.near_boundary(xy, tol)
    inner = xy[~on_b]
    bpts = xy[on_b]
    out = [inner]
    for _, run in domain.pieces():
        line = shapely.LineString(run)
        length = line.length
        if len(bpts):
            near = shapely.distance(line, shapely.points(bpts)) <= tol
            t = shapely.line_locate_point(line, shapely.points(bpts[near]))
        else:
            t = np.zeros(0)
        t = np.clip(t, 0.0, length)
        corners = np.array([0.0, length])  # the ends of a piece are the domain's corners
        t = np.unique(np.concatenate([corners, t]))
        is_corner = np.isin(t, corners)
        # drop a point too close to the point before or after it (never a corner)
        gap = np.diff(t)
        close = np.zeros(len(t), bool)
        close[1:] |= gap < s / 3.0
        close[:-1] |= (gap < s / 3.0) & is_corner[1:]
        t = t[~close | is_corner]
        g = np.diff(t)
        nins = np.maximum(np.round(g / s).astype(int) - 1, 0)
        extra = [t[i] + g[i] * np.arange(1, n + 1) / (n + 1) for i, n in enumerate(nins) if n]
        tt = np.concatenate([t, *extra]) if extra else t
        p = shapely.get_coordinates(shapely.line_interpolate_point(line, tt))
        out.append(p)
    allp = np.vstack(out)
    keep, _ = merge_points(allp, tol * 10)
    return allp[np.sort(keep)]


# -- rectangular and brick grids ---------------------------------------------------------
def rect_grid(domain: Domain, size_u: float = 5.0, size_v: float = 5.0) -> Grid:
    """Beam-column grid (7.7): columns and rows at whole divisions of the length and
    height, trimmed by the domain; the boundary edges are members."""
    u0, v0, u1, v1 = domain.bounds
    su = (u1 - u0) / max(1, round((u1 - u0) / size_u))
    sv = (v1 - v0) / max(1, round((v1 - v0) / size_v))
    us = u0 + su * np.arange(round((u1 - u0) / su) + 1)
    vs = v0 + sv * np.arange(round((v1 - v0) / sv) + 1)
    big = domain.scale
    # rows: full-width lines; columns: full-height lines
    rows = np.column_stack([np.full(len(vs), u0 - big), vs, np.full(len(vs), u1 + big), vs])
    cols = np.column_stack([us, np.full(len(us), v0 - big), us, np.full(len(us), v1 + big)])
    segs = np.vstack([rows, cols])
    uu, vv = np.meshgrid(us, vs)
    lattice = np.column_stack([uu.ravel(), vv.ravel()])
    ri, ci = np.meshgrid(np.arange(len(us)), np.arange(len(vs)))
    on = [ci.ravel(), len(vs) + ri.ravel()]
    return _line_grid(domain, segs, lattice, on, min(su, sv), {"size_u": su, "size_v": sv})


def brick_grid(
    domain: Domain, size_u: float = 5.0, size_v: float = 2.5, continuous: str = "columns"
) -> Grid:
    """Brick-like grid (7.7: a "discontinue rectangular grid", "breaking the continuity of
    the horizontal components").

    ``continuous`` 'columns' (the thesis's reading): the beam-column grid of
    :func:`rect_grid` with continuous columns ``size_u`` apart and, in every bay between
    two columns, beams ``size_v`` apart, those of neighbouring bays offset by half a row,
    so no horizontal member runs on across a column. 'rows': continuous rows ``size_v``
    apart with the vertical members of each course offset by half a brick from the course
    below (a masonry bond).
    """
    if continuous not in ("columns", "rows"):
        raise ValueError(f"continuous must be 'columns' or 'rows', got {continuous!r}")
    if continuous == "columns":
        return _brick_columns(domain, size_u, size_v)
    u0, v0, u1, v1 = domain.bounds
    su = (u1 - u0) / max(1, round((u1 - u0) / size_u))
    sv = (v1 - v0) / max(1, round((v1 - v0) / size_v))
    vs = v0 + sv * np.arange(round((v1 - v0) / sv) + 1)
    big = domain.scale
    rows = np.column_stack([np.full(len(vs), u0 - big), vs, np.full(len(vs), u1 + big), vs])
    segs, lat, on_row, on_seg = [rows], [], [], []
    nseg = len(vs)
    for k in range(len(vs) - 1):
        off = 0.5 * su * (k % 2)
        u = u0 + off + su * np.arange(int(np.floor((u1 - u0 - off) / su + 1e-9)) + 1)
        n = len(u)
        segs.append(np.column_stack([u, np.full(n, vs[k]), u, np.full(n, vs[k + 1])]))
        ids = nseg + np.arange(n)
        nseg += n
        for kk in (k, k + 1):
            lat.append(np.column_stack([u, np.full(n, vs[kk])]))
            on_row.append(np.full(n, kk))
            on_seg.append(ids)
    segs = np.vstack(segs)
    return _line_grid(
        domain,
        segs,
        np.vstack(lat),
        [np.concatenate(on_row), np.concatenate(on_seg)],
        min(su, sv),
        {"size_u": su, "size_v": sv, "continuous": "rows"},
    )


def _brick_columns(domain: Domain, size_u: float, size_v: float) -> Grid:
    """Continuous columns; the beams of odd bays half a row above those of even bays."""
    u0, v0, u1, v1 = domain.bounds
    su = (u1 - u0) / max(1, round((u1 - u0) / size_u))
    sv = (v1 - v0) / max(1, round((v1 - v0) / size_v))
    us = u0 + su * np.arange(round((u1 - u0) / su) + 1)
    big = domain.scale
    cols = np.column_stack([us, np.full(len(us), v0 - big), us, np.full(len(us), v1 + big)])
    segs, lat, on_col, on_seg = [cols], [], [], []
    nseg = len(us)
    nv = round((v1 - v0) / sv)
    for k in range(len(us) - 1):
        off = 0.5 * sv * (k % 2)
        v = v0 + off + sv * np.arange(nv + 1)
        v = v[v <= v1 + 1e-9 * domain.scale]
        n = len(v)
        segs.append(np.column_stack([np.full(n, us[k]), v, np.full(n, us[k + 1]), v]))
        ids = nseg + np.arange(n)
        nseg += n
        for kk in (k, k + 1):
            lat.append(np.column_stack([np.full(n, us[kk]), v]))
            on_col.append(np.full(n, kk))
            on_seg.append(ids)
    return _line_grid(
        domain,
        np.vstack(segs),
        np.vstack(lat),
        [np.concatenate(on_col), np.concatenate(on_seg)],
        min(su, sv),
        {"size_u": su, "size_v": sv, "continuous": "columns"},
    )


def _line_grid(domain, segs, lattice, on, size, info) -> Grid:
    """Node a set of grid segments against each other (given lattice crossings) and the
    domain boundary; keep the pieces inside; add the boundary edges; trace the cells."""

    tol = _tol(domain)
    ins = domain.contains(lattice, tol)
    lattice = lattice.copy()
    # the edge solution at the top: crossings within a third of the row height below the
    # upper edge are lifted onto it (they meet the column's own end there)
    vt = domain.top_above(lattice)
    lift = ins & (vt - lattice[:, 1] < info["size_v"] / 3.0)
    lattice[lift, 1] = vt[lift]
    pts = [lattice[ins], lattice[ins]]
    line_of = [on[0][ins], on[1][ins]]
    li, xp = _crossings(domain, segs)
    # segment end points inside the domain are nodes too (brick verticals)
    ends = np.vstack([segs[:, :2], segs[:, 2:]])
    eid = np.concatenate([np.arange(len(segs))] * 2)
    ein = domain.contains(ends, tol)
    vte = domain.top_above(ends)
    lift_e = ein & (vte - ends[:, 1] < info["size_v"] / 3.0)
    ends[lift_e, 1] = vte[lift_e]
    pts += [xp, ends[ein]]
    line_of += [li, eid[ein]]
    allp = np.vstack(pts)
    lid = np.concatenate(line_of)
    keep, inv = merge_points(allp, 10 * tol)
    xy = allp[keep]
    # consecutive nodes along each grid segment
    d = segs[lid, 2:] - segs[lid, :2]
    tt = ((allp - segs[lid, :2]) * d).sum(1)
    o = np.lexsort((tt, lid))
    same = lid[o][1:] == lid[o][:-1]
    e = np.column_stack([inv[o][:-1], inv[o][1:]])[same]
    e = unique_edges(e)
    mid = 0.5 * (xy[e[:, 0]] + xy[e[:, 1]])
    e = e[domain.contains(mid)]
    # boundary: nodes on the boundary and the polygon corners, in ring order
    xy, e = _with_boundary_edges(domain, xy, e, tol, snap=size / 4)
    off, cells = faces(xy, e)
    info = dict(info, size=size)
    return Grid(xy, e, off, cells, size, info)


def _crossings(domain: Domain, segs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(segment index, point) of every crossing of the grid segments (k, 4) with the
    boundary; only segments that can reach the boundary are tested."""
    mid = 0.5 * (segs[:, :2] + segs[:, 2:])
    half = 0.5 * np.hypot(*(segs[:, 2:] - segs[:, :2]).T)
    maybe = ~domain.contains(segs[:, :2]) | ~domain.contains(segs[:, 2:])
    short = ~maybe
    if short.any():
        reach = np.zeros(len(segs), bool)
        idx = np.flatnonzero(short)
        for r in np.unique(np.round(half[idx], 12)):  # one radius per segment family
            sel = idx[np.isclose(half[idx], r)]
            reach[sel] = domain.near_boundary(mid[sel], r * (1 + 1e-9))
        maybe |= reach
    cand = np.flatnonzero(maybe)
    a, b = domain.segments()
    out_l, out_p = [], []
    for chunk in np.array_split(cand, max(1, len(cand) * len(a) // 2_000_000 + 1)):
        sg = segs[chunk]
        p, r = sg[:, None, :2], (sg[:, 2:] - sg[:, :2])[:, None, :]
        q, s_ = a[None], (b - a)[None]
        den = r[..., 0] * s_[..., 1] - r[..., 1] * s_[..., 0]
        qp = q - p
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (qp[..., 0] * s_[..., 1] - qp[..., 1] * s_[..., 0]) / den
            w = (qp[..., 0] * r[..., 1] - qp[..., 1] * r[..., 0]) / den
        eps = 1e-12
        hit = (np.abs(den) > 1e-15) & (t >= -eps) & (t <= 1 + eps) & (w >= -eps) & (w <= 1 + eps)
        k, _ = np.nonzero(hit)
        out_l.append(chunk[k])
        out_p.append(sg[k, :2] + t[hit][:, None] * (sg[k, 2:] - sg[k, :2]))
    if not out_l:
        return np.zeros(0, np.int64), np.zeros((0, 2))
    return np.concatenate(out_l), np.vstack(out_p)


def _with_boundary_edges(domain: Domain, xy, e, tol, snap: float = 0.0):
    """Add the domain's corners and the boundary members between consecutive boundary
    nodes; a boundary node closer than ``snap`` (m) along the boundary to the next one is
    merged into it (corners stay), so trimming leaves no stub members."""
    import shapely

    ring = shapely.LinearRing(domain.uv)
    corners = domain.uv[domain.corners()]
    allp = np.vstack([xy, corners])
    keep, inv = merge_points(allp, 10 * tol)
    xy2 = allp[keep]
    e = inv[e]
    onb = np.flatnonzero(domain.near_boundary(xy2, 10 * tol))
    t = shapely.line_locate_point(ring, shapely.points(xy2[onb]))
    srt = np.argsort(t, kind="stable")
    o, t = onb[srt], t[srt]
    if snap > 0 and len(o) > 2:
        is_corner = np.zeros(len(xy2), bool)
        is_corner[inv[len(xy) :]] = True
        gap = np.diff(np.r_[t, t[0] + ring.length])
        mp = np.arange(len(xy2))
        nxt = np.roll(o, -1)
        close = (gap < snap) & ~(is_corner[o] & is_corner[nxt])
        # merge the non-corner of each close pair into the other (one merge per node)
        src = np.where(is_corner[nxt], o, nxt)[close]
        dst = np.where(is_corner[nxt], nxt, o)[close]
        free = ~np.isin(dst, src)
        mp[src[free]] = dst[free]
        e = mp[e]
        o = o[mp[o] == o]
    be = np.column_stack([o, np.roll(o, -1)])
    lines = unique_edges(np.vstack([e, be]))
    used = np.zeros(len(xy2), bool)
    used[lines.ravel()] = True
    remap = np.cumsum(used) - 1
    return xy2[used], remap[lines]
