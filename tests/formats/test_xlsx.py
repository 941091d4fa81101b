"""xlsx: one sheet per table, units in the header, frozen header, Excel tables; read back."""

from __future__ import annotations

import csv
import shutil
import subprocess

import numpy as np
import openpyxl
import pytest

from cellwall.formats._samples import grid_model, model_differences, results_model, tagged_model
from cellwall.formats.errors import InputError
from cellwall.formats.io import read_model, write_model
from cellwall.formats.model import Model

from . import cli_round_trip


@pytest.mark.parametrize(
    "make", [Model, tagged_model, results_model], ids=["empty", "tagged", "results"]
)
def test_round_trip_everything(tmp_path, make):
    m = make()
    p = str(tmp_path / "m.xlsx")
    write_model(m, p)
    back = read_model(p)
    assert list(back.tables) == list(m.tables)
    assert model_differences(m, back) == []
    assert back.meta == m.meta
    assert back.provenance == m.provenance


@pytest.mark.slow
def test_round_trip_100k_nodes(tmp_path):
    m = grid_model(250, 400)
    # openpyxl parses ~50k cells/s: keep the workbook to 0.6M cells (the full model is timed
    # in tests/bench/bench_carriers.py)
    m.tables["lines"] = m.lines.take(np.arange(10_000))
    m.tables["cells"] = m.cells.take(np.arange(10_000))
    p = str(tmp_path / "big.xlsx")
    write_model(m, p)
    back = read_model(p)
    assert model_differences(m, back) == []


def test_rows_woven_over_several_blocks_read_back_in_openpyxl(tmp_path, monkeypatch):
    # a full sheet's rows are woven a block at a time: rows on both sides of a block's
    # end, in openpyxl, are the values written (integers, floats, shared strings)
    from cellwall.formats import workbook as wb

    monkeypatch.setattr(wb, "BLOCK", 7)
    n = 50
    rng = np.random.default_rng(3)
    ids = np.arange(1, n + 1)
    x = rng.standard_normal(n) * 10.0 ** rng.integers(-8, 8, n)
    tag = np.array(["ab", "c", "d e"])[rng.integers(0, 3, n)]
    book = wb.Workbook()
    book.add("t", [wb.Column("id", ids), wb.Column("x", x), wb.Column("tag", tag)])
    p = tmp_path / "w.xlsx"
    book.save(str(p))
    rows = list(openpyxl.load_workbook(p, read_only=True)["t"].iter_rows(values_only=True))
    assert rows[0] == ("id", "x", "tag")
    want = [(int(i), float(v), str(t)) for i, v, t in zip(ids, x, tag, strict=True)]
    assert [tuple(r) for r in rows[1:]] == want


def test_sheets_deflated_by_isal_unzip_as_zlib_ones(tmp_path, monkeypatch):
    # ISA-L writes the same raw deflate format: every member of the workbook inflates
    # (zipfile, so zlib, checking each CRC) to the bytes of a workbook written with zlib
    import zipfile

    from cellwall.formats import workbook

    assert workbook._isal is not None  # a dependency
    m = results_model()
    write_model(m, str(tmp_path / "isal.xlsx"))
    monkeypatch.setattr(workbook, "_isal", None)
    write_model(m, str(tmp_path / "zlib.xlsx"))
    with zipfile.ZipFile(tmp_path / "isal.xlsx") as a, zipfile.ZipFile(tmp_path / "zlib.xlsx") as b:
        assert a.testzip() is None and a.namelist() == b.namelist()
        sheets = [n for n in a.namelist() if n.startswith("xl/worksheets/")]
        assert sheets and all(a.getinfo(n).compress_type == zipfile.ZIP_DEFLATED for n in sheets)
        for name in a.namelist():
            assert a.read(name) == b.read(name), name
        # and another compressor made them: the deflate streams differ
        assert any(a.getinfo(n).compress_size != b.getinfo(n).compress_size for n in sheets)


def test_workbook_layout(tmp_path):
    m = results_model()
    p = tmp_path / "m.xlsx"
    write_model(m, str(p))
    wb = openpyxl.load_workbook(p)  # full mode: tables and panes are visible
    assert wb.sheetnames == [*m.tables, "meta", "provenance"]
    ws = wb["nodes"]
    header = [c.value for c in ws[1]]
    assert header == ["id", "x [m]", "y [m]", "z [m]", "tags"]
    assert ws.freeze_panes == "A2"
    assert [c.value for c in ws[2]] == [10, 0.0, 0.0, 0.0, "bottom,left"]
    ((name, ref),) = ws.tables.items()
    assert ref == "A1:E10"
    cells = wb["cells"]
    assert [c.value for c in cells[1]] == ["id", "n", *[f"v{k}" for k in range(1, 8)]]
    assert [c.value for c in cells[5]][:6] == [50, 3, 21, 22, 31, None]
    assert [c.value for c in wb["displacements"][1]][2:5] == ["ux [m]", "uy [m]", "uz [m]"]
    assert wb["stresses"]["C1"].value == "von_mises [MPa]"
    for sheet in wb.sheetnames:
        assert wb[sheet].freeze_panes == "A2"
        assert len(wb[sheet].tables) == 1


def test_odd_strings_stay_text(tmp_path):
    m = Model.from_arrays(
        [1, 2, 3],
        [(0, 0, 0), (1, 0, 0), (0, 1, 0)],
        lines=[(1, 2), (2, 3), (3, 1)],
        tags=["=SUM(A1:A3)", " lead,trail ", "ü,ß,日本"],
        section=["+1", "-", "@ref"],
    )
    p = str(tmp_path / "odd.xlsx")
    write_model(m, p)
    back = read_model(p)
    assert back.nodes["tags"].tolist() == ["=SUM(A1:A3)", " lead,trail ", "ü,ß,日本"]
    assert back.lines["section"].tolist() == ["+1", "-", "@ref"]


def test_workbook_laid_out_by_hand(tmp_path):
    wb = openpyxl.Workbook()
    ws = wb.active
    ws.title = "nodes"
    ws.append(["id", "x", "y", "z", "tags"])  # no units
    ws.append([1, 0, 0, 0, "bottom"])
    ws.append([])  # an empty row is ignored
    ws.append([2, 1.5, 0, 0, None])
    ws.append([3, "2.5", 0, 0, None])  # a number typed as text
    ws2 = wb.create_sheet("lines")
    ws2.append(["id", "i", "j", "section"])
    ws2.append([1, 1, 2, 200])  # a numeric section name
    ws2.append([2, 2.0, 3, "RHS"])
    wb.create_sheet("Sheet2")  # an empty scratch sheet is skipped
    notes = wb.create_sheet("notes")  # any other sheet is carried as a table
    notes.append(["who", "weight [kg]"])
    notes.append(["Li", 72.5])
    p = tmp_path / "hand.xlsx"
    wb.save(p)
    m = read_model(str(p))
    assert m.nodes["id"].tolist() == [1, 2, 3]
    assert m.nodes["x"].tolist() == [0.0, 1.5, 2.5]
    assert m.nodes["tags"].tolist() == ["bottom", "", ""]
    assert m.lines["section"].tolist() == ["200", "RHS"]
    assert m.lines["i"].tolist() == [1, 2]
    assert list(m.tables) == ["nodes", "lines", "cells", "notes"]
    assert m.tables["notes"]["who"].tolist() == ["Li"]
    assert m.tables["notes"]["weight"].tolist() == [72.5]


@pytest.mark.parametrize(
    "rows,where",
    [
        ([["id", "x", "y", "z", "tags"], [1, 0, 0, None, ""]], "sheet 'nodes' cell D2"),
        ([["id", "x", "y", "z", "tags"], [1.5, 0, 0, 0, ""]], "sheet 'nodes' cell A2"),
        ([["id", "x", "y", "z", "tags"], [1, 0, float("nan"), 0, ""]], "sheet 'nodes' cell C2"),
        ([["id", "x", "y", "z", "tags"], [1, 0, 0, 0, ""], [1, 1, 0, 0, ""]], "cell A3"),
        ([["id", "x", "y", "z"]], "sheet 'nodes' cell E1"),
        ([[None, None]], "sheet 'nodes' cell A1"),
    ],
)
def test_broken_sheets_name_the_cell(tmp_path, rows, where):
    wb = openpyxl.Workbook()
    ws = wb.active
    ws.title = "nodes"
    for r in rows:
        ws.append(r)
    p = tmp_path / "bad.xlsx"
    wb.save(p)
    with pytest.raises(InputError) as e:
        read_model(str(p))
    assert str(e.value).startswith(f"{p}: {where}" if "sheet" in where else str(p))
    assert where in str(e.value)


def _soffice() -> str | None:
    return shutil.which("soffice") or shutil.which("libreoffice")


@pytest.mark.skipif(_soffice() is None, reason="LibreOffice is not installed")
def test_libreoffice_opens_the_workbook(tmp_path):
    m = tagged_model()
    p = tmp_path / "m.xlsx"
    write_model(m, str(p))
    out = tmp_path / "csv"
    # every sheet to its own csv (filter option 12 = -1), UTF-8 (76), comma separated (44)
    r = subprocess.run(
        [
            _soffice(),
            f"-env:UserInstallation=file://{tmp_path}/lo-profile",
            "--headless",
            "--convert-to",
            "csv:Text - txt - csv (StarCalc):44,34,76,1,,0,false,true,false,false,false,-1",
            "--outdir",
            str(out),
            str(p),
        ],
        capture_output=True,
        text=True,
        timeout=180,
    )
    assert r.returncode == 0, r.stderr
    with open(out / "m-nodes.csv", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["id", "x [m]", "y [m]", "z [m]", "tags"]
    assert [int(r[0]) for r in rows[1:]] == m.nodes["id"].tolist()
    xyz = np.array([[float(v) for v in r[1:4]] for r in rows[1:]])
    np.testing.assert_allclose(xyz, m.xyz, rtol=1e-12, atol=1e-15)
    assert [r[4] for r in rows[1:]] == m.nodes["tags"].tolist()
    with open(out / "m-cells.csv", encoding="utf-8") as f:
        cells = list(csv.reader(f))
    assert [int(v) for v in cells[1][:6]] == [3, 4, 10, 11, 21, 20]


def test_cli_round_trip(tmp_path):
    m = tagged_model()
    back = cli_round_trip(tmp_path, m, "m.xlsx")
    assert model_differences(m, back) == []
    assert back.provenance[: len(m.provenance)] == m.provenance
    assert back.provenance[-2].startswith("cw-convert m.txt -o m.xlsx")


#: LibreOffice's csv filter: every sheet to its own file, UTF-8, comma separated
CSV_ALL_SHEETS = "csv:Text - txt - csv (StarCalc):44,34,76,1,,0,false,true,false,false,false,-1"


@pytest.mark.skipif(_soffice() is None, reason="LibreOffice is not installed")
def test_sheets_without_empty_cells_leave_out_the_cell_references(tmp_path):
    # a sheet with every cell filled writes its cells without r="B7" (optional in
    # SpreadsheetML); one with an empty cell keeps them. openpyxl, LibreOffice and the
    # own reader see the same values in both.
    import zipfile

    from cellwall.formats.workbook import Column, Workbook, open_own

    ids = np.arange(1, 6)
    x = np.array([0.1, -2.5, 1e-300, 3.0, 7.25])
    name = np.array(["a", "b", "a", "c", "b"])
    wb = Workbook()
    wb.add("full", [Column("id", ids), Column("x", x, "m"), Column("name", name)])
    gap = np.array(["a", "", "a", "c", ""])
    wb.add("gaps", [Column("id", ids), Column("x", x, "m"), Column("name", gap)])
    p = tmp_path / "w.xlsx"
    wb.save(str(p))
    with zipfile.ZipFile(p) as z:
        full = z.read("xl/worksheets/sheet1.xml").decode()
        gaps = z.read("xl/worksheets/sheet2.xml").decode()
    body = full[full.index('<row r="2">') :]
    assert ' r="A' not in body and ' r="B' not in body and "<c s=" in body
    assert ' r="C3"' not in gaps and ' r="B3"' in gaps
    want_full = [(int(i), float(v), s) for i, v, s in zip(ids, x, name, strict=True)]
    want_gaps = [(int(i), float(v), s or None) for i, v, s in zip(ids, x, gap, strict=True)]
    book = openpyxl.load_workbook(p, read_only=True)
    for sheet, want in (("full", want_full), ("gaps", want_gaps)):
        rows = list(book[sheet].iter_rows(min_row=2, values_only=True))
        assert [tuple(r) for r in rows] == want, sheet
        own = list(open_own(str(p))[sheet].iter_rows())[1:]
        assert [tuple(r) + (None,) * (3 - len(r)) for r in own] == want, sheet
    out = tmp_path / "csv"
    r = subprocess.run(
        [_soffice(), f"-env:UserInstallation=file://{tmp_path}/lo-profile", "--headless",
         "--convert-to", CSV_ALL_SHEETS, "--outdir", str(out), str(p)],
        capture_output=True, text=True, timeout=180,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    with open(out / "w-full.csv", encoding="utf-8") as f:
        rows = list(csv.reader(f))[1:]
    assert [(int(a), float(b), c) for a, b, c in rows] == want_full
