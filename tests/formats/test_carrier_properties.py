"""Random valid models through the node/connectivity pair and VTK carriers: what
docs/formats.md says each carries comes back equal; what it does not carry is named by
cw-convert's warning. (The workbook's property is in test_xlsx_roundtrip.py.)

The expected values are the drawn model's own tables, never the carrier's output.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from cellwall.formats._samples import table_differences
from cellwall.formats.io import read_model, write_model
from cellwall.formats.model import Model, Table

from .strategies import frames

# any character a numpy string keeps (numpy drops trailing NULs) but surrogates
CHARS = st.characters(blacklist_categories=("Cs",), blacklist_characters="\x00")
TEXT = st.text(CHARS, max_size=8)
ODD = st.sampled_from(["\xa0", "\u2028", "\x01", "\x1f", "a b", "%41", "#", "-", "", "é\r\n"])
WORD = st.one_of(TEXT, ODD)
ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True)
COORD = st.floats(-1e5, 1e5, allow_nan=False)


def models(tag_names=WORD):
    """Nodes with negative or huge ids and sets of odd tags, lines with odd sections,
    cells."""
    tags = st.lists(tag_names, max_size=3).map(",".join)
    return frames(WORD, tags, COORD, max_nodes=7)


@st.composite
def results_models(draw) -> Model:
    """:func:`models` with displacements, reactions, modes and stresses holding NaN and
    inf, for some nodes and lines only, under cases with odd names."""
    m = draw(models(tag_names=st.sampled_from(["bottom", "top", "x y", "\u2028"])))
    nid = m.nodes["id"]
    cases = draw(st.lists(WORD.filter(bool), min_size=1, max_size=2, unique=True))

    def rows(keys, names):
        pick = [k for k in keys if draw(st.booleans())]
        cols = {"case": np.array([c for c, _ in pick], dtype=str)}
        cols["node"] = np.array([v for _, v in pick], dtype=np.int64)
        for c in names:
            cols[c] = np.array(draw(st.lists(ANY_FLOAT, min_size=len(pick), max_size=len(pick))))
        return Table(cols)

    keys = [(c, int(v)) for c in cases for v in nid]
    m.tables["displacements"] = rows(keys, "ux uy uz rx ry rz".split())
    m.tables["reactions"] = rows(keys, "fx fy fz mx my mz".split())
    modes = rows(keys, "ux uy uz rx ry rz".split())
    modes.columns = {"case": modes["case"], "mode": np.ones(len(modes), np.int64)} | {
        k: v for k, v in modes.columns.items() if k != "case"
    }
    m.tables["modes"] = modes
    lid = m.lines["id"]
    pick = [(c, int(v)) for c in cases for v in lid if draw(st.booleans())]
    m.tables["stresses"] = Table(
        {
            "case": np.array([c for c, _ in pick], dtype=str),
            "line": np.array([v for _, v in pick], dtype=np.int64),
            "von_mises": np.array(
                draw(st.lists(ANY_FLOAT, min_size=len(pick), max_size=len(pick)))
            ),
        }
    )
    return m


def tag_sets(tags) -> list[set[str]]:
    """A node's tags as a set (VTK carries one 0/1 array per tag name)."""
    return [{t for t in s.split(",") if t} for s in np.asarray(tags, str).tolist()]


def sorted_rows(t: Table, keys: tuple[str, ...]) -> Table:
    order = np.lexsort([np.asarray(t[k]) for k in reversed(keys)])
    return Table({c: np.asarray(t[c])[order] for c in t.names})


@given(models())
def test_property_pair_carries_nodes_lines_cells_exactly(tmp_path_factory, m):
    p = str(tmp_path_factory.mktemp("pair") / "m.nodes")
    write_model(m, p)
    back = read_model(p)
    assert back.nodes["tags"].tolist() == m.nodes["tags"].tolist()
    assert back.lines["section"].tolist() == m.lines["section"].tolist()
    for name in ("nodes", "lines", "cells"):
        assert table_differences(m.tables[name], back.tables[name], name) == []


@pytest.mark.parametrize("ext", ["vtu", "vtk"])
@given(m=models())
def test_property_vtk_carries_ids_tags_sections_cells(tmp_path_factory, ext, m):
    p = str(tmp_path_factory.mktemp("vtk") / f"m.{ext}")
    write_model(m, p)
    back = read_model(p)
    assert back.nodes["id"].tolist() == m.nodes["id"].tolist()  # negative ids kept
    assert back.xyz.tobytes() == m.xyz.tobytes()
    assert tag_sets(back.nodes["tags"]) == tag_sets(m.nodes["tags"])
    for name in ("lines", "cells"):
        assert table_differences(m.tables[name], back.tables[name], name) == []


@given(m=results_models())
def test_property_vtu_carries_results_with_nan_and_inf(tmp_path_factory, m):
    p = str(tmp_path_factory.mktemp("vtu") / "m.vtu")
    write_model(m, p)
    back = read_model(p)
    for name, keys in (
        ("displacements", ("case", "node")),
        ("reactions", ("case", "node")),
        ("modes", ("case", "mode", "node")),
    ):
        a = m.tables[name]
        if not len(a):
            assert name not in back.tables or not len(back.tables[name])
            continue
        assert (
            table_differences(sorted_rows(a, keys), sorted_rows(back.tables[name], keys), name)
            == []
        )
    a = m.tables["stresses"]  # one row per line and case: the drawn model has no repeats
    if len(a):
        b = back.tables["stresses"]
        assert (
            table_differences(
                sorted_rows(a, ("case", "line")), sorted_rows(b, ("case", "line")), "stresses"
            )
            == []
        )


def test_the_strings_of_the_known_losses_come_back(tmp_path):
    """No-break space, U+2028 and a control character in tags and sections (once read
    back as U+FFFD, ' 28' and an unreadable VTU)."""
    odd = ["\xa0", "a\u2028b", "c\x01d"]
    m = Model.from_arrays(
        [-5, 0, 7],
        [(0, 0, 0), (1, 0, 0), (0, 1, 0)],
        lines=[(-5, 0), (0, 7), (7, -5)],
        line_ids=[-1, 2, 3],
        tags=np.array(odd),
        section=np.array(odd),
    )
    for ext in ("nodes", "vtu", "vtk"):
        p = str(tmp_path / f"m.{ext}")
        write_model(m, p)
        back = read_model(p)
        assert back.lines["section"].tolist() == odd, ext
        assert back.lines["id"].tolist() == [-1, 2, 3], ext
        assert tag_sets(back.nodes["tags"]) == tag_sets(odd), ext


def test_cw_convert_names_what_a_carrier_does_not_carry(tmp_path):
    from cellwall.formats._samples import results_model
    from cellwall.tools.convert import app

    from ..tools.cli_runner import invoke

    m = results_model()
    m.meta["a key"] = "v"
    m.tables["notes"] = Table({"label": np.array(["007"])})
    write_model(m, str(tmp_path / "m.txt"))
    r = invoke(app, tmp_path / "m.txt", "-o", tmp_path / "m.vtu")
    assert r.returncode == 0, r.stderr
    warning = [x for x in r.stderr.splitlines() if "warning" in x]
    assert len(warning) == 1
    assert "meta" in warning[0] and "[notes]" in warning[0] and "[stresses]" in warning[0]
    r = invoke(app, tmp_path / "m.txt", "-o", tmp_path / "m.xlsx")
    assert r.returncode == 0 and "warning" not in r.stderr


# -- the native text carrier: known losses, kept visible until its escapes are fixed --------
@pytest.mark.parametrize("text", ["\xa0", "a\u2028b"], ids=["no-break-space", "u2028"])
def test_native_keeps_odd_characters(tmp_path, text):
    m = Model.from_arrays([1, 2], [(0, 0, 0), (1, 0, 0)], tags=np.array([text, ""]))
    write_model(m, str(tmp_path / "m.txt"))
    assert read_model(str(tmp_path / "m.txt")).nodes["tags"].tolist() == [text, ""]


def test_native_keeps_a_meta_key_with_a_space(tmp_path):
    m = Model.from_arrays([1], [(0, 0, 0)])
    m.meta["a key"] = "v"
    write_model(m, str(tmp_path / "m.txt"))
    assert read_model(str(tmp_path / "m.txt")).meta == {"a key": "v"}


def test_native_keeps_text_digits_in_an_extra_table(tmp_path):
    m = Model.from_arrays([1], [(0, 0, 0)])
    m.tables["notes"] = Table({"label": np.array(["007", "1"])})
    write_model(m, str(tmp_path / "m.txt"))
    assert read_model(str(tmp_path / "m.txt")).tables["notes"]["label"].tolist() == ["007", "1"]
