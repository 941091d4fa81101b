"""Float texts of whole arrays (formats/floats.py): every text reads back to the same
double, with no more significant digits than Python's shortest ``repr``; numbers read
back as Python's ``float`` and ``int`` read them, or not at all."""

from __future__ import annotations

import re

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from cellwall.formats.floats import float_rows, float_texts, parse_numbers

FINITE = st.floats(allow_nan=False, allow_infinity=False, width=64)


def digits(text: str) -> str:
    """The significant digits of a float text."""
    mantissa = re.split("[eE]", text)[0].lstrip("-").replace(".", "")
    return mantissa.strip("0") or "0"


@given(arrays(np.float64, st.integers(1, 40), elements=FINITE))
def test_texts_read_back_exactly_and_are_shortest(a):
    texts = float_texts(a)
    assert texts is not None and len(texts) == len(a)
    back = np.array([float(t) for t in texts])
    assert back.tobytes() == a.tobytes()  # the same bits, -0.0 included
    for t, v in zip(texts, a.tolist(), strict=True):
        assert len(digits(t)) <= len(digits(repr(v))), (t, repr(v))


@given(arrays(np.float64, st.tuples(st.integers(1, 12), st.integers(1, 5)), elements=FINITE))
def test_rows_are_the_values_of_each_row(block):
    rows = float_rows(block)
    assert rows is not None and len(rows) == len(block)
    back = np.array([[float(t) for t in r.split(" ")] for r in rows])
    assert back.tobytes() == block.tobytes()


def test_nothing_to_say_for_empty_or_non_finite_arrays():
    # JSON holds no nan or inf: the callers write those by repr
    assert float_texts(np.zeros(0)) is None
    assert float_texts(np.array([1.0, np.nan])) is None
    assert float_rows(np.array([[1.0, np.inf]])) is None
    assert float_texts(np.array([0.1, 1e-5, 1e16])) == ["0.1", "0.00001", "1e+16"]


# tokens a column may hold: numbers in every spelling, and what no number is
ODD = [
    "-0",
    "0",
    "+1",
    "1.",
    ".5",
    "007",
    "1_000",
    "0x10",
    "1e400",
    "-1e-400",
    "nan",
    "inf",
    "-Infinity",
    "1,5",
    "true",
    "false",
    "null",
    "[1]",
    '"1"',
    "1e5",
    "9" * 25,
    "-" * 2,
]
TOKENS = st.one_of(
    FINITE.map(repr),
    st.integers(-(2**70), 2**70).map(str),
    st.sampled_from(ODD),
)


def python_reads(tokens: list[str], kind: str) -> np.ndarray | None:
    conv = int if kind == "int" else float
    try:
        vals = [conv(t) for t in tokens]
    except ValueError:
        return None
    if kind == "int" and any(not -(2**63) <= v < 2**63 for v in vals):
        return None
    return np.array(vals, dtype=np.int64 if kind == "int" else np.float64)


@given(st.lists(TOKENS, min_size=1, max_size=12), st.sampled_from(["float", "int"]))
def test_numbers_read_as_python_reads_them_or_not_at_all(tokens, kind):
    got = parse_numbers(tokens, kind)
    ref = python_reads(tokens, kind)
    if got is None:
        return  # left to the exact path
    assert ref is not None, tokens  # never a value where Python finds none
    assert got.dtype == ref.dtype and got.tobytes() == ref.tobytes(), (tokens, got, ref)


def test_the_fast_path_takes_written_columns_and_leaves_the_rest():
    a = np.array([0.1, -0.0, 1e-300, 123456789.125, -2.5e16])
    assert parse_numbers(float_texts(a), "float").tobytes() == a.tobytes()
    assert parse_numbers(["1", "-7", "42"], "int").tolist() == [1, -7, 42]
    for tokens, kind in (
        (["1", "-0"], "float"),  # -0.0 by float(), 0 by JSON
        (["1.5", "true"], "float"),
        (["1", "2.0"], "int"),
        (["1,5"], "float"),
        (["nan"], "float"),
        ([], "float"),
    ):
        assert parse_numbers(tokens, kind) is None, tokens
