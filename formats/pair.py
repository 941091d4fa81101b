"""The thesis's two-file layout (section 6.4.3): a nodal coordinate list and a connectivity list.

``wall.nodes`` (nodal coordinate list), one node a line, metres::

    # id x y z [tags]
    1 0.0 0.0 0.0 bottom,left
    2 1.5 0.0 0.0 bottom

``wall.conn`` (connectivity list) beside it, one element a line::

    element 1 beam 1 2 section=RHS200
    element 2 tri 3 5 4
    element 3 quad 1 2 3 4

Types ``line``, ``beam``, ``bar`` (2 nodes) become model lines; ``tri`` (3), ``quad`` (4),
``pent`` (5), ``hex`` (6) and ``poly`` (3 or more) become model cells. Lines and cells are
separate tables, so a line and a cell may share an id. ``#`` starts a comment. Strings
(tags, sections) use the native format's escapes (:mod:`.strings`): ``-`` is empty,
``%XX`` the UTF-8 bytes of a character.
The pair carries nodes, lines and cells only.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

from ._convert import no_gc, require_consistent, to_float, to_int
from .errors import InputError
from .model import Model, Ragged, Table

LINE_TYPES = {"line": 2, "beam": 2, "bar": 2}
CELL_TYPES = {"tri": 3, "quad": 4, "pent": 5, "hex": 6, "poly": 0}  # 0: any count >= 3
CELL_NAME = {3: "tri", 4: "quad", 5: "pent", 6: "hex"}
NO_SECTION = "-"  # a line without a section= token


def partner_paths(path: str, conn: str | None = None) -> tuple[str, str]:
    """The ``(nodes, conn)`` paths for either file of a pair (or an explicit ``conn``)."""
    p = Path(path)
    if p.suffix.lower() == ".conn":
        return str(p.with_suffix(".nodes")), conn or str(p)
    return str(p), conn or str(p.with_suffix(".conn"))


# -- reading -------------------------------------------------------------------------------
def read_pair(path: str, conn: str | None = None) -> Model:
    """Read a nodal coordinate list and its connectivity list (either path may be given)."""
    nodes_path, conn_path = partner_paths(path, conn)
    for p, what in ((nodes_path, "nodal coordinate list"), (conn_path, "connectivity list")):
        if not Path(p).is_file():
            raise InputError(f"no such file (the {what} of the pair read from {path})", p)
    with no_gc():
        nodes, node_lines = _read_nodes(_text(nodes_path), nodes_path)
        lines, line_lines, cells, cell_lines = _read_conn(_text(conn_path), conn_path)
    model = Model({"nodes": nodes, "lines": lines, "cells": cells})
    where = {"nodes": (nodes_path, node_lines), "lines": (conn_path, line_lines)}
    where["cells"] = (conn_path, cell_lines)

    def locate(table: str, row: int):
        src, no = where.get(table, (nodes_path, None))
        return src, (int(no[row]) if no is not None and row >= 0 else None)

    return require_consistent(model, locate)


def _text(path: str) -> str:
    data = Path(path).read_bytes()
    if b"\x00" in data[:4096]:
        raise InputError("not a text file (binary data)", path, 1)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InputError("not UTF-8 text", path, data[: e.start].count(b"\n") + 1) from None


def _rows(text: str) -> tuple[np.ndarray, list[list[str]]]:
    """Line numbers and tokens of the non-comment, non-blank lines."""
    numbers, rows = [], []
    for k, ln in enumerate(text.split("\n"), start=1):
        if "#" in ln:
            ln = ln[: ln.index("#")]
        t = ln.split()
        if t:
            numbers.append(k)
            rows.append(t)
    return np.asarray(numbers, dtype=np.int64), rows


def _read_nodes(text: str, source: str) -> tuple[Table, np.ndarray]:
    from .strings import unescape

    numbers, rows = _rows(text)
    if not rows and not text.strip():
        raise InputError("empty file (expected a nodal coordinate list: id x y z [tags])", source)
    if rows and rows[0][0].lower() == "node":  # accept a leading keyword: node ID x y z
        rows = [r[1:] if r[0].lower() == "node" else r for r in rows]
    width = np.fromiter((len(r) for r in rows), np.int64, len(rows))
    bad = np.flatnonzero((width < 4) | (width > 5))
    if len(bad):
        k = int(bad[0])
        raise InputError(
            f"a node line must be 'id x y z [tags]' (4 or 5 columns), got {width[k]} columns",
            source,
            int(numbers[k]),
        )

    def at(k: int) -> int:
        return int(numbers[k])

    cols = list(itertools.zip_longest(*rows, fillvalue="-")) if rows else [()] * 5
    ids = to_int(cols[0], "node id", source, at)
    xyz = [to_float(cols[c], f"coordinate {'xyz'[c - 1]}", source, at) for c in (1, 2, 3)]
    tags = unescape(cols[4]) if len(cols) > 4 else np.full(len(rows), "", dtype="<U1")
    table = Table({"id": ids, "x": xyz[0], "y": xyz[1], "z": xyz[2], "tags": tags})
    return table, numbers


def _read_conn(text: str, source: str):
    from .strings import unescape

    numbers, rows = _rows(text)
    bad = [k for k, r in enumerate(rows) if len(r) < 4 or r[0].lower() != "element"]
    if bad:
        k = bad[0]
        raise InputError(
            "a connectivity line must be 'element ID TYPE node node ...'", source, int(numbers[k])
        )
    types = [r[2].lower() for r in rows]
    is_line = np.array([t in LINE_TYPES for t in types], dtype=bool)
    unknown = [k for k, t in enumerate(types) if t not in LINE_TYPES and t not in CELL_TYPES]
    if unknown:
        k = unknown[0]
        known = ", ".join([*LINE_TYPES, *CELL_TYPES])
        raise InputError(
            f"unknown element type {rows[k][2]!r} (known: {known})", source, int(numbers[k])
        )
    section = [r[-1][8:] if r[-1].startswith("section=") else None for r in rows]
    verts = [r[3:-1] if s is not None else r[3:] for r, s in zip(rows, section, strict=True)]
    for k, (t, v) in enumerate(zip(types, verts, strict=True)):
        need = LINE_TYPES.get(t, CELL_TYPES.get(t))
        if (need and len(v) != need) or (not need and len(v) < 3):
            want = f"{need}" if need else "at least 3"
            raise InputError(
                f"element type {t} needs {want} node ids, got {len(v)}", source, int(numbers[k])
            )

    li = np.flatnonzero(is_line)
    ci = np.flatnonzero(~is_line)

    def place(sel):
        return lambda k: int(numbers[sel[k]])

    line_ids = to_int([rows[k][1] for k in li], "element id", source, place(li))
    ends = to_int([v for k in li for v in verts[k]], "node id", source, lambda k: place(li)(k // 2))
    ends = ends.reshape(-1, 2)
    sec = [section[k] for k in li]
    sec_col = unescape([NO_SECTION if s is None else s for s in sec])
    sec_col[np.array([s is None for s in sec], dtype=bool)] = NO_SECTION
    lines = Table({"id": line_ids, "i": ends[:, 0], "j": ends[:, 1], "section": sec_col})

    counts = np.array([len(verts[k]) for k in ci], dtype=np.int64)
    offsets = np.zeros(len(ci) + 1, dtype=np.int64)
    np.cumsum(counts, out=offsets[1:])
    flat = [v for k in ci for v in verts[k]]

    def vert_place(k: int) -> int:
        return int(numbers[ci[int(np.searchsorted(offsets, k, side="right") - 1)]])

    values = to_int(flat, "node id", source, vert_place)
    cell_ids = to_int([rows[k][1] for k in ci], "element id", source, place(ci))
    cells = Table({"id": cell_ids, "nodes": Ragged(offsets, values)})
    return lines, numbers[li], cells, numbers[ci]


# -- writing -------------------------------------------------------------------------------
def write_pair(model: Model, path: str, conn: str | None = None) -> list[str]:
    """Write ``model``'s nodes, lines and cells as a ``.nodes`` + ``.conn`` pair, atomically."""
    from .io import atomic_paths

    nodes_path, conn_path = partner_paths(path, conn)
    import os

    for p in (nodes_path, conn_path):  # fail before anything is replaced
        if Path(p).is_dir():
            raise InputError("is a directory, cannot write the pair here", p)
        if Path(p).exists() and not os.access(p, os.W_OK):
            raise InputError("permission denied", p)
    nodes_text, conn_text = dumps_pair(model)
    with atomic_paths([nodes_path, conn_path]) as (tn, tc):
        Path(tn).write_text(nodes_text, encoding="utf-8")
        Path(tc).write_text(conn_text, encoding="utf-8")
    return [nodes_path, conn_path]


def dumps_pair(model: Model) -> tuple[str, str]:
    """The texts of the nodal coordinate list and the connectivity list."""
    from .strings import escape

    def strings(col) -> list[str]:
        uniq, inv = np.unique(np.asarray(col, dtype=str), return_inverse=True)
        esc = escape(uniq.tolist())
        return [esc[k] for k in inv.ravel().tolist()]

    nd = model.nodes
    n = len(nd)
    head = "# cellwall nodal coordinate list (thesis 6.4.3); units: m\n# id x y z tags\n"
    cols = [nd["id"].astype(np.int64).tolist()]
    cols += [np.asarray(nd[c], dtype=float).tolist() for c in ("x", "y", "z")]
    cols.append(strings(nd["tags"]) if n else [])
    body = ("%d %r %r %r %s\n" * n) % tuple(itertools.chain.from_iterable(zip(*cols, strict=True)))
    nodes_text = head + body

    out = ["# cellwall connectivity list (thesis 6.4.3): element ID TYPE node ids [section=NAME]\n"]
    ln = model.lines
    if len(ln):
        sec = np.asarray(ln["section"], dtype=str)
        tail = [
            "" if s == NO_SECTION else f" section={e}"
            for s, e in zip(sec.tolist(), strings(sec), strict=True)
        ]
        rows = zip(ln["id"].tolist(), ln["i"].tolist(), ln["j"].tolist(), tail, strict=True)
        out.append("".join(f"element {e} line {i} {j}{t}\n" for e, i, j, t in rows))
    cl = model.cells
    if len(cl):
        rag: Ragged = cl["nodes"]
        kinds = [CELL_NAME.get(c, "poly") for c in rag.counts.tolist()]
        out.append(
            "".join(
                f"element {e} {k} {' '.join(map(str, v))}\n"
                for e, k, v in zip(cl["id"].tolist(), kinds, rag.tolists(), strict=True)
            )
        )
    return nodes_text, "".join(out)
