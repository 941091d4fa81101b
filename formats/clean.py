"""Duplicate removal (thesis 7.1): merge coincident nodes, drop repeated lines and cells."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .model import Model, Ragged, add_tag


@dataclass
class CleanReport:
    merged_nodes: int = 0
    zero_length_lines: int = 0
    duplicate_lines: int = 0
    duplicate_cells: int = 0
    degenerate_cells: int = 0

    def __str__(self) -> str:
        return (
            f"merged {self.merged_nodes} coincident nodes, dropped {self.zero_length_lines} "
            f"zero-length lines, {self.duplicate_lines} duplicate lines, "
            f"{self.duplicate_cells} duplicate cells, {self.degenerate_cells} degenerate cells"
        )


def merge_nodes(model: Model, tol: float = 1e-6) -> tuple[Model, CleanReport]:
    """Merge nodes closer than ``tol`` metres, then drop what the merge made redundant.

    Each cluster of coincident nodes keeps its lowest id, at the position of that node;
    the kept node carries the union of the cluster's tags. Lines and cells are renumbered
    onto the kept nodes; lines that became zero-length and repeated lines (same two
    nodes, either direction) are dropped, and so are repeated cells (same vertex cycle,
    either orientation) and cells left with fewer than 3 distinct vertices. The first
    occurrence (lowest row) of a repeated line or cell is kept.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    report = CleanReport()
    m = model.copy()
    nodes = m.nodes
    n = len(nodes)
    if n > 1:
        pairs = cKDTree(m.xyz).query_pairs(tol, output_type="ndarray")
    else:
        pairs = np.zeros((0, 2), dtype=np.int64)
    if len(pairs):
        g = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
        ncomp, label = connected_components(g, directed=False)
        ids = nodes["id"]
        # representative: the lowest id in each cluster
        order = np.lexsort((ids, label))
        first = np.ones(n, bool)
        first[1:] = label[order][1:] != label[order][:-1]
        rep_row = np.empty(ncomp, np.int64)
        rep_row[label[order][first]] = order[first]
        keep_row = rep_row[label]  # for every node row, the row that replaces it
        dropped = keep_row != np.arange(n)
        report.merged_nodes = int(dropped.sum())
        # union of tags onto the kept node
        tags = nodes["tags"].astype(str)
        for r in np.flatnonzero(dropped & (tags != "")):
            for t in tags[r].split(","):
                if t:
                    tags = add_tag(tags, np.arange(n) == keep_row[r], t)
        nodes["tags"] = tags
        new_id = ids[keep_row]
        remap = dict(zip(ids.tolist(), new_id.tolist(), strict=True))
        vmap = np.vectorize(remap.__getitem__, otypes=[np.int64])
        if len(m.lines):
            m.lines["i"] = vmap(m.lines["i"])
            m.lines["j"] = vmap(m.lines["j"])
        if len(m.cells):
            m.cells["nodes"] = m.cells["nodes"].map_values(vmap)
        m.tables["nodes"] = nodes.take(~dropped)
    m, report = _drop_redundant(m, report)
    return m, report


def _drop_redundant(m: Model, report: CleanReport) -> tuple[Model, CleanReport]:
    lines = m.lines
    if len(lines):
        i, j = lines["i"], lines["j"]
        zero = i == j
        report.zero_length_lines = int(zero.sum())
        key = np.column_stack([np.minimum(i, j), np.maximum(i, j)])
        _, first = np.unique(key, axis=0, return_index=True)
        keep = np.zeros(len(lines), bool)
        keep[first] = True
        report.duplicate_lines = int((~keep & ~zero).sum())
        m.tables["lines"] = lines.take(keep & ~zero)
    cells = m.cells
    if len(cells):
        rag: Ragged = cells["nodes"]
        canon = []
        rows = []
        degenerate = 0
        for r, poly in enumerate(rag.tolists()):
            # drop consecutive repeats produced by the merge
            p = [v for k, v in enumerate(poly) if v != poly[k - 1]] if len(poly) > 1 else poly
            if len(set(p)) < 3:
                degenerate += 1
                continue
            rows.append((r, p))
            k = p.index(min(p))
            fwd = tuple(p[k:] + p[:k])
            rev = tuple([fwd[0]] + list(reversed(fwd[1:])))
            canon.append(min(fwd, rev))
        seen: set[tuple] = set()
        keep_rows, polys = [], []
        for (r, p), c in zip(rows, canon, strict=True):
            if c in seen:
                report.duplicate_cells += 1
                continue
            seen.add(c)
            keep_rows.append(r)
            polys.append(p)
        report.degenerate_cells = degenerate
        t = cells.take(np.asarray(keep_rows, dtype=np.int64))
        t.columns["nodes"] = Ragged.from_lists(polys)
        m.tables["cells"] = t
    return m, report
