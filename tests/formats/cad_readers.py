"""Independent readers of a DXF: FreeCAD's importer (``freecadcmd``) and LibreCAD's
``dxf2pdf``. Each helper returns ``None`` when the program is not installed."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np

# Run by freecadcmd: FreeCAD's own DXF importer (Import.readDXF, the C++ one), one compound
# per layer; every edge of the layer named in CW_LAYER, in the importer's order, as JSON.
FREECAD_SCRIPT = """
import json, os
import FreeCAD, Import
FreeCAD.ParamGet("User parameter:BaseApp/Preferences/Mod/Draft").SetBool("groupLayers", True)
doc = FreeCAD.newDocument("cw")
Import.readDXF(os.environ["CW_DXF"], doc.Name, True)
out = {}
for o in doc.Objects:
    s = getattr(o, "Shape", None)
    if s is None:
        continue
    out[o.Label] = {
        "edges": [[list(e.Vertexes[0].Point), list(e.Vertexes[-1].Point)] for e in s.Edges],
        "points": [list(v.Point) for v in s.Vertexes] if not s.Edges else [],
    }
with open(os.environ["CW_OUT"], "w") as f:
    json.dump(out, f)
"""


def freecad_layers(dxf: Path, tmp: Path) -> dict | None:
    """``{layer: {"edges": [[p, q], ...], "points": [...]}}`` as FreeCAD imports ``dxf``
    (coordinates in FreeCAD's millimetres); ``None`` without ``freecadcmd``."""
    exe = shutil.which("freecadcmd") or shutil.which("FreeCADCmd")
    if exe is None:
        return None
    script = tmp / "fc_import.py"
    script.write_text(FREECAD_SCRIPT)
    out = tmp / "fc_layers.json"
    home = tmp / "fc_home"
    home.mkdir(exist_ok=True)
    env = dict(os.environ, CW_DXF=str(dxf), CW_OUT=str(out), HOME=str(home))
    r = subprocess.run(
        [exe, str(script)], capture_output=True, text=True, env=env, timeout=300, cwd=tmp
    )
    assert out.exists(), r.stdout[-2000:] + r.stderr[-2000:]
    return json.loads(out.read_text())


def closed_chains(edges: list, tol: float) -> list[np.ndarray]:
    """The closed polygons an ordered edge list makes: a chain ends where an edge comes
    back to the chain's first point. Each polygon is ``(k, 3)``, one row per corner."""
    chains, current = [], []
    for p, q in edges:
        p, q = np.asarray(p, float), np.asarray(q, float)
        if current and np.linalg.norm(current[-1] - p) > tol:
            raise AssertionError(f"edge {p} -> {q} does not continue the chain")
        if not current:
            current = [p]
        current.append(q)
        if len(current) > 3 and np.linalg.norm(current[-1] - current[0]) <= tol:
            chains.append(np.array(current[:-1]))
            current = []
    assert not current, "an open chain is left at the end"
    return chains


def dxf2pdf(dxf: Path, tmp: Path) -> bytes | None:
    """The PDF LibreCAD's ``dxf2pdf`` makes of ``dxf`` with its default settings."""
    exe = shutil.which("librecad")
    if exe is None:
        return None
    out = tmp / "pdf"
    out.mkdir(exist_ok=True)
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen", HOME=str(tmp))
    r = subprocess.run(
        [exe, "dxf2pdf", "-t", str(out), str(dxf)],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        cwd=tmp,
    )
    pdf = out / (dxf.stem + ".pdf")
    assert pdf.exists(), r.stdout + r.stderr
    return pdf.read_bytes()


def media_box_mm(pdf: bytes) -> tuple[float, float]:
    """Width and height of the first page of ``pdf`` in millimetres."""
    m = re.search(rb"/MediaBox\s*\[\s*([-\d.]+)\s+([-\d.]+)\s+([-\d.]+)\s+([-\d.]+)\s*\]", pdf)
    assert m, "no MediaBox in the PDF"
    x0, y0, x1, y1 = (float(v) for v in m.groups())
    return (x1 - x0) * 25.4 / 72, (y1 - y0) * 25.4 / 72


def pdf_segments(pdf: bytes) -> int:
    """How many straight segments (``l`` operators) the page streams of ``pdf`` draw."""
    import zlib

    n = 0
    for m in re.finditer(rb"stream\r?\n(.*?)\r?\nendstream", pdf, re.S):
        try:
            text = zlib.decompress(m.group(1))
        except zlib.error:
            text = m.group(1)
        n += len(re.findall(rb"\sl\s", text))
    return n


def resaved_flat_without_xdata(dxf: Path, out: Path) -> Path:
    """``dxf`` as a 2-D CAD program that keeps no XDATA re-saves it (what LibreCAD does to
    a cellwall DXF: its GUI is the only way to save, so this is made with ezdxf): every
    CELLWALL XDATA, the application id and the header's custom properties gone, every z
    set to 0, 3DFACE and MESH entities dropped; layers, texts and polylines kept."""
    import ezdxf

    doc = ezdxf.readfile(dxf)
    msp = doc.modelspace()
    for e in list(msp):
        kind = e.dxftype()
        if kind in ("3DFACE", "MESH"):
            msp.delete_entity(e)
            continue
        e.discard_xdata("CELLWALL")
        if kind == "POINT":
            x, y, _ = e.dxf.location
            e.dxf.location = (x, y, 0.0)
        elif kind == "LINE":
            e.dxf.start = (*tuple(e.dxf.start)[:2], 0.0)
            e.dxf.end = (*tuple(e.dxf.end)[:2], 0.0)
        elif kind == "POLYLINE":
            for v in e.vertices:
                v.dxf.location = (*tuple(v.dxf.location)[:2], 0.0)
        elif kind in ("TEXT", "MTEXT"):
            x, y, _ = e.dxf.insert
            e.dxf.insert = (x, y, 0.0)
    doc.header.custom_vars.clear()
    doc.appids.discard("CELLWALL")
    doc.saveas(out)
    return out
