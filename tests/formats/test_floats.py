"""Float texts of whole arrays (formats/floats.py): every text reads back to the same
double, with no more significant digits than Python's shortest ``repr``."""

from __future__ import annotations

import re

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from cellwall.formats.floats import float_rows, float_texts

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
