"""The fully stressed continuous design (tools/design/fsd.py) against statics by hand, and
as a lower bound of the grouped member designs."""

from __future__ import annotations

import numpy as np
import pytest

from cellwall.formats.errors import InputError
from cellwall.formats.model import Model, Table
from cellwall.formats.sections import rhs
from cellwall.tools.design import analysis as A
from cellwall.tools.design import fsd
from cellwall.tools.design import members as M

D = 0.6
ALLOW = 400.0  # MPa = 400e3 kN/m2


def two_bar_truss(P: float) -> Model:
    """Node C = (0, 0, -3) hangs from S1 = (-4, 0, 0) and S2 = (2.25, 0, 0) by two bars
    pinned at both ends (bending and, at one end, torsion released), a load P (kN) down
    at C. Unit vectors from C: e1 = (-0.8, 0, 0.6) (length 5), e2 = (0.6, 0, 0.8)
    (length 3.75), e1 . e2 = 0, so the tensions are N_i = P e_i . z:
    N1 = 0.6 P, N2 = 0.8 P (statically determinate)."""
    m = Model.from_arrays(
        [1, 2, 3], [[-4.0, 0, 0], [2.25, 0, 0], [0, 0, -3.0]], [[1, 3], [2, 3]], line_ids=[1, 2]
    )
    # C: rotations and the out-of-plane uy held (the bars give them no stiffness)
    m.tables["supports"] = Table({"node": [1, 2, 3], "dofs": ["111111", "111111", "010111"]})
    m.tables["releases"] = Table(
        {"line": [1, 1, 2, 2], "end": ["i", "j", "i", "j"], "dofs": ["000011", "000111"] * 2}
    )
    m.tables["cases"] = Table({"name": ["ULS"], "kind": ["live"]})
    m.tables["loads"] = Table(
        {
            "case": ["ULS"],
            "node": [3],
            **{
                c: [v]
                for c, v in zip("fx fy fz mx my mz".split(), [0, 0, -P, 0, 0, 0], strict=True)
            },
        }
    )
    return m


def stress_only() -> M.SizingSettings:
    return M.SizingSettings(allowable=ALLOW, buckling_min=0.0, case="ULS")


@pytest.mark.parametrize("start_mm", [20.0, 8.0])
def test_determinate_truss_converges_to_closed_form_areas(start_mm):
    P = 20000.0  # kN
    m = two_bar_truss(P)
    res = fsd.fully_stressed(m, rhs(D, start_mm / 1000), stress_only(), (0.004, 0.03), exponent=1.0)
    assert res.converged
    area = res.analysis.frame.section_properties()["A"]
    expected = np.array([0.6 * P, 0.8 * P]) / (ALLOW * 1000.0)  # m2: 0.03, 0.04
    assert area == pytest.approx(expected, rel=0.01)
    assert len(res.iterations) <= 6


def test_damped_exponent_converges_to_the_same_areas():
    P = 20000.0
    res = fsd.fully_stressed(
        two_bar_truss(P), rhs(D, 0.02), stress_only(), (0.004, 0.03), exponent=2.0
    )
    assert res.converged
    area = res.analysis.frame.section_properties()["A"]
    assert area == pytest.approx(np.array([0.6, 0.8]) * P / (ALLOW * 1000.0), rel=0.01)


def test_clamped_to_the_catalogue_range():
    """A bar needing less than t_min stays at t_min; one needing more than t_max at t_max."""
    P = 20000.0
    res = fsd.fully_stressed(
        two_bar_truss(P), rhs(D, 0.02), stress_only(), (0.014, 0.015), exponent=1.0
    )
    t = res.thickness
    # needs: t1 = 12.66 mm (< 14), t2 = 17.03 mm (> 15)
    assert t == pytest.approx([0.014, 0.015], abs=1e-9)
    assert not res.passes


def test_bad_range_is_refused():
    with pytest.raises(InputError, match="t_min"):
        fsd.fully_stressed(two_bar_truss(1.0), rhs(D, 0.02), stress_only(), (0.02, 0.01))


def small_wall() -> Model:
    """The flat test wall, 20 m x 8 m, loaded by its own weight and a wind pressure."""
    from tests.tools.walls import flat_wall

    m = flat_wall(20.0, 8.0, 10, 4)
    n = len(m.nodes)
    m.tables["cases"] = Table({"name": ["G", "W"], "kind": ["dead", "wind"]})
    m.tables["gravity"] = Table({"case": ["G"], "gx": [0.0], "gy": [0.0], "gz": [-9.81]})
    m.tables["loads"] = Table(
        {
            "case": np.full(n, "W"),
            "node": m.nodes["id"],
            "fx": np.zeros(n),
            "fy": np.full(n, 500.0),
            "fz": np.zeros(n),
            "mx": np.zeros(n),
            "my": np.zeros(n),
            "mz": np.zeros(n),
        }
    )
    m.tables["combinations"] = Table(
        {"name": ["ULS", "ULS"], "case": ["G", "W"], "factor": [1.35, 1.5]}
    )
    A.prepare_supports(m)
    return m


def test_lower_bound_is_below_every_group_design():
    m = small_wall()
    default = rhs(D, 0.02)
    s = M.SizingSettings(allowable=ALLOW, buckling_min=6.0, case="ULS")
    cands = {
        "3 groups": (0.022, 0.014, 0.008),
        "4 groups": (0.024, 0.018, 0.014, 0.008),
        "6 groups": (0.030, 0.024, 0.018, 0.014, 0.011, 0.008),
    }
    low = fsd.fully_stressed(m, default, s, (0.008, 0.030))
    assert low.converged
    assert low.iterations[-1].max_utilisation <= 1.001  # fully stressed, to the tolerance
    for name, c in cands.items():
        g = M.size_members(m, default, M.SizingSettings(candidates=c, case="ULS"))
        assert low.weight <= A.steel_weight(g.analysis), name
    # and it is a real sizing: lines differ, none outside the range
    assert low.thickness.min() >= 0.008 and low.thickness.max() <= 0.030
    assert np.ptp(low.thickness) > 0


def test_buckling_governed_lines_are_raised_by_mode_energy():
    """With a buckling minimum above what the stress design gives, the lines are raised
    until the factor reaches it; the result is heavier than the stress-only sizing and
    lighter than the 6-group design under the same minimum."""
    m = small_wall()
    default = rhs(D, 0.02)
    loose = M.SizingSettings(allowable=ALLOW, buckling_min=1.0, case="ULS")
    free = fsd.fully_stressed(m, default, loose, (0.008, 0.030))
    lam_free = free.iterations[-1].buckling
    need = 1.07 * lam_free
    s = M.SizingSettings(allowable=ALLOW, buckling_min=need, case="ULS")
    low = fsd.fully_stressed(m, default, s, (0.008, 0.030))
    assert low.converged
    assert low.iterations[-1].buckling >= need * (1 - 1e-3)
    assert "buckling" in {it.governing for it in low.iterations}
    assert low.weight > free.weight
    g = M.size_members(
        m,
        default,
        M.SizingSettings(
            candidates=(0.030, 0.024, 0.018, 0.014, 0.011, 0.008), buckling_min=need, case="ULS"
        ),
    )
    assert low.weight <= A.steel_weight(g.analysis)


def test_group_candidates_span_the_range():
    assert fsd.group_candidates(0.008, 0.024, 3) == (0.024, 0.016, 0.008)
    assert fsd.group_candidates(0.008, 0.030, 6) == (0.030, 0.026, 0.021, 0.017, 0.012, 0.008)


def test_cli_lower_bound_in_the_report(tmp_path):
    """cw-members --lower-bound: the bound and the 3, 4, 6-group rows on stderr and in the
    report's lower_bound sheet, the bound the lightest, each % its own ratio."""
    from openpyxl import load_workbook

    from cellwall.formats.native import dumps
    from cellwall.tools.members import app

    from .cli_runner import invoke

    src = tmp_path / "wall.txt"
    src.write_text(dumps(small_wall()))
    r = invoke(
        app,
        src,
        "--thicknesses",
        "30,24,18,14,8",
        "--lower-bound",
        "--report",
        tmp_path / "r.xlsx",
        "-o",
        tmp_path / "out.txt",
    )
    assert r.returncode == 0, r.stderr
    assert "lower bound (fully stressed" in r.stderr and "6 groups" in r.stderr
    ws = load_workbook(tmp_path / "r.xlsx")["lower_bound"]
    rows = [c for c in ws.iter_rows(values_only=True)][1:]
    names = [x[0] for x in rows]
    assert names[0].startswith("lower bound") and names[1] == "this design"
    assert [n.split(" (")[0] for n in names[2:]] == ["3 groups", "4 groups", "6 groups"]
    low = rows[0][1]
    for _, mass, pct in rows:
        assert mass >= low
        assert pct == pytest.approx(100 * (mass - low) / low)
