"""Modifications of a pattern (thesis 6.3) in the plan and on a mapped 3-D wall."""

import numpy as np
import pytest

from cellwall.tools.patterns import modify as mod
from cellwall.tools.patterns.domain import Domain
from cellwall.tools.patterns.graph import faces
from cellwall.tools.patterns.hexagons import hexagons
from cellwall.tools.patterns.structured import tri_grid

RECT = np.array([[0.0, 0.0], [60.0, 0.0], [60.0, 30.0], [0.0, 30.0]])


def curved(uv):
    """A doubly curved map of the plan: planar cells of the plan do not stay planar."""
    u, v = uv[:, 0], uv[:, 1]
    return np.column_stack([u, 6 * np.sin(u / 15) + 0.1 * v * np.cos(u / 20), v])


def plane_dev(p):
    c = p - p.mean(axis=0)
    return np.abs(c @ np.linalg.svd(c)[2][-1]).max()


@pytest.fixture
def walls():
    """Hexagons on an equilateral triangle grid (L = 10 m) in the plan and on the mapped
    triangles (same node order): the 'tri' hexagons of the mapped wall are planar."""
    dom = Domain.make(RECT, ["bottom", "right", "top", "left"], "rect")
    g = tri_grid(dom, 10.0, rows="equilateral", edge_solution=False)
    tris = g.cells.reshape(-1, 3)
    flat = hexagons(g.xy, tris)
    mapped = hexagons(curved(g.xy), tris)
    return flat, mapped


def planar_cells(uvxyz, lines):
    off, cells = faces(uvxyz[:, :2], lines)
    dev = np.array([plane_dev(uvxyz[cells[off[k] : off[k + 1]], 2:]) for k in range(len(off) - 1)])
    return off, cells, dev


def total_length(xy, lines):
    return np.linalg.norm(xy[lines[:, 0]] - xy[lines[:, 1]], axis=1).sum()


def interior_valence3(flat):
    deg = np.bincount(flat.lines.ravel(), minlength=len(flat.xy))
    x, y = flat.xy[:, 0], flat.xy[:, 1]
    inner = (x > 12) & (x < 48) & (y > 8) & (y < 22)
    return np.flatnonzero((deg == 3) & inner)


def test_insert_triangles_added_length_closed_form(walls):
    # a node of a regular hexagon grid (edge a, lines 120 deg apart) cut at a/3: the
    # triangle's sides are a/sqrt(3) each, the three lines lose a/3 each: a (sqrt(3) - 1)
    flat, _ = walls
    a = 10.0 / 3
    k = interior_valence3(flat)[:1]
    assert mod.added_length_insert(flat.xy, flat.lines, k)[0] == pytest.approx(
        a * (np.sqrt(3) - 1), rel=1e-9
    )
    xy2, lines2 = mod.insert_triangles(flat.xy, flat.lines, k)
    change = total_length(xy2, lines2) - total_length(flat.xy, flat.lines)
    assert change == pytest.approx(a * (np.sqrt(3) - 1), rel=1e-9)


def test_double_up_added_length_closed_form(walls):
    # a regular hexagon of edge a doubled up adds 8 a (a third of its outline, 2 a, and
    # the six spokes, 6 a)
    flat, _ = walls
    a = 10.0 / 3
    tri = np.flatnonzero(flat.kind == "tri")
    cen = np.array(
        [flat.xy[flat.cells[flat.offsets[k] : flat.offsets[k + 1]]].mean(0) for k in tri]
    )
    k = tri[np.argmin(np.hypot(cen[:, 0] - 30, cen[:, 1] - 15))]
    assert mod.added_length_double(flat.xy, flat.offsets, flat.cells, [k])[0] == pytest.approx(
        8 * a, rel=1e-9
    )
    xy2, lines2 = mod.double_up(flat.xy, flat.lines, flat.offsets, flat.cells, [k], 1e-6)
    change = total_length(xy2, lines2) - total_length(flat.xy, flat.lines)
    assert change == pytest.approx(8 * a, rel=1e-9)


def test_modifications_on_a_mapped_wall_keep_planar_cells_planar(walls):
    flat, mapped = walls
    stack = np.column_stack([flat.xy, mapped.xy])  # plan u v, then x y z
    _, _, dev0 = planar_cells(stack, flat.lines)
    n_planar = int((dev0 < 1e-9).sum())
    # the hexagons on the triangles (and small corner cells) are planar, the cells
    # around the grid points are not
    assert n_planar >= int((flat.kind == "tri").sum()) and (dev0 > 1e-4).any()
    # insert triangles at six nodes: every planar cell stays planar, the triangles too
    k = interior_valence3(flat)[:6]
    xy2, lines2 = mod.insert_triangles(stack, flat.lines, k)
    off, cells, dev = planar_cells(xy2, lines2)
    assert int((np.diff(off) == 3).sum()) == 6
    assert int((dev < 1e-9).sum()) == n_planar + 6
    # new nodes lie on the mapped lines (a third of the way), not on the mapped plan
    far = np.linalg.norm(xy2[:, 2:] - curved(xy2[:, :2]), axis=1).max()
    assert far > 1e-3
    # double up three planar hexagons: each becomes 6 small hexagons, one around its
    # centroid and the pieces at its corners, all planar; the other cells stay as they were
    tri = np.flatnonzero(flat.kind == "tri")
    cen = np.array(
        [flat.xy[flat.cells[flat.offsets[j] : flat.offsets[j + 1]]].mean(0) for j in tri]
    )
    pick = tri[np.argsort(np.hypot(cen[:, 0] - 30, cen[:, 1] - 15))[:3]]
    xy3, lines3 = mod.double_up(stack, flat.lines, flat.offsets, flat.cells, pick, 1e-6)
    off3, _, dev3 = planar_cells(xy3, lines3)
    new = len(off3) - 1 - len(dev0)
    assert new >= 3 * 7
    assert int((dev3 < 1e-9).sum()) == n_planar + new


def test_sites_in_cell_planes():
    # a planar quadrilateral, tilted; its plan is an affine image of it: the site is the
    # affine image of its plan position and lies in the plane
    uv = np.array([[0.0, 0.0], [4.0, 0.0], [5.0, 3.0], [0.5, 2.0]])
    m = np.array([[1.0, 0.2], [0.3, 0.8], [0.5, -0.4]])
    xyz = uv @ m.T + [1.0, 2.0, 3.0]
    off, cells = np.array([0, 4]), np.arange(4)
    site = np.array([[2.0, 1.0]])
    p = mod.sites_in_cell_planes(xyz, uv, off, cells, site)
    np.testing.assert_allclose(p[0], site[0] @ m.T + [1.0, 2.0, 3.0], atol=1e-9)
    # a bent cell: the site lands in the best-fit plane through the vertex mean
    xyz2 = xyz.copy()
    xyz2[2] += [0, 0, 1.0]
    p = mod.sites_in_cell_planes(xyz2, uv, off, cells, site)
    from cellwall.tools.patterns.graph import cell_edges

    ab, _ = cell_edges(off, cells)
    va = np.cross(xyz2[ab[:, 0]], xyz2[ab[:, 1]]).sum(0)
    assert abs((p[0] - xyz2.mean(0)) @ va) < 1e-9 * np.linalg.norm(va)


def test_select_by_budget():
    score = np.array([5.0, 9.0, 1.0, 7.0])
    added = np.array([2.0, 3.0, 1.0, 4.0])
    # by score: 9 (3), 7 (4) -> 7 m; then 5 (2) -> 9 m
    assert mod.select_by_budget(score, added, 7.0).tolist() == [False, True, False, True]
    assert mod.select_by_budget(score, added, 8.5).tolist() == [True, True, False, True]
    assert not mod.select_by_budget(score, added, 1.0).any()
