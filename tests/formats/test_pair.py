"""The thesis's nodal coordinate list + connectivity list pair (section 6.4.3)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cellwall.formats._samples import grid_model, model_differences, tagged_model
from cellwall.formats.errors import InputError
from cellwall.formats.io import read_model, write_model
from cellwall.formats.model import Model
from cellwall.formats.pair import read_pair, write_pair

from . import cli_round_trip

GEOMETRY = ("nodes", "lines", "cells")


def test_thesis_example_reads_as_written(tmp_path):
    # the connectivity list of thesis 6.4.3, with a nodal coordinate list for its 6 points
    (tmp_path / "w.nodes").write_text(
        "# nodal coordinate list\n1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n5 0.5 2 0\n6 -0.5 2 0\n"
    )
    (tmp_path / "w.conn").write_text(
        "element 1 quad 1 2 3 4\nelement 2 tri 3 5 4\nelement 3 tri 4 5 6\n"
    )
    m = read_pair(str(tmp_path / "w.nodes"))
    assert m.nodes["id"].tolist() == [1, 2, 3, 4, 5, 6]
    assert m.nodes["y"].tolist() == [0, 0, 1, 1, 2, 2]
    assert m.nodes["tags"].tolist() == [""] * 6
    assert m.cells["id"].tolist() == [1, 2, 3]
    assert m.cells["nodes"].tolists() == [[1, 2, 3, 4], [3, 5, 4], [4, 5, 6]]
    assert len(m.lines) == 0


def test_lines_sections_and_shared_ids(tmp_path):
    (tmp_path / "w.nodes").write_text("1 0 0 0 bottom\n2 1 0 0 bottom,right\n3 1 1 0 -\n")
    (tmp_path / "w.conn").write_text(
        "element 1 beam 1 2 section=RHS200\n"
        "element 2 bar 2 3   # a comment\n"
        "\n"
        "element 1 tri 1 2 3\n"
        "element 7 poly 3 2 1\n"
    )
    m = read_pair(str(tmp_path / "w.conn"))  # either file of the pair
    assert m.lines["id"].tolist() == [1, 2]
    assert m.lines["section"].tolist() == ["RHS200", "-"]
    assert np.column_stack([m.lines["i"], m.lines["j"]]).tolist() == [[1, 2], [2, 3]]
    assert m.cells["id"].tolist() == [1, 7]
    assert m.nodes["tags"].tolist() == ["bottom", "bottom,right", ""]


@pytest.mark.parametrize("make", [Model, tagged_model], ids=["empty", "tagged"])
def test_round_trip(tmp_path, make):
    m = make()
    files = write_pair(m, str(tmp_path / "w.nodes"))
    assert files == [str(tmp_path / "w.nodes"), str(tmp_path / "w.conn")]
    back = read_model(str(tmp_path / "w.nodes"))
    assert model_differences(m, back, GEOMETRY) == []


def test_round_trip_100k_nodes(tmp_path):
    m = grid_model(250, 400)
    write_model(m, str(tmp_path / "big.nodes"))
    back = read_model(str(tmp_path / "big.conn"))
    assert len(back.nodes) == 100_000
    assert model_differences(m, back, GEOMETRY) == []


def test_explicit_conn_option(tmp_path):
    m = tagged_model()
    write_pair(m, str(tmp_path / "a.nodes"), conn=str(tmp_path / "elements.txt"))
    assert not (tmp_path / "a.conn").exists()
    back = read_pair(str(tmp_path / "a.nodes"), conn=str(tmp_path / "elements.txt"))
    assert model_differences(m, back, GEOMETRY) == []


def test_written_text_is_the_thesis_layout(tmp_path):
    m = Model.from_arrays(
        [1, 2, 3], [(0, 0, 0), (1.5, 0, 0), (1, 1, 0)], lines=[(1, 2)], cells=[[1, 2, 3]]
    )
    write_pair(m, str(tmp_path / "w.nodes"))
    rows = [r for r in (tmp_path / "w.conn").read_text().splitlines() if not r.startswith("#")]
    assert rows == ["element 1 line 1 2", "element 1 tri 1 2 3"]
    nodes = [r for r in (tmp_path / "w.nodes").read_text().splitlines() if not r.startswith("#")]
    assert nodes[1].split() == ["2", "1.5", "0.0", "0.0", "-"]


def test_write_is_atomic_for_both_files(tmp_path):
    (tmp_path / "w.nodes").write_text("old nodes\n")
    (tmp_path / "w.conn").mkdir()  # the second file cannot be replaced
    with pytest.raises(InputError, match="w.conn: is a directory"):
        write_pair(tagged_model(), str(tmp_path / "w.nodes"))
    assert (tmp_path / "w.nodes").read_text() == "old nodes\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["w.conn", "w.nodes"]


@pytest.mark.parametrize(
    "nodes,conn,where",
    [
        ("1 0 0\n", "", "w.nodes:1:"),
        ("1 0 0 0\n2 x 0 0\n", "", "w.nodes:2:"),
        ("1 0 0 0\n2 1 0 0\n", "element 1 tri 1 2\n", "w.conn:1:"),
        ("1 0 0 0\n2 1 0 0\n", "# c\nelem 1 beam 1 2\n", "w.conn:2:"),
        ("1 0 0 0\n2 1 0 0\n", "element 1 beam 1 2\nelement 2 beam 1 3\n", "w.conn:2:"),
        ("1 0 0 0\n2 1 0 0\n", "element 1 beam 1 2\nelement 1 beam 2 1\n", "w.conn:2:"),
        ("1 0 0 0\n1 1 0 0\n", "", "w.nodes:2:"),
        ("1 0 0 0\n2 1 0 0\n", "element x beam 1 2\n", "w.conn:1:"),
        ("", "", "w.nodes"),
    ],
)
def test_broken_pair_names_file_and_line(tmp_path, nodes, conn, where):
    (tmp_path / "w.nodes").write_text(nodes)
    (tmp_path / "w.conn").write_text(conn)
    with pytest.raises(InputError) as e:
        read_model(str(tmp_path / "w.nodes"))
    assert str(e.value).startswith(str(tmp_path / where)), str(e.value)


def test_cli_round_trip(tmp_path):
    m = tagged_model()
    back = cli_round_trip(tmp_path, m, "w.nodes", "w.conn")
    assert model_differences(m, back, GEOMETRY) == []


def test_format_page_example_is_what_the_writer_gives():
    import re

    from cellwall.formats.native import loads
    from cellwall.formats.pair import dumps_pair

    doc = (Path(__file__).resolve().parents[2] / "docs" / "formats.md").read_text()
    pattern = r"example used below.*?```\n(cellwall-model 1\n.*?)```"
    native = re.search(pattern, doc, re.S).group(1)
    m = loads(native, "docs/formats.md")
    nodes_text, conn_text = dumps_pair(m)
    assert f"```\n{nodes_text}```" in doc
    assert f"```\n{conn_text}```" in doc
