"""IFC4 structural analysis files (.ifc) through ifcopenshell, checked by its validator.

Entity attributes as the IFC4 schema (ISO 16739-1:2018) defines them and ifcopenshell's
schema exposes them: IfcStructuralCurveMember.Axis is "the direction which is used in the
definition of the local z axis"; IfcRectangleHollowProfileDef XDim / YDim are the extents
along the profile's x and y (the member's local y and z); IfcBoundaryNodeCondition holds
an IfcBoolean (TRUE fixed) or a stiffness measure per degree of freedom;
IfcStructuralLoadCase.SelfWeightCoefficients scales the self-weight in x, y, z.
"""

from __future__ import annotations

import pytest

ifcopenshell = pytest.importorskip(
    "ifcopenshell", reason="ifcopenshell is not installed (pip install 'cellwall[ifc]')"
)

from cellwall.formats import ifc  # noqa: E402
from cellwall.formats.errors import InputError  # noqa: E402

from . import exchange_models as em  # noqa: E402


@pytest.fixture(scope="module")
def portal_ifc():
    return em.quietly(ifc.ifc_file, em.portal())[0]


def validation_issues(f) -> list:
    import ifcopenshell.validate

    log = ifcopenshell.validate.json_logger()
    ifcopenshell.validate.validate(f, log, express_rules=True)
    return log.statements


@pytest.mark.slow
def test_schema_valid_by_ifcopenshell(portal_ifc):
    assert portal_ifc.schema == "IFC4"
    assert validation_issues(portal_ifc) == []


def test_analysis_model_groups_connections_and_members(portal_ifc):
    (sam,) = portal_ifc.by_type("IfcStructuralAnalysisModel")
    assert sam.PredefinedType == "LOADING_3D"
    (group,) = [r for r in sam.IsGroupedBy]
    names = sorted(o.Name for o in group.RelatedObjects)
    assert names == ["B1", "B2", "N1", "N2", "N3"]
    assert {g.Name for g in sam.LoadedBy} == {"L1", "L2", "ULS", "SLS"}


def test_supports_and_springs(portal_ifc):
    conns = {c.Name: c for c in portal_ifc.by_type("IfcStructuralPointConnection")}
    c1 = conns["N1"].AppliedCondition
    assert [c1[k].wrappedValue for k in range(1, 7)] == [True] * 6
    c2 = conns["N2"].AppliedCondition
    assert c2.TranslationalStiffnessX.wrappedValue is True
    assert c2.TranslationalStiffnessZ.is_a("IfcLinearStiffnessMeasure")
    assert c2.TranslationalStiffnessZ.wrappedValue == 5000.0  # kN/m
    assert conns["N3"].AppliedCondition is None
    v = conns["N3"].Representation.Representations[0].Items[0]
    assert v.is_a("IfcVertexPoint") and v.VertexGeometry.Coordinates == (4.0, 0.0, 3.0)


def test_members_profile_axis_and_releases(portal_ifc):
    mems = {m.Name: m for m in portal_ifc.by_type("IfcStructuralCurveMember")}
    # line 1 along +X with local y = +Z: local z = x cross y = -Y
    assert mems["B1"].Axis.DirectionRatios == pytest.approx((0.0, -1.0, 0.0))
    # line 2 along +Z with local y = +X: local z = Z cross X = +Y
    assert mems["B2"].Axis.DirectionRatios == pytest.approx((0.0, 1.0, 0.0))
    (p,) = portal_ifc.by_type("IfcRectangleHollowProfileDef")
    assert (p.XDim, p.YDim, p.WallThickness) == (0.4, 0.6, 0.02)
    (rel,) = [r for r in portal_ifc.by_type("IfcRelConnectsStructuralMember") if r.AppliedCondition]
    assert rel.RelatingStructuralMember.Name == "B2"
    assert rel.RelatedStructuralConnection.Name == "N3"
    c = rel.AppliedCondition
    assert [c[k].wrappedValue for k in range(1, 7)] == [True] * 4 + [False] * 2


def test_load_cases_actions_and_combinations(portal_ifc):
    cases = {c.Name: c for c in portal_ifc.by_type("IfcStructuralLoadCase")}
    assert cases["L1"].SelfWeightCoefficients == (0.0, 0.0, -1.0)
    assert (cases["L1"].ActionType, cases["L1"].ActionSource) == ("PERMANENT_G", "DEAD_LOAD_G")
    assert (cases["L2"].ActionType, cases["L2"].ActionSource) == ("VARIABLE_Q", "LIVE_LOAD_Q")
    (pa,) = portal_ifc.by_type("IfcStructuralPointAction")
    f = pa.AppliedLoad
    assert f.is_a("IfcStructuralLoadSingleForce") and (f.ForceX, f.ForceZ) == (10.0, -20.0)
    assert pa.AssignedToStructuralItem[0].RelatingElement.Name == "N3"
    (ca,) = portal_ifc.by_type("IfcStructuralCurveAction")
    assert ca.AppliedLoad.LinearForceZ == -2.5 and ca.GlobalOrLocal == "GLOBAL_COORDS"
    combos = [
        g
        for g in portal_ifc.by_type("IfcStructuralLoadGroup")
        if g.PredefinedType == "LOAD_COMBINATION"
    ]
    uls = next(g for g in combos if g.Name == "ULS")
    terms = {r.RelatedObjects[0].Name: r.Factor for r in uls.IsGroupedBy}
    assert terms == {"L1": 1.35, "L2": 1.5}


def test_portal_round_trip(tmp_path, portal_ifc):
    p = tmp_path / "p.ifc"
    portal_ifc.write(str(p))
    back = ifc.read_ifc(str(p))
    em.assert_same_analysis(em.portal(), back)
    assert back.tables["releases"]["dofs"].tolist() == ["000011"]
    assert back.tables["materials"]["fy"].tolist() == [355.0]


@pytest.mark.slow
def test_snhm_wall_valid_and_round_trip(tmp_path):
    m = em.snhm()
    f, said = em.quietly(ifc.ifc_file, m)
    assert validation_issues(f) == []
    assert any("no supports table: 111 supports" in s for s in said)
    p = tmp_path / "snhm.ifc"
    f.write(str(p))
    em.assert_same_analysis(m, ifc.read_ifc(str(p)))


def test_bad_files_one_line(tmp_path):
    p = tmp_path / "garbage.ifc"
    p.write_text("this is not STEP\n")
    r = em.cw_convert(str(p), "-o", str(tmp_path / "x.txt"))
    em.assert_one_line_error(r, str(p), "not an IFC file")
    good = tmp_path / "good.ifc"
    em.quietly(ifc.write_ifc, em.portal(), str(good))
    text = good.read_text()
    bad = tmp_path / "kilo.ifc"
    # forces in newtons where the reader expects kN: refused, naming the entity
    bad.write_text(
        text.replace(
            "IFCSIUNIT(*,.FORCEUNIT.,.KILO.,.NEWTON.)", "IFCSIUNIT(*,.FORCEUNIT.,$,.NEWTON.)"
        )
    )
    with pytest.raises(InputError) as e:
        ifc.read_ifc(str(bad))
    assert "FORCEUNIT is NEWTON; this reader takes KILONEWTON" in str(e.value)
    assert str(e.value).startswith(f"{bad}: #")


@pytest.mark.slow
def test_the_wall_read_back_deflects_as_the_wall_written(tmp_path):
    em.assert_wall_round_trip(tmp_path, "snhm.ifc", ifc.write_ifc, ifc.read_ifc)
