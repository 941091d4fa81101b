"""A fast reader for the entities of an untouched cellwall DXF file.

:mod:`cellwall.formats.dxf` formats its POINT, LINE, 3DFACE and MESH entities from fixed
templates. When every entity of the ENTITIES section still matches those templates
group code for group code (the file has not been re-saved by another program), the XDATA
records are picked out of the tag stream by position, which is some ten times faster than
building ezdxf entities; the drawing aids (cell outlines, texts, the paper sheet) are
skipped. Anything else returns ``None`` and the caller reads the file with
ezdxf.

:func:`parse_file` streams the file: the ENTITIES section is read in pieces of
:data:`CHUNK_BYTES`, cut at entity boundaries, and each piece's records become numpy
arrays at once, so the memory is the model's arrays plus one piece's tags (a 1M-node
model reads in well under 4 GiB).
"""

from __future__ import annotations

import functools
import itertools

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


CHUNK_BYTES = 16 << 20
_START = b"\n  2\nENTITIES\n"
_END = b"  0\nENDSEC\n"


def parse(text: str):
    """The records of a cellwall DXF text, or ``None`` (see :func:`_parse`)."""
    from ._convert import no_gc

    start = text.find("\n  2\nENTITIES\n")
    if start < 0:
        return None
    start += len("\n  2\nENTITIES\n")
    end = text.find("  0\nENDSEC\n", start)
    if end < 0:
        return None
    with no_gc():  # millions of small objects and no cycles: the collector only slows this
        return _parse(text[start:end])


def parse_file(path: str):
    """``(model, where, counts, header pairs)`` of an untouched cellwall DXF at ``path``,
    or ``None`` when the file is anything else (then ezdxf reads it).

    ``where`` maps a table to ``(entity kind, handles)`` for error places; ``counts`` the
    entities read by type; ``header pairs`` the header's custom properties.
    """
    from ._convert import no_gc
    from .dxf_meta import header_pairs

    try:
        f = open(path, "rb")
    except OSError:
        return None
    with f, no_gc():
        head = f.read(1 << 20)
        at = head.find(_START)
        while at < 0 and len(head) < (64 << 20):
            more = f.read(1 << 20)
            if not more:
                return None
            head += more
            at = head.find(_START)
        if at < 0 or b"\nAC1024\n" not in head[:20000] or b"\nCELLWALL\n" not in head[:at]:
            return None
        try:
            pairs = header_pairs(head[:at].decode("utf-8"))
        except UnicodeDecodeError:
            return None
        f.seek(-16, 2)
        if not f.read().rstrip().endswith(b"\n  0\nEOF"):
            return None  # cut short: the structure check names the place
        f.seek(at + len(_START))
        parts = _Parts()
        rest = b""
        while True:
            block = f.read(CHUNK_BYTES)
            buf = rest + block
            end = buf.find(_END)
            if end >= 0 and (end == 0 or buf[end - 1 : end] == b"\n"):
                piece, rest = buf[:end], None
            elif not block:
                return None
            else:
                cut = buf.rfind(b"\n  0\n")
                if cut < 0:
                    rest = buf
                    continue
                piece, rest = buf[: cut + 1], buf[cut + 1 :]
            if piece:
                try:
                    ok = parts.add(piece.decode("utf-8"))
                except UnicodeDecodeError:
                    return None
                if not ok:
                    return None
            if rest is None:
                break
    return parts.model(), parts.where(), parts.counts(), pairs


class _Parts:
    """Records of the pieces of an ENTITIES section, as numpy arrays."""

    def __init__(self):
        self.nodes, self.lines, self.cells = [], [], []

    def add(self, text: str) -> bool:
        parsed = _parse(text)
        if parsed is None:
            return False
        from .dxf import _unesc

        (nh, nid, x, y, z, tags), (lh, lid, li, lj, sec), (ch, cid, verts) = parsed
        try:
            tag_map = {u: _unesc(u) for u in set(tags)}
            sec_map = {u: _unesc(u) for u in set(sec)}
            self.nodes.append(
                (
                    to_hex(nh),
                    to_int(nid),
                    np.column_stack([to_float(x), to_float(y), to_float(z)]),
                    np.asarray([tag_map[t] for t in tags] or [""], str)[: len(tags)],
                )
            )
            self.lines.append(
                (
                    to_hex(lh),
                    np.column_stack([to_int(lid), to_int(li), to_int(lj)]).reshape(-1, 3),
                    np.asarray([sec_map[u] for u in sec] or [""], str)[: len(sec)],
                )
            )
            counts = np.fromiter(map(len, verts), np.int64, len(verts))
            flat = to_int(list(itertools.chain.from_iterable(verts)))
            self.cells.append((to_hex(ch), to_int(cid), counts, flat))
        except ValueError:
            return False
        return True

    def model(self):
        from .model import Model, Ragged, Table

        def cat(rows, k, empty):
            parts = [r[k] for r in rows if len(r[k])]
            return np.concatenate(parts) if parts else empty

        xyz = cat(self.nodes, 2, np.zeros((0, 3)))
        ijk = cat(self.lines, 1, np.zeros((0, 3), np.int64))
        counts = cat(self.cells, 2, np.zeros(0, np.int64))
        offsets = np.zeros(len(counts) + 1, np.int64)
        np.cumsum(counts, out=offsets[1:])
        nodes = Table(
            {
                "id": cat(self.nodes, 1, np.zeros(0, np.int64)),
                "x": np.ascontiguousarray(xyz[:, 0]),
                "y": np.ascontiguousarray(xyz[:, 1]),
                "z": np.ascontiguousarray(xyz[:, 2]),
                "tags": _strings([r[3] for r in self.nodes]),
            }
        )
        lines = Table(
            {
                "id": np.ascontiguousarray(ijk[:, 0]),
                "i": np.ascontiguousarray(ijk[:, 1]),
                "j": np.ascontiguousarray(ijk[:, 2]),
                "section": _strings([r[2] for r in self.lines]),
            }
        )
        cells = Table(
            {
                "id": cat(self.cells, 1, np.zeros(0, np.int64)),
                "nodes": Ragged(offsets, cat(self.cells, 3, np.zeros(0, np.int64))),
            }
        )
        return Model({"nodes": nodes, "lines": lines, "cells": cells})

    def where(self) -> dict:
        empty = np.zeros(0, np.int64)
        return {
            "nodes": ("POINT", np.concatenate([r[0] for r in self.nodes] or [empty])),
            "lines": ("LINE", np.concatenate([r[0] for r in self.lines] or [empty])),
            "cells": ("face", np.concatenate([r[0] for r in self.cells] or [empty])),
        }

    def counts(self):
        from collections import Counter

        c = Counter(
            POINT=sum(len(r[0]) for r in self.nodes),
            LINE=sum(len(r[0]) for r in self.lines),
            **{"3DFACE/MESH": sum(len(r[0]) for r in self.cells)},
        )
        return Counter({k: v for k, v in c.items() if v})


def _strings(parts: list[np.ndarray]) -> np.ndarray:
    parts = [p for p in parts if len(p)]
    if not parts:
        return np.zeros(0, dtype="<U1")
    width = max(p.dtype.itemsize for p in parts) // 4
    return np.concatenate([p.astype(f"<U{max(width, 1)}") for p in parts])


def _parse(text: str):
    """``(nodes, lines, cells)`` record lists of the entities ``text`` (whole entities
    of a cellwall DXF's ENTITIES section), or ``None``.

    nodes: ``(handles, ids, x, y, z, tags)``; lines: ``(handles, ids, i, j, sections)``;
    cells: ``(handles, ids, vertex lists)``; strings still escaped.
    """
    pairs = text.split("\n")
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
    # the group values after each entity's start: id, x, y, z, tags / id, i, j, section
    nodes = tuple([values[s + o] for s in pts] for o in (1, 11, 6, 7, 8, 12))
    lines = tuple([values[s + o] for s in lns] for o in (1, 14, 15, 16, 17))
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


def to_hex(tokens: list[str]) -> np.ndarray:
    return np.fromiter((int(t, 16) for t in tokens), np.int64, len(tokens))


def to_float(tokens: list[str]) -> np.ndarray:
    return np.fromiter(map(float, tokens), float, len(tokens))
