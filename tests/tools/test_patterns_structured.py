"""Structured grids and hexagons against closed-form geometry (thesis 6.2, 7.7)."""

import numpy as np
import pytest

from cellwall.tools.patterns.domain import Domain
from cellwall.tools.patterns.hexagons import hexagons
from cellwall.tools.patterns.structured import brick_grid, rect_grid, tri_grid

# Stand-in of the SNHM unfolded domain (the surface module provides the real one).
SNHM = np.array([[0.0, 0.0], [165.0, 0.0], [165.0, 33.0], [118.0, 33.0], [0.0, 15.0]])
EDGES = ["bottom", "right", "top", "top", "left"]


def top(u):
    return np.minimum(15.0 + 18.0 * u / 118.0, 33.0)


@pytest.fixture
def snhm():
    return Domain.make(SNHM, EDGES, "snhm")


def ruled(uv):
    """A ruled surface: straight lines from a curved bottom to a curved top at each u."""
    u, v = uv[:, 0], uv[:, 1]
    t = v / 33.0
    bottom = np.column_stack([u, 3 * np.sin(u / 25), np.zeros_like(u)])
    upper = np.column_stack([u + 2 * np.cos(u / 40), 8 + 4 * np.sin(u / 30), np.full_like(u, 33.0)])
    return (1 - t)[:, None] * bottom + t[:, None] * upper


def plane_dev(p):
    c = p - p.mean(axis=0)
    n = np.linalg.svd(c)[2][-1]
    return np.abs(c @ n).max()


def lengths(xy, lines):
    return np.linalg.norm(xy[lines[:, 0]] - xy[lines[:, 1]], axis=1)


def away_from_top(xy, lines, margin):
    """Lines away from the edges: the middle more than ``margin`` from the left and right
    edges and clear of the triangles the edge solution touches at the top (points moved
    within 2L/3 of it, triangles one row high): margin (sqrt(3)/2 + 2/3)."""
    mid = 0.5 * (xy[lines[:, 0], :2] + xy[lines[:, 1], :2])
    u, v = mid[:, 0], mid[:, 1]
    clear = margin * (np.sqrt(3) / 2 + 2 / 3)
    return (top(u) - v > clear) & (u > margin) & (u < 165 - margin)


def test_rounded_size_and_rows(snhm):
    # thesis 6.2.1: "the distances between different cutting curves were defined by L",
    # rounded to whole divisions of the height: 33 m / round(33 / 10) = 11 m
    g = tri_grid(snhm, 10.0)
    assert g.size == pytest.approx(165.0 / round(16.5))
    bottom = np.sort(g.xy[np.abs(g.xy[:, 1]) < 1e-9, 0])
    assert np.allclose(np.diff(bottom), g.size)
    low = (g.xy[:, 0] > 120) & (g.xy[:, 1] < 20)
    rows = np.unique(np.round(g.xy[low, 1], 9))
    assert np.allclose(rows, np.arange(2) * 33 / round(33 / 10))
    assert g.info["row_height"] == pytest.approx(11.0)
    # equilateral rows on request
    g = tri_grid(snhm, 10.0, rows="equilateral")
    low = (g.xy[:, 0] > 120) & (g.xy[:, 1] < 20)
    rows = np.unique(np.round(g.xy[low, 1], 9))
    assert np.allclose(rows, np.arange(3) * g.size * np.sqrt(3) / 2)


@pytest.mark.parametrize("L", [11.0, 8.0, 6.5])
def test_rows_are_L_apart_and_points_offset_by_half(snhm, L):
    # thesis 6.2.1: rows L apart (whole divisions of the height), points L apart (whole
    # divisions of the length), offset by size/2 between even and odd rows
    g = tri_grid(snhm, L, edge_solution=False)
    h = 33 / round(33 / L)
    s = 165 / round(165 / L)
    assert g.info["row_height"] == pytest.approx(h)
    right = np.unique(np.round(g.xy[np.isclose(g.xy[:, 0], 165.0), 1], 9))
    assert np.allclose(right, np.arange(len(right)) * h)
    for k in (0, 1):
        row = np.sort(g.xy[np.isclose(g.xy[:, 1], k * h) & (g.xy[:, 0] > 118), 0])
        row = row[row < 165 - 1e-9]
        assert np.allclose(np.diff(row), s)
        r = (row - 0.5 * s * k) / s  # whole numbers: offset by s/2 on odd rows
        assert np.allclose(r, np.round(r), atol=1e-9)
    # interior lines: the row segments s and the slanted sides sqrt(h^2 + s^2/4)
    far = away_from_top(g.xy, g.lines, L)
    ln = lengths(g.xy, g.lines)[far]
    side = np.hypot(h, s / 2)
    assert np.all(np.isclose(ln, s) | np.isclose(ln, side))
    assert g.info["mean_line"] == pytest.approx(lengths(g.xy, g.lines).mean())


def test_edge_solution(snhm):
    L = 11.0
    g = tri_grid(snhm, L)
    d = top(g.xy[:, 0]) - g.xy[:, 1]
    on_top = np.abs(d) < 1e-6
    assert on_top.sum() > 10
    # no point is left within L/3 below the upper edge
    assert not ((d > 1e-6) & (d < L / 3 - 1e-9)).any()
    assert g.info["projected"] > 0 and g.info["moved_down"] > 0
    # boundary gaps filled: consecutive points along the top at most ~1.5 L apart
    t = np.sort(g.xy[on_top, 0])
    assert np.diff(t).max() < 1.5 * L


def test_hex_members_are_third_of_L(snhm):
    L = 11.0
    g = tri_grid(snhm, L, rows="equilateral")
    hm = hexagons(g.xy, g.cells.reshape(-1, 3))
    far = away_from_top(hm.xy, hm.lines, L)
    rel = np.abs(lengths(hm.xy, hm.lines)[far] / (L / 3) - 1)
    assert far.sum() > 30
    assert rel.max() < 1e-9


def test_hex_on_mapped_triangles_is_planar(snhm):
    g = tri_grid(snhm, 11.0)
    tris = g.cells.reshape(-1, 3)
    hm = hexagons(ruled(g.xy), tris)
    tri = np.flatnonzero(hm.kind == "tri")
    dev = [plane_dev(hm.xy[hm.cells[hm.offsets[k] : hm.offsets[k + 1]]]) for k in tri]
    assert len(dev) == len(tris)
    assert max(dev) < 1e-9
    # the same hexagons built in 2-D and mapped point by point are not planar
    flat = hexagons(g.xy, tris)
    mapped = ruled(flat.xy)
    dev2 = [plane_dev(mapped[flat.cells[flat.offsets[k] : flat.offsets[k + 1]]]) for k in tri]
    assert max(dev2) > 1e-4


def test_hex_with_randomness_keeps_lengths(snhm):
    L = 11.0
    g = tri_grid(snhm, L, rsc=0.1, seed=4, rows="equilateral")
    hm = hexagons(g.xy, g.cells.reshape(-1, 3))
    far = away_from_top(hm.xy, hm.lines, L)
    r = lengths(hm.xy, hm.lines)[far] / (L / 3)
    assert r.min() >= 0.8 and r.max() <= 1.2
    assert r.std() > 0.01  # the points did move


def test_randomness_is_seeded(snhm):
    a = tri_grid(snhm, 11.0, rsc=0.15, seed=1).xy
    b = tri_grid(snhm, 11.0, rsc=0.15, seed=1).xy
    c = tri_grid(snhm, 11.0, rsc=0.15, seed=2).xy
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    steps = np.linalg.norm(a - tri_grid(snhm, 11.0).xy, axis=1)
    assert steps.max() <= 0.15 * 11.0 + 1e-12


def test_hex_cells_cover_the_triangles(snhm):
    from cellwall.tools.patterns.graph import polygon_areas

    g = tri_grid(snhm, 11.0)
    hm = hexagons(g.xy, g.cells.reshape(-1, 3))
    area = polygon_areas(hm.xy, hm.offsets, hm.cells)
    assert (area > 0).all()
    assert area.sum() == pytest.approx(snhm.area, rel=1e-9)


def test_rect_grid_members(snhm):
    g = rect_grid(snhm, 5.0, 5.0)
    su, sv = g.info["size_u"], g.info["size_v"]
    assert su == pytest.approx(5.0) and sv == pytest.approx(33 / 7)
    L = lengths(g.xy, g.lines)
    far = away_from_top(g.xy, g.lines, sv)
    assert np.all(np.isclose(L[far], su) | np.isclose(L[far], sv))
    from cellwall.tools.patterns.graph import polygon_areas

    assert polygon_areas(g.xy, g.offsets, g.cells).sum() == pytest.approx(snhm.area)


def test_brick_grid_offsets(snhm):
    g = brick_grid(snhm, 5.0, 2.5, continuous="rows")
    sv = g.info["size_v"]
    vert = np.abs(g.xy[g.lines[:, 0], 0] - g.xy[g.lines[:, 1], 0]) < 1e-9
    lo = np.minimum(g.xy[g.lines[:, 0], 1], g.xy[g.lines[:, 1], 1])
    u = g.xy[g.lines[vert, 0], 0]
    course = np.round(lo[vert] / sv).astype(int)
    # verticals of odd courses sit half a brick from those of even courses
    frac = np.mod(u / 5.0 - 0.5 * (course % 2), 1.0)
    inner = (u > 1e-9) & (u < 165 - 1e-9)
    assert np.allclose(np.minimum(frac, 1 - frac)[inner], 0, atol=1e-9)
    from cellwall.tools.patterns.graph import polygon_areas

    assert polygon_areas(g.xy, g.offsets, g.cells).sum() == pytest.approx(snhm.area)


def test_brick_grid_is_the_beam_column_grid_with_offset_beams(snhm):
    # thesis 7.7: the brick-like model breaks "the continuity of the horizontal
    # components" of the beam-column grid, at the same cell size (4 m)
    g = brick_grid(snhm, 4.0, 4.0)
    su, sv = g.info["size_u"], g.info["size_v"]
    assert su == pytest.approx(165 / round(165 / 4)) and sv == pytest.approx(33 / round(33 / 4))
    a, b = g.xy[g.lines[:, 0]], g.xy[g.lines[:, 1]]
    horiz = np.abs(a[:, 1] - b[:, 1]) < 1e-9
    vert = np.abs(a[:, 0] - b[:, 0]) < 1e-9
    mid_u = 0.5 * (a[:, 0] + b[:, 0])
    bay = np.floor(mid_u / su + 1e-9).astype(int)
    # columns stand on whole multiples of su (continuous), beams span one bay
    assert np.allclose(np.mod(a[vert, 0] / su + 0.5, 1) - 0.5, 0, atol=1e-9)
    interior = horiz & (a[:, 1] > 1e-9) & (a[:, 1] < top(mid_u) - sv / 3)
    span = np.abs(a[interior, 0] - b[interior, 0])
    assert np.allclose(span, su)
    # beams at whole rows in even bays, half a row up in odd bays
    r = (a[interior, 1] - 0.5 * sv * (bay[interior] % 2)) / sv
    assert np.allclose(r, np.round(r), atol=1e-9)
    assert (bay[interior] % 2 == 1).any() and (bay[interior] % 2 == 0).any()
    # no beam runs on across an interior column: its ends are T-joints, not crosses
    deg = np.bincount(g.lines.ravel(), minlength=len(g.xy))
    inner = (g.xy[:, 0] > 1e-9) & (g.xy[:, 0] < 165 - 1e-9) & (g.xy[:, 1] > 1e-9)
    inner &= top(g.xy[:, 0]) - g.xy[:, 1] > sv
    assert inner.sum() > 50 and (deg[inner] == 3).all()
    # member length: about that of the beam-column grid of the same cells
    rect = rect_grid(snhm, 4.0, 4.0)
    ratio = lengths(g.xy, g.lines).sum() / lengths(rect.xy, rect.lines).sum()
    assert 0.97 < ratio < 1.03
    from cellwall.tools.patterns.graph import polygon_areas

    assert polygon_areas(g.xy, g.offsets, g.cells).sum() == pytest.approx(snhm.area)


def test_boundary_tags(snhm):
    g = tri_grid(snhm, 11.0)
    tags = snhm.tags(g.xy)
    at = {tuple(np.round(p, 6)): t for p, t in zip(g.xy.tolist(), tags.tolist(), strict=True)}
    assert at[(0.0, 0.0)] == "bottom,left"
    assert at[(165.0, 0.0)] == "bottom,right"
    assert at[(165.0, 33.0)] == "top,right"
    assert at[(0.0, 15.0)] == "top,left"
    bottom = np.abs(g.xy[:, 1]) < 1e-9
    assert all("bottom" in t for t in tags[bottom])
    inner = (
        (g.xy[:, 1] > 1)
        & (g.xy[:, 0] > 1)
        & (g.xy[:, 0] < 164)
        & (top(g.xy[:, 0]) - g.xy[:, 1] > 1)
    )
    assert (tags[inner] == "interior").all()


def test_lean_adds_divisions_with_height(snhm):
    L, lean = 11.0, 0.01
    g = tri_grid(snhm, L, lean=lean, edge_solution=False, rows="equilateral")
    h = (165 / 15) * np.sqrt(3) / 2
    for k in (0, 2):  # even rows start on the left edge and end on the right edge
        row = np.sort(g.xy[np.isclose(g.xy[:, 1], k * h) & (g.xy[:, 0] > 118 - 1e-9), 0])
        step = np.diff(row)
        n = round(165 * (1 + lean * k * h) / L)
        assert np.allclose(step, 165 / n)


def test_fit_height_divides_the_height(snhm):
    g = tri_grid(snhm, 11.0, fit_height=True, edge_solution=False, rows="equilateral")
    right = np.unique(np.round(g.xy[np.isclose(g.xy[:, 0], 165.0), 1], 9))
    rows = round(33 / (11 * np.sqrt(3) / 2))
    assert np.allclose(right, np.linspace(0, 33, rows + 1))
