"""DXF drawings of the surface: the curves (exact SPLINE entities), the rulings and the
unfolded domain outline; and the fabrication segments, one layer per piece."""

from __future__ import annotations

import numpy as np

from .surface import Surface


def _new_doc():
    import ezdxf

    doc = ezdxf.new("R2010", setup=False)
    doc.units = 6  # metres
    return doc


def surface_dxf(surface: Surface, path: str, n_rulings: int = 65) -> None:
    """Layers BOTTOM, TOP (splines), RULINGS (lines), DOMAIN (closed polyline in u, v)."""
    doc = _new_doc()
    for name, color in (("BOTTOM", 1), ("TOP", 5), ("RULINGS", 8), ("DOMAIN", 3)):
        doc.layers.add(name, color=color)
    msp = doc.modelspace()
    for name, curve in (("BOTTOM", surface.bottom), ("TOP", surface.top)):
        spline = msp.add_spline(dxfattribs={"layer": name})
        spline.dxf.degree = curve.k
        spline.control_points = [tuple(p) for p in curve.c]
        spline.knots = list(map(float, curve.t))
    t = np.linspace(0.0, 1.0, n_rulings)
    b, c = surface.bottom(t), surface.top(t)
    for p, q in zip(b, c, strict=True):
        msp.add_line(tuple(p), tuple(q), dxfattribs={"layer": "RULINGS"})
    uv, _ = surface.domain()
    msp.add_lwpolyline([tuple(p) for p in uv], close=True, dxfattribs={"layer": "DOMAIN"})
    _finish(
        doc,
        np.vstack([b, c]),
        [
            "surface",
            "BOTTOM, TOP  edge curves",
            "RULINGS  rulings",
            "DOMAIN  unfolded domain (u, v)",
        ],
        extra=uv,
    )
    doc.saveas(path)


def segments_dxf(pieces, path: str) -> None:
    """One closed 3D polyline per piece (its boundary on the surface), layer SEG_iu_iv."""
    doc = _new_doc()
    msp = doc.modelspace()
    for p in pieces:
        layer = f"SEG_{p.iu:02d}_{p.iv:02d}"
        doc.layers.add(layer)
        msp.add_polyline3d([tuple(x) for x in p.outline], close=True, dxfattribs={"layer": layer})
    pts = np.vstack([np.asarray(p.outline, float) for p in pieces]) if pieces else np.zeros((0, 3))
    _finish(doc, pts, [f"{len(pieces)} fabrication segments", "SEG_iu_iv  one layer per piece"])
    doc.saveas(path)


def _finish(doc, xyz: np.ndarray, rows: list[str], extra: np.ndarray | None = None) -> None:
    """Text block, extents, layers and A3 sheet (:mod:`cellwall.formats.dxf_sheet`)."""
    import datetime

    from cellwall.formats import dxf_sheet

    pts = np.asarray(xyz, float).reshape(-1, 3)
    if extra is not None and len(extra):
        e = np.asarray(extra, float)
        pts = np.vstack([pts, np.column_stack([e[:, :2], np.zeros(len(e))])])
    rows = [*rows, f"date: {datetime.date.today().isoformat()}"]
    dxf_sheet.finish(doc, pts, rows)
