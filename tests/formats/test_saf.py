"""SAF workbooks (.saf.xlsx): sheets and columns as the SAF 2.2.0 tables define them.

The column headers quoted below are those of the "Specification in excel" tables of
saf.guide (github.com/StructuralAnalysisFormat/StructuralAnalysisFormat-Doc, commit
359016b2, docs/structural-analysis-elements/*.md, docs/supports-and-hinges/*.md,
docs/loads/*.md), the metric units those of its annex "Units table"
(docs/annexes/units.md) and the parametric Box shape ``A; tha; B; thb1; thb2`` [mm] that
of docs/annexes/supported-shapes-of-parametric-cross-section.md.
"""

from __future__ import annotations

import pytest

from cellwall.formats import saf
from cellwall.formats.errors import InputError

from . import exchange_models as em

# the spec's column headers (a subset: the ones the writer fills), in the spec's order
SPEC = {
    "StructuralMaterial": "Name|Type|Subtype|Quality|Unit mass [kg/m3]|E modulus [MPa]|"
    "G modulus [MPa]|Poisson Coefficient|Thermal expansion [1/K]|Id",
    "StructuralCrossSection": "Name|Material|Cross-section type|Shape|Parameters [mm]|"
    "A [m2]|Iy [m4]|Iz [m4]|It [m4]|Id",
    "StructuralPointConnection": "Name|Coordinate X [m]|Coordinate Y [m]|Coordinate Z [m]|Id",
    "StructuralCurveMember": "Name|Type|Cross section|Nodes|Segments|Length [m]|LCS|"
    "LCS Rotation [deg]|Coordinate X [m]|Coordinate Y [m]|Coordinate Z [m]|System line|"
    "Analysis Y Eccentricity of Beg Node [mm]|Analysis Z Eccentricity of Beg Node [mm]|"
    "Analysis Y Eccentricity of End Node [mm]|Analysis Z Eccentricity of End Node [mm]|"
    "Behaviour in analysis|Id",
    "StructuralPointSupport": "Name|Type|Boundary condition|Node|ux|uy|uz|fix|fiy|fiz|"
    "Stiffness X [MN/m]|Stiffness Y [MN/m]|Stiffness Z [MN/m]|Stiffness Fix [MNm/rad]|"
    "Stiffness Fiy [MNm/rad]|Stiffness Fiz [MNm/rad]|Id",
    "StructuralLoadGroup": "Name|Load group type|Relation|Load type|Id",
    "StructuralLoadCase": "Name|Description|Action type|Load group|Load type|Duration|Id",
    "StructuralLoadCombination": "Name|Description|Category|Type|Id|Load case name 1|"
    "Load factor 1|Multiplier 1|Load case name 2|Load factor 2|Multiplier 2",
    "StructuralPointAction": "Name|Type|Direction|Force action|Reference node|Value [kN]|"
    "Load case|Coordinate system|Id",
    "StructuralCurveAction": "Name|Type|Force action|Distribution|Direction|Value 1 [kN/m]|"
    "Member|Load case|Coordinate system|Location|Coordinate definition|Origin|Extent|"
    "Start point [m]|End point [m]|Eccentricity ey [mm]|Eccentricity ez [mm]|Id",
}


@pytest.fixture(scope="module")
def sheets():
    return em.quietly(saf.saf_sheets, em.portal())[0]


def rows_by_header(sheets, name):
    header, rows = sheets[name]
    return [dict(zip(header, r, strict=True)) for r in rows]


def test_sheet_and_column_names_are_the_spec_s(sheets):
    assert list(sheets) == list(SPEC)
    for name, cols in SPEC.items():
        assert sheets[name][0] == cols.split("|"), name


def test_material_in_mpa(sheets):
    (m,) = rows_by_header(sheets, "StructuralMaterial")
    assert (m["Type"], m["Quality"]) == ("Steel", "S355")
    assert m["E modulus [MPa]"] == 210000 and m["G modulus [MPa]"] == 81000
    assert m["Unit mass [kg/m3]"] == 7850


def test_rhs_as_a_parametric_box_in_mm(sheets):
    (s,) = rows_by_header(sheets, "StructuralCrossSection")
    # Box: A (width, along y) ; tha (web) ; B (height, along z) ; thb1 ; thb2
    assert (s["Cross-section type"], s["Shape"]) == ("Parametric", "Box")
    assert s["Parameters [mm]"] == "400; 20; 600; 20; 20"
    # A = B D - (B - 2t)(D - 2t) = 0.4*0.6 - 0.36*0.56
    assert s["A [m2]"] == pytest.approx(0.4 * 0.6 - 0.36 * 0.56)


def test_members_carry_their_local_y(sheets):
    b1, b2 = rows_by_header(sheets, "StructuralCurveMember")
    assert b1["Nodes"] == "N1; N2" and b1["Segments"] == "Line" and b1["Length [m]"] == 4
    assert b1["LCS"] == "y by vector" and b1["LCS Rotation [deg]"] == 0
    xyz = "Coordinate X [m]", "Coordinate Y [m]", "Coordinate Z [m]"
    assert [b1[c] for c in xyz] == pytest.approx([0, 0, 1])
    assert [b2[c] for c in xyz] == pytest.approx([1, 0, 0])


def test_supports_rigid_free_flexible_in_mn_per_m(sheets):
    s1, s2 = rows_by_header(sheets, "StructuralPointSupport")
    assert s1["Type"] == "Fixed" and [s1[c] for c in saf.FIX] == ["Rigid"] * 6
    assert s1["Boundary condition"] == "In node" and s1["Node"] == "N1"
    assert [s2[c] for c in saf.FIX] == ["Rigid", "Rigid", "Flexible", "Free", "Free", "Free"]
    assert s2["Stiffness Z [MN/m]"] == 5.0  # 5000 kN/m


def test_cases_groups_combinations_and_actions(sheets):
    c1, c2 = rows_by_header(sheets, "StructuralLoadCase")
    assert (c1["Action type"], c1["Load type"]) == ("Permanent", "Self weight")
    assert (c2["Action type"], c2["Duration"]) == ("Variable", "Short")
    groups = {
        g["Name"]: g["Load group type"] for g in rows_by_header(sheets, "StructuralLoadGroup")
    }
    assert groups[c1["Load group"]] == "Permanent" and groups[c2["Load group"]] == "Variable"
    uls, sls = rows_by_header(sheets, "StructuralLoadCombination")
    assert (uls["Category"], uls["Load case name 2"], uls["Load factor 2"]) == ("ULS", "L2", 1.5)
    assert sls["Category"] == "SLS"
    f = rows_by_header(sheets, "StructuralPointAction")
    assert [(a["Direction"], a["Value [kN]"], a["Reference node"]) for a in f] == [
        ("X", 10.0, "N3"),
        ("Z", -20.0, "N3"),
    ]
    (w,) = rows_by_header(sheets, "StructuralCurveAction")
    assert (w["Member"], w["Direction"], w["Value 1 [kN/m]"], w["Coordinate system"]) == (
        "B1",
        "Z",
        -2.5,
        "Global",
    )


def test_what_saf_cannot_hold_is_said():
    _, said = em.quietly(saf.saf_sheets, em.portal())
    assert "saf: member end releases not written (RelConnectsStructuralMember is not)" in said
    assert any("column tags not written" in s for s in said)
    assert any("duration Short (assumed)" in s for s in said)


def test_portal_round_trip(tmp_path):
    p = tmp_path / "portal.saf.xlsx"
    m = em.portal()
    em.quietly(saf.write_saf, m, str(p))
    em.assert_same_analysis(m, saf.read_saf(str(p)))


def test_snhm_wall_round_trip(tmp_path):
    p = tmp_path / "snhm.saf.xlsx"
    m = em.snhm()
    em.quietly(saf.write_saf, m, str(p))
    back = saf.read_saf(str(p))
    em.assert_same_analysis(m, back)
    assert back.tables["materials"]["fy"].tolist() == [355.0]


def test_model_sheet_says_version_and_units(tmp_path):
    import openpyxl

    p = tmp_path / "p.saf.xlsx"
    em.quietly(saf.write_saf, em.portal(), str(p))
    wb = openpyxl.load_workbook(p)
    rows = {r[0]: r[1] for r in wb["Model"].iter_rows(values_only=True)}
    assert rows["SAF Version"] == "2.2.0" and rows["System of units"] == "Metric"
    assert rows["Global coordinate system"] == "Z vertical"
    assert rows["LCS of cross-section"] == "ZYX"


def _broken(tmp_path, edit) -> str:
    import openpyxl

    p = tmp_path / "good.saf.xlsx"
    em.quietly(saf.write_saf, em.portal(), str(p))
    wb = openpyxl.load_workbook(p)
    edit(wb)
    out = tmp_path / "bad.saf.xlsx"
    wb.save(out)
    return str(out)


def test_missing_sheet_named(tmp_path):
    path = _broken(tmp_path, lambda wb: wb.remove(wb["StructuralPointConnection"]))
    with pytest.raises(InputError) as e:
        saf.read_saf(path)
    assert "sheet 'StructuralPointConnection'" in str(e.value)
    assert "no sheet named 'StructuralPointConnection'" in str(e.value)


def test_wrong_unit_named_by_cell(tmp_path):
    def mm(wb):
        wb["StructuralPointConnection"]["B1"] = "Coordinate X [mm]"

    with pytest.raises(InputError) as e:
        saf.read_saf(_broken(tmp_path, mm))
    assert "sheet 'StructuralPointConnection' cell B1" in str(e.value)
    assert "is in [mm]; SAF's metric unit is [m]" in str(e.value)


def test_imperial_model_refused(tmp_path):
    def imperial(wb):
        ws = wb["Model"]
        for row in ws.iter_rows():
            if row[0].value == "System of units":
                row[1].value = "Imperial"

    with pytest.raises(InputError) as e:
        saf.read_saf(_broken(tmp_path, imperial))
    assert "sheet 'Model' cell B6" in str(e.value)


def test_text_in_a_number_cell_and_missing_column_through_cw_convert(tmp_path):
    def text(wb):
        wb["StructuralPointConnection"]["C3"] = "one"

    path = _broken(tmp_path, text)
    r = em.cw_convert(path, "-o", str(tmp_path / "x.txt"))
    em.assert_one_line_error(r, path, "sheet 'StructuralPointConnection' cell C3", "'one'")

    def no_nodes_column(wb):
        wb["StructuralCurveMember"]["D1"] = "Knots"

    path = _broken(tmp_path, no_nodes_column)
    r = em.cw_convert(path, "-o", str(tmp_path / "y.txt"))
    em.assert_one_line_error(r, "sheet 'StructuralCurveMember'", "missing column 'Nodes'")


def test_plain_xlsx_stays_native_and_to_saf_is_known(tmp_path):
    from cellwall.formats.registry import carrier_for, get

    assert carrier_for("wall.saf.xlsx").name == "saf"
    assert carrier_for("wall.xlsx").name == "xlsx"
    assert get("saf").name == "saf"
    from cellwall.formats.native import dumps

    src = tmp_path / "p.txt"
    src.write_text(dumps(em.portal()))
    r = em.cw_convert(str(src), "--to", "saf", "-o", str(tmp_path / "p.xlsx"))
    assert r.returncode == 0, r.stderr
    em.assert_same_analysis(em.portal(), saf.read_saf(str(tmp_path / "p.xlsx")))


@pytest.mark.slow
def test_the_wall_read_back_deflects_as_the_wall_written(tmp_path):
    em.assert_wall_round_trip(tmp_path, "snhm.saf.xlsx", saf.write_saf, saf.read_saf)
