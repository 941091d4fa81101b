"""xlsx carries what docs/formats.md says, exactly; what it cannot carry is refused.

The workbook is read back with openpyxl (an independent reader) for its layout, and
through the carrier for the round trip.
"""

from __future__ import annotations

import warnings

import numpy as np
import openpyxl
import pytest
from hypothesis import given
from hypothesis import strategies as st

from cellwall.formats._samples import model_differences, results_model, tagged_model
from cellwall.formats.errors import InputError
from cellwall.formats.io import read_model, write_model
from cellwall.formats.model import Model, Ragged, Table
from cellwall.formats.workbook import Column, Workbook

from .strategies import INT64, frames

SIX = "fx fy fz mx my mz".split()


def triangle(**kw) -> Model:
    return Model.from_arrays(
        [1, 2, 3], [(0, 0, 0), (1, 0, 0), (0, 1, 0)], lines=[(1, 2), (2, 3), (3, 1)], **kw
    )


def loads_table(cases: list[str], value=1.0) -> Table:
    n = len(cases)
    return Table(
        {"case": np.array(cases), "node": np.resize([1, 2, 3], n)}
        | {k: np.full(n, value) for k in SIX}
    )


def round_trip(m: Model, tmp_path) -> Model:
    p = str(tmp_path / "m.xlsx")
    write_model(m, p)
    return read_model(p)


def all_cell_values(path) -> list:
    wb = openpyxl.load_workbook(path, read_only=True)
    return [v for ws in wb for row in ws.iter_rows(values_only=True) for v in row]


@pytest.mark.parametrize(
    "cases",
    [
        ["=SUM(A1)"] * 3,
        ["+1"] * 3,
        ["-W"] * 232,
        ["-", "-"],
        ["@ref"] * 4,
        [" lead", " lead", "trail ", "trail "],
        ["a\rb", "a\r\nb", "a\nb"],
        ["_x0041_", "_x000D_ tail"],
        ["007", "1e5", "TRUE", "nan"],
    ],
    ids=[
        "formula",
        "plus",
        "minus-W",
        "two-dashes",
        "at",
        "edge-spaces",
        "cr",
        "escape",
        "numlike",
    ],
)
def test_text_in_a_repeated_column_comes_back_equal(tmp_path, cases):
    m = triangle()
    m.tables["loads"] = loads_table(cases)  # case is the first column, not the last
    back = round_trip(m, tmp_path)
    assert back.tables["loads"]["case"].tolist() == cases
    assert model_differences(m, back) == []


def test_non_finite_results_and_missing_values(tmp_path):
    m = triangle()
    t = loads_table(["ULS"] * 6)
    t["fx"] = np.array([-np.inf, -np.inf, -np.inf, np.inf, np.nan, np.nan])
    m.tables["loads"] = t
    p = tmp_path / "m.xlsx"
    write_model(m, str(p))
    back = read_model(str(p)).tables["loads"]["fx"]
    assert back[:4].tolist() == [-np.inf, -np.inf, -np.inf, np.inf]
    assert np.isnan(back[4:]).all()
    texts = [v for v in all_cell_values(p) if isinstance(v, str)]
    assert "nan" not in texts and "NaN" not in texts
    ws = openpyxl.load_workbook(p, read_only=True)["loads"]
    rows = list(ws.iter_rows(values_only=True))
    assert rows[5][2] is None and rows[6][2] is None  # missing: an empty cell


def test_ids_beyond_2_53_are_exact(tmp_path):
    big = [2**53 + 1, 2**62 + 7, -(2**63)]
    m = Model.from_arrays(big, [(0, 0, 0), (1, 0, 0), (0, 1, 0)], lines=[big[:2]])
    m.tables["extra"] = Table({"id": np.array(big), "x": np.array([0.5, 1.0, 2.0])})
    back = round_trip(m, tmp_path)
    assert back.nodes["id"].tolist() == big
    assert back.lines["i"].tolist() == big[:1]
    assert back.tables["extra"]["id"].tolist() == big
    assert back.tables["extra"]["id"].dtype.kind == "i"


def test_floats_keep_every_digit(tmp_path):
    x = np.array([0.1 + 0.2, 1 / 3, 2.0**-1074, 1.7976931348623157e308, -0.0, 5e-324 * 3])
    m = triangle()
    m.tables["extra"] = Table({"x": x})
    back = round_trip(m, tmp_path).tables["extra"]["x"]
    assert back.tobytes() == x.tobytes()


@pytest.mark.parametrize(
    "change, words",
    [
        (lambda m: m.tables.__setitem__("a" * 32, Table({"x": np.ones(1)})), "1 to 31"),
        (lambda m: m.tables.__setitem__("a/b", Table({"x": np.ones(1)})), "sheet name"),
        (lambda m: m.lines.__setitem__("section", np.array(["ok", "x\ufffey", "z"])), "U+FFFE"),
        (lambda m: m.lines.__setitem__("section", np.array(["\x01", "", ""])), "U+0001"),
        (lambda m: m.meta.__setitem__("k", "a\x0bb"), "U+000B"),
        (lambda m: m.meta.__setitem__("k", "x" * 40_000), "32,767"),
        (lambda m: m.meta.__setitem__("k", "a_x005F_b"), "x005F_"),
    ],
    ids=["long-name", "slash", "fffe", "control", "meta-control", "too-long", "escape"],
)
def test_what_xlsx_cannot_hold_is_refused(tmp_path, change, words):
    m = triangle()
    change(m)
    p = tmp_path / "m.xlsx"
    with pytest.raises(InputError) as e:
        write_model(m, str(p))
    assert words in str(e.value)
    assert not p.exists() and list(tmp_path.iterdir()) == []  # nothing left behind


def test_a_table_longer_than_a_sheet_goes_on_to_further_sheets(tmp_path, monkeypatch):
    # sheets of 10 rows below the header: the nodes, lines and (ragged) cells of a 6 x 5
    # grid go over several sheets each, said in a warning, and read back as one table
    from cellwall.formats import workbook
    from cellwall.formats._samples import grid_model

    monkeypatch.setattr(workbook, "MAX_ROWS", 11)
    m = grid_model(6, 5)
    p = tmp_path / "g.xlsx"
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        write_model(m, str(p))
    said = [str(x.message) for x in w]
    assert any(
        "table [nodes] has 30 rows, more than an xlsx sheet holds (10 below the header): "
        "written over 3 sheets (nodes, nodes (2), nodes (3))" in x
        for x in said
    ), said
    names = openpyxl.load_workbook(p, read_only=True).sheetnames
    assert names[:3] == ["nodes", "nodes (2)", "nodes (3)"]
    k = -(-len(m.lines) // 10)
    assert f"lines ({k})" in names and f"lines ({k + 1})" not in names
    back = read_model(str(p))
    assert model_differences(m, back) == []
    assert list(back.tables) == list(m.tables)


def test_a_bad_cell_in_a_further_sheet_is_named_by_that_sheet(tmp_path, monkeypatch):
    from cellwall.formats import workbook
    from cellwall.formats._samples import grid_model

    monkeypatch.setattr(workbook, "MAX_ROWS", 11)
    p = tmp_path / "g.xlsx"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        write_model(grid_model(6, 5), str(p))
    wb = openpyxl.load_workbook(p)
    wb["nodes (2)"]["B4"] = "east"
    assert "sheet 'nodes (2)' cell B4" in saved_and_refused(wb, p)
    # a part whose columns are not its table's is refused, naming it
    wb["nodes (2)"]["B4"] = 1.0
    wb["nodes (2)"]["F1"] = "colour"  # a column its table has not
    assert "sheet 'nodes (2)' row 1: the columns differ" in saved_and_refused(wb, p)


def saved_and_refused(wb, p) -> str:
    """Save the openpyxl workbook ``wb`` at ``p``; the error reading it back."""
    wb.save(p)
    with pytest.raises(InputError) as e:
        read_model(str(p))
    return str(e.value)


def test_a_sheet_at_the_row_limit_is_written(tmp_path):
    wb = Workbook()
    wb.add("x", [Column("k", np.arange(1_048_575, dtype=np.int64))])
    wb.check()  # exactly full: accepted
    wb.add("y", [Column("k", np.arange(1_048_576, dtype=np.int64))])
    with pytest.raises(InputError, match="table \\[y\\]"):
        wb.check()


def test_support_dofs_typed_as_numbers(tmp_path):
    """Calc turns a typed 010000 into the number 10000: the zeros come back, said."""
    wb = openpyxl.Workbook()
    ws = wb.active
    ws.title = "nodes"
    ws.append(["id", "x", "y", "z", "tags"])
    for k, x in enumerate((0.0, 1.0, 2.0), start=1):
        ws.append([k, x, 0, 0, ""])
    sup = wb.create_sheet("supports")
    sup.append(["node", "dofs"])
    sup.append([1, 10000])
    sup.append([2, 111111])
    sup.append([3, "000111"])
    p = tmp_path / "s.xlsx"
    wb.save(p)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        m = read_model(str(p))
    assert m.tables["supports"]["dofs"].tolist() == ["010000", "111111", "000111"]
    assert len(w) == 1 and "sheet 'supports' cell B2" in str(w[0].message)
    for bad in (12, 1.5, 1111111):
        sup["B2"] = bad
        said = saved_and_refused(wb, p)
        assert "sheet 'supports' cell B2" in said and "0/1" in said


def test_layout_widths_formats_and_empty_cells(tmp_path):
    m = results_model()
    m.tables["displacements"]["ux"][0] = np.nan
    p = tmp_path / "r.xlsx"
    write_model(m, str(p))
    wb = openpyxl.load_workbook(p)
    ws = wb["nodes"]
    assert ws["A2"].number_format == "0" and ws["B2"].number_format == "0.000"
    for col in "ABCDE":
        header = ws[f"{col}1"].value
        assert ws.column_dimensions[col].width >= len(header) + 1, header
    tags = max(len(t) for t in m.nodes["tags"].tolist())
    assert ws.column_dimensions["E"].width >= tags
    d = wb["displacements"]
    assert d["C2"].value is None  # NaN: an empty cell
    assert d["C3"].data_type == "n" and d["C3"].number_format == "0.000000"
    assert wb["stresses"]["C2"].number_format == "0.0"  # MPa
    r = wb["reactions"]
    assert r["C1"].value == "fx [kN]" and r["C2"].number_format == "0.00"


def test_summary_sheet_has_units(tmp_path):
    m = triangle()
    m.tables["summary"] = Table(
        {
            "case": np.array(["ULS"]),
            "applied_fx": np.array([1.5]),
            "max_u": np.array([0.01]),
            "max_von_mises": np.array([123.4]),
            "buckling_factor": np.array([np.nan]),
            "steel_t": np.array([12.5]),
        }
    )
    p = tmp_path / "s.xlsx"
    write_model(m, str(p))
    head = [c.value for c in openpyxl.load_workbook(p)["summary"][1]]
    assert head == [
        "case",
        "applied_fx [kN]",
        "max_u [m]",
        "max_von_mises [MPa]",
        "buckling_factor",
        "steel_t [t]",
    ]
    assert model_differences(m, read_model(str(p))) == []


# -- property: random valid models come back equal ---------------------------------------
_BAD = [chr(c) for c in range(32) if chr(c) not in "\t\n\r"] + ["\ufffe", "\uffff"]
TEXT = st.text(
    st.characters(blacklist_categories=("Cs",), blacklist_characters=_BAD), max_size=10
).filter(lambda s: "x005F_" not in s)
ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True)
FINITE = st.floats(-1e12, 1e12, allow_nan=False, allow_infinity=False)


@st.composite
def models(draw) -> Model:
    m = draw(frames(TEXT, TEXT, FINITE))
    node_ids, n = m.nodes["id"], len(m.nodes)
    pool = draw(st.lists(TEXT, min_size=1, max_size=3))
    k = draw(st.integers(0, 6))
    if k:
        cases = [draw(st.sampled_from(pool)) for _ in range(k)]
        m.tables["loads"] = Table(
            {"case": np.array(cases, dtype=str), "node": node_ids[np.resize(np.arange(n), k)]}
            | {c: np.array(draw(st.lists(ANY_FLOAT, min_size=k, max_size=k))) for c in SIX}
        )
        extra = {
            "count": np.array(draw(st.lists(INT64, min_size=k, max_size=k)), dtype=np.int64),
            "value": np.array([draw(FINITE)] + draw(st.lists(ANY_FLOAT, min_size=k - 1))),
            "label": np.array(draw(st.lists(TEXT, min_size=k, max_size=k)), dtype=str),
        }
        extra["value"] = extra["value"][:k]
        m.tables["notes"] = Table(extra)
    m.meta = draw(st.dictionaries(TEXT.filter(bool), TEXT, max_size=3))
    m.provenance = draw(st.lists(TEXT.filter(bool), max_size=3))
    return m


def read_with_openpyxl(p: str) -> Model:
    """The carrier's reader through openpyxl, as for a workbook another program saved."""
    from unittest import mock

    with mock.patch("cellwall.formats.workbook.open_own", return_value=None):
        return read_model(p)


def sheet_rows(wb) -> dict[str, list[tuple]]:
    out = {}
    for name in wb.sheetnames:
        rows = []
        for r in wb[name].iter_rows(values_only=True):
            r = list(r)
            while r and r[-1] is None:
                r.pop()
            rows.append(tuple(r))
        out[name] = rows
    return out


@pytest.mark.parametrize("make", [results_model, tagged_model])
def test_own_reader_gives_openpyxls_rows(tmp_path, make):
    """Workbooks cellwall wrote are parsed directly; openpyxl must see the same cells."""
    from cellwall.formats.workbook import open_own

    m = make()
    m.tables["odd"] = Table(
        {
            "s": np.array(["=1", "a&b<c>", "_x0041_", "é\r\n", ""]),
            "big": np.array([2**60, 1, -2, 3, 4]),
            "f": np.array([np.nan, np.inf, -0.0, 1e-300, 2.5]),
        }
    )
    p = str(tmp_path / "m.xlsx")
    write_model(m, p)
    own = open_own(p)
    assert own is not None
    ours = sheet_rows(own)
    own.close()
    theirs = sheet_rows(openpyxl.load_workbook(p, read_only=True))
    assert ours == theirs
    assert model_differences(m, read_with_openpyxl(p)) == []


def test_a_resaved_workbook_is_read_by_openpyxl(tmp_path):
    from cellwall.formats.workbook import open_own

    p = tmp_path / "m.xlsx"
    write_model(tagged_model(), str(p))
    wb = openpyxl.load_workbook(p)
    wb.save(p)  # another program's save: no longer cellwall's own layout
    assert open_own(str(p)) is None
    assert model_differences(tagged_model(), read_model(str(p))) == []


@given(models())
def test_property_random_models_come_back_equal(tmp_path_factory, m):
    p = str(tmp_path_factory.mktemp("prop") / "m.xlsx")
    write_model(m, p)
    back = read_model(p)
    assert model_differences(m, read_with_openpyxl(p)) == []  # the other reader agrees
    assert list(back.tables) == list(m.tables)
    assert model_differences(m, back) == []
    for name, t in m.tables.items():  # kinds too (model_differences takes int == float)
        for c in t.names:
            a, b = t[c], back.tables[name][c]
            if not isinstance(a, Ragged):
                assert np.asarray(a).dtype.kind == np.asarray(b).dtype.kind, (name, c)
    assert back.meta == m.meta
    assert back.provenance == m.provenance


@pytest.mark.slow
def test_cli_refuses_a_2m_row_table_whose_name_leaves_no_room_for_its_sheets(tmp_path):
    # 2M rows take two sheets, and 'x (2)' of a 28-character table name is over Excel's
    # 31 characters: refused at once, one line, nothing written
    import subprocess
    import sys
    from pathlib import Path

    from cellwall.formats.native import dumps

    n = 2_000_000
    m = triangle()
    name = "results_of_the_long_study_x1"
    m.tables[name] = Table({"k": np.arange(n, dtype=np.int64)})
    (tmp_path / "big.txt").write_text(dumps(m))
    exe = str(Path(sys.executable).with_name("cw-convert"))
    r = subprocess.run([exe, "big.txt", "-o", "big.xlsx"], cwd=tmp_path, capture_output=True)
    err = r.stderr.decode()
    assert r.returncode == 2, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert f"table [{name}]: 2,000,000 rows" in err and "1,048,575" in err
    assert f"'{name} (2)'" in err and "31 characters" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["big.txt"]


@pytest.mark.parametrize("damage", ["string-id", "lost-sheet"])
def test_a_damaged_own_workbook_is_one_error(tmp_path, damage):
    import zipfile

    p = tmp_path / "m.xlsx"
    write_model(tagged_model(), str(p))
    bad = tmp_path / "bad.xlsx"
    with zipfile.ZipFile(p) as src, zipfile.ZipFile(bad, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if damage == "string-id" and item.filename == "xl/worksheets/sheet1.xml":
                data = data.replace(b'r="E2"><v>', b'r="E2"><v>9', 1)  # no such string
            if damage == "lost-sheet" and item.filename == "xl/worksheets/sheet2.xml":
                continue
            dst.writestr(item, data)
    with pytest.raises(InputError) as e:
        read_model(str(bad))
    assert str(e.value).startswith(f"{bad}: not an xlsx workbook")


def test_empty_meta_key_and_provenance_line(tmp_path):
    m = triangle()
    m.meta = {"": "value of an empty key", "k": ""}
    back = round_trip(m, tmp_path)
    assert back.meta == m.meta
    m.provenance = ["cw-a", "", "cw-b"]
    with pytest.warns(UserWarning, match="empty row"):
        write_model(m, str(tmp_path / "p.xlsx"))
    assert read_model(str(tmp_path / "p.xlsx")).provenance == ["cw-a", "cw-b"]
