"""Size fields, point sets, Voronoi/CVT quality against closed forms and independent
geometry (shapely areas, k-d tree distances)."""

import numpy as np
import pytest

from cellwall.formats.errors import InputError
from cellwall.tools.patterns import sizefield as sf
from cellwall.tools.patterns.domain import Domain
from cellwall.tools.patterns.graph import delaunay, triangle_edges
from cellwall.tools.patterns.quality import report, triangle_quality
from cellwall.tools.patterns.unstructured import PACK_RATIO, packing, springs
from cellwall.tools.patterns.voronoi import cvt, voronoi_cells, voronoi_mesh

SNHM = np.array([[0.0, 0.0], [165.0, 0.0], [165.0, 33.0], [118.0, 33.0], [0.0, 15.0]])
EDGES = ["bottom", "right", "top", "top", "left"]


@pytest.fixture(scope="module")
def snhm():
    return Domain.make(SNHM, EDGES, "snhm")


def smooth(xy):
    """A smooth 3:1 field along the length: 1.2 m to 3.6 m."""
    return 1.2 * (2 - np.cos(np.pi * xy[:, 0] / 165.0))


@pytest.fixture(scope="module")
def relaxed(snhm):
    field = sf.build(snhm, smooth)
    x, fixed, info = springs(snhm, field, seed=1)
    y, fixed_y, _ = cvt(x, fixed, snhm, field)
    return field, x, fixed_y, y, info


def test_count_estimate_closed_form():
    dom = Domain.make([[0, 0], [40, 0], [40, 20], [0, 20]], None, "rect")
    f = sf.build(dom, sf.constant(2.0))
    assert f.count_estimate(dom) == pytest.approx(2 * 800 / (np.sqrt(3) * 4), rel=0.01)


def test_gradient_limit_bounds_the_slope():
    dom = Domain.make([[0, 0], [60, 0], [60, 20], [0, 20]], None, "rect")
    raw = sf.regions(sf.constant(6.0), [(np.array([[0, 0], [20, 0], [20, 20], [0, 20]]), 1.0)])
    f = sf.build(dom, raw, grade=0.2)
    du = f.u[1] - f.u[0]
    slope = np.abs(np.diff(f.h, axis=1)) / du
    assert slope.max() <= 0.2 + 1e-9
    # never larger than the designer's field; unchanged far from the jump
    uu, vv = np.meshgrid(f.u, f.v)
    rawh = raw(np.column_stack([uu.ravel(), vv.ravel()])).reshape(uu.shape)
    assert (f.h <= rawh + 1e-12).all()
    assert np.allclose(f.h[:, f.u < 20], 1.0) and np.allclose(f.h[:, f.u > 46], 6.0)
    # the limited field rises at the grade from the region border: 1 + 0.2 (u - 20)
    mid = (f.u > 21) & (f.u < 44)
    assert np.allclose(f.h[10, mid], 1 + 0.2 * (f.u[mid] - 20), atol=0.2 * du)


def test_piecewise_and_image(tmp_path, snhm):
    f = sf.piecewise("v", "0:8,15:5,33:4")
    q = np.array([[10.0, 0.0], [10.0, 7.5], [10.0, 24.0], [10.0, 50.0]])
    assert np.allclose(f(q), [8.0, 6.5, 4.5, 4.0])
    from PIL import Image

    img = np.tile(np.linspace(0, 255, 64).astype(np.uint8), (16, 1))  # black left, white right
    Image.fromarray(img).save(tmp_path / "g.png")
    g = sf.image(str(tmp_path / "g.png"), snhm, 2.0, 6.0)
    h = g(np.array([[0.0, 10.0], [165.0, 10.0], [82.5, 10.0]]))
    assert h[0] == pytest.approx(2.0, abs=0.05) and h[1] == pytest.approx(6.0, abs=0.05)
    assert h[2] == pytest.approx(4.0, abs=0.1)


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan")])
def test_bad_sizes(snhm, bad):
    with pytest.raises(InputError):
        sf.build(snhm, lambda xy: np.full(len(xy), bad))


def test_unreadable_image(tmp_path, snhm):
    p = tmp_path / "x.png"
    p.write_text("not an image")
    with pytest.raises(InputError, match="cannot read the image"):
        sf.image(str(p), snhm, 1, 2)


def test_packing_keeps_circles_apart(snhm):
    field = sf.build(snhm, smooth)
    pts = packing(snhm, field, seed=3)
    from scipy.spatial import cKDTree

    d, j = cKDTree(pts).query(pts, k=2)
    h = field(pts)
    mean_h = 0.5 * (h + h[j[:, 1]])
    assert (d[:, 1] >= PACK_RATIO * mean_h * (1 - 1e-9)).all()
    est = field.count_estimate(snhm)
    assert 0.8 * est < len(pts) < 1.1 * est


def test_springs_count_from_the_estimate(relaxed):
    _, x, fixed, _, info = relaxed
    assert info["interior"] == round(info["estimate"] - 0.5 * info["boundary"])
    assert len(x) == info["interior"] + info["boundary"]


def test_delaunay_after_cvt_quality(snhm, relaxed):
    field, _, fixed, y, _ = relaxed
    t = delaunay(y, snhm)
    q = triangle_quality(np.column_stack([y, np.zeros(len(y))]), t)
    assert q.mean() >= 0.95
    inner = ~fixed[t].any(axis=1)
    p = y[t[inner]]
    ang = []
    for k in range(3):
        a, b, c = p[:, k], p[:, (k + 1) % 3], p[:, (k + 2) % 3]
        u, w = b - a, c - a
        ang.append(np.degrees(np.arccos((u * w).sum(1) / np.hypot(*u.T) / np.hypot(*w.T))))
    assert np.min(ang) >= 30.0


def test_voronoi_after_cvt_quality(snhm, relaxed):
    import shapely

    field, _, fixed, y, _ = relaxed
    vm = voronoi_mesh(y, snhm)
    counts = np.diff(vm.offsets)
    on_b = snhm.boundary_distance(vm.xy) <= 1e-6
    row = np.repeat(np.arange(len(counts)), counts)
    interior = np.bincount(row, weights=on_b[vm.cells], minlength=len(counts)) == 0
    sides = counts[interior]
    assert (sides == 6).mean() >= 0.70
    assert ((sides >= 5) & (sides <= 7)).all()
    # size fidelity from shapely areas: spacing of a hexagonal lattice with that area
    polys = [
        shapely.Polygon(vm.xy[vm.cells[vm.offsets[k] : vm.offsets[k + 1]]])
        for k in np.flatnonzero(interior)
    ]
    area = np.array([p.area for p in polys])
    dev = np.abs(np.sqrt(2 * area / np.sqrt(3)) / field(y[vm.site[interior]]) - 1)
    assert dev.mean() <= 0.05
    assert np.percentile(dev, 95) <= 0.15


def test_voronoi_cells_partition_the_domain(snhm, relaxed):
    import shapely

    _, x, _, _, _ = relaxed
    cells = voronoi_cells(x, snhm)
    polys = [
        shapely.Polygon(cells.coords[cells.offsets[k] : cells.offsets[k + 1]])
        for k in range(len(x))
    ]
    areas = np.array([p.area for p in polys])
    assert areas.sum() == pytest.approx(snhm.area, rel=1e-9)
    assert shapely.union_all(polys).area == pytest.approx(snhm.area, rel=1e-9)
    # every cell vertex is nearest to its own site (the Voronoi property)
    from scipy.spatial import cKDTree

    row = np.repeat(np.arange(len(x)), np.diff(cells.offsets))
    d, _ = cKDTree(x).query(cells.coords)
    own = np.hypot(*(cells.coords - x[row]).T)
    assert np.allclose(own, d, atol=1e-7)


def test_report_measures_a_regular_lattice():
    # equilateral triangles of side 2: quality 1, angles 60, lengths 2
    s = 2.0
    pts = np.array(
        [[i * s + (j % 2) * s / 2, j * s * np.sqrt(3) / 2] for j in range(6) for i in range(8)]
    )
    t = delaunay(pts)
    side = np.linalg.norm(pts[t] - pts[np.roll(t, 1, axis=1)], axis=2)
    t = t[np.isclose(side, s).all(axis=1)]
    off = np.arange(0, 3 * len(t) + 1, 3)
    r = report(pts, triangle_edges(t), off, t.ravel(), np.zeros(len(pts), bool))
    assert r["tri_quality_min"] == pytest.approx(1.0)
    assert r["min_angle"] == pytest.approx(60.0)
    assert r["length_cv"] == pytest.approx(0.0, abs=1e-12)
