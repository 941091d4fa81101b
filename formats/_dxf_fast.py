"""A fast reader for the entities of an untouched cellwall DXF file.

:mod:`cellwall.formats.dxf` formats its POINT, LINE, 3DFACE and MESH entities from fixed
templates. When every entity of the ENTITIES section still matches those templates
group code for group code (the file has not been re-saved by another program), the XDATA
records are picked out of the tag stream by position, which is some ten times faster than
building ezdxf entities; the drawing aids (cell outlines, texts, the paper sheet) are
skipped. Anything else returns ``None`` and the caller reads the file with
ezdxf.
"""

from __future__ import annotations

import functools

import numpy as np

# layers of the drawing aids, which readers of a cellwall DXF skip
DRAWING_LAYERS = frozenset({"CELLS_OUTLINE", "LEGEND", "SHEET"})
_ENTITY = ["  0", "  5", "330", "100", "  8", "100"]
_XD = ["1001", "1000", "1071", "1070"]


def _codes(spec: str) -> list[str]:
    return [c.rjust(3) for c in spec.split()]


POINT = _ENTITY + _codes("10 20 30 1001 1000 1071 1000")
LINE = _ENTITY + _codes("10 20 30 11 21 31 1001 1000 1071 1071 1071 1000")


@functools.cache
def face_codes(c: int) -> list[str]:
    return _ENTITY + _codes("10 20 30 11 21 31 12 22 32 13 23 33") + _XD + ["1071"] * c


@functools.cache
def mesh_codes(c: int) -> list[str]:
    body = _codes("71 72 91 92") + _codes("10 20 30") * c + _codes("93") + _codes("90") * (c + 1)
    return _ENTITY + body + _codes("94 95 90") + _XD + ["1071"] * c


def parse(text: str):
    """The records of a cellwall DXF text, or ``None`` (see :func:`_parse`)."""
    from ._convert import no_gc

    with no_gc():  # millions of small objects and no cycles: the collector only slows this
        return _parse(text)


def _parse(text: str):
    """``(nodes, lines, cells)`` record lists of a cellwall DXF text, or ``None``.

    nodes: ``(handles, ids, x, y, z, tags)``; lines: ``(handles, ids, i, j, sections)``;
    cells: ``(handles, ids, vertex lists)``; strings still escaped.
    """
    start = text.find("\n  2\nENTITIES\n")
    if start < 0:
        return None
    start += len("\n  2\nENTITIES\n")
    end = text.find("  0\nENDSEC\n", start)
    if end < 0:
        return None
    pairs = text[start:end].split("\n")
    if pairs and pairs[-1] == "":
        pairs.pop()
    if len(pairs) % 2:
        return None
    codes, values = pairs[0::2], pairs[1::2]
    starts = [k for k, c in enumerate(codes) if c == "  0"]
    if not starts:
        return tuple([] for _ in range(6)), tuple([] for _ in range(5)), ([], [], [])
    if starts[0] != 0:
        return None
    bounds = starts[1:] + [len(codes)]
    pts, lns, cls = [], [], []
    for s, e in zip(starts, bounds, strict=True):
        kind = values[s]
        n = e - s
        if kind == "POINT":
            if n != len(POINT) or codes[s:e] != POINT or values[s + 10] != "node":
                return None
            pts.append(s)
        elif kind == "LINE":
            if n != len(LINE) or codes[s:e] != LINE or values[s + 13] != "line":
                return None
            lns.append(s)
        elif kind in ("3DFACE", "MESH"):
            c = int(values[e - 1 - _count_back(codes, s, e)]) if n > 10 else -1
            want = face_codes(c) if kind == "3DFACE" else mesh_codes(c)
            if c < 3 or n != len(want) or codes[s:e] != want:
                return None
            cls.append((s, e, c))
        elif _drawing_aid(codes, values, s, e):
            continue  # cell outlines, text block, paper sheet: no model data
        else:
            return None
        if values[s + 9 if kind == "POINT" else s + 12 if kind == "LINE" else e - 4 - c] != (
            "CELLWALL"
        ):
            return None
    nodes = (
        [values[s + 1] for s in pts],
        [values[s + 11] for s in pts],
        [values[s + 6] for s in pts],
        [values[s + 7] for s in pts],
        [values[s + 8] for s in pts],
        [values[s + 12] for s in pts],
    )
    lines = (
        [values[s + 1] for s in lns],
        [values[s + 14] for s in lns],
        [values[s + 15] for s in lns],
        [values[s + 16] for s in lns],
        [values[s + 17] for s in lns],
    )
    cells = (
        [values[s + 1] for s, _, _ in cls],
        [values[e - c - 2] for s, e, c in cls],
        [values[e - c : e] for s, e, c in cls],
    )
    return nodes, lines, cells


def _drawing_aid(codes: list[str], values: list[str], s: int, e: int) -> bool:
    """Whether the entity ``s:e`` lies on a drawing-aid layer or in paper space."""
    for k in range(s + 1, min(e, s + 8)):
        if codes[k] == " 67" and values[k].strip() == "1":
            return True
        if codes[k] == "  8":
            return values[k] in DRAWING_LAYERS
    return False


def _count_back(codes: list[str], s: int, e: int) -> int:
    """How many trailing 1071 vertex-id codes an entity ends with (after its 1070 count)."""
    k = e - 1
    while k > s and codes[k] == "1071":
        k -= 1
    return e - 1 - k


def to_int(tokens: list[str]) -> np.ndarray:
    return np.fromiter(map(int, tokens), np.int64, len(tokens))


def to_float(tokens: list[str]) -> np.ndarray:
    return np.fromiter(map(float, tokens), float, len(tokens))
