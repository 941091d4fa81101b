"""DXF: exact round trip of cellwall drawings, ezdxf audit, and hand-drawn DXF reading."""

from __future__ import annotations

import re

import ezdxf
import numpy as np
import pytest
from ezdxf.lldxf.validator import is_valid_layer_name

from cellwall.formats._samples import grid_model, model_differences, tagged_model
from cellwall.formats.dxf import APPID, layer_name, read_dxf
from cellwall.formats.errors import InputError
from cellwall.formats.io import read_model, write_model
from cellwall.formats.model import Model

from . import cli_round_trip

GEOMETRY = ("nodes", "lines", "cells")


def audit_errors(path) -> list:
    doc = ezdxf.readfile(path)
    auditor = doc.audit()
    return [str(e.message) for e in auditor.errors]


@pytest.mark.parametrize("make", [Model, tagged_model], ids=["empty", "tagged"])
def test_round_trip_and_audit(tmp_path, make):
    m = make()
    p = str(tmp_path / "m.dxf")
    write_model(m, p)
    assert audit_errors(p) == []
    back = read_model(p)
    assert model_differences(m, back, GEOMETRY) == []


def test_drawing_contents(tmp_path):
    m = tagged_model()
    p = str(tmp_path / "m.dxf")
    write_model(m, p)
    doc = ezdxf.readfile(p)
    assert doc.dxfversion == "AC1024"  # R2010
    assert doc.header["$INSUNITS"] == 6  # metres
    msp = doc.modelspace()
    points = msp.query("POINT")
    assert len(points) == 9 and {e.dxf.layer for e in points} == {"NODES"}
    lines = msp.query("LINE")
    assert len(lines) == 8
    assert sorted({e.dxf.layer for e in lines}) == sorted(
        {"LINES_RHS 200x100", "LINES_cold-formed #2", "LINES_-", "LINES__", "LINES_a%b"}
        | {"LINES_RHS"}
    )
    # a line's end points are its nodes' coordinates
    first = lines[0]
    assert tuple(first.dxf.start) == (0.0, 0.0, 0.0) and tuple(first.dxf.end) == (1.25, 0.0, 0.0)
    faces, meshes = msp.query("3DFACE"), msp.query("MESH")
    assert len(faces) == 4 and len(meshes) == 3  # 3-4 vertices as faces, 5-7 as meshes
    assert sorted(len(e.vertices) for e in meshes) == [5, 6, 7]
    xd = [t.value for t in points[0].get_xdata(APPID)]
    assert xd == ["node", 10, "bottom,left"]


def test_layer_names_are_valid():
    assert layer_name("RHS 200/100") == "LINES_RHS 200_100"
    assert layer_name("") == "LINES__"
    assert is_valid_layer_name(layer_name('a<b>c:d;e*f?"g'))


@pytest.mark.slow
def test_round_trip_100k_nodes(tmp_path):
    m = grid_model(250, 400)
    p = str(tmp_path / "big.dxf")
    write_model(m, p)
    back = read_model(p)
    assert model_differences(m, back, GEOMETRY) == []


def hand_drawn(path, jitter: float) -> None:
    """A square frame drawn by hand: LINEs, an LWPOLYLINE, a 3D POLYLINE, a POINT."""
    doc = ezdxf.new("R2000")
    msp = doc.modelspace()
    msp.add_line((0, 0, 0), (2, 0, 0), dxfattribs={"layer": "BEAMS"})
    msp.add_line((2 + jitter, 0, 0), (2, 2, 0), dxfattribs={"layer": "BEAMS"})
    msp.add_line((2, 2, 0), (2, 0, 0), dxfattribs={"layer": "BEAMS"})  # drawn twice
    msp.add_lwpolyline([(2, 2), (0, 2 - jitter), (0, 0)], dxfattribs={"layer": "EDGE"})
    msp.add_polyline3d([(0, 0, 0), (1, 1, 3), (2, 2, 0)], dxfattribs={"layer": "STRUTS"})
    msp.add_point((5, 5, 5))
    doc.saveas(path)


def test_hand_drawn_dxf_merges_end_points(tmp_path):
    p = str(tmp_path / "sketch.dxf")
    hand_drawn(p, jitter=4e-7)
    m = read_dxf(p)  # default tolerance 1e-6 m
    # nodes numbered 1.. in drawing order: (0,0,0) (2,0,0) (2,2,0) (0,2,0) (1,1,3) (5,5,5)
    assert m.nodes["id"].tolist() == [1, 2, 3, 4, 5, 6]
    expect = [(0, 0, 0), (2, 0, 0), (2, 2, 0), (0, 2, 0), (1, 1, 3), (5, 5, 5)]
    np.testing.assert_allclose(m.xyz, expect, atol=1e-6)
    ij = np.column_stack([m.lines["i"], m.lines["j"]]).tolist()
    assert ij == [[1, 2], [2, 3], [3, 4], [4, 1], [1, 5], [5, 3]]
    assert m.lines["section"].tolist() == ["BEAMS", "BEAMS", "EDGE", "EDGE", "STRUTS", "STRUTS"]
    assert m.lines["id"].tolist() == [1, 2, 3, 4, 5, 6]


def test_hand_drawn_tolerance_option(tmp_path):
    p = str(tmp_path / "sketch.dxf")
    hand_drawn(p, jitter=4e-7)
    m = read_model(p, tol=1e-8)  # the jittered line end (2 + 4e-7, 0, 0) stays apart
    assert len(m.nodes) == 7
    assert m.xyz[2].tolist() == [2 + 4e-7, 0.0, 0.0]
    assert len(read_model(p, tol=1e-3).nodes) == 6


def test_hand_drawn_faces_become_cells(tmp_path):
    doc = ezdxf.new("R2010")
    msp = doc.modelspace()
    msp.add_3dface([(0, 0, 0), (1, 0, 0), (1, 1, 0), (1, 1, 0)])
    msp.add_3dface([(0, 0, 0), (1, 1, 0), (0, 1, 0), (0, 1, 0)])
    mesh = msp.add_mesh()
    with mesh.edit_data() as d:
        d.vertices = [(1, 0, 0), (2, 0, 0), (2.5, 1, 0), (2, 2, 0), (1, 1, 0)]
        d.faces = [(0, 1, 2, 3, 4)]
    p = str(tmp_path / "faces.dxf")
    doc.saveas(p)
    m = read_dxf(p)
    assert len(m.nodes) == 7
    np.testing.assert_array_equal(m.xyz[4:], [(2, 0, 0), (2.5, 1, 0), (2, 2, 0)])
    assert m.cells["nodes"].tolists() == [[1, 2, 3], [1, 3, 4], [2, 5, 6, 7, 3]]


def test_not_a_dxf(tmp_path):
    p = tmp_path / "memo.dxf"
    p.write_text("0\nSECTION\n2\nHEADER\n")
    with pytest.raises(InputError) as e:
        read_model(str(p))
    assert str(e.value).startswith(str(p))


def test_no_entities(tmp_path):
    doc = ezdxf.new("R2010")
    p = str(tmp_path / "blank.dxf")
    doc.saveas(p)
    with pytest.raises(InputError, match="no model in the drawing: read nothing"):
        read_model(p)


def test_cli_round_trip(tmp_path):
    m = tagged_model()
    back = cli_round_trip(tmp_path, m, "m.dxf")
    assert audit_errors(str(tmp_path / "m.dxf")) == []
    assert model_differences(m, back, GEOMETRY) == []


def test_ezdxf_reading_gives_the_same_model(tmp_path, monkeypatch):
    """Re-saved by ezdxf, the file no longer matches the fast templates: ezdxf reads it."""
    import cellwall.formats._dxf_fast as fast

    m = tagged_model()
    p = str(tmp_path / "m.dxf")
    write_model(m, p)
    doc = ezdxf.readfile(p)
    doc.saveas(str(tmp_path / "resaved.dxf"))
    calls = []
    parse = fast.parse_file
    monkeypatch.setattr(fast, "parse_file", lambda path: calls.append(parse(path)) or calls[-1])
    for name in ("m.dxf", "resaved.dxf"):
        back = read_model(str(tmp_path / name))
        assert model_differences(m, back, GEOMETRY) == []
    assert calls[0] is not None  # the untouched file took the fast path
    monkeypatch.setattr(fast, "parse_file", lambda path: None)  # force ezdxf
    assert model_differences(m, read_model(p), GEOMETRY) == []


def test_truncated_dxf(tmp_path):
    p = tmp_path / "m.dxf"
    write_model(tagged_model(), str(p))
    data = p.read_bytes()
    p.write_bytes(data[: len(data) // 2])
    with pytest.raises(InputError) as e:
        read_model(str(p))
    # the file, and the line where ezdxf can tell one (where the cut falls varies: the
    # header carries the time of writing)
    assert re.match(rf"{re.escape(str(p))}(:\d+)?: ", str(e.value)), str(e.value)
    assert "\n" not in str(e.value)


def test_bad_xdata_names_the_line(tmp_path):
    p = tmp_path / "m.dxf"
    write_model(tagged_model(), str(p))
    text = p.read_text()
    # the id of line 4 becomes text: '1000\nline\n1071\n4\n' -> '1071\nfour\n'
    bad = text.replace("1000\nline\n1071\n4\n", "1000\nline\n1071\nfour\n", 1)
    assert bad != text
    p.write_text(bad)
    with pytest.raises(InputError) as e:
        read_model(str(p))
    msg = str(e.value)
    line = int(msg[len(str(p)) + 1 :].split(":")[0])
    assert bad.split("\n")[line - 1 : line + 1] in (["1071", "four"], ["four", "1071"]), msg


def test_hand_drawn_in_millimetres_reads_in_metres(tmp_path):
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 4  # millimetres
    msp = doc.modelspace()
    msp.add_line((0, 0, 0), (1500, 0, 0))
    msp.add_line((1500.0004, 0, 0), (1500, 2000, 0))  # 0.4 micrometres apart: merged
    p = str(tmp_path / "mm.dxf")
    doc.saveas(p)
    m = read_dxf(p)
    np.testing.assert_allclose(m.xyz, [(0, 0, 0), (1.5, 0, 0), (1.5, 2.0, 0)], atol=1e-12)
    assert len(m.lines) == 2


def test_too_long_text_is_refused_before_writing(tmp_path):
    m = Model.from_arrays([1, 2], [(0, 0, 0), (1, 0, 0)], lines=[(1, 2)], section=["S" * 300])
    out = tmp_path / "m.dxf"
    out.write_text("old")
    with pytest.raises(InputError, match="255 bytes"):
        write_model(m, str(out))
    assert out.read_text() == "old"
