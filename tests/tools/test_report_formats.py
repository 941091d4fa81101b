"""Report outputs follow their extension: .xlsx, .csv/.tsv for one table, others refused
(before any work, nothing written, one line naming what can be written)."""

from __future__ import annotations

import csv
import subprocess

import pytest
from openpyxl import load_workbook

from cellwall.formats.native import dumps

from .walls import flat_wall, solved_flat_wall

LAW = "# length span\n0 20\n10 20\n"


def run(cmd, cwd, stdin=None):
    return subprocess.run(cmd, cwd=cwd, input=stdin, capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    return solved_flat_wall(tmp_path_factory.mktemp("solved"))


def loads_report(tmp_path, report: str):
    """cw-loads on the flat wall (stdin) with the span law, writing ``report``."""
    (tmp_path / "law.txt").write_text(LAW)
    cmd = ["cw-loads", "-", "--span-law", "law.txt", "--report", report, "-o", "o.txt"]
    r = run(cmd, tmp_path, dumps(flat_wall()))
    assert r.returncode == 0, r.stderr
    return r


def test_loads_report_as_csv(tmp_path):
    r = loads_report(tmp_path, "t.csv")
    rows = list(csv.reader((tmp_path / "t.csv").open()))
    assert rows[0] == ["case", "title", "Fx [kN]", "Fy [kN]", "Fz [kN]"]
    assert [r[0] for r in rows[1:6]] == ["L1", "L2", "L3", "L4", "L5"]
    assert float(rows[2][4]) == -2400.0 and "-2400.00" in r.stderr  # L2, as printed


def test_loads_report_as_xlsx_has_units_and_numbers(tmp_path):
    loads_report(tmp_path, "t.xlsx")
    ws = load_workbook(tmp_path / "t.xlsx")["load totals"]
    assert [c.value for c in ws[1]] == ["case", "title", "Fx [kN]", "Fy [kN]", "Fz [kN]"]
    assert ws["E3"].value == -2400.0 and ws["E3"].number_format == "0.00"
    assert ws.freeze_panes == "A2" and len(ws.tables) == 1


@pytest.mark.parametrize(
    "cmd, what",
    [
        (["cw-loads", "in.txt", "--report", "t.txt", "-o", "o.txt"], ".xlsx, .csv, .tsv"),
        (["cw-solve", "in.txt", "--xlsx", "r.csv", "-o", "o.txt"], ".xlsx"),
        (["cw-members", "in.txt", "--report", "r.ods", "-o", "o.txt"], ".xlsx"),
        (["cw-compare", "in.txt", "-o", "c.json"], ".xlsx, .csv, .tsv"),
        (["cw-loft", "-o", "o.txt", "--segments", "4", "2", "--segments-xlsx", "s.pdf"], ".csv"),
    ],
    ids=["loads", "solve", "members", "compare", "loft"],
)
def test_unknown_report_extensions_are_refused_up_front(tmp_path, cmd, what):
    (tmp_path / "in.txt").write_text(dumps(flat_wall()))
    r = run(cmd, tmp_path)
    assert r.returncode == 2, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr
    assert "can be written as" in r.stderr and what in r.stderr, r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.txt"]  # nothing written


def test_compare_writes_a_workbook_for_xlsx(tmp_path, solved):
    r = run(["cw-compare", str(solved), "-o", "c.xlsx"], tmp_path)
    assert r.returncode == 0, r.stderr
    ws = load_workbook(tmp_path / "c.xlsx")["comparison"]
    head = [c.value for c in ws[1]]
    assert head[:3] == ["model", "pattern", "parameters"]
    assert {"L2 [kN]", "mean_line [m]", "max_vm [MPa]", "steel [t]"} <= set(head)
    row = dict(zip(head, [c.value for c in ws[2]], strict=True))
    assert row["L2 [kN]"] == 2400.0  # a number, not text: 12 x 20 m x 10 m
    assert row["nodes"] == 18  # (5 + 1) x (2 + 1) nodes
    r = run(["cw-compare", str(solved), "-o", "c.tsv"], tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "c.tsv").read_text().split("\n")[0].split("\t")[:2] == ["model", "pattern"]
