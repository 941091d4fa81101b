"""cw-members: member design (thesis 7.6) and the uniform reduction principle (7.7)."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

from cellwall.formats.native import dumps, loads
from cellwall.formats.sections import SectionSpec
from cellwall.tools.design import loads as L
from cellwall.tools.design import members as M
from cellwall.tools.design.analysis import prepare_supports

from .walls import flat_wall

LAW = (np.array([0.0, 10.0]), np.array([20.0, 20.0]))


def wall(roof_dead: float = 24.0):
    m = flat_wall(10, 4, 5, 2)
    L.generate(m, LAW, L.LoadSettings(roof_dead=roof_dead), "law")
    prepare_supports(m, None)
    return m


START = SectionSpec(name="RHS600x20", D=0.6, B=0.6, t=0.02)


@pytest.mark.parametrize("method", ["stress", "region", "line", "zone"])
def test_sizing_converges_and_every_group_meets_the_criteria(method):
    s = M.SizingSettings(method=method, allowable=60.0, buckling_min=6.0, regions=2)
    res = M.size_members(wall(), START, s)
    assert res.converged
    an = res.analysis
    vm = an.stresses["ULS"].max
    assert np.nanmax(vm) <= 60.0
    assert an.buckling["ULS"].factors[0] >= 6.0
    # the lines really carry the thickness reported
    t = np.array([an.specs[k].t for k in an.section_index])
    np.testing.assert_array_equal(t, res.thickness)
    # lightest sufficient: one candidate thinner would exceed the allowable somewhere
    if method == "stress":
        cands = sorted(set(s.candidates) | {0.02})
        for tt in np.unique(res.thickness):
            k = cands.index(tt)
            if k == 0:
                continue
            sel = res.thickness == tt
            thinner = M.stress_for(an, cands[k - 1], "ULS", s)[sel]
            assert (thinner > 60.0).any()


def test_sizing_never_gets_heavier_than_a_passing_uniform_start():
    s = M.SizingSettings(allowable=400.0)
    res = M.size_members(wall(), START, s)
    assert res.start_passes
    assert M._weight(res.analysis) <= res.start_weight + 1e-9


def test_buckling_governs_raises_the_thinnest_candidate():
    # a very high buckling minimum cannot be met by thin walls
    s = M.SizingSettings(allowable=400.0, buckling_min=300.0)
    res = M.size_members(wall(), START, s)
    assert res.analysis.buckling["ULS"].factors[0] >= 300.0 or res.thickness.min() == 0.024


def test_uniform_reduction_brackets_the_first_failure():
    s = M.SizingSettings(allowable=200.0, buckling_min=6.0)
    red = M.uniform_reduction(wall(), START, s, tol=0.02)
    passed = [tr for tr in red.trials if tr[3]]
    failed = [tr for tr in red.trials if not tr[3]]
    best = max(passed, key=lambda tr: -tr[0])  # the smallest passing scale
    assert best[0] == pytest.approx(red.scale)
    below = [tr[0] for tr in failed if tr[0] < red.scale]
    assert below and (red.scale - max(below)) / red.scale <= 0.02
    assert red.section.t / red.section.D == pytest.approx(0.02 / 0.6)
    assert red.governing != "-"


def test_cli_members_and_report(tmp_path):
    m = wall()
    r = subprocess.run(
        ["cw-members", "-", "--report", str(tmp_path / "r.xlsx"), "--dxf", str(tmp_path / "g.dxf")],
        input=dumps(m),
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    out = loads(r.stdout)
    g = out.tables["member_groups"]
    assert g["lines"].sum() == len(out.lines)
    assert "member design" in r.stderr and "groups" in r.stderr
    # the groups' "max von Mises" is the design case's (ULS), not the first load case's
    st = out.tables["stresses"]
    uls = st["von_mises"][st["case"] == "ULS"]
    l1 = st["von_mises"][st["case"] == "L1"]
    assert g["max_von_mises"].max() == pytest.approx(uls.max(), rel=1e-9)
    assert uls.max() > 1.5 * l1.max()
    import ezdxf
    from openpyxl import load_workbook

    wb = load_workbook(tmp_path / "r.xlsx")
    assert wb.sheetnames == ["groups", "iterations", "utilisation"]
    doc = ezdxf.readfile(tmp_path / "g.dxf")
    assert not doc.audit().has_errors


@pytest.mark.parametrize(
    "args, words",
    [
        (["--thicknesses", "24,x"], "--thicknesses"),
        (["--thicknesses", "24,-8"], "> 0"),
        (["--method", "random"], "--method"),
        (["--case", "ULT"], "'ULT'"),
        (["--thicknesses", "400"], "does not fit"),
    ],
)
def test_cli_bad_input(args, words):
    r = subprocess.run(
        ["cw-members", "-", *args], input=dumps(wall()), capture_output=True, text=True
    )
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1 and words in r.stderr, r.stderr


def test_thickness_for_weight_reproduces_the_weight():
    m = wall()
    t = M.thickness_for_weight(m, 5.0, 0.6)
    A = 0.6**2 - (0.6 - 2 * t) ** 2
    assert A * 54.0 * 7850 / 1000 == pytest.approx(5.0, rel=1e-12)  # 54 m of lines


def test_cli_match_weight(tmp_path):
    m = wall()
    ref = tmp_path / "ref.txt"
    r = subprocess.run(
        ["cw-solve", "-", "--t", "0.012", "-o", str(ref), "-q"],
        input=dumps(m),
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    r = subprocess.run(
        ["cw-members", "-", "--match-weight", str(ref)],
        input=dumps(m),
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    out = loads(r.stdout)
    ref_w = loads(ref.read_text()).tables["summary"]["steel_t"][0]
    assert out.tables["summary"]["steel_t"][0] == pytest.approx(ref_w, rel=1e-9)
    assert out.tables["sections"]["t"][0] == pytest.approx(0.012, rel=1e-9)


def test_without_the_start_candidate_only_the_given_thicknesses_are_used():
    # thesis 7.6.3: four groups t = 24/18/14/8 mm by local beam stress; the start 20 mm
    # is no group of its own
    s = M.SizingSettings(allowable=60.0, start_candidate=False)
    res = M.size_members(wall(), START, s)
    assert set(np.unique(res.thickness).tolist()) <= {0.024, 0.018, 0.014, 0.008}
    assert np.nanmax(res.analysis.stresses["ULS"].max) <= 60.0


def test_zones_cover_the_lines_next_to_a_demanding_line():
    # method zone: a line takes the thickest need among the lines sharing a node with it
    s = M.SizingSettings(method="stress", allowable=60.0, start_candidate=False, max_iter=1)
    an = M.size_members(wall(), START, s).analysis
    cands = sorted(s.candidates)
    need = M._choose(an, cands, s)
    zone = M._choose(an, cands, M.SizingSettings(method="zone", allowable=60.0))
    e = an.frame.elements
    for k in range(len(e)):
        touch = np.isin(e[:, 0], e[k]) | np.isin(e[:, 1], e[k])
        assert zone[k] == need[touch].max()
