"""The releases and materials tables (and a section's Iw) round-trip through native and xlsx."""

from __future__ import annotations

import numpy as np
import pytest

from cellwall.formats.model import Model, Table
from cellwall.formats.native import dumps, loads
from cellwall.formats.xlsx import read_xlsx, write_xlsx


def model() -> Model:
    m = Model.from_arrays([1, 2, 3], [[0, 0, 0], [1, 0, 0], [2, 0, 0]], [[1, 2], [2, 3]])
    m.lines["section"] = np.array(["I300", "I300"])
    m.tables["sections"] = Table(
        {
            "name": ["I300"],
            "shape": ["generic"],
            "D": [np.nan],
            "B": [np.nan],
            "t": [np.nan],
            "material": ["S355"],
            "A": [53.8e-4],
            "Iy": [8356e-8],
            "Iz": [604e-8],
            "J": [20.1e-8],
            "Iw": [125.9e-9],
        }
    )
    m.tables["materials"] = Table(
        {"name": ["S355"], "E": [200e6], "G": [76.9e6], "density": [7850.0], "fy": [355.0]}
    )
    m.tables["releases"] = Table({"line": [1, 2], "end": ["j", "i"], "dofs": ["000011", "000110"]})
    return m


def check(back: Model):
    r = back.tables["releases"]
    assert r["line"].tolist() == [1, 2] and r["end"].tolist() == ["j", "i"]
    assert r["dofs"].tolist() == ["000011", "000110"]  # leading zeros kept: text, not numbers
    mt = back.tables["materials"]
    assert mt["name"].tolist() == ["S355"] and mt["E"][0] == 200e6 and mt["fy"][0] == 355.0
    assert back.tables["sections"]["Iw"][0] == pytest.approx(125.9e-9, rel=1e-15)
    assert back.tables["sections"]["material"].tolist() == ["S355"]


def test_native_round_trip():
    check(loads(dumps(model())))


def test_xlsx_round_trip(tmp_path):
    p = tmp_path / "m.xlsx"
    write_xlsx(model(), str(p))
    check(read_xlsx(str(p)))


def test_native_releases_missing_column_is_an_error():
    from cellwall.formats.errors import InputError

    text = dumps(model()).replace("line end dofs", "line end")
    with pytest.raises(InputError):
        loads(text)
