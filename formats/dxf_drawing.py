"""Reading a DXF drawn by hand (no cellwall XDATA) into a model.

What becomes what (see docs/formats.md, "Drawings made by hand"):

- ``LINE``, ``LWPOLYLINE``, 2D/3D ``POLYLINE``: one line per segment (bulges, arcs in a
  polyline, are flattened like ARCs); ``ARC``, ``CIRCLE``, ``ELLIPSE``, ``SPLINE``:
  polylines whose chords stay within ``chord`` metres of the curve; each line's section
  is its layer's name;
- ``POINT``: a node; a POINT on a layer ``TAG_<name>`` tags its node ``<name>``;
- ``3DFACE``, ``MESH`` faces, polyface and polygon-mesh ``POLYLINE`` faces: cells;
- ``INSERT``: its block's entities, exploded (nested blocks too), in the INSERT's place;
  entities on layer ``0`` inside a block take the INSERT's layer;
- anything else (TEXT, HATCH, DIMENSION, ...) is ignored and counted.

Coordinates are scaled to metres (``--units`` or ``$INSUNITS``), end points within the
merge tolerance become one node, end points on another line's interior split that line
(a T-junction).
"""

from __future__ import annotations

import math
import warnings
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from .dxf_units import check_extent, drawing_scale
from .errors import InputError
from .model import Model

CHORD_M = 1e-3  # default chord tolerance (m): largest distance of a chord from its curve
MERGE_RELATIVE = 1e-6  # default merge tolerance, times the bounding-box diagonal
TAG_PREFIX = "TAG_"
CURVES = ("ARC", "CIRCLE", "ELLIPSE", "SPLINE")
MAX_NESTING = 16


@dataclass
class DrawingReport:
    """What reading a drawing did: entities read and ignored (by type), the unit, the
    merge tolerance (m), end points merged and T-junction splits."""

    read: Counter = field(default_factory=Counter)
    ignored: Counter = field(default_factory=Counter)
    unit: str = "m"
    tol: float = 0.0
    merged: int = 0
    split: int = 0
    chord: float = CHORD_M  # chord tolerance (m) of the curves read as chords
    curved: int = 0  # entities with curves (arcs, splines, bulges) read as chords

    def entity_line(self) -> str:
        def listing(c: Counter) -> str:
            return ", ".join(
                f"{n} {k}" for k, n in sorted(c.items(), key=lambda kv: (-kv[1], kv[0]))
            )

        text = f"read {listing(self.read) or 'nothing'}"
        return text + (f"; ignored {listing(self.ignored)}" if self.ignored else "")

    def lines(self) -> list[str]:
        chords = f"; {self.curved} curved entities as chords within {self.chord:.3g} m"
        return [
            self.entity_line(),
            f"unit {self.unit}; merged {self.merged} end points within {self.tol:.3g} m; "
            f"split lines at {self.split} T-junctions" + (chords if self.curved else ""),
        ]


class _Collector:
    """Points, segments and faces in drawing units, as entities are visited."""

    def __init__(self, chord_units: float):
        self.chord = chord_units
        self.pts: list[tuple[float, float, float]] = []
        self.tags: dict[int, str] = {}
        self.segs: list[tuple[int, int]] = []
        self.seg_layer: list[str] = []
        self.faces: list[list[int]] = []
        self.face_src: list[str] = []
        self.report = DrawingReport()

    def add(self, p) -> int:
        self.pts.append((float(p[0]), float(p[1]), float(p[2]) if len(p) > 2 else 0.0))
        return len(self.pts) - 1

    def chain(self, points, layer: str, closed: bool = False) -> None:
        ks = [self.add(p) for p in points]
        if closed and len(ks) > 2 and self.pts[ks[0]] != self.pts[ks[-1]]:
            ks.append(ks[0])
        for a, b in zip(ks[:-1], ks[1:], strict=True):
            self.segs.append((a, b))
            self.seg_layer.append(layer)

    def face(self, vertices, where: str) -> None:
        vs = [tuple(v) for v in vertices]
        uniq = [v for k, v in enumerate(vs) if k == 0 or v != vs[k - 1]]
        if len(uniq) > 1 and uniq[-1] == uniq[0]:
            uniq.pop()
        self.faces.append([self.add(v) + 1 for v in uniq])
        self.face_src.append(where)


def _where(e) -> str:
    handle = e.dxf.get("handle") or "(in a block)"
    return f"{e.dxftype()} entity #{handle}"


def _visit(e, c: _Collector, path: str, layer: str, depth: int = 0, root=None) -> None:
    """Add entity ``e`` (drawn on ``layer``; in the block of INSERT ``root``) to ``c``."""
    t = e.dxftype()
    root = root or e
    where = _where(root) + ("" if root is e else f" ({t} in its block)")
    try:
        if t == "INSERT":
            if depth >= MAX_NESTING:
                raise InputError(f"blocks nested deeper than {MAX_NESTING}", path, where)
            c.report.read["INSERT"] += depth == 0
            for v in e.virtual_entities():
                vl = v.dxf.get("layer", "0")
                _visit(v, c, path, layer if vl == "0" else vl, depth + 1, root)
            return
        if t == "POINT":
            k = c.add(e.dxf.location)
            if layer.upper().startswith(TAG_PREFIX) and len(layer) > len(TAG_PREFIX):
                c.tags[k] = layer[len(TAG_PREFIX) :]
        elif t == "LINE":
            c.chain([e.dxf.start, e.dxf.end], layer)
        elif t == "LWPOLYLINE":
            if any(b for b in e.get_points("b")):
                _flatten_path(e, c, layer)
            else:
                c.chain(list(e.vertices_in_wcs()), layer, e.closed)
        elif t == "POLYLINE":
            if e.is_poly_face_mesh or e.is_polygon_mesh:
                from ezdxf.render import MeshBuilder

                mesh = MeshBuilder.from_polyface(e)
                for face in mesh.faces:
                    c.face([mesh.vertices[k] for k in face], where)
            elif any(v.dxf.get("bulge", 0) for v in e.vertices):
                _flatten_path(e, c, layer)
            else:
                c.chain(list(e.points_in_wcs()), layer, e.is_closed)
        elif t in CURVES:
            c.report.curved += 1
            pts = list(e.flattening(c.chord))
            c.chain(pts, layer, closed=t == "CIRCLE")
        elif t == "3DFACE":
            c.face([v for k in range(4) if (v := e.dxf.get(f"vtx{k}")) is not None], where)
        elif t == "MESH":
            vs = list(e.vertices)
            for f in e.faces:
                c.face([vs[k] for k in f], where)
        else:
            c.report.ignored[t] += 1
            return
    except InputError:
        raise
    except Exception as err:  # ezdxf raises several kinds for a damaged entity
        msg = " ".join(str(err).split()) or type(err).__name__
        raise InputError(f"unreadable {t} ({msg})", path, where) from None
    if depth == 0:
        c.report.read[t] += 1
    if c.pts and not np.isfinite(c.pts[-1]).all():
        raise InputError("non-finite coordinate", path, where)


def _flatten_path(e, c: _Collector, layer: str) -> None:
    """A 2-D polyline with bulges: each bulged segment an exact circular arc, cut into
    chords within the chord tolerance; coordinates from the entity's OCS to the WCS."""
    from ezdxf.math import ConstructionArc, Vec2, bulge_to_arc

    c.report.curved += 1
    if e.dxftype() == "LWPOLYLINE":
        xyb = [(p[0], p[1], p[2]) for p in e.get_points("xyb")]
        z, closed = float(e.dxf.elevation), e.closed
    else:
        xyb = [(*tuple(v.dxf.location)[:2], v.dxf.get("bulge", 0.0)) for v in e.vertices]
        z, closed = float(e.dxf.elevation[2]), e.is_closed
    if closed and len(xyb) > 1:
        xyb.append((xyb[0][0], xyb[0][1], 0.0))
    pts = [Vec2(xyb[0][:2])]
    for (x0, y0, bulge), (x1, y1, _) in zip(xyb[:-1], xyb[1:], strict=True):
        start, end = Vec2(x0, y0), Vec2(x1, y1)
        if bulge and start != end:
            centre, a0, a1, r = bulge_to_arc(start, end, bulge)
            arc = ConstructionArc(centre, r, math.degrees(a0), math.degrees(a1))
            arc_pts = [Vec2(p) for p in arc.flattening(c.chord)]
            if (arc_pts[0] - start).magnitude > (arc_pts[-1] - start).magnitude:
                arc_pts.reverse()  # a negative bulge runs clockwise
            pts += arc_pts[1:-1]
        pts.append(end)
    ocs = e.ocs()
    c.chain([ocs.to_wcs((p.x, p.y, z)) for p in pts], layer)


def default_tolerance(xyz: np.ndarray) -> float:
    """The merge tolerance (m) of a drawing: 1e-6 of its bounding-box diagonal, never
    below 64 ulps of its largest coordinate (float noise), never 0."""
    if not len(xyz):
        return 0.0
    diag = float(np.linalg.norm(np.ptp(xyz, axis=0)))
    noise = 64 * np.finfo(float).eps * float(np.abs(xyz).max())
    return max(MERGE_RELATIVE * diag, noise, np.finfo(float).tiny)


def read_drawing(
    doc,
    entities,
    path: str,
    tol: float | None = None,
    units: str | None = None,
    chord: float | None = None,
    section_prefix: str = "",
) -> tuple[Model, DrawingReport]:
    """The model drawn by ``entities`` of ``doc``, and what reading it did.

    ``tol`` (m): merge tolerance, default :func:`default_tolerance`; ``units``: the
    drawing unit (overrides ``$INSUNITS``); ``chord`` (m): chord tolerance of curves,
    default :data:`CHORD_M`; ``section_prefix``: taken off layer names for sections
    (``LINES_`` for a cellwall DXF re-saved without its XDATA).
    """
    from .clean import merge_nodes

    scale, unit = drawing_scale(doc.header.get("$INSUNITS"), units, path)
    chord_m = CHORD_M if chord is None else float(chord)
    if not chord_m > 0:
        raise InputError(f"--chord must be a number > 0, got {chord!r}")
    c = _Collector(chord_m / scale)
    c.report.unit, c.report.chord = unit, chord_m
    for e in entities:
        _visit(e, c, path, e.dxf.get("layer", "0"))
    if not c.pts:
        raise InputError(
            f"no model in the drawing: {c.report.entity_line()} (a model is drawn with LINE, "
            "POLYLINE, ARC, SPLINE, POINT, 3DFACE or MESH entities)",
            path,
        )
    xyz = np.asarray(c.pts, float).reshape(-1, 3) * scale
    diag = float(np.linalg.norm(np.ptp(xyz, axis=0)))
    check_extent(diag, unit, path)
    n = len(xyz)
    tags = np.full(n, "", dtype=object)
    for k, tag in c.tags.items():
        tags[k] = tag
    model = Model.from_arrays(
        np.arange(1, n + 1),
        xyz,
        lines=np.asarray(c.segs, np.int64).reshape(-1, 2) + 1,
        cells=c.faces,
        section=[
            s[len(section_prefix) :] if section_prefix and s.startswith(section_prefix) else s
            for s in c.seg_layer
        ],
    )
    model.nodes["tags"] = tags.astype(str)
    tol_m = default_tolerance(xyz) if tol is None else float(tol)
    c.report.tol = tol_m
    model, clean = merge_nodes(model, tol_m)
    c.report.merged = clean.merged_nodes
    model, c.report.split = split_t_junctions(model, tol_m)
    if c.report.split:
        model, _ = merge_nodes(model, 0.0)  # a split may repeat a line drawn twice
    return _renumbered(model, n), c.report


def split_t_junctions(model: Model, tol: float) -> tuple[Model, int]:
    """Split every line at the line end points that lie on its interior within ``tol``
    metres (more than ``tol`` from both its ends); return the model and the number of
    split points."""
    m = len(model.lines)
    if m == 0:
        return model, 0
    from scipy.spatial import cKDTree

    xyz = model.xyz
    ij = np.column_stack([model.node_index(model.lines["i"]), model.node_index(model.lines["j"])])
    ends = np.unique(ij)
    a, b = xyz[ij[:, 0]], xyz[ij[:, 1]]
    d = b - a
    length = np.linalg.norm(d, axis=1)
    # long lines are queried piece by piece, so that no ball holds half the drawing
    piece = max(4.0 * float(np.median(length)), 8.0 * tol)
    pieces = np.maximum(np.ceil(length / piece), 1).astype(np.int64)
    owner = np.repeat(np.arange(m), pieces)
    first = np.repeat(np.cumsum(pieces) - pieces, pieces)
    k = np.arange(len(owner)) - first
    f0, f1 = k / pieces[owner], (k + 1) / pieces[owner]
    centre = a[owner] + ((f0 + f1) / 2)[:, None] * d[owner]
    radius = length[owner] / pieces[owner] / 2 + tol
    tree = cKDTree(xyz[ends])
    near = tree.query_ball_point(centre, radius, return_sorted=False)
    counts = np.fromiter(map(len, near), np.int64, len(owner))
    if counts.sum() == 0:
        return model, 0
    line = np.repeat(owner, counts)
    node = ends[np.concatenate([np.asarray(v, np.int64) for v in near if v])]
    pair = np.unique(line * len(xyz) + node)  # a node near two pieces of one line
    line, node = pair // len(xyz), pair % len(xyz)
    keep = (node != ij[line, 0]) & (node != ij[line, 1])
    line, node = line[keep], node[keep]
    rel = xyz[node] - a[line]
    t = np.einsum("ij,ij->i", rel, d[line]) / np.maximum(length[line] ** 2, np.finfo(float).tiny)
    off = np.linalg.norm(rel - t[:, None] * d[line], axis=1)
    along = t * length[line]
    hit = (off <= tol) & (along > tol) & (along < length[line] - tol)
    line, node, t = line[hit], node[hit], t[hit]
    if not len(line):
        return model, 0
    # stops along every line: its start (t=0), the split points, its end (t=1)
    all_lines = np.arange(m)
    s_line = np.concatenate([all_lines, line, all_lines])
    s_t = np.concatenate([np.zeros(m), t, np.ones(m)])
    s_node = np.concatenate([ij[:, 0], node, ij[:, 1]])
    order = np.lexsort((s_t, s_line))
    s_line, s_node = s_line[order], s_node[order]
    same = s_line[1:] == s_line[:-1]
    parent = s_line[:-1][same]
    ids = model.nodes["id"]
    lines = model.lines.take(parent)
    lines["i"] = ids[s_node[:-1][same]]
    lines["j"] = ids[s_node[1:][same]]
    lines["id"] = np.arange(1, len(parent) + 1)
    model.tables["lines"] = lines
    return model, int(len(line))


def _renumbered(model: Model, n: int) -> Model:
    """Nodes numbered 1.. in drawing order, lines and cells likewise."""
    old = model.nodes["id"]
    remap = np.zeros(n + 1, np.int64)
    remap[old] = np.arange(1, len(old) + 1)
    model.nodes["id"] = np.arange(1, len(old) + 1)
    if len(model.lines):
        model.lines["i"] = remap[model.lines["i"]]
        model.lines["j"] = remap[model.lines["j"]]
        model.lines["id"] = np.arange(1, len(model.lines) + 1)
    if len(model.cells):
        model.cells["nodes"] = model.cells["nodes"].map_values(lambda v: remap[v])
        model.cells["id"] = np.arange(1, len(model.cells) + 1)
    return model


def cellwall_layout(doc) -> bool:
    """Whether a drawing has the layers of a model DXF cellwall writes (``NODES`` and
    ``LINES_<section>``, or the legend mark), whatever program saved it last."""
    from .dxf_meta import LEGEND_MARK

    layers = {layer.dxf.name for layer in doc.layers}
    if "NODES" in layers and any(n.startswith("LINES_") for n in layers):
        return True
    return any(str(t).startswith(LEGEND_MARK) for t in _legend(doc))


def _legend(doc) -> list[str]:
    return [
        str(t.dxf.text)
        for t in doc.modelspace().query("TEXT MTEXT")
        if t.dxf.get("layer") == "LEGEND"
    ]


def warn_lost_xdata(doc, xyz: np.ndarray, path: str, partly: bool) -> None:
    """Warn that a cellwall model DXF is read as a drawing: its CELLWALL XDATA is gone
    (re-saved by a program that drops XDATA, e.g. LibreCAD) or, ``partly``, missing on
    entities added by hand; ids are then renumbered. Warn too when such a drawing is flat
    (every z = 0) although its model was 3-D (``space 3d`` in its meta or legend)."""
    from .dxf_meta import header_meta

    if partly:
        warnings.warn(
            f"{path}: a cellwall DXF with entities that carry no CELLWALL XDATA (added by "
            "hand?): read as a drawing, ids renumbered 1.. in drawing order",
            stacklevel=2,
        )
    else:
        warnings.warn(
            f"{path}: a cellwall DXF without its CELLWALL XDATA (re-saved by another CAD "
            "program?): ids renumbered 1.. in drawing order, node tags lost, sections from "
            "the LINES_ layers",
            stacklevel=2,
        )
    legend = _legend(doc)
    space = header_meta(doc).get("space") or next(
        (t.split(":", 1)[1].strip() for t in legend if t.startswith("space:")), None
    )
    if space == "3d" and len(xyz) and not np.any(xyz[:, 2]):
        warnings.warn(
            f"{path}: every z is 0 but the model was 3-D (space 3d): the heights were lost "
            "when the drawing was re-saved (a 2-D CAD program keeps x, y only)",
            stacklevel=2,
        )
