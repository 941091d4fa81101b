"""cw-mesh from the shell and its modifications, checked with independent geometry."""

import subprocess
import sys

import numpy as np
import pytest

from cellwall.formats.native import loads

from .cli_runner import refused


def run(*args, prog="mesh"):
    return subprocess.run(
        [sys.executable, "-m", f"cellwall.tools.{prog}", *map(str, args)],
        capture_output=True,
        text=True,
    )


def ok(*args, prog="mesh"):
    r = run(*args, prog=prog)
    assert r.returncode == 0, r.stderr
    return r


@pytest.fixture(scope="module")
def points(tmp_path_factory):
    d = tmp_path_factory.mktemp("mesh")
    p = d / "pts.txt"
    ok("springs", "--size", "4", "-o", p, prog="grid")
    return p


@pytest.fixture(scope="module")
def cvt_model(points):
    out = points.parent / "cvt.txt"
    ok("cvt", points, "-o", out)
    return out


@pytest.fixture
def wall(tmp_path):
    """The SNHM stand-in polygon (165 m long, top rising from 15 m to 33 m at 118 m)."""
    p = tmp_path / "snhm.txt"
    p.write_text("0 0 bottom\n165 0 right\n165 33 top\n118 33 top\n0 15 left\n")
    return p


def simple_lines(m):
    """True when no two lines cross or overlap (shapely, independent of cellwall)."""
    import shapely

    xy = m.xyz[:, :2]
    ij = m.line_nodes()
    ml = shapely.MultiLineString([xy[[a, b]] for a, b in ij.tolist()])
    return ml.is_simple


def test_delaunay_voronoi_hex(tmp_path, points):
    for cmd in ("delaunay", "voronoi"):
        out = tmp_path / f"{cmd}.txt"
        ok(cmd, points, "-o", out)
        m = loads(out.read_text())
        assert len(m.cells) > 50 and simple_lines(m)
        assert {"bottom", "top", "left", "right"} <= set(m.tag_names())
    tri = tmp_path / "tri.txt"
    ok("tri", "-o", tri, prog="grid")
    hexo = tmp_path / "hex.txt"
    ok("hex", tri, "-o", hexo)
    m = loads(hexo.read_text())
    assert simple_lines(m) and "tri" in set(m.cells["kind"].tolist())


def test_check_and_fail_on(tmp_path, cvt_model):
    r = ok("check", cvt_model)
    assert "hex_fraction" in r.stderr and "fidelity_mean" in r.stderr
    r = run("check", cvt_model, "--fail-on", "hex_fraction<1.01")
    assert r.returncode == 1 and "quality check failed" in r.stderr
    x = tmp_path / "q.xlsx"
    ok("check", cvt_model, "-o", x)
    from openpyxl import load_workbook

    wb = load_workbook(x)
    names = [c.value for c in wb["quality"]["A"]]
    assert "min_angle" in names
    cells = list(wb["cells"].values)
    assert cells[0][:3] == ("cell", "sides", "min_angle [deg]")
    m = loads(cvt_model.read_text())
    assert [r[1] for r in cells[1:]] == m.cells["nodes"].counts.tolist()


def test_clean_removes_short_lines(tmp_path, cvt_model):
    out = tmp_path / "c.txt"
    ok("clean", cvt_model, "-o", out)
    m = loads(out.read_text())
    xy, ij = m.xyz[:, :2], m.line_nodes()
    L = np.hypot(*(xy[ij[:, 0]] - xy[ij[:, 1]]).T)
    # local size: the smallest target h of the cells at either end
    h = np.full(len(xy), np.inf)
    rag = m.cells["nodes"]
    np.minimum.at(h, m.node_index(rag.values), np.repeat(m.cells["h"], rag.counts))
    assert (L >= 0.25 * np.minimum(h[ij[:, 0]], h[ij[:, 1]]) - 1e-9).all()
    assert simple_lines(m)


def equilateral_hex(tmp_path, wall, size: float):
    """cw-grid tri (equilateral rows) then cw-mesh hex on the wall: the path and the model."""
    tri, hexo = tmp_path / "tri.txt", tmp_path / "hex.txt"
    ok("tri", "--size", str(size), "--rows", "equilateral", wall, "-o", tri, prog="grid")
    ok("hex", tri, "-o", hexo)
    return hexo, loads(hexo.read_text())


def test_insert_triangles_closed_form(tmp_path, wall):
    hexo, m = equilateral_hex(tmp_path, wall, 9)
    xy = m.xyz[:, :2]
    # an interior node of valence 3 near the middle of the wall
    ij = m.line_nodes()
    val = np.bincount(ij.ravel(), minlength=len(xy))
    cand = np.flatnonzero((val == 3) & (np.asarray(m.nodes["tags"]) == "interior"))
    k = cand[np.argmin(np.hypot(xy[cand, 0] - 80, xy[cand, 1] - 9))]
    out = tmp_path / "ins.txt"
    ok("insert-triangles", hexo, "--select-ids", int(m.nodes["id"][k]), "-o", out)
    m2 = loads(out.read_text())
    xy2 = m2.xyz[:, :2]
    counts = m2.cells["nodes"].counts
    tris = [m2.node_index(m2.cells["nodes"][c]) for c in np.flatnonzero(counts == 3)]
    near = [t for t in tris if np.hypot(*(xy2[t].mean(0) - xy[k])) < 1.0]
    assert len(near) == 1
    side = np.linalg.norm(xy2[near[0]] - xy2[np.roll(near[0], 1)], axis=1)
    a = 9.0 * 165 / 9 / round(165 / 9) / 3  # hexagon edge L/3 with the rounded L
    assert np.allclose(side, a / 3 * np.sqrt(3), rtol=1e-9)  # cuts at a/3, 120 deg apart
    assert simple_lines(m2)


def test_double_up_closed_form(tmp_path, wall):
    hexo, m = equilateral_hex(tmp_path, wall, 11)
    region = tmp_path / "r.txt"
    region.write_text("60 0\n100 0\n100 12\n60 12\n")
    out = tmp_path / "dbl.txt"
    ok("double-up", hexo, "--select-region", region, "-o", out)
    m2 = loads(out.read_text())
    assert len(m2.cells) > len(m.cells) and simple_lines(m2)
    xy2, ij = m2.xyz[:, :2], m2.line_nodes()
    L = np.hypot(*(xy2[ij[:, 0]] - xy2[ij[:, 1]]).T)
    assert np.isclose(L, 11 / 9).sum() >= 12  # hexagons of a third of the edge 11/3


def test_combine_has_no_crossings(tmp_path, cvt_model):
    region = tmp_path / "r.txt"
    region.write_text("40 3\n90 3\n90 12\n40 12\n")
    out = tmp_path / "comb.txt"
    ok("combine", cvt_model, "--select-region", region, "-o", out)
    m = loads(out.read_text())
    before = loads(cvt_model.read_text())
    assert simple_lines(m)
    # each joined pair of sites: the shared Voronoi edge split in two, plus site-X, X-site
    added = len(m.lines) - len(before.lines)
    assert added > 40 and added % 3 == 0
    assert len(m.cells) > len(before.cells) + 20


def bad(tmp_path, *args):
    out = tmp_path / "never.txt"
    return refused(run(*args, "-o", out), "mesh", out)


def test_empty_selection(tmp_path, cvt_model):
    region = tmp_path / "far.txt"
    region.write_text("500 500\n510 500\n510 510\n")
    assert "empty" in bad(tmp_path, "double-up", cvt_model, "--select-region", region)
    assert "no cell with id" in bad(tmp_path, "double-up", cvt_model, "--select-ids", "999999")


def test_bad_select_top(tmp_path, cvt_model):
    assert "FIELD:FRACTION" in bad(tmp_path, "double-up", cvt_model, "--select-top", "vm")
    assert "--results" in bad(tmp_path, "double-up", cvt_model, "--select-top", "vm:0.1")
    both = bad(tmp_path, "double-up", cvt_model, "--select-top", "vm:0.1", "--select-ids", "1")
    assert "one selection" in both


def test_bad_model_file(tmp_path):
    p = tmp_path / "broken.txt"
    p.write_text("cellwall-model 1\n[nodes] 2\nid x y z tags\n1 0 0 0 -\n")
    assert "broken.txt" in bad(tmp_path, "voronoi", p)


def test_hex_on_the_mapped_grid_is_planar(tmp_path):
    """cw-grid tri -> cw-uvmap (the SNHM surface) -> cw-mesh hex -> cw-mesh check."""
    tri, mapped, hexo = tmp_path / "t.txt", tmp_path / "t3.txt", tmp_path / "h3.txt"
    ok("tri", "--size", "11", "-o", tri, prog="grid")
    ok(tri, "-q", "-o", mapped, prog="uvmap")
    ok("hex", mapped, "-o", hexo)
    m = loads(hexo.read_text())
    kind = np.asarray(m.cells["kind"])
    rag = m.cells["nodes"]
    dev = []
    for k in np.flatnonzero(kind == "tri"):
        p = m.xyz[m.node_index(rag[k])]
        c = p - p.mean(axis=0)
        n = np.linalg.svd(c)[2][-1]
        dev.append(np.abs(c @ n).max())
    assert len(dev) > 50 and max(dev) < 1e-9
    assert np.ptp(m.xyz[:, 2]) > 1.0  # really on the curved surface
    r = ok("check", hexo)
    assert "planarity_max_tri" in r.stderr


def results_model(tmp_path, hot_u):
    """A domain-space results model: von Mises 400 MPa on the lines right of hot_u, 100
    MPa elsewhere (a grid of 2 m squares over 0..160 x 0..14)."""
    from cellwall.formats.model import Model, Table
    from cellwall.formats.native import dumps

    u, v = np.meshgrid(np.arange(0, 161, 2.0), np.arange(0, 15, 2.0))
    xy = np.column_stack([u.ravel(), v.ravel()])
    n = len(xy)
    idx = np.arange(n).reshape(u.shape)
    lines = np.vstack(
        [
            np.column_stack([idx[:, :-1].ravel(), idx[:, 1:].ravel()]),
            np.column_stack([idx[:-1, :].ravel(), idx[1:, :].ravel()]),
        ]
    )
    m = Model.from_arrays(np.arange(1, n + 1), np.column_stack([xy, np.zeros(n)]), lines + 1)
    mid = xy[lines].mean(axis=1)[:, 0]
    vm = np.where(mid > hot_u, 400.0, 100.0)
    m.tables["stresses"] = Table(
        {"case": np.full(len(lines), "ULS"), "line": np.arange(1, len(lines) + 1), "von_mises": vm}
    )
    m.meta["space"] = "domain"
    p = tmp_path / "res.txt"
    p.write_text(dumps(m))
    return p, xy


def test_adaptive_size_field_from_results(tmp_path):
    res, _ = results_model(tmp_path, 100.0)
    out = tmp_path / "a.txt"
    ok("springs", "--from-results", res, "--rule", "vm:100:6,400:3", "-o", out, prog="grid")
    m = loads(out.read_text())
    h = np.asarray(m.nodes["h"])
    x = m.xyz[:, 0]
    assert np.allclose(h[x < 60], 6.0) and np.allclose(h[(x > 140) & (m.xyz[:, 1] < 12)], 3.0)
    # the density follows: about (6/3)^2 = 4 times more points per area on the hot side
    y = m.xyz[:, 1]
    left = ((x > 10) & (x < 50) & (y > 1) & (y < 12)).sum()  # two boxes of equal area
    right = ((x > 115) & (x < 155) & (y > 1) & (y < 12)).sum()
    assert 3.0 < right / left < 5.0


def test_select_field(tmp_path, wall):
    tri, hexo = tmp_path / "t.txt", tmp_path / "h.txt"
    ok("tri", "--size", "11", wall, "-o", tri, prog="grid")
    ok("hex", tri, "-o", hexo)
    res, _ = results_model(tmp_path, 1e9)  # nothing hot: the selection is empty
    m = loads(hexo.read_text())
    assert "empty" in bad(tmp_path, "double-up", hexo, "--select-field", "vm>300", "--results", res)
    # hot lines on the same node ids as the hexagon model
    from cellwall.formats.model import Table
    from cellwall.formats.native import dumps

    xy = m.xyz[:, :2]
    ij = m.line_nodes()
    hot = xy[ij].mean(axis=1)[:, 0] > 140
    m.tables["stresses"] = Table(
        {
            "case": np.full(len(ij), "ULS"),
            "line": np.asarray(m.lines["id"]),
            "von_mises": np.where(hot, 350.0, 50.0),
        }
    )
    res2 = tmp_path / "res2.txt"
    res2.write_text(dumps(m))
    out = tmp_path / "d.txt"
    ok("double-up", hexo, "--select-field", "vm>300", "--results", res2, "-o", out)
    m2 = loads(out.read_text())
    x2 = m2.xyz[:, 0]
    assert (x2 > 130).sum() > 2 * (m.xyz[:, 0] > 130).sum()  # subdivided on the right
    assert np.allclose(np.sort(x2[x2 < 100]), np.sort(m.xyz[m.xyz[:, 0] < 100, 0]))  # not left


def test_a_drawing_input_says_what_was_read(tmp_path):
    """Every command reading a DXF model says what the drawing held, as cw-convert does."""
    g, d = tmp_path / "g.txt", tmp_path / "g.dxf"
    ok("tri", "--size", "11", "-q", "-o", g, prog="grid")
    ok(g, "-q", "-o", d, prog="convert")
    r = run("check", d)
    assert r.returncode == 0, r.stderr
    m = loads(g.read_text())
    said = f"read {len(m.lines)} LINE, {len(m.cells)} 3DFACE/MESH, {len(m.nodes)} POINT"
    assert said in r.stderr.splitlines()[0], r.stderr
