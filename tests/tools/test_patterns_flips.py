"""Delaunay triangulations repaired by edge flips after a move (tools/patterns/flips.py)
and the Voronoi cells built on them: checked against Qhull's triangulation of the moved
points and against scipy's Voronoi regions clipped by shapely."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import Delaunay, Voronoi

from cellwall.tools.patterns.domain import Domain
from cellwall.tools.patterns.flips import moved, triangulate
from cellwall.tools.patterns.voronoi import Diagram, far_points, voronoi_cells

FAR = np.array([[-1e3, -1e3], [1e3, -1e3], [1e3, 1e3], [-1e3, 1e3]])


def lattice(rng, nx=40, ny=25, jitter=0.15):
    """A jittered triangular lattice of spacing 1, four far points around it, and the
    mask of the points that stay (the outer rows and the far points, as the boundary
    points of a CVT: Delaunay triangles between them and the far points are slivers)."""
    j, i = np.mgrid[0:ny, 0:nx]
    p = np.column_stack([(i + 0.5 * (j % 2)).ravel(), (j * np.sqrt(3) / 2).ravel()])
    ring = ((i == 0) | (i == nx - 1) | (j == 0) | (j == ny - 1)).ravel()
    p = np.vstack([p + rng.uniform(-jitter, jitter, p.shape), FAR])
    return p, np.r_[ring, [True] * 4]


def triangles(simplices) -> set:
    return set(map(tuple, np.sort(np.asarray(simplices), axis=1).tolist()))


def smooth_move(p, stay, amp, rng):
    """A smooth displacement field (two sine waves) of the points that do not stay."""
    k = rng.uniform(0.2, 0.5, 4)
    d = amp * np.column_stack(
        [np.sin(k[0] * p[:, 1] + k[1] * p[:, 0]), np.cos(k[2] * p[:, 0] - k[3] * p[:, 1])]
    )
    d += rng.normal(0, 0.2 * amp, p.shape)
    d[stay] = 0.0
    return p + d


@pytest.mark.parametrize("amp", [0.01, 0.05, 0.12])
def test_flipped_triangulation_is_qhulls_of_the_moved_points(amp):
    rng = np.random.default_rng(11)
    p, stay = lattice(rng)
    tri = triangulate(p)
    q = smooth_move(p, stay, amp, rng)
    new = moved(tri, q)
    assert new is not None
    ref = Delaunay(q)
    assert triangles(new.simplices) == triangles(ref.simplices)
    # counter-clockwise, and each neighbour shares the edge opposite the vertex
    a, b, c = (q[new.simplices[:, k]] for k in range(3))
    assert ((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0] > 0).all()
    t, k = np.nonzero(new.neighbors >= 0)
    u = new.neighbors[t, k]
    edge = np.sort(np.column_stack([new.simplices[t, (k + 1) % 3], new.simplices[t, (k + 2) % 3]]))
    for e, nb in zip(edge.tolist(), u.tolist(), strict=True):
        assert set(e) <= set(new.simplices[nb].tolist())
    assert (new.neighbors[u].T == t).any(axis=0).all()
    # as many hull edges as Qhull's
    assert (new.neighbors < 0).sum() == (ref.neighbors < 0).sum()


def test_repeated_moves_stay_delaunay():
    rng = np.random.default_rng(2)
    p, stay = lattice(rng, 30, 20, 0.3)
    tri = triangulate(p)
    for _ in range(6):
        p = smooth_move(p, stay, 0.06, rng)
        tri = moved(tri, p)
        assert tri is not None
        assert triangles(tri.simplices) == triangles(Delaunay(p).simplices)


def test_a_triangle_turned_over_asks_for_a_new_triangulation():
    rng = np.random.default_rng(4)
    p, _ = lattice(rng, 10, 8)
    tri = triangulate(p)
    q = p.copy()
    q[[20, 21]] = q[[21, 20]]  # two neighbours swap places
    assert moved(tri, q) is None
    assert moved(tri, q[:-1]) is None  # a different number of points


def rectangle(w=30.0, h=18.0) -> Domain:
    return Domain.make(np.array([[0, 0], [w, 0], [w, h], [0, h]], float), None, "test")


def reference_cells(sites, domain):
    """scipy's Voronoi regions of the sites with a bounded region, clipped by shapely:
    {site row: clipped polygon}."""
    import shapely

    vor = Voronoi(np.vstack([sites, FAR * 10]))
    out = {}
    for k in range(len(sites)):
        reg = vor.regions[vor.point_region[k]]
        if not reg or -1 in reg:
            continue
        poly = shapely.Polygon(vor.vertices[reg]).convex_hull
        out[k] = shapely.intersection(poly, domain.polygon)
    return out


def polygon_areas(cells):
    counts = np.diff(cells.offsets)
    row = np.repeat(np.arange(len(counts)), counts)
    idx = np.arange(len(cells.coords))
    nxt = np.where(idx + 1 < cells.offsets[row + 1], idx + 1, cells.offsets[row])
    p, q = cells.coords, cells.coords[nxt]
    return 0.5 * np.bincount(row, p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1], len(counts))


def test_cells_from_the_flipped_triangulation_equal_shapely_clipped_scipy_voronoi():
    import shapely

    rng = np.random.default_rng(8)
    dom = rectangle(31.0, 18.0)
    p, stay = lattice(rng, 30, 20, 0.2)
    sites = p[:-4] + [0.6, 0.5]  # inside the rectangle; the outer cells are cut by it
    stay = stay[:-4]
    diagram = Diagram(dom, sites)
    diagram(sites)
    for _ in range(3):  # Lloyd-like small moves: the triangulation is repaired by flips
        sites = smooth_move(sites, stay, 0.05, rng)
        cells = diagram(sites)
    assert diagram.qhull == 1
    ref = reference_cells(sites, dom)
    area = polygon_areas(cells)
    assert len(ref) == len(sites) and cells.clipped.sum() > 60
    for k, poly in ref.items():
        mine = shapely.Polygon(cells.coords[cells.offsets[k] : cells.offsets[k + 1]])
        assert area[k] == pytest.approx(poly.area, rel=1e-9, abs=1e-9)
        assert shapely.symmetric_difference(mine, poly).area < 1e-9
    assert area.sum() == pytest.approx(dom.area, rel=1e-12)
    assert (area > 0).all()


def test_cells_of_the_same_sites_are_reused_and_equal_to_a_fresh_diagram():
    rng = np.random.default_rng(9)
    dom = rectangle()
    sites = rng.uniform([0.3, 0.3], [29.7, 17.7], (300, 2))
    diagram = Diagram(dom, sites)
    a = diagram(sites)
    assert diagram(sites.copy()) is a
    fresh = voronoi_cells(sites, dom, triangulate(np.vstack([sites, far_points(sites, dom)])))
    np.testing.assert_array_equal(a.offsets, fresh.offsets)
    np.testing.assert_allclose(polygon_areas(a), polygon_areas(fresh), rtol=1e-12)


def test_spring_pairs_after_moves_are_the_delaunay_edges_in_the_domain(monkeypatch):
    from cellwall.tools.patterns import flips
    from cellwall.tools.patterns.domain import default_domain
    from cellwall.tools.patterns.graph import delaunay, triangle_edges
    from cellwall.tools.patterns.unstructured import _neighbours

    dom = default_domain()
    rng = np.random.default_rng(3)
    j, i = np.mgrid[0:16, 0:70]
    x = np.column_stack([(2.3 * (i + 0.5 * (j % 2))).ravel(), (2.0 * j).ravel() + 1.0])
    x = x[dom.contains(x)] + rng.uniform(-0.3, 0.3, (int(dom.contains(x).sum()), 2))
    stay = dom.boundary_distance(x) < 2.5  # the outer points stay, as springs' boundary
    runs = []
    qhull = flips.triangulate
    monkeypatch.setattr(flips, "triangulate", lambda p: runs.append(1) or qhull(p))
    last: list = []
    for _ in range(4):
        got = _neighbours(x, dom, 0, last)
        ref = triangle_edges(delaunay(x, dom))
        assert set(map(tuple, np.sort(got, axis=1).tolist())) == set(
            map(tuple, np.sort(ref, axis=1).tolist())
        )
        x = np.where(stay[:, None], x, x + rng.normal(0, 0.03, x.shape))
    assert len(runs) == 1  # the first triangulation; the others were repaired by flips


def test_cells_of_some_sites_only():
    import shapely

    rng = np.random.default_rng(12)
    dom = rectangle(31.0, 18.0)
    p, _ = lattice(rng, 30, 20, 0.2)
    sites = p[:-4] + [0.6, 0.5]
    only = rng.uniform(size=len(sites)) < 0.2
    only[0] = True  # the cell at a corner of the domain
    cells = Diagram(dom, sites)(sites, only)
    counts = np.diff(cells.offsets)
    assert (counts[~only] == 0).all() and (counts[only] >= 3).all()
    ref = reference_cells(sites, dom)
    area = polygon_areas(cells)
    for k in np.flatnonzero(only).tolist():
        mine = shapely.Polygon(cells.coords[cells.offsets[k] : cells.offsets[k + 1]])
        assert area[k] == pytest.approx(ref[k].area, rel=1e-9)
        assert shapely.symmetric_difference(mine, ref[k]).area < 1e-9
