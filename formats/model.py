"""The in-memory model: named tables of numpy columns.

A :class:`Model` is an ordered set of :class:`Table` objects (``nodes``, ``lines``,
``cells``, ``sections``, ``supports``, ``loads``, ``combinations``, result tables ...)
plus ``meta`` (key -> value strings) and ``provenance`` (the command lines that touched it).
Every column is a 1-D numpy array; a ragged column (the vertices of a cell) is a
:class:`Ragged` (CSR offsets + values). The known tables and their columns are in
:mod:`cellwall.formats.schema`; unknown tables are carried through unchanged.

Units: metres, kN, kNm, kN/m2; stresses in MPa.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field

import numpy as np

from .errors import ModelError


@dataclass
class Ragged:
    """A ragged integer column: row ``k`` is ``values[offsets[k]:offsets[k+1]]``."""

    offsets: np.ndarray
    values: np.ndarray

    @classmethod
    def from_lists(cls, rows: Iterable[Iterable[int]]) -> Ragged:
        rows = [np.asarray(list(r), dtype=np.int64) for r in rows]
        counts = np.array([len(r) for r in rows], dtype=np.int64)
        offsets = np.zeros(len(rows) + 1, dtype=np.int64)
        np.cumsum(counts, out=offsets[1:])
        values = np.concatenate(rows) if rows else np.zeros(0, dtype=np.int64)
        return cls(offsets, values.astype(np.int64))

    @classmethod
    def empty(cls) -> Ragged:
        return cls(np.zeros(1, dtype=np.int64), np.zeros(0, dtype=np.int64))

    def __len__(self) -> int:
        return len(self.offsets) - 1

    def __getitem__(self, k):
        if isinstance(k, (int, np.integer)):
            return self.values[self.offsets[k] : self.offsets[k + 1]]
        idx = np.arange(len(self))[k]
        return Ragged.from_lists(self.values[self.offsets[i] : self.offsets[i + 1]] for i in idx)

    def __iter__(self) -> Iterator[np.ndarray]:
        for k in range(len(self)):
            yield self[k]

    @property
    def counts(self) -> np.ndarray:
        return np.diff(self.offsets)

    def row_ids(self) -> np.ndarray:
        """For each value, the row it belongs to."""
        return np.repeat(np.arange(len(self)), self.counts)

    def map_values(self, f) -> Ragged:
        return Ragged(self.offsets.copy(), np.asarray(f(self.values), dtype=np.int64))

    def tolists(self) -> list[list[int]]:
        v = self.values.tolist()
        o = self.offsets.tolist()
        return [v[o[k] : o[k + 1]] for k in range(len(self))]

    def __eq__(self, other) -> bool:  # type: ignore[override]
        return (
            isinstance(other, Ragged)
            and np.array_equal(self.offsets, other.offsets)
            and np.array_equal(self.values, other.values)
        )


Column = np.ndarray | Ragged


class Table:
    """An ordered mapping of column name -> 1-D array (all the same length)."""

    def __init__(self, columns: dict[str, Column] | None = None):
        self.columns: dict[str, Column] = {}
        for k, v in (columns or {}).items():
            self[k] = v

    def __len__(self) -> int:
        for v in self.columns.values():
            return len(v)
        return 0

    def __getitem__(self, name: str) -> Column:
        return self.columns[name]

    def __setitem__(self, name: str, value) -> None:
        if not isinstance(value, Ragged):
            value = np.asarray(value)
        if self.columns and len(value) != len(self):
            first = next(iter(self.columns))
            if not (len(self.columns) == 1 and first == name):
                raise ValueError(f"column {name!r} has {len(value)} rows, table has {len(self)}")
        self.columns[name] = value

    def __contains__(self, name: str) -> bool:
        return name in self.columns

    def get(self, name: str, default=None):
        return self.columns.get(name, default)

    @property
    def names(self) -> list[str]:
        return list(self.columns)

    def take(self, idx) -> Table:
        """A new table with the rows ``idx`` (indices or boolean mask)."""
        idx = np.asarray(idx)
        if idx.dtype == bool:
            idx = np.flatnonzero(idx)
        return Table({k: v[idx] for k, v in self.columns.items()})

    def copy(self) -> Table:
        def dup(v):
            return Ragged(v.offsets.copy(), v.values.copy()) if isinstance(v, Ragged) else v.copy()

        return Table({k: dup(v) for k, v in self.columns.items()})

    def __repr__(self) -> str:
        return f"Table({len(self)} rows: {', '.join(self.columns)})"


@dataclass
class Model:
    """Nodes, lines, cells and everything that travels with them.

    ``tables`` keeps its insertion order; ``nodes``, ``lines`` and ``cells`` always exist.
    """

    tables: dict[str, Table] = field(default_factory=dict)
    meta: dict[str, str] = field(default_factory=dict)
    provenance: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        from .schema import empty_table

        for name in ("nodes", "lines", "cells"):
            if name not in self.tables:
                self.tables[name] = empty_table(name)
        order = ["nodes", "lines", "cells"]
        self.tables = {k: self.tables[k] for k in order} | {
            k: v for k, v in self.tables.items() if k not in order
        }

    # -- construction -------------------------------------------------------------------
    @classmethod
    def from_arrays(
        cls,
        node_ids,
        xyz,
        lines=None,
        line_ids=None,
        cells=None,
        cell_ids=None,
        tags=None,
        section=None,
    ) -> Model:
        """Build a model from plain arrays; lines ``(m, 2)`` and cells by node *id*."""
        node_ids = np.asarray(node_ids, dtype=np.int64)
        xyz = np.asarray(xyz, dtype=float).reshape(-1, 3)
        n = len(node_ids)
        tags_col = np.asarray(tags if tags is not None else [""] * n, dtype=str)
        if tags_col.size == 0:
            tags_col = np.zeros(0, dtype="<U1")
        nodes = Table(
            {"id": node_ids, "x": xyz[:, 0], "y": xyz[:, 1], "z": xyz[:, 2], "tags": tags_col}
        )
        tables = {"nodes": nodes}
        if lines is not None:
            lines = np.asarray(lines, dtype=np.int64).reshape(-1, 2)
            m = len(lines)
            ids = np.arange(1, m + 1) if line_ids is None else np.asarray(line_ids, np.int64)
            sec = np.asarray(section if section is not None else ["-"] * m, dtype=str)
            if sec.size == 0:
                sec = np.zeros(0, dtype="<U1")
            tables["lines"] = Table({"id": ids, "i": lines[:, 0], "j": lines[:, 1], "section": sec})
        if cells is not None:
            rag = cells if isinstance(cells, Ragged) else Ragged.from_lists(cells)
            ids = np.arange(1, len(rag) + 1) if cell_ids is None else np.asarray(cell_ids, np.int64)
            tables["cells"] = Table({"id": ids, "nodes": rag})
        return cls(tables)

    # -- access ----------------------------------------------------------------------------
    @property
    def nodes(self) -> Table:
        return self.tables["nodes"]

    @property
    def lines(self) -> Table:
        return self.tables["lines"]

    @property
    def cells(self) -> Table:
        return self.tables["cells"]

    @property
    def xyz(self) -> np.ndarray:
        """Node coordinates as an ``(n, 3)`` array in metres."""
        n = self.nodes
        return np.column_stack([n["x"], n["y"], n["z"]]).astype(float, copy=False)

    def set_xyz(self, xyz: np.ndarray) -> None:
        xyz = np.asarray(xyz, dtype=float)
        self.nodes["x"], self.nodes["y"], self.nodes["z"] = xyz[:, 0], xyz[:, 1], xyz[:, 2]

    def node_index(self, ids) -> np.ndarray:
        """Row indices of node ``ids``; raises :class:`ModelError` for an unknown id."""
        idx, ok = lookup(self.nodes["id"], ids)
        if not ok.all():
            bad = np.asarray(ids).ravel()[~ok.ravel()][0]
            raise ModelError(f"unknown node id {bad}")
        return idx

    def line_nodes(self) -> np.ndarray:
        """``(m, 2)`` row indices of the end nodes of every line."""
        return np.column_stack(
            [self.node_index(self.lines["i"]), self.node_index(self.lines["j"])]
        ).reshape(-1, 2)

    def line_lengths(self) -> np.ndarray:
        """Length of every line (m), in the order of the lines table."""
        xyz = self.xyz
        ends = self.line_nodes()
        return np.linalg.norm(xyz[ends[:, 1]] - xyz[ends[:, 0]], axis=1)

    def steel_mass(self, density: float | None = None) -> float:
        """Steel mass of the lines (t): sum of section area x length x density (kg/m3,
        default steel's 7850)."""
        from .sections import STEEL_DENSITY, steel_mass

        return steel_mass(self, density=STEEL_DENSITY if density is None else density)

    def has_tag(self, tag: str) -> np.ndarray:
        """Boolean mask of the nodes that carry ``tag``."""
        return has_tag(self.nodes["tags"], tag)

    def tag_names(self) -> list[str]:
        t = self.nodes["tags"]
        if len(t) == 0:
            return []
        names: set[str] = set()
        for s in np.unique(t).tolist():
            names.update(x for x in s.split(",") if x)
        return sorted(names)

    def table(self, name: str) -> Table | None:
        return self.tables.get(name)

    def copy(self) -> Model:
        return Model(
            {k: v.copy() for k, v in self.tables.items()}, dict(self.meta), list(self.provenance)
        )

    def summary(self) -> str:
        parts = [f"{len(t)} {k}" for k, t in self.tables.items() if len(t) or k in ("nodes",)]
        return ", ".join(parts)


# -- helpers -----------------------------------------------------------------------------
def lookup(keys: np.ndarray, query) -> tuple[np.ndarray, np.ndarray]:
    """Positions of ``query`` values in ``keys`` (unique ints) and a found-mask."""
    keys = np.asarray(keys)
    query = np.asarray(query)
    if len(keys) == 0:
        return np.zeros(query.shape, np.int64), np.zeros(query.shape, bool)
    order = np.argsort(keys, kind="stable")
    sk = keys[order]
    pos = np.searchsorted(sk, query)
    pos = np.clip(pos, 0, len(sk) - 1)
    found = sk[pos] == query
    return order[pos], found


def has_tag(tags: np.ndarray, tag: str) -> np.ndarray:
    """Mask of the comma-separated tag strings that contain ``tag``."""
    tags = np.asarray(tags, dtype=str)
    if tags.size == 0:
        return np.zeros(0, dtype=bool)
    uniq, inv = np.unique(tags, return_inverse=True)
    hit = np.array([tag in u.split(",") for u in uniq.tolist()], dtype=bool)
    return hit[inv.ravel()]


def add_tag(tags: np.ndarray, mask: np.ndarray, tag: str) -> np.ndarray:
    """Return ``tags`` with ``tag`` added to the rows in ``mask``."""
    tags = np.asarray(tags, dtype=str)
    out = tags.astype(object)
    uniq, inv = np.unique(tags[mask], return_inverse=True) if mask.any() else ([], [])
    new = []
    for u in list(uniq):
        parts = [x for x in u.split(",") if x]
        if tag not in parts:
            parts.append(tag)
        new.append(",".join(parts))
    if mask.any():
        out[np.flatnonzero(mask)] = np.asarray(new, dtype=object)[np.asarray(inv).ravel()]
    return out.astype(str) if out.size else tags
