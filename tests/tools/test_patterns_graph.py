"""Planar-graph helpers and the short-line collapse on small hand-made cases."""

import numpy as np
import pytest

from cellwall.tools.patterns.graph import faces, merge_points, polygon_areas, unique_edges
from cellwall.tools.patterns.modify import collapse_short


def grid(n):
    u, v = np.meshgrid(np.arange(n + 1.0), np.arange(n + 1.0))
    xy = np.column_stack([u.ravel(), v.ravel()])
    idx = np.arange(len(xy)).reshape(n + 1, n + 1)
    e = np.vstack(
        [
            np.column_stack([idx[:, :-1].ravel(), idx[:, 1:].ravel()]),
            np.column_stack([idx[:-1, :].ravel(), idx[1:, :].ravel()]),
        ]
    )
    return xy, e


def test_faces_of_a_square_grid():
    xy, e = grid(3)
    off, cells = faces(xy, e)
    assert len(off) - 1 == 9
    assert (np.diff(off) == 4).all()
    assert np.allclose(polygon_areas(xy, off, cells), 1.0)  # unit squares, counter-clockwise


def test_faces_with_a_hole_and_a_dangling_line():
    xy, e = grid(2)
    # remove the lines around the centre node 4: one 2x2 face remains
    e = e[~(e == 4).any(axis=1)]
    off, cells = faces(xy, e)
    assert len(off) - 1 == 1 and np.diff(off)[0] == 8
    assert polygon_areas(xy, off, cells)[0] == 4.0


def test_unique_edges_and_merge():
    e = unique_edges(np.array([[1, 2], [2, 1], [3, 3], [0, 5], [5, 0]]))
    assert e.tolist() == [[1, 2], [0, 5]]
    keep, inv = merge_points(np.array([[0, 0], [1, 0], [1e-9, 0], [1, 1e-9]]), 1e-6)
    assert keep.tolist() == [0, 1] and inv.tolist() == [0, 1, 0, 1]


def test_collapse_short_keeps_corners():
    # a unit square whose bottom edge has an extra node 0.01 from the corner (0, 0)
    xy = np.array([[0, 0], [0.01, 0], [1, 0], [1, 1], [0, 1]], float)
    lines = np.array([[0, 1], [1, 2], [2, 3], [3, 4], [4, 0]])
    off = np.array([0, 5])
    cells = np.array([0, 1, 2, 3, 4])
    rank = np.array([2, 1, 2, 2, 2])  # corners above boundary nodes
    out = collapse_short(xy, lines, off, cells, np.ones(5), 0.25, rank)
    xy2, lines2, off2, cells2, mp, n = out
    assert n == 1
    assert np.allclose(xy2[mp[0]], [0, 0])  # the corner stays where it was
    assert len(unique_edges(lines2)) == 4 and np.diff(off2).tolist() == [4]


def test_non_convex_domain_is_covered_exactly():
    """A U-shaped wall: the clipped Voronoi cells and the clipped Delaunay triangles cover
    the polygon exactly, and no two lines cross (shapely)."""
    import shapely

    from cellwall.tools.patterns import sizefield as sf
    from cellwall.tools.patterns.domain import Domain
    from cellwall.tools.patterns.graph import delaunay
    from cellwall.tools.patterns.unstructured import springs
    from cellwall.tools.patterns.voronoi import voronoi_mesh

    uv = np.array([[0, 0], [60, 0], [60, 30], [40, 30], [40, 12], [20, 12], [20, 30], [0, 30]])
    dom = Domain.make(uv.astype(float), None, "U")
    x, _, _ = springs(dom, sf.build(dom, sf.constant(2.0)), seed=1, iterations=10)
    vm = voronoi_mesh(x, dom)
    polys = [
        shapely.Polygon(vm.xy[vm.cells[vm.offsets[k] : vm.offsets[k + 1]]])
        for k in range(len(vm.site))
    ]
    assert sum(p.area for p in polys) == pytest.approx(1440.0, rel=1e-9)
    lines = shapely.MultiLineString([vm.xy[[a, b]] for a, b in vm.lines.tolist()])
    assert lines.is_simple
    t = delaunay(x, dom)
    area = sum(shapely.Polygon(x[r]).area for r in t)
    assert area == pytest.approx(1440.0, rel=1e-9)


@pytest.mark.parametrize("h", [0, 1, 2, 7, 1000])
def test_cycles_of_random_permutations_match_connected_components(h):
    """Members of each cycle as scipy's connected components find them, cycles numbered
    by their smallest member, each walked from it along the permutation."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    from cellwall.tools.patterns.graph import cycles

    nxt = np.random.default_rng(h).permutation(h)
    offsets, seq = cycles(nxt)
    g = coo_matrix((np.ones(h), (np.arange(h), nxt)), shape=(h, h))
    ncyc, lab = connected_components(g, directed=True, connection="weak") if h else (0, [])
    assert len(offsets) - 1 == ncyc
    for k in range(ncyc):
        members = seq[offsets[k] : offsets[k + 1]]
        assert sorted(members.tolist()) == np.flatnonzero(lab == lab[members[0]]).tolist()
        assert members[0] == members.min()
        np.testing.assert_array_equal(nxt[members[:-1]], members[1:])
        assert nxt[members[-1]] == members[0]
    heads = seq[offsets[:-1]]
    assert (np.diff(heads) > 0).all()
