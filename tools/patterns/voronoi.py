"""Voronoi diagrams clipped to the domain (the dual of the Qhull Delaunay triangulation
through scipy.spatial, clipping through GEOS/shapely) and the centroidal Voronoi
tessellation (thesis 6.4.2 'centralized Voronoi'), by over-relaxed Lloyd iterations."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .domain import Domain
from .flips import Triangulation, moved, triangulate
from .graph import cell_edges, merge_rounded, select_rows, unique_edges


@dataclass
class Cells:
    """Ragged polygons as flat coordinates: cell k is ``coords[offsets[k]:offsets[k+1]]``
    (counter-clockwise, not closed), one per site."""

    coords: np.ndarray
    offsets: np.ndarray
    clipped: np.ndarray | None = None  # the cells cut by the domain boundary


def far_points(sites: np.ndarray, domain: Domain) -> np.ndarray:
    """Four points far around the sites: with them every site's cell is closed."""
    c = sites.mean(axis=0)
    r = 10.0 * max(domain.scale, float(np.ptp(sites, axis=0).max()))
    return c + r * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], float)


def voronoi_cells(
    sites: np.ndarray,
    domain: Domain,
    tri: Triangulation | None = None,
    only: np.ndarray | None = None,
) -> Cells:
    """The Voronoi cell of every site, clipped to the domain. ``tri``: the Delaunay
    triangulation of the sites followed by four ``far_points`` (default: Qhull's);
    ``only``: a mask of the sites whose cells are wanted (the others come out empty)."""
    import shapely
    from scipy.spatial import cKDTree

    n = len(sites)
    # the Voronoi vertices are the circumcentres of the Delaunay triangles; with the far
    # points around, every real site is interior and its cell a closed polygon
    if tri is None:
        tri = triangulate(np.vstack([sites, far_points(sites, domain)]))
    allp, tri = tri.points, tri.simplices
    cc = circumcentres(allp[tri[:, 0]], allp[tri[:, 1]], allp[tri[:, 2]])
    s = tri.ravel()
    v = np.repeat(np.arange(len(tri)), 3)
    ok = s < n
    if only is not None:
        ok[ok] = only[s[ok]]
    s, v = s[ok], v[ok]
    d = cc[v] - sites[s]
    # counter-clockwise around each site: one sort by site + angle / (2 pi) in [0, 1)
    turn = (np.arctan2(d[:, 1], d[:, 0]) + np.pi) * (0.5 / np.pi * (1 - 1e-9))
    o = np.argsort(s + turn)
    s, v = s[o], v[o]
    counts = np.bincount(s, minlength=n)
    offsets = np.zeros(n + 1, np.int64)
    np.cumsum(counts, out=offsets[1:])
    coords = cc[v]
    # cells to clip: a vertex outside the domain, or a domain corner inside the cell
    real = np.zeros(len(tri), bool)
    real[v] = True
    real = np.flatnonzero(real)
    outside = np.zeros(len(tri), bool)
    outside[real] = ~domain.contains(cc[real])
    bad = np.bincount(s, weights=outside[v], minlength=n) > 0
    _, owner = cKDTree(sites).query(domain.uv)
    bad[owner if only is None else owner[only[owner]]] = True
    idx = np.flatnonzero(bad)
    if len(idx) == 0:
        return Cells(coords, offsets, bad)
    sel_off, sel_rows = select_rows(offsets, np.arange(len(coords)), bad)
    rings = shapely.linearrings(
        coords[sel_rows], indices=np.repeat(np.arange(len(idx)), np.diff(sel_off))
    )
    polys = shapely.polygons(rings)
    clipped = shapely.intersection(polys, domain.polygon)
    multi = shapely.get_type_id(clipped) != 3
    if multi.any():  # keep the part holding the site (or the largest)
        for k in np.flatnonzero(multi):
            parts = [g for g in shapely.get_parts(clipped[k]) if shapely.get_type_id(g) == 3]
            if not parts:
                clipped[k] = shapely.Polygon()
                continue
            areas = [p.area for p in parts]
            clipped[k] = parts[int(np.argmax(areas))]
    clipped = shapely.orient_polygons(clipped, exterior_cw=False)
    cc, ci = shapely.get_coordinates(clipped, return_index=True)
    # drop the closing point of each ring
    last = np.r_[ci[1:] != ci[:-1], True]
    cc, ci = cc[~last], ci[~last]
    counts[idx] = np.bincount(ci, minlength=len(idx))
    off2 = np.zeros(n + 1, np.int64)
    np.cumsum(counts, out=off2[1:])
    # the unclipped cells and the clipped ones, each in order, merged by site
    keep = ~bad[s]
    site = np.concatenate([s[keep], idx[ci]])
    order = np.argsort(site, kind="stable")
    return Cells(np.concatenate([coords[keep], cc])[order], off2, bad)


def circumcentres(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Circumcentre of each triangle (a, b, c), each (t, 2)."""
    bx, by = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]
    cx, cy = c[:, 0] - a[:, 0], c[:, 1] - a[:, 1]
    d = 2.0 * (bx * cy - by * cx)
    b2, c2 = bx * bx + by * by, cx * cx + cy * cy
    with np.errstate(divide="ignore", invalid="ignore"):
        return a + np.column_stack([(cy * b2 - by * c2) / d, (bx * c2 - cx * b2) / d])


@dataclass
class VoronoiMesh:
    xy: np.ndarray  # (n, 2) Voronoi vertices (nodes)
    lines: np.ndarray
    offsets: np.ndarray
    cells: np.ndarray
    site: np.ndarray  # the site row of every cell


def voronoi_mesh(sites: np.ndarray, domain: Domain) -> VoronoiMesh:
    """Nodes, lines and cells of the clipped Voronoi diagram (coincident vertices merged,
    cells on the boundary closed by the domain edges)."""
    cells = voronoi_cells(sites, domain)
    counts = np.diff(cells.offsets)
    tol = 1e-7 * domain.scale
    keep, inv = merge_rounded(cells.coords, tol)
    xy = cells.coords[keep]
    vals = inv
    # drop repeated consecutive vertices created by the merge
    row = np.repeat(np.arange(len(counts)), counts)
    o = cells.offsets
    pos = np.arange(len(vals)) - o[row]
    prev = np.where(pos == 0, o[row + 1] - 1, np.arange(len(vals)) - 1)
    dup = vals == vals[prev]
    dup &= counts[row] > 1
    vals2 = vals[~dup]
    c2 = np.bincount(row[~dup], minlength=len(counts))
    off = np.zeros(len(counts) + 1, np.int64)
    np.cumsum(c2, out=off[1:])
    good = c2 >= 3
    off, vals2 = select_rows(off, vals2, good)
    site = np.flatnonzero(good)
    ab, _ = cell_edges(off, vals2)
    lines = unique_edges(ab)
    used = np.zeros(len(xy), bool)
    used[lines.ravel()] = True
    remap = np.cumsum(used) - 1
    return VoronoiMesh(xy[used], remap[lines], off, remap[vals2], site)


def density_centroids(cells: Cells, sites: np.ndarray, size) -> np.ndarray:
    """Centroid of each cell under the density 1/h^4 (the 2-D CVT density giving cells of
    spacing proportional to h), by a fan of triangles from the site."""
    counts = np.diff(cells.offsets)
    n = len(counts)
    row = np.repeat(np.arange(n), counts)
    idx = np.arange(len(cells.coords))
    pos = idx - cells.offsets[row]
    nxt = np.where(pos + 1 < counts[row], idx + 1, cells.offsets[row])
    p0 = sites[row]
    p1, p2 = cells.coords, cells.coords[nxt]
    area = 0.5 * (
        (p1[:, 0] - p0[:, 0]) * (p2[:, 1] - p0[:, 1])
        - (p1[:, 1] - p0[:, 1]) * (p2[:, 0] - p0[:, 0])
    )
    cen = (p0 + p1 + p2) / 3.0
    w = area * size(cen) ** -4.0
    W = np.bincount(row, weights=w, minlength=n)
    cx = np.bincount(row, weights=w * cen[:, 0], minlength=n)
    cy = np.bincount(row, weights=w * cen[:, 1], minlength=n)
    out = sites.copy()
    ok = W > 0
    out[ok] = np.column_stack([cx[ok], cy[ok]]) / W[ok, None]
    return out


class Diagram:
    """The clipped Voronoi cells of sites that move a little at a time: the Delaunay
    triangulation of the last call is repaired by edge flips (``flips.moved``) instead
    of a new Qhull run; a new one is made when the sites change in number or a triangle
    turned over. The cells of the same sites are returned again without work."""

    def __init__(self, domain: Domain, sites: np.ndarray):
        self.domain = domain
        self.far = far_points(np.asarray(sites, float), domain)
        self.tri: Triangulation | None = None
        self.last: tuple[np.ndarray, Cells] | None = None
        self.qhull = 0  # Qhull runs (the rest were repaired by flips)

    def __call__(self, sites: np.ndarray, only: np.ndarray | None = None) -> Cells:
        """The cells of ``sites`` (of the ``only`` ones, see ``voronoi_cells``)."""
        last = self.last
        if only is None and last is not None and last[0].shape == sites.shape:
            if np.array_equal(last[0], sites):
                return last[1]
        allp = np.vstack([sites, self.far])
        tri = None if self.tri is None else moved(self.tri, allp)
        if tri is None:
            tri = triangulate(allp)
            self.qhull += 1
        self.tri = tri
        cells = voronoi_cells(sites, self.domain, tri, only)
        self.last = None if only is not None else (sites.copy(), cells)
        return cells


def cvt(
    sites: np.ndarray,
    fixed: np.ndarray,
    domain: Domain,
    size,
    iterations: int = 30,
    relax: float = 1.7,
    tol: float = 1e-3,
    progress=None,
) -> tuple[np.ndarray, np.ndarray, int]:
    """Lloyd iterations towards the centroidal Voronoi tessellation with density 1/h^4.

    ``fixed`` sites (the boundary points) stay; the others move ``relax`` times the way
    to their cell centroid (over-relaxation, 1 = plain Lloyd), falling back to the
    centroid itself where that would leave the domain. Every 10 steps, and in up to 5
    rounds of 5 more steps at the end, an interior cell with 4 or fewer sides loses its
    site and one with 8 or more is split in two, so the interior ends with 5-7 sided
    cells only; in the end rounds only the sites within ``LOCAL`` local sizes of such a
    change move (the rest has converged). Stops when the largest move is below ``tol``
    times the local size and no such cell is left. Returns (sites, fixed mask, steps).
    """
    x = np.asarray(sites, float).copy()
    fixed = np.asarray(fixed, bool).copy()
    steps = 0
    diagram = Diagram(domain, x)

    def lloyd(x, fixed, n, fix_every, active=None):
        nonlocal steps
        hloc = size(x)
        for k in range(1, n + 1):
            cells = diagram(x, active)
            if fix_every and k % fix_every == 0 and k < n:  # the end rounds do the last
                x, fixed, where = _fix_defects(x, fixed, cells, size)
                if len(where):
                    hloc = size(x)
                    cells = diagram(x)
            c = density_centroids(cells, x, size)
            new = x + relax * (c - x)
            out = ~domain.contains(new)
            new[out] = c[out]
            free = ~fixed if active is None else ~fixed & active
            move = np.hypot(*(new - x).T) / hloc
            x = np.where(free[:, None], new, x)
            steps += 1
            if progress is not None:
                progress(steps, float(move[free].max()) if free.any() else 0.0)
            if not free.any() or move[free].max() < tol:
                break
            if k % 5 == 0:
                hloc = size(x)
        return x, fixed

    x, fixed = lloyd(x, fixed, iterations, 10)
    for _ in range(5):  # clear the last 4- and 8-sided interior cells
        x, fixed, where = _fix_defects(x, fixed, diagram(x), size)
        if not len(where):
            break
        # the rest is converged: only the sites near the changed ones move
        x, fixed = lloyd(x, fixed, 5, 0, _near(x, where, size, LOCAL))
    return x, fixed, steps


LOCAL = 5.0  # the end rounds move the sites within this many local sizes of a change


def _near(x: np.ndarray, where: np.ndarray, size, radius: float) -> np.ndarray:
    """Mask of the sites within ``radius`` local sizes of one of the points ``where``."""
    from scipy.spatial import cKDTree

    d, _ = cKDTree(where).query(x)
    return d <= radius * size(x)


def _fix_defects(x, fixed, cells: Cells, size):
    """Remove the sites of interior cells with <= 4 sides, split those with >= 8.
    Returns (sites, fixed mask, the places of the removed and split sites)."""
    counts = np.diff(cells.offsets)
    inner = ~fixed & ~cells.clipped
    few = inner & (counts <= 4)
    many = inner & (counts >= 8)
    if not (few.any() or many.any()):
        return x, fixed, np.zeros((0, 2))
    rows = np.flatnonzero(many)
    far = np.zeros((len(rows), 2))
    for k, r in enumerate(rows.tolist()):  # a handful of cells
        p = cells.coords[cells.offsets[r] : cells.offsets[r + 1]] - x[r]
        far[k] = p[np.argmax(np.hypot(p[:, 0], p[:, 1]))]
    e = far / np.maximum(np.hypot(far[:, 0], far[:, 1]), 1e-300)[:, None]
    h = size(x[rows])[:, None]
    keep = ~(few | many)
    new = np.vstack([x[keep], x[rows] + 0.3 * h * e, x[rows] - 0.3 * h * e])
    fx = np.concatenate([fixed[keep], np.zeros(2 * len(rows), bool)])
    return new, fx, x[few | many]
