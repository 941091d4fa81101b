"""cw-loft through its command line: good inputs, the outputs, and bad inputs."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from cellwall.formats.io import read_model

from .cli_runner import invoke

R1, R2, H, PHI = 10.0, 14.0, 8.0, math.pi / 2


def run(*args):
    """cw-loft in-process (stdout and stderr apart, exit code)."""
    from cellwall.tools import loft

    return invoke(loft.app, *args)


def run_process(*args) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "cellwall.tools.loft", *map(str, args)],
        capture_output=True,
        text=True,
    )


def arc_points(radius: float, z: float, n: int = 24, phi: float = PHI) -> np.ndarray:
    a = np.linspace(0, phi, n)
    return np.column_stack([radius * np.cos(a), radius * np.sin(a), np.full(n, z)])


def circle_poles(radius: float, z: float, n: int = 400) -> np.ndarray:
    """Poles of a clamped uniform cubic fitted by scipy to the arc (exact to ~1e-11 m)."""
    from scipy.interpolate import make_lsq_spline

    knots = np.r_[np.zeros(3), np.linspace(0, 1, n - 2), np.ones(3)]
    t = np.linspace(0, 1, 20 * n)
    pts = np.column_stack([radius * np.cos(PHI * t), radius * np.sin(PHI * t), np.full_like(t, z)])
    return make_lsq_spline(t, pts, knots, 3).c


def write_points(path, pts, sep=" "):
    path.write_text("# x y z\n" + "".join(sep.join(repr(float(v)) for v in p) + "\n" for p in pts))
    return path


@pytest.fixture
def arcs(tmp_path):
    return (
        write_points(tmp_path / "bottom.txt", arc_points(R1, 0.0)),
        write_points(tmp_path / "top.txt", arc_points(R2, H), sep=","),
    )


def assert_clean_failure(r, out_path, *words):
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith("cw-loft: error: ")
    assert "Traceback" not in r.stderr
    for w in words:
        assert w in lines[0], lines[0]
    assert not out_path.exists()
    assert list(out_path.parent.glob(f".{out_path.name}*")) == []


def test_two_point_files_give_a_surface_file(arcs, tmp_path):
    out = tmp_path / "wall.txt"
    r = run(*arcs, "-o", out)
    assert r.returncode == 0, r.stderr
    m = read_model(str(out))
    assert m.meta["kind"] == "surface" and m.meta["degree"] == "3"
    cur = m.tables["curves"]
    bottom = np.column_stack([cur["x"], cur["y"], cur["z"]])[cur["curve"] == "bottom"]
    np.testing.assert_allclose(bottom, arc_points(R1, 0.0), atol=1e-11)
    dom = m.tables["domain"]
    u, v = dom["u"], dom["v"]
    assert 0.5 * np.sum(u * np.roll(v, -1) - np.roll(u, -1) * v) > 0  # counter-clockwise
    assert set(dom["edge"]) == {"bottom", "right", "top", "left"}
    assert float(m.meta["H_max"]) == pytest.approx(H)
    # input files untouched
    assert arcs[0].read_text().startswith("# x y z")


def test_surface_streams_to_stdout_when_piped(arcs):
    r = run_process(*arcs)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("cellwall-model 1")
    assert "[curves]" in r.stdout and "[domain]" in r.stdout


def test_dxf_input_by_layer_gives_the_same_poles(arcs, tmp_path):
    import ezdxf

    doc = ezdxf.new()
    msp = doc.modelspace()
    msp.add_spline(dxfattribs={"layer": "inner"}).control_points = [
        tuple(p) for p in arc_points(R1, 0.0)
    ]
    msp.add_polyline3d([tuple(p) for p in arc_points(R2, H)], dxfattribs={"layer": "outer"})
    doc.saveas(tmp_path / "curves.dxf")
    out = tmp_path / "from_dxf.txt"
    r = run(tmp_path / "curves.dxf", "--bottom-layer", "inner", "--top-layer", "outer", "-o", out)
    assert r.returncode == 0, r.stderr
    cur = read_model(str(out)).tables["curves"]
    xyz = np.column_stack([cur["x"], cur["y"], cur["z"]])
    np.testing.assert_allclose(xyz[cur["curve"] == "bottom"], arc_points(R1, 0.0), atol=1e-9)
    np.testing.assert_allclose(xyz[cur["curve"] == "top"], arc_points(R2, H), atol=1e-9)


def test_dxf_curves_in_millimetres_and_units_option(tmp_path):
    """A DXF drawn in millimetres gives the poles in metres; --units overrides the header."""
    import ezdxf

    def drawn(insunits: int, name: str):
        doc = ezdxf.new()
        doc.header["$INSUNITS"] = insunits
        msp = doc.modelspace()
        mm = [tuple(1000 * p) for p in arc_points(R1, 0.0)]
        msp.add_polyline3d(mm, dxfattribs={"layer": "BOTTOM"})
        msp.add_polyline3d(
            [tuple(1000 * p) for p in arc_points(R2, H)], dxfattribs={"layer": "TOP"}
        )
        doc.saveas(tmp_path / name)
        return tmp_path / name

    for args in ([drawn(4, "mm.dxf")], [drawn(0, "none.dxf"), "--units", "mm"]):
        out = tmp_path / "o.txt"
        r = run(*args, "-o", out)
        assert r.returncode == 0, r.stderr
        cur = read_model(str(out)).tables["curves"]
        xyz = np.column_stack([cur["x"], cur["y"], cur["z"]])
        np.testing.assert_allclose(xyz[cur["curve"] == "bottom"], arc_points(R1, 0.0), atol=1e-9)
        np.testing.assert_allclose(xyz[cur["curve"] == "top"], arc_points(R2, H), atol=1e-9)
    # read as metres (no unit declared): 1000 times too large, said and warned about
    r = run(tmp_path / "none.dxf", "-o", tmp_path / "big.txt")
    assert "taken as metres" in r.stderr and "give --units mm" in r.stderr


def test_top_law_imposes_heights_along_the_plan_length(tmp_path):
    bottom = write_points(tmp_path / "b.txt", arc_points(60.0, 0.0, 40, math.pi))
    top = write_points(tmp_path / "t.txt", arc_points(62.0, 20.0, 40, math.pi))
    out = tmp_path / "law.txt"
    r = run(bottom, top, "--top-law", "thesis", "-o", out)
    assert r.returncode == 0, r.stderr
    from cellwall.tools.surface import load_surface

    s = load_surface(str(out))
    p = s.top(np.linspace(0, 1, 200001))
    length = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(p[:, :2], axis=0), axis=1))])
    law = np.where(length <= 118, 15 + 18 * length / 118, 33.0)
    away = np.abs(length - 118) > 3  # the fitted curve rounds the law's corner
    assert np.abs(p[away, 2] - law[away]).max() < 0.005
    assert np.abs(p[:, 2] - law).max() < 0.05
    assert p[:, 2].max() <= 33.0 + 1e-9


def test_law_file(tmp_path, arcs):
    law = tmp_path / "law.txt"
    law.write_text("length height\n0 8\n30 9\n")
    out = tmp_path / "w.txt"
    assert run(*arcs, "--top-law", law, "-o", out).returncode == 0
    bad = tmp_path / "bad_law.txt"
    bad.write_text("0 8\n30 9\n20 10\n")
    assert_clean_failure(
        run(*arcs, "--top-law", bad, "-o", tmp_path / "x.txt"),
        tmp_path / "x.txt",
        "bad_law.txt:3",
        "increase",
    )


def test_drawing_and_segments(arcs, tmp_path):
    import ezdxf
    from openpyxl import load_workbook

    arcs = (
        write_points(tmp_path / "cb.txt", circle_poles(R1, 0.0)),
        write_points(tmp_path / "ct.txt", circle_poles(R2, H)),
    )
    out, dxf, xlsx, sdxf = (tmp_path / n for n in ("w.txt", "w.dxf", "s.xlsx", "s.dxf"))
    r = run(
        *arcs,
        "-o",
        out,
        "--dxf",
        dxf,
        "--segments",
        4,
        2,
        "--segments-xlsx",
        xlsx,
        "--segments-dxf",
        sdxf,
    )
    assert r.returncode == 0, r.stderr
    doc = ezdxf.readfile(dxf)
    layers = {e.dxf.layer for e in doc.modelspace()}
    assert layers == {"BOTTOM", "TOP", "RULINGS", "DOMAIN", "LEGEND"}
    spline = doc.modelspace().query("SPLINE[layer=='BOTTOM']")[0]
    np.testing.assert_allclose(np.array(spline.control_points), circle_poles(R1, 0.0), atol=1e-12)
    ws = load_workbook(xlsx)["segments"]
    rows = list(ws.iter_rows(values_only=True))
    head, body = rows[0], rows[1:]
    assert len(body) == 8
    col = {name: k for k, name in enumerate(head)}
    slant = math.hypot(H, R2 - R1)
    frustum_area = PHI / 2 * (R1 + R2) * slant  # closed form, the whole surface
    assert sum(r[col["area [m2]"]] for r in body) == pytest.approx(frustum_area, rel=1e-6)
    # equal pieces along the wall on a frustum: each v-strip has the same area
    bottom_edges = [r[col["bottom [m]"]] for r in body if r[col["iv"]] == 1]
    assert sum(bottom_edges) == pytest.approx(R1 * PHI, rel=1e-6)
    for r_ in body:  # left/right edges are rulings: half the slant each
        assert r_[col["left [m]"]] == pytest.approx(slant / 2, rel=1e-9)
    seg_layers = {e.dxf.layer for e in ezdxf.readfile(sdxf).modelspace()} - {"LEGEND"}
    assert len(seg_layers) == 8
    table = read_model(str(out)).tables["segments"]  # for cw-plot and scripts
    assert len(table) == 8
    assert np.sum(table["area"]) == pytest.approx(frustum_area, rel=1e-6)
    first = np.array([table["p1x"][0], table["p1y"][0], table["p1z"][0]])
    np.testing.assert_allclose(first, [R1, 0.0, 0.0], atol=1e-9)


# -- bad input, as a new user would try ----------------------------------------------------
def test_too_few_points(tmp_path, arcs):
    few = write_points(tmp_path / "few.txt", arc_points(R2, H, 3))
    out = tmp_path / "o.txt"
    assert_clean_failure(
        run(arcs[0], few, "-o", out), out, "few.txt", "3 control points", "at least 4"
    )


def test_points_out_of_sequence(tmp_path, arcs):
    pts = arc_points(R1, 0.0)
    pts[[5, 15]] = pts[[15, 5]]
    shuffled = write_points(tmp_path / "shuffled.txt", pts)
    out = tmp_path / "o.txt"
    r = run(shuffled, arcs[1], "-o", out)
    assert_clean_failure(r, out, "shuffled.txt:", "crosses itself", "in sequence")


def test_dxf_without_the_named_layers(tmp_path):
    import ezdxf

    doc = ezdxf.new()
    doc.modelspace().add_line((0, 0, 0), (10, 0, 0), dxfattribs={"layer": "WALL"})
    doc.saveas(tmp_path / "plan.dxf")
    out = tmp_path / "o.txt"
    assert_clean_failure(
        run(tmp_path / "plan.dxf", "-o", out), out, "plan.dxf", "'BOTTOM'", "WALL", "--bottom-layer"
    )


def test_top_curve_below_the_bottom(tmp_path, arcs):
    out = tmp_path / "o.txt"
    before = arcs[0].read_bytes(), arcs[1].read_bytes()
    r = run(arcs[1], arcs[0], "-o", out)  # swapped
    assert_clean_failure(r, out, "not above the bottom")
    assert (arcs[0].read_bytes(), arcs[1].read_bytes()) == before


def test_not_numbers_and_wrong_field_count(tmp_path, arcs):
    bad = tmp_path / "bad.txt"
    bad.write_text("0 0 0\n1 0 0\n2 x 0\n3 0 0\n")
    out = tmp_path / "o.txt"
    assert_clean_failure(run(bad, arcs[1], "-o", out), out, "bad.txt:3", "not a number")
    bad.write_text("0 0 0\n1 0\n")
    assert_clean_failure(run(bad, arcs[1], "-o", out), out, "bad.txt:2", "3 numbers")


def test_missing_file_and_wrong_argument_count(tmp_path, arcs):
    out = tmp_path / "o.txt"
    assert_clean_failure(run(tmp_path / "nope.txt", arcs[1], "-o", out), out, "nope.txt")
    assert_clean_failure(run(arcs[0], "-o", out), out, "two point files")
    xlsx = tmp_path / "s.xlsx"
    assert_clean_failure(run(*arcs, "--segments-xlsx", xlsx, "-o", out), out, "--segments NU NV")
    assert not xlsx.exists()
    assert_clean_failure(run(*arcs, "--segments", 0, 2, "-o", out), out, "positive")


def test_outputs_appear_together_or_not_at_all(arcs, tmp_path):
    out = tmp_path / "w.txt"
    r = run(*arcs, "-o", out, "--dxf", tmp_path / "no_such_dir" / "w.dxf")
    assert_clean_failure(r, out, "no_such_dir", "does not exist")


def test_dxf_line_chain_and_lwpolyline(tmp_path):
    import ezdxf

    b, t = arc_points(R1, 0.0, 8), arc_points(R2, H, 8)
    doc = ezdxf.new()
    msp = doc.modelspace()
    order = [3, 0, 6, 2, 5, 1, 4]  # LINEs drawn in no particular order, some reversed
    for k in order:
        p, q = (b[k], b[k + 1]) if k % 2 else (b[k + 1], b[k])
        msp.add_line(tuple(p), tuple(q), dxfattribs={"layer": "BOTTOM"})
    lw = msp.add_lwpolyline([tuple(p[:2]) for p in t[::-1]], dxfattribs={"layer": "TOP"})
    lw.dxf.elevation = H
    doc.saveas(tmp_path / "chain.dxf")
    out = tmp_path / "chain.txt"
    r = run(tmp_path / "chain.dxf", "-o", out)
    assert r.returncode == 0, r.stderr
    cur = read_model(str(out)).tables["curves"]
    xyz = np.column_stack([cur["x"], cur["y"], cur["z"]])
    got_b = xyz[cur["curve"] == "bottom"]
    if np.linalg.norm(got_b[0] - b[0]) > 1e-9:  # a chain has no preferred direction
        got_b = got_b[::-1]
    np.testing.assert_allclose(got_b, b, atol=1e-9)
    got_t = xyz[cur["curve"] == "top"]  # drawn the other way: turned to follow the bottom
    if np.linalg.norm(got_t[0] - got_b[0]) > np.linalg.norm(got_t[-1] - got_b[0]):
        got_t = got_t[::-1]
    np.testing.assert_allclose(got_t, t, atol=1e-9)
    assert (
        np.linalg.norm(xyz[cur["curve"] == "top"][0, :2] - xyz[cur["curve"] == "bottom"][0, :2]) < 5
    )


def test_point_files_in_opposite_directions(tmp_path, arcs):
    rev = write_points(tmp_path / "rev.txt", arc_points(R2, H)[::-1])
    out = tmp_path / "o.txt"
    assert_clean_failure(run(arcs[0], rev, "-o", out), out, "rev.txt", "other way round")


def test_decimal_commas_and_tabs(tmp_path, arcs):
    pts = arc_points(R1, 0.0)
    text = "".join("\t".join(f"{v:.6f}".replace(".", ",") for v in p) + "\n" for p in pts)
    f = tmp_path / "comma.txt"
    f.write_text(text.replace("\t", " "))
    out = tmp_path / "c.txt"
    assert run(f, arcs[1], "-o", out).returncode == 0
    cur = read_model(str(out)).tables["curves"]
    np.testing.assert_allclose(cur["x"][cur["curve"] == "bottom"], pts[:, 0], atol=1e-6)


def test_broken_dxf_and_two_curves_on_a_layer(tmp_path):
    import ezdxf

    junk = tmp_path / "junk.dxf"
    junk.write_text("this is not a drawing\n")
    out = tmp_path / "o.txt"
    assert_clean_failure(run(junk, "-o", out), out, "junk.dxf:1:", "not a DXF file")
    doc = ezdxf.new()
    msp = doc.modelspace()
    for z in (0.0, 1.0):
        msp.add_polyline3d([tuple(p) for p in arc_points(R1, z, 6)], dxfattribs={"layer": "BOTTOM"})
    msp.add_polyline3d([tuple(p) for p in arc_points(R2, H, 6)], dxfattribs={"layer": "TOP"})
    doc.saveas(tmp_path / "two.dxf")
    assert_clean_failure(run(tmp_path / "two.dxf", "-o", out), out, "two.dxf", "several curves")


def test_cad_spline_with_fit_points_is_refitted_and_reported(tmp_path):
    import ezdxf

    doc = ezdxf.new()
    msp = doc.modelspace()
    a = np.array([0.0, 0.1, 0.3, 0.35, 0.8, 1.2, PHI])  # uneven: chord-length knots
    b = np.column_stack([R1 * np.cos(a), R1 * np.sin(a), 0 * a])
    t = np.column_stack([R2 * np.cos(a), R2 * np.sin(a), 0 * a + H])
    msp.add_spline(fit_points=[tuple(p) for p in b], dxfattribs={"layer": "BOTTOM"})
    msp.add_spline(fit_points=[tuple(p) for p in t], dxfattribs={"layer": "TOP"})
    doc.saveas(tmp_path / "fit.dxf")
    out = tmp_path / "fit.txt"
    r = run(tmp_path / "fit.dxf", "-o", out)
    assert r.returncode == 0, r.stderr
    assert "refitted" in r.stderr and "largest deviation" in r.stderr
    from cellwall.tools.surface import load_surface

    s = load_surface(str(out))
    # a fit-point spline passes through its fit points: so must the refitted curve
    p = s.bottom(np.linspace(0, 1, 20001))
    for q in b:
        assert np.linalg.norm(p - q, axis=1).min() < 1e-3


def test_roof_span_law_option_leaves_the_default_alone(tmp_path):
    from cellwall.tools.surface import snhm_surface

    law = tmp_path / "span.txt"
    law.write_text("# length span\n0 10\n165 10\n")
    out = tmp_path / "s.txt"
    before = snhm_surface().span_law.copy()
    assert run("--roof-span", law, "-o", out).returncode == 0
    span = read_model(str(out)).tables["roof_span"]
    np.testing.assert_array_equal(span["span"], [10.0, 10.0])
    np.testing.assert_array_equal(snhm_surface().span_law, before)


def test_curves_inside_an_inserted_block_are_read(tmp_path):
    """A drawing whose two curves sit in a block placed by an INSERT: the block is
    exploded and the wall is as long as the block's curves (50 m)."""
    import ezdxf

    doc = ezdxf.new()
    doc.header["$INSUNITS"] = 6
    blk = doc.blocks.new("CURVES")
    for z, layer in ((0, "BOTTOM"), (20, "TOP")):
        pts = [(x, 0.02 * x * (50 - x), z) for x in range(0, 51, 10)]
        blk.add_polyline3d(pts, dxfattribs={"layer": layer})
    doc.modelspace().add_blockref("CURVES", (10, 0, 0))
    p = tmp_path / "block.dxf"
    doc.saveas(p)
    r = subprocess.run(
        ["cw-loft", str(p), "-o", str(tmp_path / "s.txt")], capture_output=True, text=True
    )
    assert r.returncode == 0, r.stderr
    # the plan length of a polyline through these points, by hand: sum of its chords
    x = np.arange(0, 51, 10.0)
    y = 0.02 * x * (50 - x)
    plan = float(np.hypot(np.diff(x), np.diff(y)).sum())
    assert "wall length" in r.stderr
    said = float(r.stderr.split("wall length ")[1].split(" m")[0])
    assert abs(said - plan) < 0.05 * plan
