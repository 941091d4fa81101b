"""Voronoi diagrams clipped to the domain (Qhull through scipy.spatial, clipping through
GEOS/shapely) and the centroidal Voronoi tessellation (thesis 6.4.2 'centralized
Voronoi'), by Lloyd iterations with over-relaxation."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .domain import Domain
from .graph import cell_edges, merge_points, select_rows, unique_edges


@dataclass
class Cells:
    """Ragged polygons as flat coordinates: cell k is ``coords[offsets[k]:offsets[k+1]]``
    (counter-clockwise, not closed), one per site."""

    coords: np.ndarray
    offsets: np.ndarray


def voronoi_cells(sites: np.ndarray, domain: Domain) -> Cells:
    """The Voronoi cell of every site, clipped to the domain."""
    import shapely
    from scipy.spatial import Voronoi, cKDTree

    n = len(sites)
    c = sites.mean(axis=0)
    r = 10.0 * max(domain.scale, float(np.ptp(sites, axis=0).max()))
    far = c + r * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], float)
    vor = Voronoi(np.vstack([sites, far]))
    rp = vor.ridge_points.astype(np.int64)
    rv = np.asarray(vor.ridge_vertices, dtype=np.int64)
    # (site, vertex) pairs from the ridges of real sites
    s = np.concatenate([rp[:, 0], rp[:, 0], rp[:, 1], rp[:, 1]])
    v = np.concatenate([rv[:, 0], rv[:, 1], rv[:, 0], rv[:, 1]])
    ok = (s < n) & (v >= 0)
    s, v = s[ok], v[ok]
    key = np.unique(s * (len(vor.vertices) + 1) + v)
    s, v = key // (len(vor.vertices) + 1), key % (len(vor.vertices) + 1)
    d = vor.vertices[v] - sites[s]
    ang = np.arctan2(d[:, 1], d[:, 0])
    o = np.lexsort((ang, s))
    s, v = s[o], v[o]
    counts = np.bincount(s, minlength=n)
    offsets = np.zeros(n + 1, np.int64)
    np.cumsum(counts, out=offsets[1:])
    coords = vor.vertices[v]
    # cells to clip: a vertex outside the domain, or a domain corner inside the cell
    outside = ~domain.contains(coords)
    bad = np.bincount(s, weights=outside, minlength=n) > 0
    _, owner = cKDTree(sites).query(domain.uv)
    bad[owner] = True
    idx = np.flatnonzero(bad)
    if len(idx) == 0:
        return Cells(coords, offsets)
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
    newcount = np.bincount(ci, minlength=len(idx))
    counts2 = counts.copy()
    counts2[idx] = newcount
    off2 = np.zeros(n + 1, np.int64)
    np.cumsum(counts2, out=off2[1:])
    out = np.empty((off2[-1], 2))
    keep_rows = ~bad[np.repeat(np.arange(n), counts)]
    good_row = np.repeat(np.arange(n), counts)[keep_rows]
    # place the unclipped cells
    rank_in = np.arange(len(coords)) - offsets[np.repeat(np.arange(n), counts)]
    out[off2[good_row] + rank_in[keep_rows]] = coords[keep_rows]
    site_of_new = idx[ci]
    cstart = np.zeros(len(idx) + 1, np.int64)
    np.cumsum(newcount, out=cstart[1:])
    rank_new = np.arange(len(cc)) - cstart[ci]
    out[off2[site_of_new] + rank_new] = cc
    return Cells(out, off2)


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
    keep, inv = merge_points(cells.coords, tol)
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


def cvt(
    sites: np.ndarray,
    fixed: np.ndarray,
    domain: Domain,
    size,
    iterations: int = 60,
    relax: float = 1.6,
    tol: float = 1e-3,
    progress=None,
) -> tuple[np.ndarray, int]:
    """Lloyd iterations towards the centroidal Voronoi tessellation with density 1/h^4.

    ``fixed`` sites (the boundary points) stay; the others move to ``relax`` times the way
    to their cell centroid (over-relaxation, 1 = plain Lloyd), falling back to the
    centroid itself where that would leave the domain. Stops when the largest move is
    below ``tol`` times the local size. Returns (sites, iterations used).
    """
    x = np.asarray(sites, float).copy()
    free = ~np.asarray(fixed, bool)
    hloc = size(x)
    it = 0
    for it in range(1, iterations + 1):
        cells = voronoi_cells(x, domain)
        c = density_centroids(cells, x, size)
        step = c - x
        new = x + relax * step
        out = ~domain.contains(new)
        new[out] = c[out]
        move = np.hypot(*(new - x).T) / hloc
        x[free] = new[free]
        if progress is not None:
            progress(it, float(move[free].max()) if free.any() else 0.0)
        if not free.any() or move[free].max() < tol:
            break
        if it % 5 == 0:
            hloc = size(x)
    return x, it
