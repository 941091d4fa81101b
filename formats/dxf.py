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
from collections import Counter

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
    """DXF-safe escapes of ``values`` (see :func:`.dxf_meta.dxf_escape`), each distinct
    string escaped once."""
    from .dxf_meta import dxf_escape

    uniq, inv = np.unique(np.asarray(values, dtype=str), return_inverse=True)
    esc = dxf_escape(uniq.tolist())
    return [esc[k] for k in inv.ravel().tolist()]


def _unesc(s: str) -> str:
    from .strings import unescape

    return str(unescape([s])[0])


# -- writing -------------------------------------------------------------------------------
def write_dxf(model: Model, path: str) -> None:
    """Write ``model`` as a DXF R2010 file at ``path`` (the entities in chunks of
    :data:`CHUNK_ROWS` rows, so memory stays a few times the model's own)."""
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        for part in dxf_parts(model):
            f.write(part)


def dxf_text(model: Model) -> str:
    """The DXF text of ``model``."""
    return "".join(dxf_parts(model))


def dxf_parts(model: Model):
    """The DXF text of ``model`` in pieces: header to ENTITIES, entity chunks, the rest."""
    import ezdxf

    from .dxf_meta import properties, warn_dropped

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
    props = properties(model)
    warn_dropped(model)
    doc = ezdxf.new("R2010", setup=False)
    doc.header["$INSUNITS"] = INSUNITS_METRES
    doc.header["$MEASUREMENT"] = 1
    for tag, value in props:
        doc.header.custom_vars.append(tag, value)
    doc.appids.add(APPID)
    sections = np.asarray(model.lines["section"], dtype=str)
    uniq, sec_idx = np.unique(sections, return_inverse=True)
    layers = [layer_name(s) for s in uniq.tolist()]
    for name in ["NODES", "CELLS", OUTLINE_LAYER, *dict.fromkeys(layers)]:
        if name not in doc.layers:
            doc.layers.add(name)
    doc.layers.get(OUTLINE_LAYER).color = 8  # grey
    _dress(doc, model, uniq.tolist())
    n_handles = len(model.nodes) + len(model.lines) + len(model.cells)
    n_handles += int(np.sum(model.cells["nodes"].counts + 2))
    text, at, owner, seed = _skeleton(doc, n_handles)
    yield text[:at]
    end = yield from _entities(model, owner, seed, np.asarray(layers)[sec_idx.ravel()])
    assert end == seed + n_handles
    yield text[at:]


def _skeleton(doc, n_handles: int) -> tuple[str, int, str, int]:
    """The text of ``doc`` with ``n_handles`` handles kept free for entities written as
    text: (text, where the ENTITIES go, the model space's handle, the first free handle)."""
    owner = doc.modelspace().block_record.dxf.handle
    buf = io.StringIO()
    doc.write(buf)
    text = buf.getvalue()
    del buf
    m = re.search(r"\$HANDSEED\n  5\n([0-9A-Fa-f]+)\n", text)
    seed = int(m.group(1), 16)
    text = text[: m.start(1)] + f"{seed + n_handles:X}" + text[m.end(1) :]
    return text, text.index("ENTITIES\n") + len("ENTITIES\n"), owner, seed


def write_line_drawing(
    doc, path: str, xyz: np.ndarray, ends: np.ndarray, layers: np.ndarray, rgb=None
) -> None:
    """Write ``doc`` (an ezdxf document with its layers, texts and sheet) with one 3D
    LINE per row of ``ends`` (m, 2 node rows into ``xyz``) on ``layers`` (m,) and, if
    given, the true colour ``rgb`` (m, 3) ints 0-255; the LINEs are formatted as text
    (see the module docstring), the file replaced atomically."""
    from .io import atomic_path

    n = len(ends)
    text, at, owner, seed = _skeleton(doc, n)
    head = _HEAD.format(kind="LINE", owner=owner, sub="AcDbLine")
    if rgb is not None:
        head = head.replace("100\nAcDbLine\n", "420\n%d\n100\nAcDbLine\n")
    tmpl = head + " 10\n%r\n 20\n%r\n 30\n%r\n 11\n%r\n 21\n%r\n 31\n%r\n"
    with atomic_path(path) as tmp, open(tmp, "w", encoding="utf-8", newline="\n") as f:
        f.write(text[:at])
        for a in range(0, n, CHUNK_ROWS):
            b = min(a + CHUNK_ROWS, n)
            cols = [range(seed + a, seed + b), np.asarray(layers[a:b], dtype=str).tolist()]
            if rgb is not None:
                c = np.asarray(rgb[a:b], dtype=np.int64)
                cols.append(((c[:, 0] << 16) | (c[:, 1] << 8) | c[:, 2]).tolist())
            cols += [xyz[ends[a:b, e], q].tolist() for e in (0, 1) for q in range(3)]
            f.write((tmpl * (b - a)) % _chain(*cols))
        f.write(text[at:])


def _dress(doc, model: Model, sections: list[str]) -> None:
    """Text block, extents and A3 sheet of the drawing (see :mod:`.dxf_sheet`)."""
    from . import dxf_sheet

    rows = dxf_sheet.model_rows(model, model.meta.get("name") or None)
    legend = ["layers:", "NODES  nodes (points)"]
    legend += [f"{layer_name(s)}  members, section {s}" for s in sections[:20]]
    if len(sections) > 20:
        legend.append(f"... {len(sections) - 20} more LINES_ layers")
    legend += ["CELLS  cell faces", f"{OUTLINE_LAYER}  cell outlines"]
    from .dxf_meta import LEGEND_MARK

    legend.append(f"{LEGEND_MARK}: ids, tags and sections in {APPID} XDATA")
    if model.meta.get("space"):
        legend.append(f"space: {model.meta['space']}")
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


CHUNK_ROWS = 50_000  # entities formatted at a time


def _entities(model: Model, owner: str, seed: int, line_layers: np.ndarray):
    """Yield the entity text chunk by chunk; return the next free handle."""
    nodes, lines, cells = model.nodes, model.lines, model.cells
    n = len(nodes)
    sxyz = _coordinate_strings(model)  # formatted once, picked by index for lines and faces
    tmpl = _HEAD.format(kind="POINT", owner=owner, sub="AcDbPoint") + (
        f" 10\n%s\n 20\n%s\n 30\n%s\n{_XD}1000\nnode\n1071\n%d\n1000\n%s\n"
    )
    for a in range(0, n, CHUNK_ROWS):
        b = min(a + CHUNK_ROWS, n)
        ids = nodes["id"][a:b].tolist()
        tags = _esc(nodes["tags"][a:b].tolist())
        coords = [sxyz[a:b, q].tolist() for q in range(3)]
        yield (tmpl * (b - a)) % _chain(
            range(seed + a, seed + b), ["NODES"] * (b - a), *coords, ids, tags
        )
    seed += n
    m = len(lines)
    ends = model.line_nodes() if m else np.zeros((0, 2), np.int64)
    tmpl = _HEAD.format(kind="LINE", owner=owner, sub="AcDbLine") + (
        " 10\n%s\n 20\n%s\n 30\n%s\n 11\n%s\n 21\n%s\n 31\n%s\n"
        f"{_XD}1000\nline\n1071\n%d\n1071\n%d\n1071\n%d\n1000\n%s\n"
    )
    for a in range(0, m, CHUNK_ROWS):
        b = min(a + CHUNK_ROWS, m)
        cols = [sxyz[ends[a:b, e], q].tolist() for e in (0, 1) for q in range(3)]
        sec = _esc(np.asarray(lines["section"][a:b], str).tolist())
        ij = [lines[c][a:b].tolist() for c in ("id", "i", "j")]
        yield (tmpl * (b - a)) % _chain(
            range(seed + a, seed + b), line_layers[a:b].tolist(), *cols, *ij, sec
        )
    seed += m
    nc = len(cells)
    rag: Ragged = cells["nodes"]
    vidx = model.node_index(rag.values) if nc else np.zeros(0, np.int64)
    for a in range(0, nc, CHUNK_ROWS):
        b = min(a + CHUNK_ROWS, nc)
        yield _cells_text(_rows(rag, a, b), vidx, cells["id"][a:b], owner, seed + a, sxyz)
    seed += nc
    for a in range(0, nc, CHUNK_ROWS):
        b = min(a + CHUNK_ROWS, nc)
        text, seed = _outlines_text(_rows(rag, a, b), vidx, owner, seed, sxyz)
        yield text
    return seed


def _rows(rag: Ragged, a: int, b: int) -> Ragged:
    """Rows ``a:b`` of ``rag``, offsets still into ``rag.values``."""
    return Ragged(rag.offsets[a : b + 1], rag.values)


def _outlines_text(
    rag: Ragged, vidx_all: np.ndarray, owner: str, seed: int, sxyz: np.ndarray
) -> tuple[str, int]:
    """Each cell of ``rag`` as a closed 3D POLYLINE (VERTEX ... SEQEND) on the outline
    layer (``rag.offsets`` index ``vidx_all``, the node rows of every cell vertex)."""
    counts = np.diff(rag.offsets)
    offs = rag.offsets - rag.offsets[0]
    vidx = vidx_all[rag.offsets[0] : rag.offsets[-1]].tolist()
    n_cells, n_vert = len(counts), len(vidx)
    # handles: polyline, its vertices, its seqend, cell after cell
    first = seed + np.concatenate([[0], np.cumsum(counts + 2)[:-1]]).astype(np.int64)
    head = "  0\n%s\n  5\n%X\n330\n%s\n100\nAcDbEntity\n  8\n" + OUTLINE_LAYER + "\n"
    poly = head + "100\nAcDb3dPolyline\n 66\n1\n 10\n0.0\n 20\n0.0\n 30\n0.0\n 70\n9\n"
    vert = head + (
        "100\nAcDbVertex\n100\nAcDb3dPolylineVertex\n 10\n%s\n 20\n%s\n 30\n%s\n 70\n32\n"
    )
    row = np.repeat(np.arange(n_cells), counts)
    vh = (first[row] + 1 + (np.arange(n_vert) - offs[row])).tolist()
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
    offs = offs.tolist()
    out = [
        "  0\nPOLYLINE\n" + pparts[k] + "".join(vparts[offs[k] : offs[k + 1]]) + sparts[k]
        for k in range(n_cells)
    ]
    return "".join(out), seed + int(np.sum(counts + 2))


def _cells_text(
    rag: Ragged, vidx_all: np.ndarray, ids: np.ndarray, owner: str, seed: int, sxyz: np.ndarray
) -> str:
    """3DFACE / MESH entities of the cells ``rag`` (formatted a vertex count at a time)."""
    counts = np.diff(rag.offsets)
    starts = rag.offsets[:-1]
    texts = np.empty(len(counts), dtype=object)
    handles = np.arange(seed, seed + len(counts))
    for c in np.unique(counts).tolist():
        rows = np.flatnonzero(counts == c)
        at = starts[rows][:, None] + np.arange(c)
        conn = vidx_all[at]
        vids = rag.values[at]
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
# entity types the drawing reader makes model data of (the rest is ignored and counted)
MODEL_KINDS = frozenset(
    {"POINT", "LINE", "3DFACE", "MESH", "LWPOLYLINE", "POLYLINE", "INSERT"}
    | {"ARC", "CIRCLE", "ELLIPSE", "SPLINE"}
)


def read_dxf(
    path: str,
    tol: float | None = None,
    units: str | None = None,
    chord: float | None = None,
    notes: list[str] | None = None,
) -> Model:
    """Read a DXF: exactly when written by cellwall, else as a drawing (see
    :mod:`.dxf_drawing`): ``tol`` merge tolerance (m, default relative to the drawing's
    size), ``units`` the drawing unit overriding ``$INSUNITS``, ``chord`` the chord
    tolerance of curves (m). ``notes`` receives what was read and ignored."""
    from .dxf_units import drawing_scale

    notes = [] if notes is None else notes
    fast = _read_fast(path, notes)
    if fast is not None:
        return _scaled(fast, units, path)
    doc = _open(path)
    msp = doc.modelspace()
    from .dxf_drawing import cellwall_layout, read_drawing, warn_lost_xdata

    ours = APPID in doc.appids
    layout = ours or cellwall_layout(doc)
    entities, aids = [], 0
    for e in msp:
        if layout and e.dxf.get("layer") in DRAWING_LAYERS:
            aids += 1  # written by cellwall: outlines, texts are drawing aids
        else:
            entities.append(e)
    model_ents = [e for e in entities if e.dxftype() in MODEL_KINDS]
    from .dxf_meta import from_pairs

    meta, prov = from_pairs(doc.header.custom_vars)
    if ours and model_ents and all(e.has_xdata(APPID) for e in model_ents):
        drawing_scale(6, units, path)  # a wrong --units is refused here too
        model = _read_exact(model_ents, path)
        model.meta, model.provenance = meta, prov
        counts = Counter(e.dxftype() for e in model_ents)
        ignored = Counter(e.dxftype() for e in entities if e.dxftype() not in MODEL_KINDS)
        notes.append(_listing(counts, ignored, aids))
        return _scaled(model, units, path)
    if ours and not entities:
        notes.append(_listing(Counter(), Counter(), aids))
        return _scaled(Model(meta=meta, provenance=prov), units, path)
    prefix = "LINES_" if layout else ""
    model, report = read_drawing(doc, entities, path, tol, units, chord, prefix)
    if layout:
        warn_lost_xdata(doc, model.xyz, path, partly=any(e.has_xdata(APPID) for e in model_ents))
    if aids:
        report.ignored["drawing aids"] = aids
    model.meta.update(meta)
    model.provenance.extend(prov)
    notes.extend(report.lines())
    return model


def _listing(counts: Counter, ignored: Counter, aids: int) -> str:
    from .dxf_drawing import DrawingReport

    text = DrawingReport(read=counts, ignored=ignored).entity_line()
    return (
        text + f" ({APPID} XDATA: ids kept" + (f"; {aids} drawing aids skipped)" if aids else ")")
    )


def _scaled(model: Model, units: str | None, path: str) -> Model:
    """A cellwall DXF is in metres; ``units`` (when given) overrides that."""
    if units is None or units == "m":
        return model
    from .dxf_units import drawing_scale

    scale, _ = drawing_scale(6, units, path)
    model.set_xyz(model.xyz * scale)
    return model


def _read_fast(path: str, notes: list[str]) -> Model | None:
    """An untouched cellwall DXF, read by position (see :mod:`._dxf_fast`); else ``None``."""
    from . import _dxf_fast as fast

    parsed = fast.parse_file(path)
    if parsed is None:
        return None
    model, where, counts, pairs = parsed
    from ._convert import require_consistent
    from .dxf_meta import from_pairs

    model.meta, model.provenance = from_pairs(pairs)

    def locate(table: str, row: int):
        kind, handles = where.get(table, ("entity", np.zeros(0, np.int64)))
        place = f"{kind} entity #{int(handles[row]):X}" if 0 <= row < len(handles) else None
        return path, place

    model = require_consistent(model, locate)
    notes.append(_listing(counts, Counter(), 0))
    return model


def _open(path: str):
    import ezdxf

    from ._dxf_scan import check_structure

    with open(path, "rb") as f:
        data = f.read()
    if not data.strip():
        raise InputError("empty file (expected a DXF drawing)", path)
    binary = data.startswith(b"AutoCAD Binary DXF")
    if not binary:
        if b"\x00" in data[:4096]:
            raise InputError("not a DXF file (binary data)", path, 1)
        check_structure(path, data)
    del data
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
        if binary:
            raise InputError(f"damaged binary DXF ({msg})", path, "binary DXF") from None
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


from .dxf_units import metres_per_unit  # noqa: E402,F401  (kept for callers)
