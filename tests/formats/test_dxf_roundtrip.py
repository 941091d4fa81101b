"""DXF carries what docs/formats.md says, exactly; what it cannot carry is refused or
warned about. A hypothesis property over random valid models, read back by both
readers (the fast one of untouched cellwall files and ezdxf's), and the cases it found."""

from __future__ import annotations

import tempfile
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from cellwall.formats import _dxf_fast
from cellwall.formats._samples import model_differences
from cellwall.formats.errors import InputError
from cellwall.formats.io import read_model, write_model
from cellwall.formats.model import Model, Table
from cellwall.formats.validate import check

GEOMETRY = ("nodes", "lines", "cells")
# text a user may type, and what breaks naive carriers: no-break and other spaces, line
# separators, escapes of the native format, DXF's own caret and \U+ escapes, digits
ALPHABET = st.sampled_from(
    list("aZ09_-#%,.;:^\\+=é字 ") + ["\u00a0", "\u2028", "\u2029", "\t", "\n", "\r", "\x07", "U"]
)
TEXT = st.text(ALPHABET, max_size=12) | st.sampled_from(["007", "1e5", "-", "", "%20", "TRUE"])
COORD = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False, allow_subnormal=True)


@st.composite
def models(draw) -> Model:
    n = draw(st.integers(0, 8))
    ids = draw(st.lists(st.integers(-(2**31) + 1, 2**31 - 1), min_size=n, max_size=n, unique=True))
    xyz = np.array(draw(st.lists(st.tuples(COORD, COORD, COORD), min_size=n, max_size=n)))
    tags = draw(st.lists(TEXT, min_size=n, max_size=n))
    lines, cells = [], []
    if n >= 2:
        pick = st.sampled_from(ids)
        lines = draw(st.lists(st.tuples(pick, pick).filter(lambda p: p[0] != p[1]), max_size=6))
    if n >= 3:
        cells = draw(
            st.lists(
                st.lists(st.sampled_from(ids), min_size=3, max_size=7, unique=True), max_size=4
            )
        )
    m = Model.from_arrays(
        ids,
        xyz.reshape(-1, 3),
        lines=lines,
        line_ids=draw(
            st.lists(st.integers(1, 10**6), min_size=len(lines), max_size=len(lines), unique=True)
        ),
        cells=cells,
        cell_ids=draw(
            st.lists(st.integers(1, 10**6), min_size=len(cells), max_size=len(cells), unique=True)
        ),
        tags=tags,
        section=draw(st.lists(TEXT, min_size=len(lines), max_size=len(lines))),
    )
    m.meta = draw(st.dictionaries(TEXT, TEXT, max_size=4))
    m.provenance = draw(st.lists(TEXT, max_size=3))
    assume(not check(m))  # a valid model (e.g. no zero-length line: two nodes at one place)
    return m


def both_readers(m: Model, folder: Path) -> list[Model]:
    p = str(folder / "m.dxf")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a carried model writes without a warning
        write_model(m, p)
    fast = read_model(p)
    parse_file = _dxf_fast.parse_file
    _dxf_fast.parse_file = lambda path: None  # ezdxf's reading
    try:
        slow = read_model(p)
    finally:
        _dxf_fast.parse_file = parse_file
    return [fast, slow]


@given(models())
def test_what_dxf_carries_comes_back_equal(m):
    with tempfile.TemporaryDirectory() as d:
        for back in both_readers(m, Path(d)):
            assert model_differences(m, back, GEOMETRY) == []
            assert back.meta == m.meta
            assert back.provenance == m.provenance


@pytest.mark.parametrize(
    "text",
    ["a\u00a0b", "line\u2028sep", "007", "key with spaces", "%41", "^J", "\\U+0041", "bell\x07"],
    ids=["nbsp", "u2028", "007", "spaces", "percent", "caret", "dxf-unicode", "control"],
)
def test_found_cases(tmp_path, text):
    m = Model.from_arrays(
        [1, 2], [(0, 0, 0), (1, 0, 0)], lines=[(1, 2)], tags=[text, "x"], section=[text]
    )
    m.meta = {text: text}
    m.provenance = [text]
    for back in both_readers(m, tmp_path):
        assert back.nodes["tags"].tolist() == [text, "x"]
        assert back.lines["section"].tolist() == [text]
        assert back.meta == {text: text} and back.provenance == [text]


def test_what_dxf_cannot_carry_is_warned_about(tmp_path):
    m = Model.from_arrays([1, 2], [(0, 0, 0), (1, 0, 0)], lines=[(1, 2)])
    m.tables["supports"] = Table({"node": np.array([1]), "dofs": np.array(["111111"])})
    m.nodes["u"] = np.array([0.0, 1.0])
    with pytest.warns(
        UserWarning, match="DXF does not carry nodes columns u; table supports: dropped"
    ):
        write_model(m, str(tmp_path / "m.dxf"))


def test_too_long_meta_is_refused_before_writing(tmp_path):
    m = Model.from_arrays([1], [(0, 0, 0)])
    m.meta["note"] = "n" * 3000
    out = tmp_path / "m.dxf"
    with pytest.raises(InputError, match="2049 characters"):
        write_model(m, str(out))
    assert not out.exists()
