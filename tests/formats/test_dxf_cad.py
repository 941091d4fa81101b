"""The model DXF as CAD programs see it: FreeCAD finds every cell, LibreCAD prints an A3
page, extents and layers are declared, the text block does not overlap in plan."""

from __future__ import annotations

import subprocess
import sys

import ezdxf
import numpy as np
import pytest
from ezdxf import recover

from cellwall.formats._samples import grid_model, tagged_model
from cellwall.formats.io import read_model, write_model
from cellwall.formats.model import Model

from .cad_readers import closed_chains, dxf2pdf, freecad_layers, media_box_mm, pdf_segments


def mixed_model() -> Model:
    """Triangles of a grid plus the 3- to 7-gons of the tagged sample, side by side."""
    a, b = grid_model(5, 4), tagged_model()
    from cellwall.formats.model import Ragged, Table

    shift = 100
    nodes = {
        k: np.concatenate([a.nodes[k], b.nodes[k] + (shift if k == "id" else 0)])
        for k in ("id", "x", "y", "z")
    }
    nodes["x"][len(a.nodes) :] += 10.0
    nodes["tags"] = np.concatenate([a.nodes["tags"], b.nodes["tags"]])
    lines = {
        "id": np.concatenate([a.lines["id"], b.lines["id"] + shift]),
        "i": np.concatenate([a.lines["i"], b.lines["i"] + shift]),
        "j": np.concatenate([a.lines["j"], b.lines["j"] + shift]),
        "section": np.concatenate([a.lines["section"], b.lines["section"]]),
    }
    rows = a.cells["nodes"].tolists() + [[v + shift for v in r] for r in b.cells["nodes"].tolists()]
    cells = {
        "id": np.concatenate([a.cells["id"], b.cells["id"] + shift]),
        "nodes": Ragged.from_lists(rows),
    }
    return Model(
        {"nodes": Table(nodes), "lines": Table(lines), "cells": Table(cells)},
        meta={"name": "mixed"},
    )


@pytest.fixture(scope="module")
def ids_dxf(tmp_path_factory):
    """``cw-convert MODEL -o ids.dxf`` of the mixed model."""
    tmp = tmp_path_factory.mktemp("cad")
    model = mixed_model()
    src = tmp / "model.txt"
    write_model(model, str(src))
    out = tmp / "ids.dxf"
    r = subprocess.run(
        [sys.executable, "-m", "cellwall.tools.convert", str(src), "-o", str(out)],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    return read_model(str(src)), out, tmp


def cell_polygons(model: Model) -> list[np.ndarray]:
    xyz = model.xyz
    return [xyz[model.node_index(np.asarray(r))] for r in model.cells["nodes"].tolists()]


def assert_same_polygons(found: list[np.ndarray], cells: list[np.ndarray], tol: float):
    """Every cell is one found polygon with its corners in order (any start, either way)."""
    assert len(found) == len(cells)
    for k, (f, c) in enumerate(zip(found, cells, strict=True)):
        assert f.shape == c.shape, f"cell {k}: {len(f)} corners found, {len(c)} in the model"
        np.testing.assert_allclose(f, c, atol=tol, err_msg=f"cell {k}")


def test_freecad_imports_every_cell(ids_dxf):
    model, dxf, tmp = ids_dxf
    layers = freecad_layers(dxf, tmp)
    if layers is None:
        pytest.skip("FreeCAD (freecadcmd) is not installed")
    # FreeCAD keeps no 3DFACE/MESH: the cells come from the closed 3D polylines.
    # Its importer converts the drawing's metres to millimetres.
    chains = closed_chains(layers["CELLS_OUTLINE"]["edges"], tol=1e-6)
    assert_same_polygons([c / 1000 for c in chains], cell_polygons(model), tol=1e-9)
    # and every line and node
    n_edges = sum(len(v["edges"]) for k, v in layers.items() if k.startswith("LINES_"))
    assert n_edges == len(model.lines)
    assert len(layers["NODES"]["points"]) == len(model.nodes)


def test_ezdxf_recover_finds_every_cell_outline(ids_dxf):
    """ezdxf's tolerant reader (recover + audit) on the hand-formatted entities."""
    model, dxf, _ = ids_dxf
    doc, auditor = recover.readfile(dxf)
    assert not auditor.has_errors and not auditor.fixes
    polys = doc.modelspace().query("POLYLINE[layer=='CELLS_OUTLINE']")
    assert all(p.is_3d_polyline and p.is_closed for p in polys)
    found = [np.array([tuple(v) for v in p.points()]) for p in polys]
    assert_same_polygons(found, cell_polygons(model), tol=0.0)


def test_extents_layers_and_text_block(ids_dxf):
    model, dxf, _ = ids_dxf
    doc = ezdxf.readfile(dxf)
    lo, hi = np.array(doc.header["$EXTMIN"]), np.array(doc.header["$EXTMAX"])
    xyz = model.xyz
    assert np.all(lo <= xyz.min(axis=0)) and np.all(hi >= xyz.max(axis=0))
    assert np.all(np.abs(lo) < 1e6) and np.all(np.abs(hi) < 1e6)  # not the +/-1e20 default
    assert lo[2] == pytest.approx(xyz[:, 2].min()) and hi[2] == pytest.approx(xyz[:, 2].max())
    used = {e.dxf.layer for layout in doc.layouts for e in layout}
    assert {"LEGEND", "CELLS_OUTLINE", "SHEET"} <= used
    assert used <= {layer.dxf.name for layer in doc.layers}
    texts = doc.modelspace().query("TEXT")
    assert texts and {t.dxf.layer for t in texts} == {"LEGEND"}
    assert texts[0].dxf.text == "mixed" and any("date:" in t.dxf.text for t in texts)
    # in plan (x, y): the rows do not overlap each other and stay clear of the wall
    ys = sorted(t.dxf.insert[1] for t in texts)
    h = texts[0].dxf.height
    assert min(np.diff(ys)) >= 1.5 * h
    assert min(t.dxf.insert[0] for t in texts) > xyz[:, 0].max()
    assert h == pytest.approx(0.015 * np.hypot(*np.ptp(xyz[:, :2], axis=0)))


def test_a3_sheet_with_title_block(ids_dxf):
    model, dxf, _ = ids_dxf
    doc = ezdxf.readfile(dxf)
    sheet = doc.layouts.get("A3")
    assert sheet.dxf.paper_width == 420 and sheet.dxf.paper_height == 297
    assert tuple(doc.header["$PLIMMAX"]) == pytest.approx((0.42, 0.297))
    vps = [v for v in sheet.query("VIEWPORT") if v.dxf.id > 1]
    assert len(vps) == 2
    scales = {round(v.dxf.view_height / v.dxf.height, 6) for v in vps}  # model m per paper m
    assert len(scales) == 1
    scale = scales.pop()
    assert scale in (50, 100, 200, 250, 500, 1000)
    plan, elevation = vps
    assert tuple(plan.dxf.view_direction_vector) == (0, 0, 1)
    assert elevation.dxf.view_direction_vector[2] == 0  # a horizontal view: an elevation
    # the wall's plan, drawn at that scale, fits its viewport
    span = np.ptp(model.xyz[:, :2], axis=0) / scale
    assert span[0] < plan.dxf.width and span[1] < plan.dxf.height
    # and every viewport lies on the sheet
    for v in vps:
        cx, cy, _ = v.dxf.center
        assert 0 < cx - v.dxf.width / 2 and cx + v.dxf.width / 2 < 0.42
        assert 0 < cy - v.dxf.height / 2 and cy + v.dxf.height / 2 < 0.297
    texts = " | ".join(t.dxf.text for t in sheet.query("TEXT"))
    assert "mixed" in texts and "date:" in texts and f"1:{scale:g}" in texts


def test_librecad_prints_an_a3_page(ids_dxf):
    _, dxf, tmp = ids_dxf
    pdf = dxf2pdf(dxf, tmp)
    if pdf is None:
        pytest.skip("LibreCAD is not installed")
    w, h = media_box_mm(pdf)
    assert (w, h) == pytest.approx((420, 297), abs=1)  # was 420 m before paper limits
    assert len(pdf) > 5000  # the wall and the texts are drawn, not an empty page


def only(dxf, kinds: set[str], out):
    """A copy of ``dxf`` with nothing but the model-space entities of ``kinds``."""
    doc = ezdxf.readfile(dxf)
    for layout in doc.layouts:
        for e in list(layout):
            if layout.name != "Model" or e.dxftype() not in kinds:
                layout.delete_entity(e)
    doc.saveas(out)
    return out


def test_librecad_draws_every_cell_edge(ids_dxf):
    """LibreCAD keeps the outline polylines (every edge drawn), not the MESH faces."""
    model, dxf, tmp = ids_dxf
    outlines = dxf2pdf(only(dxf, {"POLYLINE"}, tmp / "outlines.dxf"), tmp)
    if outlines is None:
        pytest.skip("LibreCAD is not installed")
    edges = int(model.cells["nodes"].counts.sum())
    assert pdf_segments(outlines) >= edges
    faces = dxf2pdf(only(dxf, {"3DFACE", "MESH"}, tmp / "faces.dxf"), tmp)
    assert pdf_segments(faces) < edges  # the 5- to 7-gons (MESH) are lost without them


def test_snhm_sized_scale_is_standard():
    from cellwall.formats.dxf_sheet import standard_scale

    # 80 m on 0.4 m of paper: 1:200
    assert standard_scale(np.array([80.0, 30.0]), np.array([0.4, 0.2])) == 200
    assert standard_scale(np.array([80.1, 30.0]), np.array([0.4, 0.2])) == 250
