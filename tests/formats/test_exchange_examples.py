"""The example files of docs/examples are what the writers write today.

docs/examples/snhm_wall.txt is the SNHM wall with a 16 m grid (cw-loft, cw-grid tri -L 16
--rsc 0.2 --seed 1, cw-uvmap, cw-mesh hex, cw-loads); each example is regenerated from it
and compared: the GSA text byte for byte, the SAF workbook cell by cell, the IFC file
line by line except its header's time stamp and ifcopenshell's version. To refresh them
after a deliberate change: ``cw-convert docs/examples/snhm_wall.txt -o docs/examples/
snhm_wall.gwa`` (and ``.saf.xlsx``, ``.ifc``).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest

from cellwall.formats.io import read_model, write_model

EXAMPLES = Path(__file__).resolve().parents[2] / "docs" / "examples"
SOURCE = EXAMPLES / "snhm_wall.txt"


def regenerate(tmp_path: Path, ending: str) -> Path:
    model = read_model(str(SOURCE))
    model.provenance.append(f"cw-convert snhm_wall.txt -o snhm_wall{ending}")
    out = tmp_path / f"snhm_wall{ending}"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        write_model(model, str(out))
    return out


def test_gwa_example_is_current(tmp_path):
    new = regenerate(tmp_path, ".gwa")
    assert new.read_bytes() == (EXAMPLES / "snhm_wall.gwa").read_bytes()


def test_saf_example_is_current(tmp_path):
    import openpyxl

    new = regenerate(tmp_path, ".saf.xlsx")
    a = openpyxl.load_workbook(new, read_only=True)
    b = openpyxl.load_workbook(EXAMPLES / "snhm_wall.saf.xlsx", read_only=True)
    assert a.sheetnames == b.sheetnames
    for s in a.sheetnames:
        assert list(a[s].iter_rows(values_only=True)) == list(b[s].iter_rows(values_only=True)), s


def test_ifc_example_is_current(tmp_path):
    pytest.importorskip("ifcopenshell", reason="ifcopenshell is not installed")
    new = regenerate(tmp_path, ".ifc")

    def body(p: Path) -> list[str]:
        return [x for x in p.read_text().splitlines() if not x.startswith("FILE_NAME(")]

    assert body(new) == body(EXAMPLES / "snhm_wall.ifc")


def test_examples_are_small():
    for p in EXAMPLES.iterdir():
        assert p.stat().st_size < 400_000, p


def test_formats_page_lists_the_analysis_carriers():
    from cellwall.formats.registry import get

    doc = (EXAMPLES.parent / "formats.md").read_text()
    for name in ("gwa", "saf", "ifc"):
        c = get(name)
        assert c.can_read and c.can_write
        for e in c.extensions:
            assert f"`{e}`" in doc, e
