"""Consistency checks of a model: each problem names its table and row."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ModelError
from .model import Model, Ragged, lookup
from .schema import missing_columns


@dataclass(frozen=True)
class Problem:
    table: str
    row: int  # 0-based row in the table, -1 for the whole table
    message: str


def check(model: Model, zero_length: float = 1e-9) -> list[Problem]:
    """All the problems of ``model`` (empty list when it is consistent).

    Checked: required columns, duplicate node/line/cell ids, non-finite node
    coordinates, lines and cells naming unknown nodes, lines shorter than
    ``zero_length`` metres (including a line from a node to itself), cells with fewer
    than 3 distinct vertices.
    """
    out: list[Problem] = []
    for name, table in model.tables.items():
        miss = missing_columns(name, table.names)
        if miss:
            out.append(Problem(name, -1, f"table [{name}] lacks column(s) {', '.join(miss)}"))
    if out:
        return out

    nodes = model.nodes
    nid = nodes["id"]
    out += _duplicates("nodes", nid, "node")
    xyz = model.xyz
    bad = np.flatnonzero(~np.isfinite(xyz).all(axis=1))
    for r in bad[:1]:
        out.append(Problem("nodes", int(r), f"node {nid[r]} has a non-finite coordinate"))

    lines = model.lines
    if len(lines):
        out += _duplicates("lines", lines["id"], "line")
        ends = np.column_stack([lines["i"], lines["j"]])
        pos, ok = lookup(nid, ends)
        bad = np.flatnonzero(~ok.all(axis=1))
        if len(bad):
            r = int(bad[0])
            missing = ends[r][~ok[r]][0]
            out.append(Problem("lines", r, f"line {lines['id'][r]} names unknown node {missing}"))
        else:
            d = np.linalg.norm(xyz[pos[:, 0]] - xyz[pos[:, 1]], axis=1)
            short = np.flatnonzero(~(d > zero_length))
            if len(short):
                r = int(short[0])
                out.append(
                    Problem(
                        "lines",
                        r,
                        f"line {lines['id'][r]} has zero length "
                        f"(nodes {lines['i'][r]} and {lines['j'][r]}; {len(short)} such lines)",
                    )
                )
    cells = model.cells
    if len(cells):
        out += _duplicates("cells", cells["id"], "cell")
        rag: Ragged = cells["nodes"]
        _, ok = lookup(nid, rag.values)
        if not ok.all():
            k = int(np.flatnonzero(~ok)[0])
            r = int(rag.row_ids()[k])
            out.append(
                Problem("cells", r, f"cell {cells['id'][r]} names unknown node {rag.values[k]}")
            )
        few = np.flatnonzero(rag.counts < 3)
        if len(few):
            r = int(few[0])
            out.append(Problem("cells", r, f"cell {cells['id'][r]} has fewer than 3 vertices"))
    return out


def _duplicates(table: str, ids: np.ndarray, what: str) -> list[Problem]:
    if len(ids) < 2:
        return []
    order = np.argsort(ids, kind="stable")
    s = ids[order]
    dup = np.flatnonzero(s[1:] == s[:-1])
    if not len(dup):
        return []
    r = int(order[dup[0] + 1])
    return [Problem(table, r, f"duplicate {what} id {ids[r]} ({len(dup)} duplicates)")]


def require_valid(model: Model, locate=None) -> Model:
    """Raise :class:`ModelError` for the first problem; ``locate(table, row)`` gives its place."""
    problems = check(model)
    if problems:
        p = problems[0]
        place = locate(p.table, p.row) if locate else None
        raise ModelError(p.message, place=place)
    return model
