"""GSA 10 text (.gwa): records against their field order, units, round trips, bad files.

The field orders quoted below are those of the Speckle GSA connector's GWA schema
(github.com/specklesystems/speckle-sharp, ConnectorGSA/GSAProxy/GwaParsers, removed from
the main branch in commit ddce516e), e.g. ``NODE.3 | num | name | colour | x | y | z |
restraint | axis | mesh_size | springProperty | massProperty``; the SECTION.7, MAT_STEEL.3,
PROP_SPR.4, LOAD_TITLE.2, ANAL.1 and COMBINATION.1 layouts follow the complete records in
its ConnectorGSATests (e.g. ``STD RHS 100 50 5 10`` for a hollow rectangle D B tw tf, mm;
the connector itself writes ``STD%RHS(m)%D%B%tw%tf``, GSA's ``%`` form with the unit named).
"""

from __future__ import annotations

import numpy as np
import pytest

from cellwall.formats import gwa
from cellwall.formats.errors import InputError

from . import exchange_models as em


def records(text: str, key: str) -> list[list[str]]:
    return [r.split("\t") for r in text.splitlines() if r.split("\t")[0] == key]


@pytest.fixture(scope="module")
def portal_text() -> str:
    return em.quietly(gwa.dumps_gwa, em.portal())[0]


def test_units_are_si_by_unit_data(portal_text):
    # UNIT_DATA.1 | option | name | factor
    units = {r[1]: (r[2], r[3]) for r in records(portal_text, "UNIT_DATA.1")}
    assert units == {
        "FORCE": ("N", "1"),
        "LENGTH": ("m", "1"),
        "DISP": ("m", "1"),
        "SECTION": ("m", "1"),
        "MASS": ("kg", "1"),
        "STRESS": ("Pa", "1"),
    }


def test_node_records_restraint_and_spring(portal_text):
    # NODE.3 | num | name | colour | x | y | z | restraint | axis | mesh_size | springProperty
    n = records(portal_text, "NODE.3")
    assert n[0] == ["NODE.3", "1", "bottom", "NO_RGB", "0", "0", "0", "fix"]
    assert n[1] == [
        "NODE.3",
        "2",
        "bottom,right",
        "NO_RGB",
        "4",
        "0",
        "0",
        "xy",
        "GLOBAL",
        "0",
        "1",
    ]
    assert n[2] == ["NODE.3", "3", "top", "NO_RGB", "4", "0", "3"]
    # PROP_SPR.4 | num | name | colour | GENERAL | curve_x | stiff_x | ... | curve_zz | stiff_zz
    # | damping: 5000 kN/m = 5e6 N/m in z
    (s,) = records(portal_text, "PROP_SPR.4")
    assert s[4] == "GENERAL" and len(s) == 18
    assert [float(s[6 + 2 * d]) for d in range(6)] == [0, 0, 5e6, 0, 0, 0]


@pytest.mark.parametrize(
    "fixed,code",
    [
        ("000000", "free"),
        ("111000", "pin"),
        ("111111", "fix"),
        ("110000", "xy"),
        ("001100", "zxx"),
        ("100100", "xxx"),
        ("110011", "xyyyzz"),
    ],
)
def test_restraint_codes_both_ways(fixed, code):
    f = [c == "1" for c in fixed]
    code_written = gwa.restraint_code(np.array(f))
    # x, xx, xxx: the translation, the rotation, both (per axis, in x y z order)
    assert gwa.parse_restraint(code_written) == f
    assert gwa.parse_restraint(code) == f


def test_element_orientation_angle_and_releases(portal_text):
    # EL.4 | num | name | colour | type | prop | group | topo() | orient_node | orient_angle |
    # is_rls { | rls { | k } } | off_x1 | off_x2 | off_y | off_z
    e = records(portal_text, "EL.4")
    # line 1 along +X: GSA's default y is +Y; y wanted along +Z is +90 deg about x
    assert e[0] == [
        "EL.4",
        "1",
        "",
        "NO_RGB",
        "BEAM",
        "1",
        "1",
        "1",
        "2",
        "0",
        "90",
        "NO_RLS",
        "0",
        "0",
        "0",
        "0",
    ]
    # line 2 vertical: default y = +Y; y along +X is -90 deg about +Z; j end frees ry, rz
    assert e[1][9:13] == ["0", "-90", "RLS", "FFFFFF"] and e[1][13] == "FFFFRR"


def test_section_is_an_rhs_catalogue_string_in_mm(portal_text):
    (s,) = records(portal_text, "SECTION.7")
    assert s[3] == "RHS600x400x20" and s[4] == "1D_GENERIC"
    comp = s[s.index("SECTION_COMP.4") :]
    # SECTION_COMP | ref | name | matAnal | matType | matRef | desc
    assert comp[3:6] == ["STEEL", "1", "STD%RHS(mm)%600%400%20%20"]
    assert gwa.parse_rhs_description("STD RHS 600 400 20 20") == (0.6, 0.4, 0.02)
    assert gwa.parse_rhs_description("STD%RHS(m)%0.6%0.4%0.02%0.02") == (0.6, 0.4, 0.02)


def test_steel_in_pascal_and_kg_per_m3(portal_text):
    # MAT_STEEL.3 | num | <MAT.10 | name | E | f | nu | G | rho | alpha ...> | fy | fu | eps_p | Eh
    (m,) = records(portal_text, "MAT_STEEL.3")
    assert m[2:4] == ["MAT.10", "S355"]
    assert float(m[4]) == 210e9 and float(m[5]) == 355e6 and float(m[7]) == 81e9
    assert float(m[8]) == 7850
    assert float(m[6]) == pytest.approx(210 / (2 * 81) - 1)  # nu = E / 2G - 1
    assert float(m[-4]) == 355e6


def test_load_records_in_newton(portal_text):
    # LOAD_TITLE.2 | case | title | type | source | category | dir | include | bridge
    t = records(portal_text, "LOAD_TITLE.2")
    assert [r[1:4] for r in t] == [
        ["1", "self-weight", "LC_PERM_SELF"],
        ["2", "roof live load", "LC_VAR_IMP"],
    ]
    # LOAD_NODE.2 | name | list | case | axis | dir | value: 10 kN = 10000 N
    assert records(portal_text, "LOAD_NODE.2") == [
        ["LOAD_NODE.2", "", "3", "2", "GLOBAL", "X", "10000"],
        ["LOAD_NODE.2", "", "3", "2", "GLOBAL", "Z", "-20000"],
    ]
    # LOAD_BEAM_UDL.2 | name | list | case | axis | proj | dir | value: -2.5 kN/m
    assert records(portal_text, "LOAD_BEAM_UDL.2") == [
        ["LOAD_BEAM_UDL.2", "", "1", "2", "GLOBAL", "NO", "Z", "-2500"]
    ]
    # LOAD_GRAVITY.3 | name | elemlist | nodelist | case | x | y | z (in g)
    assert records(portal_text, "LOAD_GRAVITY.3") == [
        ["LOAD_GRAVITY.3", "", "all", "all", "1", "0", "0", "-1"]
    ]


def test_tasks_analysis_cases_and_combinations(portal_text):
    # TASK.2 | task | name | stage | GSS | solution | mode_1 | ...
    tasks = records(portal_text, "TASK.2")
    assert [r[1:7] for r in tasks] == [
        ["1", "static", "0", "GSS", "STATIC", "1"],
        ["2", "buckling", "0", "GSS", "BUCKLING", "6"],
    ]
    assert all(len(r) == 1 + 22 for r in tasks)  # the 22 fields the schema lists
    # ANAL.1 | case | name | task | desc ; COMBINATION.1 | case | name | desc
    anal = records(portal_text, "ANAL.1")
    assert anal[:2] == [["ANAL.1", "1", "L1", "1", "L1"], ["ANAL.1", "2", "L2", "1", "L2"]]
    # buckling of what cw-solve buckles: ULS (the model has no buckling table)
    assert anal[2:] == [["ANAL.1", "3", "buckling ULS", "2", "1.35L1 + 1.5L2"]]
    assert records(portal_text, "COMBINATION.1") == [
        ["COMBINATION.1", "1", "ULS", "1.35A1 + 1.5A2"],
        ["COMBINATION.1", "2", "SLS", "1A1 + 1A2"],
    ]


def test_buckling_analyses_follow_a_solved_model_s_buckling_table():
    from cellwall.formats.model import Table

    m = em.portal()
    m.tables["buckling"] = Table(
        {
            "case": np.array(["SLS", "SLS", "L2"]),
            "mode": np.array([1, 2, 1]),
            "factor": [9.0, 12.0, 20.0],
        }
    )
    text = em.quietly(gwa.dumps_gwa, m)[0]
    assert [r[2:] for r in records(text, "ANAL.1")[2:]] == [
        ["buckling SLS", "2", "1L1 + 1L2"],
        ["buckling L2", "2", "1L2"],
    ]


def test_portal_round_trip(portal_text):
    m = em.portal()
    back = gwa.loads_gwa(portal_text, "portal.gwa")
    em.assert_same_analysis(m, back)
    assert back.tables["releases"]["dofs"].tolist() == ["000011"]
    assert back.tables["releases"]["end"].tolist() == ["j"]
    assert back.nodes["tags"].tolist() == ["bottom", "bottom,right", "top"]
    assert back.tables["materials"]["fy"].tolist() == [355.0]
    assert back.tables["cases"]["title"].tolist() == ["self-weight", "roof live load"]


def test_snhm_wall_round_trip_and_what_is_said():
    m = em.snhm()
    text, said = em.quietly(gwa.dumps_gwa, m)
    back = gwa.loads_gwa(text, "snhm.gwa")
    em.assert_same_analysis(m, back)
    # the wall has no supports or materials table: both assumptions are said, and every
    # table GSA cannot hold is named once with its row count
    assert any("no supports table: 111 supports from the tag rules" in s for s in said)
    assert any("no materials table" in s for s in said)
    assert any("table cells (162 rows) not written" in s for s in said)
    assert sum("not written" in s for s in said) == 6
    assert len(back.tables["supports"]) == 111


def test_case_names_that_gsa_numbers_are_kept_in_titles():
    m = em.portal()
    m.tables["cases"]["name"] = np.array(["G", "Q"])
    for t in ("loads", "line_loads", "gravity", "combinations"):
        tab = m.tables[t]
        tab["case"] = np.array([{"L1": "G", "L2": "Q"}[c] for c in tab["case"].tolist()])
    text, said = em.quietly(gwa.dumps_gwa, m)
    assert records(text, "LOAD_TITLE.2")[0][2] == "G: self-weight"
    assert any("case names are not GSA's L1" in s for s in said)
    back = gwa.loads_gwa(text, "x.gwa")
    em.assert_same_analysis(m, back)


def test_a_file_in_kn_mm_mpa_reads_in_model_units():
    # GSA's engineering units: kN, mm, N/mm2, t; the values by hand
    text = "\n".join(
        [
            "UNIT_DATA.1\tFORCE\tkN\t0.001",
            "UNIT_DATA.1\tLENGTH\tmm\t1000",
            "UNIT_DATA.1\tSTRESS\tN/mm²\t1e-06",
            "UNIT_DATA.1\tMASS\tt\t0.001",
            "MAT_STEEL.3\t1\tMAT.10\tS355\t210000\t355\t0.3\t81000\t7.85e-09\t1.2e-05"
            "\tMAT_ANAL.1\tS355\tNO_RGB\tMAT_ELAS_ISO\t6\t210000\t0.3\t7.85e-09\t1.2e-05"
            "\t81000\t0\t0\t0\t0\t0\t0\t0\t0.05\t0\tSteel\t355\t0\t0\t0",
            "PROP_SPR.4\t1\ts\tNO_RGB\tGENERAL\t0\t0\t0\t0\t0\t5\t0\t0\t0\t0\t0\t1e6\t0",
            "NODE.3\t1\t\tNO_RGB\t0\t0\t0\tfix",
            "NODE.3\t2\t\tNO_RGB\t4000\t0\t0\tfree\tGLOBAL\t0\t1",
            "EL.4\t1\t\tNO_RGB\tBEAM\t1\t1\t1\t2\t0\t0\tNO_RLS\t0\t0\t0\t0",
            "LOAD_TITLE.2\t1\tlive\tLC_VAR_IMP\t1\t~\tNONE\tINC_BOTH\t",
            "LOAD_NODE.2\t\t2\t1\tGLOBAL\tZ\t-10",
            "LOAD_NODE.2\t\t2\t1\tGLOBAL\tYY\t2000",
            "LOAD_BEAM_UDL.2\t\t1\t1\tGLOBAL\tNO\tZ\t-0.0025",
        ]
    )
    m = gwa.loads_gwa(text, "kn_mm.gwa")
    assert m.nodes["x"].tolist() == [0.0, 4.0]
    mat = m.tables["materials"]
    assert mat["E"][0] == pytest.approx(210e6) and mat["G"][0] == pytest.approx(81e6)
    assert mat["density"][0] == pytest.approx(7850) and mat["fy"][0] == pytest.approx(355)
    sup = m.tables["supports"]
    assert sup["kz"][1] == pytest.approx(5000)  # 5 kN/mm
    assert sup["krz"][1] == pytest.approx(1000)  # 1e6 kNmm/rad = 1000 kNm/rad
    loads = m.tables["loads"]
    assert loads["fz"][0] == pytest.approx(-10) and loads["my"][0] == pytest.approx(2.0)
    assert m.tables["line_loads"]["wz"][0] == pytest.approx(-2.5)


def test_orientation_node_read_as_gsa_defines_it():
    # an element along +X whose orientation node lies at +Z: local y is +Z
    text = (
        "NODE.3\t1\t\tNO_RGB\t0\t0\t0\tfix\nNODE.3\t2\t\tNO_RGB\t2\t0\t0\n"
        "NODE.3\t3\t\tNO_RGB\t0\t0\t5\n"
        "EL.4\t1\t\tNO_RGB\tBEAM\t1\t1\t1\t2\t3\t0\tNO_RLS\t0\t0\t0\t0\n"
    )
    m = gwa.loads_gwa(text, "o.gwa")
    assert [m.lines[c][0] for c in ("vx", "vy", "vz")] == pytest.approx([0, 0, 1])


@pytest.mark.parametrize(
    "body,line,what",
    [
        ("NODE.2\t1\t\tNO_RGB\t0\t0\t0\n", 2, "NODE.2 is not read (this reader knows NODE.3)"),
        ("UNIT_DATA.1\tLENGTH\tfurlong\t0.005\n", 2, "UNIT_DATA LENGTH is 'furlong'"),
        ("NODE.3\t1\t\tNO_RGB\t0\t0\n", 2, "has 5 fields after the keyword, needs 6"),
        ("EL.4\t1\t\tNO_RGB\tBEAM\t1\t1\t1\n", 2, "EL.4 record has 7 fields"),
        ("NODE.3\t1\t\tNO_RGB\t0\tzero\t0\n", 2, "y must be a number, got 'zero'"),
        ("NODE.3\t1\t\tNO_RGB\t0\t0\t0\tabc\n", 2, "restraint 'abc'"),
        ("hello world\n", 2, "not a GSA text record"),
    ],
)
def test_bad_records_name_file_and_line(body, line, what):
    text = "! a file\n" + body
    with pytest.raises(InputError) as e:
        gwa.loads_gwa(text, "bad.gwa")
    assert str(e.value).startswith(f"bad.gwa:{line}: ") and what in str(e.value), str(e.value)


def test_bad_file_through_cw_convert_is_one_line(tmp_path):
    good = em.quietly(gwa.dumps_gwa, em.portal())[0].splitlines()
    k = next(i for i, r in enumerate(good) if r.startswith("EL.4"))
    good[k] = "\t".join(good[k].split("\t")[:6])  # a record cut short
    src = tmp_path / "cut.gwa"
    src.write_text("\n".join(good[: k + 1]) + "\n")
    out = tmp_path / "out.txt"
    out.write_text("precious\n")
    r = em.cw_convert(str(src), "-o", str(out))
    em.assert_one_line_error(r, f"{src}:{k + 1}:", "EL.4 record has 5 fields")
    assert out.read_text() == "precious\n"


def test_cw_convert_writes_and_reads_gwa_with_one_line_warnings(tmp_path):
    from cellwall.formats.native import dumps

    src = tmp_path / "portal.txt"
    src.write_text(dumps(em.portal()))
    r = em.cw_convert(str(src), "-o", str(tmp_path / "p.gwa"))
    assert r.returncode == 0, r.stderr
    assert all(x.startswith("cw-convert: ") for x in r.stderr.strip().split("\n")), r.stderr
    r = em.cw_convert(str(tmp_path / "p.gwa"), "-o", str(tmp_path / "back.txt"))
    assert r.returncode == 0, r.stderr


@pytest.mark.slow
def test_the_wall_read_back_deflects_as_the_wall_written():
    # the analysis of the GSA file read back (explicit supports, steel, axes) gives the
    # displacements of the model written (supports by tags, default steel, node normals)
    m = em.snhm()
    back = gwa.loads_gwa(em.quietly(gwa.dumps_gwa, m)[0], "snhm.gwa")
    em.assert_deflects_alike(m, back, {"L1", "L2", "L3", "L4", "L5", "SLS", "ULS"})
