"""The native text format: round trips, streaming, and broken files."""

from __future__ import annotations

import numpy as np
import pytest

from cellwall.formats.errors import InputError
from cellwall.formats.model import Model, Ragged, Table
from cellwall.formats.native import dumps, loads

from ..conftest import lattice


def same(a: Model, b: Model) -> None:
    assert list(a.tables) == list(b.tables)
    for name, t in a.tables.items():
        u = b.tables[name]
        assert t.names == u.names, name
        for c in t.names:
            x, y = t[c], u[c]
            if isinstance(x, Ragged):
                assert x == y
            elif np.asarray(x).dtype.kind == "f":
                np.testing.assert_array_equal(x, y)
            else:
                assert np.asarray(x).tolist() == np.asarray(y).tolist(), (name, c)
    assert a.meta == b.meta
    assert a.provenance == b.provenance


def test_round_trip_is_exact(lattice_model):
    lattice_model.meta["title"] = "cylinder lattice"
    lattice_model.provenance.append("cw-test --flag 'a b'")
    text = dumps(lattice_model)
    again = loads(text)
    same(lattice_model, again)
    assert dumps(again) == text  # stable bytes


def test_empty_model_round_trips():
    m = Model()
    same(m, loads(dumps(m)))


def test_floats_survive_exactly():
    xyz = np.array([[0.1, 1 / 3, -2.5e-17], [1e300, -0.0, 123456789.123456789]])
    m = Model.from_arrays([1, 2], xyz)
    np.testing.assert_array_equal(loads(dumps(m)).xyz, xyz)


HARD_FLOATS = [
    0.1, 1 / 3, -0.0, 1e-5, 2.2722079920319393e-05, 5e-324, 2.2250738585072014e-308,
    1.7976931348623157e308, 1e16, 1e22, 123456789.123456789, 1.0, -7.0,
]  # fmt: skip


@pytest.mark.parametrize("fast", [True, False], ids=["orjson", "repr"])
def test_float_texts_read_back_exactly_and_as_floats(fast, monkeypatch):
    # the block writer (orjson's shortest texts) and the repr fallback: every value reads
    # back to the same bits, and whole numbers keep a point, so an unknown column stays float
    import cellwall.formats.floats as floats

    assert floats._orjson is not None  # a dependency
    if not fast:
        monkeypatch.setattr(floats, "_orjson", None)
    v = np.array(HARD_FLOATS)
    m = Model.from_arrays(np.arange(1, len(v) + 1), np.column_stack([v, -v, v[::-1]]))
    m.tables["extra"] = Table({"w": v, "k": np.arange(len(v)), "u": v / 3})
    text = dumps(m)
    back = loads(text, validate=False)  # (coordinates beyond plausible on purpose)
    np.testing.assert_array_equal(back.xyz, m.xyz)
    assert np.signbit(back.xyz[2, 0]) and not np.signbit(back.xyz[2, 1])  # -0.0 kept
    for c in ("w", "u"):
        assert back.tables["extra"][c].dtype == np.float64
        np.testing.assert_array_equal(back.tables["extra"][c], m.tables["extra"][c])
    assert back.tables["extra"]["k"].dtype == np.int64
    rows = text.split("[extra]")[1].splitlines()[2:]  # after the count and the header
    assert rows[11] == "1.0 11 0.3333333333333333" and rows[2] == "-0.0 2 -0.0"


def test_float_blocks_with_nan_or_inf_are_written_value_by_value():
    # a block holding nan/inf is not JSON: those columns go by repr, the others by blocks
    m = Model.from_arrays([1, 2], np.array([[0.0, 1.5, 2.0], [3.0, 4.0, 5.25]]))
    m.tables["extra"] = Table({"w": np.array([np.nan, np.inf]), "k": np.array([1, 2])})
    back = loads(dumps(m), validate=False)
    np.testing.assert_array_equal(back.tables["extra"]["w"], [np.nan, np.inf])
    np.testing.assert_array_equal(back.xyz, m.xyz)


def test_strings_with_spaces_and_markers_round_trip():
    m = Model.from_arrays([1, 2], np.zeros((2, 3)) + [[0, 0, 0], [1, 0, 0]], [[1, 2]])
    m.lines["section"] = np.array(["RHS 600 x 20 # 100%"])
    m.nodes["tags"] = np.array(["-", ""])
    m.tables["cases"] = Table(
        {"name": np.array(["L1"]), "kind": np.array(["dead"]), "title": np.array(["self weight"])}
    )
    b = loads(dumps(m))
    assert b.lines["section"].tolist() == ["RHS 600 x 20 # 100%"]
    assert b.nodes["tags"].tolist() == ["-", ""]
    assert b.tables["cases"]["title"].tolist() == ["self weight"]


def test_unknown_tables_and_columns_are_kept():
    text = (
        "cellwall-model 1\n[nodes] 1\nid x y z tags colour\n7 1 2 3 - red\n"
        "[extra] 2\nk w label\n1 0.5 a\n2 1.5 b\n[end]\n"
    )
    m = loads(text)
    assert m.nodes["colour"].tolist() == ["red"]
    assert m.tables["extra"]["k"].dtype == np.int64
    assert m.tables["extra"]["w"].tolist() == [0.5, 1.5]
    assert "[extra] 2" in dumps(m)


def test_comments_and_blank_lines_are_skipped_and_lines_counted():
    text = (
        "cellwall-model 1\n# c\n[nodes] 2\n# comment\nid x y z tags\n"
        "1 0 0 0 -\n\n# x\n2 1 0 x -\n[end]\n"
    )
    with pytest.raises(InputError) as e:
        loads(text, "m.txt")
    assert str(e.value).startswith("m.txt:9: ")


def doc(*rows: str) -> str:
    """A native file of version 1 with the given lines after its first."""
    return "\n".join(("cellwall-model 1", *rows)) + "\n"


N = "id x y z tags"  # the node table's header
A, B, C = "1 0 0 0 -", "2 1 0 0 -", "3 0 1 0 -"
E = "[end]"

BROKEN = {
    "truncated": (doc("[nodes] 2", N, A), 4, "truncated"),
    "rows missing": (doc("[nodes] 3", N, A, B, E), 5, "declares 3 rows"),
    "column count": (doc("[nodes] 2", N, A, "2 1 0 -", E), 5, "4 values, expected 5"),
    "text in number": (doc("[nodes] 1", N, "1 0 zero 0 -", E), 4, "must be a number"),
    "nan": (doc("[nodes] 1", N, "1 0 nan 0 -", E), 4, "non-finite"),
    "inf": (doc("[nodes] 1", N, "1 0 0 inf -", E), 4, "non-finite"),
    "float id": (doc("[nodes] 1", N, "1.5 0 0 0 -", E), 4, "integer"),
    "missing node": (
        doc("[nodes] 2", N, A, B, "[lines] 2", "id i j section", "1 1 2 a", "2 2 9 a", E),
        9,
        "unknown node 9",
    ),
    "duplicate ids": (doc("[nodes] 2", N, A, "1 1 0 0 -", E), 5, "duplicate node id 1"),
    "zero length": (
        doc("[nodes] 2", N, A, "2 0 0 0 -", "[lines] 1", "id i j section", "1 1 2 a", E),
        8,
        "zero length",
    ),
    "cell unknown node": (
        doc("[nodes] 3", N, A, B, C, "[cells] 1", "id nodes", "5 3 1 2 4", E),
        9,
        "unknown node 4",
    ),
    "bad ragged count": (doc("[nodes] 0", N, "[cells] 1", "id nodes", "5 4 1 2 4", E), 6, "count"),
    "missing column": (doc("[nodes] 0", "id x y tags", E), 3, "lacks column(s) z"),
    "no count": (doc("[nodes]", N, E), 2, "row count"),
    "not a model": ("x y z\n1 2 3\n", 1, "not a cellwall model"),
    "newer version": ("cellwall-model 9\n[end]\n", 1, "newer"),
    "twice": (doc("[meta]", "[meta]", E), 3, "twice"),
}


@pytest.mark.parametrize("case", list(BROKEN))
def test_broken_files_name_the_line(case):
    text, line, words = BROKEN[case]
    with pytest.raises(InputError) as e:
        loads(text, "bad.txt")
    msg = str(e.value)
    assert msg.startswith(f"bad.txt:{line}: "), msg
    assert words in msg
    assert "\n" not in msg


def test_empty_text():
    with pytest.raises(InputError, match="empty file"):
        loads("", "e.txt")


def test_large_model_round_trip():
    m = lattice(300, 100)  # 30k nodes, 60k lines, 30k cells
    b = loads(dumps(m))
    np.testing.assert_array_equal(b.xyz, m.xyz)
    assert b.cells["nodes"] == m.cells["nodes"]
    assert b.lines["i"].tolist() == m.lines["i"].tolist()
