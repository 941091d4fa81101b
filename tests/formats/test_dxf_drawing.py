"""DXF drawings from CAD programs: units, merge tolerance, T-junctions, curves by chords,
exploded blocks, polyface meshes, tags from layers, the read/ignored count, and a
cellwall DXF re-saved flat without its XDATA. Expected values are closed-form."""

from __future__ import annotations

import math
import subprocess
import sys
import warnings
from pathlib import Path

import ezdxf
import numpy as np
import pytest

from cellwall.formats.dxf import read_dxf
from cellwall.formats.dxf_drawing import default_tolerance, split_t_junctions
from cellwall.formats.errors import InputError
from cellwall.formats.io import write_model
from cellwall.formats.model import Model

from .cad_readers import resaved_flat_without_xdata

EXE = str(Path(sys.executable).with_name("cw-convert"))


def save(tmp_path, build, units: int | None = 6, name: str = "d.dxf") -> str:
    doc = ezdxf.new("R2010")
    if units is None:
        doc.header.hdrvars.pop("$INSUNITS", None)
    else:
        doc.header["$INSUNITS"] = units
    build(doc, doc.modelspace())
    p = str(tmp_path / name)
    doc.saveas(p)
    return p


def read(path, **kw) -> tuple[Model, list[str], list[str]]:
    """The model, the notes and the warnings of reading ``path``."""
    notes: list[str] = []
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        m = read_dxf(path, notes=notes, **kw)
    return m, notes, [str(x.message) for x in w]


def convert(*args, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([EXE, *map(str, args)], capture_output=True, text=True, cwd=cwd)


def square(doc, msp, size=4000.0):
    pts = [(0, 0), (size, 0), (size, size), (0, size)]
    for a, b in zip(pts, pts[1:] + pts[:1], strict=True):
        msp.add_line(a, b, dxfattribs={"layer": "EDGE"})


# -- units -----------------------------------------------------------------------------------
def test_units_option_overrides_the_header(tmp_path):
    p = save(tmp_path, square, units=4)  # declared millimetres: a 4 m square
    m, notes, _ = read(p)
    assert np.ptp(m.xyz[:, 0]) == 4.0 and "unit mm" in notes[1]
    m, notes, _ = read(p, units="cm")  # the user says centimetres: 40 m
    assert np.ptp(m.xyz[:, 0]) == pytest.approx(40.0, rel=1e-15) and "unit cm" in notes[1]


@pytest.mark.parametrize(
    ("code", "metres"), [(1, 0.0254), (2, 0.3048), (5, 0.01), (14, 0.1), (10, 0.9144)]
)
def test_insunits_codes(tmp_path, code, metres):
    p = save(tmp_path, lambda d, m: square(d, m, 100.0), units=code)
    m, _, _ = read(p)
    assert np.ptp(m.xyz[:, 0]) == pytest.approx(100.0 * metres, rel=1e-15)


def test_missing_unit_is_said_on_stderr(tmp_path):
    p = save(tmp_path, lambda d, m: square(d, m, 12.0), units=0)
    r = convert(p, "-o", tmp_path / "o.txt")
    assert r.returncode == 0, r.stderr
    assert "declares no unit ($INSUNITS missing or 0): taken as metres" in r.stderr
    r = convert(p, "-o", tmp_path / "o.txt", "--units", "m")
    assert "declares no unit" not in r.stderr


def test_implausible_extent_suggests_a_unit(tmp_path):
    # a 40 m wall drawn in millimetres, but the header says metres: 40 km
    p = save(tmp_path, lambda d, m: square(d, m, 40000.0), units=6)
    _, _, warned = read(p)
    assert len(warned) == 1 and "implausibly large" in warned[0]
    assert "in mm it would be 56.57 m (give --units mm)" in warned[0]  # diagonal 40 * sqrt(2)
    # a 12 m wall drawn in metres, read as millimetres: 17 mm of diagonal
    p = save(tmp_path, lambda d, m: square(d, m, 12.0), units=4, name="small.dxf")
    _, _, warned = read(p)
    assert len(warned) == 1 and "implausibly small" in warned[0] and "--units m)" in warned[0]
    _, _, warned = read(p, units="m")
    assert warned == []


# -- merge tolerance and T-junctions ---------------------------------------------------------
def test_default_tolerance_is_relative_to_the_drawing(tmp_path):
    xyz = np.array([[0.0, 0, 0], [300.0, 400.0, 0]])  # diagonal 500 m
    assert default_tolerance(xyz) == pytest.approx(5e-4)
    far = np.array([[1e9, 0, 0], [1e9 + 1e-3, 0, 0]])  # tiny drawing far away: float noise
    assert default_tolerance(far) == pytest.approx(64 * np.finfo(float).eps * (1e9 + 1e-3))


def jittered(jitter):
    def build(doc, msp):
        msp.add_line((0, 0), (100, 0))
        msp.add_line((100 + jitter, 0), (100, 50))
        msp.add_line((100, 50 + jitter), (0, 0))

    return build


def test_merge_count_and_tolerance(tmp_path):
    # diagonal sqrt(100^2 + 50^2) = 111.8 m: default tolerance 1.118e-4 m
    p = save(tmp_path, jittered(1e-4))
    m, notes, _ = read(p)
    assert len(m.nodes) == 3 and len(m.lines) == 3
    assert "merged 3 end points within 0.000112 m" in notes[1]
    p = save(tmp_path, jittered(2e-4), name="apart.dxf")
    m, notes, _ = read(p)
    assert len(m.nodes) == 5 and "merged 1 end points" in notes[1]
    m, notes, _ = read(p, tol=1e-3)  # --merge
    assert len(m.nodes) == 3 and "merged 3 end points within 0.001 m" in notes[1]


def t_frame(doc, msp):
    msp.add_line((0, 0), (4, 0), dxfattribs={"layer": "BEAM"})
    msp.add_line((2, 1e-7), (2, 3), dxfattribs={"layer": "POST"})  # ends on the beam
    msp.add_line((1, 3), (3, 3), dxfattribs={"layer": "TOP"})  # T at its middle too
    msp.add_line((4, 0), (6, 0), dxfattribs={"layer": "BEAM"})  # a plain continuation


def test_t_junctions_split_the_line(tmp_path):
    m, notes, _ = read(save(tmp_path, t_frame), tol=1e-6)
    assert "split lines at 2 T-junctions" in notes[1]
    ij = {
        tuple(sorted(m.xyz[m.node_index([i, j])][:, :2].round(6).ravel()))
        for i, j in zip(m.lines["i"], m.lines["j"], strict=True)
    }
    segments = {
        ((0, 0), (2, 0)),
        ((2, 0), (4, 0)),
        ((2, 0), (2, 3)),
        ((1, 3), (2, 3)),
        ((2, 3), (3, 3)),
        ((4, 0), (6, 0)),
    }
    assert ij == {tuple(sorted(np.ravel(s).astype(float))) for s in segments}
    assert m.lines["section"].tolist() == ["BEAM", "BEAM", "POST", "TOP", "TOP", "BEAM"]


def test_t_junction_split_is_vectorised_on_a_large_grid():
    """k long horizontal lines, each crossed by n short verticals ending on it:
    k * n split points, k * (n + 1) + k * n lines, in well under a second."""
    import time

    k, n = 100, 1000
    xs = np.arange(1, n + 1, dtype=float)
    pts, lines = [], []
    for r in range(k):
        y = 10.0 * r
        a = len(pts)
        pts += [(0.0, y, 0.0), (n + 1.0, y, 0.0)]
        lines.append((a, a + 1))
        base = len(pts)
        pts += [(x, y, 0.0) for x in xs] + [(x, y + 5.0, 0.0) for x in xs]
        lines += [(base + q, base + n + q) for q in range(n)]
    ids = np.arange(1, len(pts) + 1)
    m = Model.from_arrays(ids, np.array(pts), lines=np.array(lines) + 1)
    t = time.process_time()
    out, count = split_t_junctions(m, 1e-6)
    assert time.process_time() - t < 2.0
    assert count == k * n
    assert len(out.lines) == k * (n + 1) + k * n
    assert np.allclose(out.line_lengths().sum(), m.line_lengths().sum())


# -- entities -------------------------------------------------------------------------------
def test_arc_and_circle_by_chords(tmp_path):
    r, chord = 5.0, 1e-3

    def build(doc, msp):
        msp.add_arc((10, 0), r, 0, 90, dxfattribs={"layer": "ARCH"})
        msp.add_circle((30, 0), 2.0, dxfattribs={"layer": "RING"})

    m, notes, _ = read(save(tmp_path, build), chord=chord)
    assert notes[0] == "read 1 ARC, 1 CIRCLE"
    assert notes[1].endswith("; 2 curved entities as chords within 0.001 m")  # said
    arc = m.lines["section"] == "ARCH"
    ends = m.line_nodes()[arc]
    p = m.xyz[ends]
    # every vertex on the circle, every chord within the tolerance of it
    assert np.allclose(np.linalg.norm(p[..., :2] - [10, 0], axis=-1), r, atol=1e-12)
    half = np.linalg.norm(p[:, 1] - p[:, 0], axis=1) / 2
    sagitta = r - np.sqrt(r**2 - half**2)
    assert sagitta.max() <= chord
    # and no more pieces than twice the fewest that would do
    fewest = math.ceil((math.pi / 2) / (2 * math.acos(1 - chord / r)))
    assert fewest <= arc.sum() <= 2 * fewest
    ring = m.line_nodes()[m.lines["section"] == "RING"]
    assert sorted(np.bincount(ring.ravel())[np.unique(ring)].tolist()) == [2] * len(ring)


def test_ellipse_spline_and_bulge(tmp_path):
    def build(doc, msp):
        msp.add_ellipse((0, 0), major_axis=(4, 0), ratio=0.5, dxfattribs={"layer": "ELL"})
        # a clamped degree-2 spline on 3 control points is the Bezier parabola y = x(2 - x)
        msp.add_open_spline([(0, 0), (1, 2), (2, 0)], degree=2, dxfattribs={"layer": "SPL"})
        # bulge 1: a half circle of radius 1 from (10, 0) to (12, 0)
        msp.add_lwpolyline([(10, 0, 1), (12, 0, 0)], format="xyb", dxfattribs={"layer": "BUL"})

    m, notes, _ = read(save(tmp_path, build), chord=1e-3)
    assert notes[0] == "read 1 ELLIPSE, 1 LWPOLYLINE, 1 SPLINE"
    xyz, sec = m.xyz, m.lines["section"]

    def verts(layer):
        return xyz[np.unique(m.line_nodes()[sec == layer])]

    e = verts("ELL")
    assert np.allclose((e[:, 0] / 4) ** 2 + (e[:, 1] / 2) ** 2, 1, atol=1e-12)
    s = verts("SPL")
    assert len(s) > 3 and np.allclose(s[:, 1], s[:, 0] * (2 - s[:, 0]), atol=1e-12)
    b = verts("BUL")
    assert len(b) > 3 and np.allclose(np.linalg.norm(b[:, :2] - [11, 0], axis=1), 1, atol=1e-9)


def test_nested_blocks_are_exploded(tmp_path):
    def build(doc, msp):
        inner = doc.blocks.new("INNER")
        inner.add_line((0, 0), (1, 0))  # layer 0: takes the layer of the INSERT
        outer = doc.blocks.new("OUTER")
        outer.add_blockref("INNER", (0, 1))
        outer.add_line((0, 0), (0, 1), dxfattribs={"layer": "OWN"})
        msp.add_blockref(
            "OUTER", (10, 0), dxfattribs={"layer": "BLK", "rotation": 90, "xscale": 2, "yscale": 2}
        )
        msp.add_text("note")

    m, notes, _ = read(save(tmp_path, build))
    assert notes[0] == "read 1 INSERT; ignored 1 TEXT"
    got = {
        (s, tuple(np.round(m.xyz[m.node_index([i, j])][:, :2], 9).ravel()))
        for i, j, s in zip(m.lines["i"], m.lines["j"], m.lines["section"], strict=True)
    }
    # rotated 90 deg and scaled 2 about (10, 0): (x, y) -> (10 - 2y, 2x)
    assert got == {("BLK", (8.0, 0.0, 8.0, 2.0)), ("OWN", (10.0, 0.0, 8.0, 0.0))}


def test_polyface_mesh_becomes_cells(tmp_path):
    def build(doc, msp):
        pf = msp.add_polyface()
        pf.append_face([(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)])
        pf.append_face([(1, 0, 0), (2, 0, 0), (1, 1, 0)])

    m, notes, _ = read(save(tmp_path, build))
    assert notes[0] == "read 1 POLYLINE"
    rows = [m.xyz[m.node_index(r)].tolist() for r in m.cells["nodes"].tolists()]
    assert rows == [
        [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]],
        [[1, 0, 0], [2, 0, 0], [1, 1, 0]],
    ]
    assert len(m.nodes) == 5


def test_tags_from_tag_layers(tmp_path):
    def build(doc, msp):
        msp.add_line((0, 0), (5, 0), dxfattribs={"layer": "BEAM"})
        msp.add_point((0, 0), dxfattribs={"layer": "TAG_support"})
        msp.add_point((0, 0), dxfattribs={"layer": "TAG_bottom"})
        msp.add_point((5, 0), dxfattribs={"layer": "SUPPORT"})  # not a TAG_ layer

    m, _, _ = read(save(tmp_path, build))
    tags = dict(zip(map(tuple, m.xyz[:, :2].tolist()), m.nodes["tags"].tolist(), strict=True))
    assert set(tags[(0.0, 0.0)].split(",")) == {"support", "bottom"}
    assert tags[(5.0, 0.0)] == ""


def test_cw_convert_prints_what_was_read_and_ignored(tmp_path):
    def build(doc, msp):
        for k in range(3):
            msp.add_line((k, 0), (k + 1, 0))
        msp.add_lwpolyline([(0, 1), (1, 1), (1, 2)])
        msp.add_text("a")
        msp.add_text("b")
        msp.add_mtext("c")

    p = save(tmp_path, build)
    r = convert(p, "-o", tmp_path / "o.txt")
    assert r.returncode == 0, r.stderr
    assert "cw-convert: read 3 LINE, 1 LWPOLYLINE; ignored 2 TEXT, 1 MTEXT\n" in r.stderr


# -- a cellwall DXF re-saved by a 2-D program ------------------------------------------------
def test_resaved_flat_without_xdata_is_warned(tmp_path):
    from cellwall.formats._samples import tagged_model

    m = tagged_model()
    m.meta["space"] = "3d"
    src = tmp_path / "m.dxf"
    write_model(m, str(src))
    flat = resaved_flat_without_xdata(src, tmp_path / "flat.dxf")
    back, notes, warned = read(str(flat))
    assert any("without its CELLWALL XDATA" in w and "ids renumbered" in w for w in warned)
    assert any("every z is 0 but the model was 3-D" in w for w in warned)
    # the members come back from the LINES_ layers (not the cell outlines): 8 lines, their
    # sections; the drawing aids are counted, not read
    assert len(back.lines) == 8 and "drawing aids" in notes[0]
    # (flat, line 10-20 lies on line 10-11: split there, its piece a repeated line)
    assert (
        {"RHS 200x100", "RHS"}
        <= set(back.lines["section"].tolist())
        <= {"RHS 200x100", "cold-formed #2", "-", "_", "a%b", "RHS"}
    )
    # a planar model (space domain) loses nothing by being flat: no height warning
    m.meta["space"] = "domain"
    m.set_xyz(m.xyz * [1, 1, 0])
    write_model(m, str(src))
    _, _, warned = read(str(resaved_flat_without_xdata(src, tmp_path / "flat2.dxf")))
    assert len(warned) == 1 and "without its CELLWALL XDATA" in warned[0]


def test_hand_added_line_in_a_cellwall_dxf_is_warned(tmp_path):
    from cellwall.formats._samples import tagged_model

    src = tmp_path / "m.dxf"
    write_model(tagged_model(), str(src))
    doc = ezdxf.readfile(src)
    doc.modelspace().add_line((0, 0, 0), (0, 0, 5), dxfattribs={"layer": "LINES_extra"})
    doc.saveas(src)
    back, _, warned = read(str(src))
    assert any("carry no CELLWALL XDATA (added by hand?)" in w for w in warned)
    assert len(back.lines) == 9


def test_refused_unit_code(tmp_path):
    p = save(tmp_path, square, units=42)
    with pytest.raises(InputError, match=r"header \$INSUNITS: unknown \$INSUNITS code 42"):
        read(p)
