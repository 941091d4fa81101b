"""DXF (R2010, via ezdxf) for CAD: the model as 3D LINEs, POINTs and faces.

Written: nodes as POINTs on layer ``NODES``; lines as 3D LINEs on layer
``LINES_<section>`` (characters a layer name cannot hold become ``_``); cells as 3DFACEs
(3 or 4 vertices; a triangle repeats its last vertex) or MESH entities (5 or more) on
layer ``CELLS``, and again as closed 3D POLYLINEs on layer ``CELLS_OUTLINE`` (FreeCAD and
LibreCAD import no 3DFACE or MESH but keep polylines). ``$INSUNITS`` is 6 (metres). A text
block beside the wall (name, pattern, criteria, date, layer legend), the extents and a
plot-ready A3 layout are added by :mod:`.dxf_sheet`; readers skip those (and the
outlines), which carry no model data. Every entity carries XDATA of the
application ``CELLWALL``: ``node id tags``, ``line id i j section``, ``cell id n v1 ..
vn`` (strings escaped as in the native format), so a cellwall DXF reads back exactly.

A DXF drawn by hand (LINEs, LWPOLYLINEs, POLYLINEs, POINTs, 3DFACEs and MESHes without
that XDATA) reads too: the end points are merged within ``tol`` metres into nodes
numbered 1.. in drawing order, polylines become one line per segment, faces become
cells, each line's section is its layer
name, zero-length and repeated lines are dropped (thesis 7.1). Coordinates are scaled
to metres by the drawing's ``$INSUNITS`` (millimetres, centimetres, inches, feet, ...;
unitless is taken as metres) before merging.

The document skeleton (header, tables, objects) is made by ezdxf; the entities, which are
most of a large file, are formatted directly as DXF text (ezdxf would take minutes at a
few hundred thousand entities) and the result is what ezdxf itself reads and audits clean.
"""

from __future__ import annotations

import io
import itertools
import re
from pathlib import Path

import numpy as np

from ._dxf_fast import DRAWING_LAYERS
from .errors import InputError
from .model import Model, Ragged, Table

APPID = "CELLWALL"
INSUNITS_METRES = 6
_BAD_LAYER = re.compile(r'[<>/\\":;?*|=`,\x00-\x1f]')
INT32 = 2**31 - 1
XDATA_TEXT = 255  # bytes in one XDATA string (group 1000)
OUTLINE_LAYER = "CELLS_OUTLINE"

_HEAD = "  0\n{kind}\n  5\n%X\n330\n{owner}\n100\nAcDbEntity\n  8\n%s\n100\n{sub}\n"
_XD = f"1001\n{APPID}\n"


def layer_name(section: str) -> str:
    """The layer of the lines of ``section``."""
    return "LINES_" + (_BAD_LAYER.sub("_", section) or "_")


def _esc(values) -> list[str]:
    """Native-format escapes of ``values``, each distinct string escaped once."""
    from .native import escape

    uniq, inv = np.unique(np.asarray(values, dtype=str), return_inverse=True)
    esc = escape(uniq.tolist())
    return [esc[k] for k in inv.ravel().tolist()]


def _unesc(s: str) -> str:
    from .native import unescape

    return str(unescape([s])[0])


# -- writing -------------------------------------------------------------------------------
def write_dxf(model: Model, path: str) -> None:
    """Write ``model`` as a DXF R2010 file at ``path``."""
    Path(path).write_text(dxf_text(model), encoding="utf-8")


def dxf_text(model: Model) -> str:
    """The DXF text of ``model``."""
    import ezdxf

    for name in ("nodes", "lines", "cells"):
        ids = model.tables[name]["id"]
        if len(ids) and (ids.max() > INT32 or ids.min() < -INT32):
            raise InputError(f"{name} ids beyond 32 bits cannot be stored in DXF XDATA")
    for table, col in (("nodes", "tags"), ("lines", "section")):
        values = np.asarray(model.tables[table][col], dtype=str)
        long = [v for v in np.unique(values).tolist() if len(_esc([v])[0].encode()) > XDATA_TEXT]
        if long:
            raise InputError(
                f"{table} {col} {long[0][:40]!r}... is longer than the {XDATA_TEXT} bytes "
                "a DXF XDATA string holds"
            )
    doc = ezdxf.new("R2010", setup=False)
    doc.header["$INSUNITS"] = INSUNITS_METRES
    doc.header["$MEASUREMENT"] = 1
    doc.appids.add(APPID)
    sections = np.asarray(model.lines["section"], dtype=str)
    uniq, sec_idx = np.unique(sections, return_inverse=True)
    layers = [layer_name(s) for s in uniq.tolist()]
    for name in ["NODES", "CELLS", OUTLINE_LAYER, *dict.fromkeys(layers)]:
        if name not in doc.layers:
            doc.layers.add(name)
    doc.layers.get(OUTLINE_LAYER).color = 8  # grey
    _dress(doc, model, uniq.tolist())
    owner = doc.modelspace().block_record.dxf.handle
    buf = io.StringIO()
    doc.write(buf)
    text = buf.getvalue()
    m = re.search(r"\$HANDSEED\n  5\n([0-9A-Fa-f]+)\n", text)
    seed = int(m.group(1), 16)
    parts, seed = _entities(model, owner, seed, np.asarray(layers)[sec_idx.ravel()])
    text = text[: m.start(1)] + f"{seed:X}" + text[m.end(1) :]
    at = text.index("ENTITIES\n") + len("ENTITIES\n")
    return text[:at] + parts + text[at:]


def _dress(doc, model: Model, sections: list[str]) -> None:
    """Text block, extents and A3 sheet of the drawing (see :mod:`.dxf_sheet`)."""
    from . import dxf_sheet

    rows = dxf_sheet.model_rows(model, model.meta.get("name") or None)
    legend = ["layers:", "NODES  nodes (points)"]
    legend += [f"{layer_name(s)}  members, section {s}" for s in sections[:20]]
    if len(sections) > 20:
        legend.append(f"... {len(sections) - 20} more LINES_ layers")
    legend += ["CELLS  cell faces", f"{OUTLINE_LAYER}  cell outlines"]
    dxf_sheet.finish(doc, model.xyz, rows + legend, sheet_rows=rows)


def _chain(*cols) -> tuple:
    return tuple(itertools.chain.from_iterable(zip(*cols, strict=True)))


def _coordinate_strings(model: Model) -> np.ndarray:
    """``(n, 3)`` object array of each node coordinate's shortest exact text (``repr``)."""
    xyz = model.xyz
    out = np.empty(xyz.shape, dtype=object)
    for q in range(3):
        out[:, q] = [repr(v) for v in xyz[:, q].tolist()]
    return out


def _entities(model: Model, owner: str, seed: int, line_layers: np.ndarray) -> tuple[str, int]:
    nodes, lines, cells = model.nodes, model.lines, model.cells
    out = []
    n = len(nodes)
    sxyz = _coordinate_strings(model)  # formatted once, picked by index for lines and faces
    if n:
        tmpl = _HEAD.format(kind="POINT", owner=owner, sub="AcDbPoint") + (
            f" 10\n%s\n 20\n%s\n 30\n%s\n{_XD}1000\nnode\n1071\n%d\n1000\n%s\n"
        )
        handles = range(seed, seed + n)
        seed += n
        ids = nodes["id"].tolist()
        tags = _esc(nodes["tags"].tolist())
        coords = [sxyz[:, q].tolist() for q in range(3)]
        out.append((tmpl * n) % _chain(handles, ["NODES"] * n, *coords, ids, tags))
    m = len(lines)
    if m:
        ends = model.line_nodes()
        tmpl = _HEAD.format(kind="LINE", owner=owner, sub="AcDbLine") + (
            " 10\n%s\n 20\n%s\n 30\n%s\n 11\n%s\n 21\n%s\n 31\n%s\n"
            f"{_XD}1000\nline\n1071\n%d\n1071\n%d\n1071\n%d\n1000\n%s\n"
        )
        handles = range(seed, seed + m)
        seed += m
        cols = [sxyz[ends[:, e], q].tolist() for e in (0, 1) for q in range(3)]
        sec = _esc(np.asarray(lines["section"], str).tolist())
        ij = [lines["id"].tolist(), lines["i"].tolist(), lines["j"].tolist()]
        out.append((tmpl * m) % _chain(handles, line_layers.tolist(), *cols, *ij, sec))
    if len(cells):
        out.append(_cells_text(model, owner, seed, sxyz))
        seed += len(cells)
        text, seed = _outlines_text(model, owner, seed, sxyz)
        out.append(text)
    return "".join(out), seed


def _outlines_text(model: Model, owner: str, seed: int, sxyz: np.ndarray) -> tuple[str, int]:
    """Each cell as a closed 3D POLYLINE (VERTEX ... SEQEND) on the outline layer."""
    rag: Ragged = model.cells["nodes"]
    counts = rag.counts
    vidx = model.node_index(rag.values).tolist()
    n_cells, n_vert = len(counts), len(vidx)
    # handles: polyline, its vertices, its seqend, cell after cell
    first = seed + np.concatenate([[0], np.cumsum(counts + 2)[:-1]]).astype(np.int64)
    head = "  0\n%s\n  5\n%X\n330\n%s\n100\nAcDbEntity\n  8\n" + OUTLINE_LAYER + "\n"
    poly = head + "100\nAcDb3dPolyline\n 66\n1\n 10\n0.0\n 20\n0.0\n 30\n0.0\n 70\n9\n"
    vert = head + (
        "100\nAcDbVertex\n100\nAcDb3dPolylineVertex\n 10\n%s\n 20\n%s\n 30\n%s\n 70\n32\n"
    )
    row = rag.row_ids()
    vh = (first[row] + 1 + (np.arange(n_vert) - rag.offsets[row])).tolist()
    owners = [f"{h:X}" for h in first[row].tolist()]
    vtext = (vert * n_vert) % _chain(
        ["VERTEX"] * n_vert, vh, owners, *(sxyz[vidx, q].tolist() for q in range(3))
    )
    # cut back per vertex, then group per cell
    marker = "  0\nVERTEX\n"
    vparts = [marker + t for t in vtext.split(marker)[1:]]
    ptext = (poly * n_cells) % _chain(["POLYLINE"] * n_cells, first.tolist(), [owner] * n_cells)
    pparts = [t for t in ptext.split("  0\nPOLYLINE\n")[1:]]
    seq_h = (first + counts + 1).tolist()
    seqs = (head * n_cells) % _chain(
        ["SEQEND"] * n_cells, seq_h, [f"{h:X}" for h in first.tolist()]
    )
    sparts = ["  0\nSEQEND\n" + t for t in seqs.split("  0\nSEQEND\n")[1:]]
    offs = rag.offsets.tolist()
    out = [
        "  0\nPOLYLINE\n" + pparts[k] + "".join(vparts[offs[k] : offs[k + 1]]) + sparts[k]
        for k in range(n_cells)
    ]
    return "".join(out), seed + int(np.sum(counts + 2))


def _cells_text(model: Model, owner: str, seed: int, sxyz: np.ndarray) -> str:
    """3DFACE / MESH entities in the cells' order (formatted a vertex count at a time)."""
    cells = model.cells
    rag: Ragged = cells["nodes"]
    counts = rag.counts
    vidx = model.node_index(rag.values)
    ids = cells["id"]
    texts = np.empty(len(cells), dtype=object)
    handles = np.arange(seed, seed + len(cells))
    for c in np.unique(counts).tolist():
        rows = np.flatnonzero(counts == c)
        conn = vidx[rag.offsets[rows][:, None] + np.arange(c)]
        vids = rag.values[rag.offsets[rows][:, None] + np.arange(c)]
        xd = f"{_XD}1000\ncell\n1071\n%d\n1070\n{c}\n" + "1071\n%d\n" * c
        if c <= 4:
            kind = "3DFACE"
            tmpl = _HEAD.format(kind=kind, owner=owner, sub="AcDbFace")
            corner = [conn[:, min(k, c - 1)] for k in range(4)]
            tmpl += "".join(f" 1{k}\n%s\n 2{k}\n%s\n 3{k}\n%s\n" for k in range(4)) + xd
            coords = [sxyz[v, q].tolist() for v in corner for q in range(3)]
        else:
            kind = "MESH"
            tmpl = _HEAD.format(kind=kind, owner=owner, sub="AcDbSubDMesh")
            tmpl += f" 71\n2\n 72\n0\n 91\n0\n 92\n{c}\n" + " 10\n%s\n 20\n%s\n 30\n%s\n" * c
            tmpl += f" 93\n{c + 1}\n 90\n{c}\n" + "".join(f" 90\n{k}\n" for k in range(c))
            tmpl += " 94\n0\n 95\n0\n 90\n0\n" + xd
            coords = [sxyz[conn[:, k], q].tolist() for k in range(c) for q in range(3)]
        cols = [handles[rows].tolist(), ["CELLS"] * len(rows), *coords, ids[rows].tolist()]
        cols += [vids[:, k].tolist() for k in range(c)]
        # one formatting pass for the group, cut back into entities at their first line
        marker = f"  0\n{kind}\n"
        body = (tmpl * len(rows)) % _chain(*cols)
        texts[rows] = [marker + t for t in body.split(marker)[1:]]
    return "".join(texts.tolist())


# -- reading -------------------------------------------------------------------------------
def read_dxf(path: str, tol: float = 1e-6) -> Model:
    """Read a DXF: exactly when written by cellwall, else by merging end points within ``tol``."""
    fast = _read_fast(path)
    if fast is not None:
        return fast
    doc = _open(path)
    msp = doc.modelspace()
    kinds = ("POINT", "LINE", "3DFACE", "MESH", "LWPOLYLINE", "POLYLINE")
    entities = [e for e in msp if e.dxftype() in kinds]
    if APPID in doc.appids:  # written by cellwall: outlines, texts are drawing aids
        entities = [e for e in entities if e.dxf.layer not in DRAWING_LAYERS]
    if not entities and APPID in doc.appids:
        return Model()  # an empty cellwall model
    if not entities:
        raise InputError(
            "no POINT, LINE, LWPOLYLINE, POLYLINE, 3DFACE or MESH entities in the model space",
            path,
        )
    tagged = [e.has_xdata(APPID) for e in entities]
    if all(tagged):
        return _read_exact(entities, path)
    return _read_drawn(entities, path, tol, metres_per_unit(doc.header.get("$INSUNITS", 0)))


def _read_fast(path: str) -> Model | None:
    """An untouched cellwall DXF, read by position (see :mod:`._dxf_fast`); else ``None``."""
    from . import _dxf_fast as fast

    try:
        text = Path(path).read_bytes().decode("utf-8")
    except (UnicodeDecodeError, OSError):
        return None
    head = text[:20000]
    if "\nAC1024\n" not in head or f"\n{APPID}\n" not in text[: text.find("ENTITIES")]:
        return None
    parsed = fast.parse(text)
    if parsed is None:
        return None
    (nh, nid, x, y, z, tags), (lh, lid, li, lj, sec), (ch, cid, verts) = parsed
    tag_map = {u: _unesc(u) for u in set(tags)}
    try:
        nodes = Table(
            {
                "id": fast.to_int(nid),
                "x": fast.to_float(x),
                "y": fast.to_float(y),
                "z": fast.to_float(z),
                "tags": np.asarray([tag_map[t] for t in tags] or [""], str)[: len(tags)],
            }
        )
        secs = {u: _unesc(u) for u in set(sec)}
        lines = Table(
            {
                "id": fast.to_int(lid),
                "i": fast.to_int(li),
                "j": fast.to_int(lj),
                "section": np.asarray([secs[u] for u in sec] or [""], str)[: len(sec)],
            }
        )
        counts = np.fromiter(map(len, verts), np.int64, len(verts))
        offsets = np.zeros(len(verts) + 1, np.int64)
        np.cumsum(counts, out=offsets[1:])
        flat = list(itertools.chain.from_iterable(verts))
        cells = Table({"id": fast.to_int(cid), "nodes": Ragged(offsets, fast.to_int(flat))})
    except ValueError:
        return None  # let ezdxf read it and name the bad entity
    model = Model({"nodes": nodes, "lines": lines, "cells": cells})
    from ._convert import require_consistent

    where = {"nodes": ("POINT", nh), "lines": ("LINE", lh), "cells": ("face", ch)}

    def locate(table: str, row: int):
        kind, handles = where.get(table, ("entity", []))
        place = f"{kind} entity #{handles[row]}" if 0 <= row < len(handles) else None
        return path, place

    return require_consistent(model, locate)


def _open(path: str):
    import ezdxf

    with open(path, "rb") as f:
        head = f.read(4096)
    if b"\x00" in head and not head.startswith(b"AutoCAD Binary DXF"):
        raise InputError("not a DXF file (binary data)", path, 1)
    if not head.strip():
        raise InputError("empty file (expected a DXF drawing)", path)
    try:
        return ezdxf.readfile(path)
    except ezdxf.DXFStructureError as e:
        msg = " ".join(str(e).split())
        m = re.search(r"line:? (\d+)", msg)
        raise InputError(
            f"not a valid DXF file: {msg}", path, int(m.group(1)) if m else None
        ) from None
    except Exception as e:  # ezdxf raises several kinds for a damaged file
        msg = " ".join(str(e).split()) or type(e).__name__
        if "is not a DXF file" in msg:
            msg = "no DXF group code / value structure found"
        raise InputError(f"not a readable DXF file: {msg}", path) from None


def _where(e) -> str:
    return f"{e.dxftype()} entity #{e.dxf.handle}"


def _xdata(e, path: str) -> list:
    return [t.value for t in e.get_xdata(APPID)]


def _read_exact(entities, path: str) -> Model:
    node_rows, line_rows, cell_rows = [], [], []
    for e in entities:
        xd = _xdata(e, path)
        kind = xd[0] if xd else None
        try:
            if kind == "node":
                p = e.dxf.location
                node_rows.append((int(xd[1]), p.x, p.y, p.z, _unesc(str(xd[2])), e))
            elif kind == "line":
                line_rows.append((int(xd[1]), int(xd[2]), int(xd[3]), _unesc(str(xd[4])), e))
            elif kind == "cell":
                cnt = int(xd[2])
                vs = [int(v) for v in xd[3 : 3 + cnt]]
                if len(vs) != cnt:
                    raise ValueError(f"{cnt} vertex ids announced, {len(vs)} found")
                cell_rows.append((int(xd[1]), vs, e))
            else:
                raise ValueError(f"unknown record kind {kind!r}")
        except (ValueError, IndexError, TypeError) as err:
            raise InputError(f"bad {APPID} XDATA ({err})", path, _where(e)) from None
    xyz = np.array([r[1:4] for r in node_rows], float).reshape(-1, 3)
    nodes = Table(
        {
            "id": np.array([r[0] for r in node_rows], np.int64),
            "x": xyz[:, 0],
            "y": xyz[:, 1],
            "z": xyz[:, 2],
            "tags": np.array([r[4] for r in node_rows] or [""], str)[: len(node_rows)],
        }
    )
    lines = Table(
        {
            "id": np.array([r[0] for r in line_rows], np.int64),
            "i": np.array([r[1] for r in line_rows], np.int64),
            "j": np.array([r[2] for r in line_rows], np.int64),
            "section": np.array([r[3] for r in line_rows] or [""], str)[: len(line_rows)],
        }
    )
    cells = Table(
        {
            "id": np.array([r[0] for r in cell_rows], np.int64),
            "nodes": Ragged.from_lists(r[1] for r in cell_rows),
        }
    )
    model = Model({"nodes": nodes, "lines": lines, "cells": cells})
    ents = {"nodes": node_rows, "lines": line_rows, "cells": cell_rows}
    from ._convert import require_consistent

    return require_consistent(
        model, lambda t, r: (path, _where(ents[t][r][-1]) if t in ents and r >= 0 else None)
    )


# $INSUNITS code -> metres per drawing unit (0, unitless, is taken as metres)
UNIT_METRES = {0: 1.0, 1: 0.0254, 2: 0.3048, 4: 1e-3, 5: 1e-2, 6: 1.0, 7: 1e3, 14: 0.1}


def metres_per_unit(insunits) -> float:
    """The length of one drawing unit in metres, from the ``$INSUNITS`` header code."""
    try:
        code = int(insunits)
    except (TypeError, ValueError):
        code = 0
    return UNIT_METRES.get(code, 1.0)


def _read_drawn(entities, path: str, tol: float, scale: float = 1.0) -> Model:
    from .clean import merge_nodes

    pts: list[tuple[float, float, float]] = []
    segs: list[tuple[int, int]] = []
    seg_layer: list[str] = []
    faces: list[list[int]] = []

    def add(p) -> int:
        pts.append((float(p[0]), float(p[1]), float(p[2]) if len(p) > 2 else 0.0))
        return len(pts) - 1

    for e in entities:
        t = e.dxftype()
        layer = e.dxf.layer
        if t == "POINT":
            add(e.dxf.location)
        elif t == "LINE":
            segs.append((add(e.dxf.start), add(e.dxf.end)))
            seg_layer.append(layer)
        elif t in ("LWPOLYLINE", "POLYLINE"):
            if t == "POLYLINE" and (e.is_poly_face_mesh or e.is_polygon_mesh):
                continue
            vs = list(e.vertices_in_wcs()) if t == "LWPOLYLINE" else list(e.points_in_wcs())
            ks = [add(v) for v in vs]
            if e.is_closed and len(ks) > 2:
                ks.append(ks[0])
            for a, b in itertools.pairwise(ks):
                segs.append((a, b))
                seg_layer.append(layer)
        elif t == "3DFACE":
            vs = [e.dxf.get(f"vtx{k}") for k in range(4)]
            uniq = [v for k, v in enumerate(vs) if v is not None and (k == 0 or v != vs[k - 1])]
            if len(uniq) > 1 and uniq[-1] == uniq[0]:
                uniq.pop()
            faces.append([add(v) + 1 for v in uniq])
        elif t == "MESH":
            vs = list(e.vertices)
            for face in e.faces:
                faces.append([add(vs[k]) + 1 for k in face])
        if pts and not all(np.isfinite(pts[-1])):
            raise InputError("non-finite coordinate", path, _where(e))
    n = len(pts)
    ids = np.arange(1, n + 1)
    segs_a = np.asarray(segs, np.int64).reshape(-1, 2) + 1
    model = Model.from_arrays(
        ids,
        np.asarray(pts, float).reshape(-1, 3) * scale,
        lines=segs_a,
        cells=faces,
        section=seg_layer,
    )
    model, _ = merge_nodes(model, tol)
    # renumber the surviving nodes 1.. in drawing order
    old = model.nodes["id"]
    new = np.arange(1, len(old) + 1)
    remap = np.zeros(n + 1, np.int64)
    remap[old] = new
    model.nodes["id"] = new
    if len(model.lines):
        model.lines["i"] = remap[model.lines["i"]]
        model.lines["j"] = remap[model.lines["j"]]
        model.lines["id"] = np.arange(1, len(model.lines) + 1)
    if len(model.cells):
        model.cells["nodes"] = model.cells["nodes"].map_values(lambda v: remap[v])
        model.cells["id"] = np.arange(1, len(model.cells) + 1)
    return model
