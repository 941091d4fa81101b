"""Duplicate removal (thesis 7.1) and model checks."""

from __future__ import annotations

import numpy as np

from cellwall.formats.clean import merge_nodes
from cellwall.formats.model import Model
from cellwall.formats.validate import check


def test_merge_coincident_nodes_keeps_lowest_id_and_union_of_tags():
    # two triangles drawn separately, sharing an edge drawn twice (nodes 2~5, 3~6)
    m = Model.from_arrays(
        [1, 2, 3, 5, 6, 7],
        [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 0, 1e-9], [0, 1, 0], [1, 1, 0]],
        lines=[[1, 2], [2, 3], [3, 1], [5, 6], [6, 7], [7, 5], [6, 5]],
        cells=[[1, 2, 3], [5, 7, 6], [3, 2, 1]],
        tags=["", "bottom", "", "right", "top", ""],
    )
    out, rep = merge_nodes(m, tol=1e-6)
    assert rep.merged_nodes == 2
    assert out.nodes["id"].tolist() == [1, 2, 3, 7]
    assert sorted(out.nodes["tags"][1].split(",")) == ["bottom", "right"]
    assert out.nodes["tags"][2] == "top"
    # line 2-3 appears three times (2-3, 5-6, 6-5): two dropped
    assert rep.duplicate_lines == 2
    pairs = {tuple(sorted(p)) for p in zip(out.lines["i"], out.lines["j"], strict=True)}
    assert pairs == {(1, 2), (2, 3), (1, 3), (3, 7), (2, 7)}
    # cell [3,2,1] is [1,2,3] reversed
    assert rep.duplicate_cells == 1
    assert len(out.cells) == 2
    assert check(out) == []


def test_merge_reports_lines_collapsed_to_a_point():
    m = Model.from_arrays([1, 2, 3], [[0, 0, 0], [0, 0, 0], [2, 0, 0]], lines=[[1, 2], [2, 3]])
    out, rep = merge_nodes(m, 1e-6)
    assert rep.zero_length_lines == 1
    assert out.lines["i"].tolist() == [1] and out.lines["j"].tolist() == [3]


def test_check_finds_each_kind_of_problem():
    base = Model.from_arrays([1, 2, 3], np.eye(3), lines=[[1, 2], [2, 3]], cells=[[1, 2, 3]])
    assert check(base) == []
    dup = base.copy()
    dup.nodes["id"] = np.array([1, 2, 2])
    assert any("duplicate node id 2" in p.message for p in check(dup))
    miss = base.copy()
    miss.lines["j"] = np.array([2, 4])
    p = check(miss)[0]
    assert (p.table, p.row) == ("lines", 1) and "unknown node 4" in p.message
    nan = base.copy()
    nan.nodes["y"] = np.array([0.0, np.nan, 0.0])
    assert check(nan)[0].row == 1
    self_loop = base.copy()
    self_loop.lines["j"] = np.array([1, 3])
    assert "zero length" in check(self_loop)[0].message
