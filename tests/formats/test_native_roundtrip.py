"""The native text format keeps any valid model: a property over odd text (every
Unicode character but surrogates), meta keys with spaces, provenance lines that look
like headers and extra tables with text that reads as a number."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from cellwall.formats.model import Model, Table
from cellwall.formats.native import dumps, loads

from .test_native import same

TEXT = st.text(st.characters(exclude_categories=("Cs",)), max_size=12)
NAME = st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,6}", fullmatch=True).filter(
    lambda s: s not in ("end", "meta", "provenance")
)
# text values that look like numbers, headers or markers
AWKWARD = st.sampled_from(
    [
        "007",
        "1e5",
        "nan",
        "-inf",
        "-",
        "",
        "[x]",
        "[end]",
        "[nodes] 3",
        "#",
        "%",
        "%2D",
        " a  b ",
        "a\u00a0b",
        "x\u2028y",
        "\x00",
        "\r\n",
        "1_0",
    ]
)
VALUE = st.one_of(TEXT, AWKWARD)


@st.composite
def models(draw) -> Model:
    n = draw(st.integers(0, 4))
    m = Model.from_arrays(np.arange(1, n + 1), np.arange(3 * n, dtype=float).reshape(n, 3))
    m.nodes["tags"] = np.array(draw(st.lists(VALUE, min_size=n, max_size=n)), dtype=str)
    m.meta = draw(st.dictionaries(VALUE, VALUE, max_size=4))
    m.provenance = draw(st.lists(VALUE, max_size=4))
    k = draw(st.integers(1, 4))
    m.tables["cases"] = Table(
        {
            "name": np.array([f"c{i}" for i in range(k - 1)] + [draw(VALUE) or "z"], dtype=str),
            "kind": np.array(draw(st.lists(VALUE, min_size=k, max_size=k)), dtype=str),
        }
    )
    for name in draw(st.lists(NAME, max_size=2, unique=True)):
        rows = draw(st.integers(0, 4))
        cols = {}
        for c in draw(st.lists(NAME, min_size=1, max_size=3, unique=True)):
            kind = draw(st.sampled_from(["text", "int", "float"]))
            if kind == "text":
                cols[c] = np.array(draw(st.lists(VALUE, min_size=rows, max_size=rows)), str)
            elif kind == "int":
                cols[c] = np.array(
                    draw(st.lists(st.integers(-(2**63), 2**63 - 1), min_size=rows, max_size=rows)),
                    np.int64,
                )
            else:
                cols[c] = np.array(draw(st.lists(st.floats(), min_size=rows, max_size=rows)))
        m.tables[name] = Table(cols)
    return m


@given(models())
def test_any_model_round_trips_exactly(m):
    text = dumps(m)
    again = loads(text, validate=False)
    for name, t in m.tables.items():
        for c in t.names:
            if len(t) == 0:  # an empty column has no values to tell its kind
                continue
            a, b = np.asarray(t[c]), np.asarray(again.tables[name][c])
            assert a.dtype.kind == b.dtype.kind or {a.dtype.kind, b.dtype.kind} <= {"U", "S"}
            if a.dtype.kind == "f":
                np.testing.assert_array_equal(a, b)
            else:
                assert a.tolist() == b.tolist(), (name, c)
    assert again.meta == {str(k): str(v) for k, v in m.meta.items()}
    assert again.provenance == m.provenance
    assert dumps(again) == text or any(len(t) == 0 for t in m.tables.values())


def test_known_cases_come_back():
    m = Model.from_arrays([1], [[0.0, 0.0, 0.0]])
    m.meta = {"a b": "x  y ", "k": "\x00"}
    m.provenance = ["[end]", "[nodes] 3", "", "-", "#x"]
    m.nodes["tags"] = np.array(["a\u00a0b"])
    m.tables["cases"] = Table({"name": np.array(["[x]"]), "kind": np.array(["x\u2028y"])})
    m.tables["extra"] = Table({"code": np.array(["007"]), "w": np.array([1.5])})
    b = loads(dumps(m))
    same(m, b)
    assert b.tables["extra"]["code"].tolist() == ["007"]
    assert b.nodes["tags"].tolist() == ["a\u00a0b"]
    assert b.tables["cases"]["kind"].tolist() == ["x\u2028y"]
