"""Demand measures and size rules (tools/design/demand.py, energy.py) against hand values."""

from __future__ import annotations

import numpy as np
import pytest

from cellwall.formats.errors import InputError
from cellwall.formats.model import Model, Table
from cellwall.formats.sections import rhs
from cellwall.tools.design import demand
from cellwall.tools.design import energy as E
from cellwall.tools.design import members as M

D, T = 0.6, 0.02
E_STEEL = 210e6  # kN/m2
AREA = D * D - (D - 2 * T) ** 2
I_SQ = (D**4 - (D - 2 * T) ** 4) / 12


def cantilever(P: float, H: float, L1: float = 4.0, L2: float = 2.0) -> Model:
    """Two lines along x from a clamped node 1: 1-2 (L1) and 2-3 (L2); at the tip 3 a
    transverse load P (z) and an axial pull H (x), case ULS."""
    m = Model.from_arrays(
        [1, 2, 3], [[0, 0, 0], [L1, 0, 0], [L1 + L2, 0, 0]], [[1, 2], [2, 3]], line_ids=[1, 2]
    )
    m.tables["supports"] = Table({"node": [1], "dofs": ["111111"]})
    m.tables["cases"] = Table({"name": ["ULS"], "kind": ["live"]})
    m.tables["loads"] = Table(
        {
            "case": ["ULS"],
            "node": [3],
            **{
                c: [v] for c, v in zip("fx fy fz mx my mz".split(), [H, 0, P, 0, 0, 0], strict=True)
            },
        }
    )
    return m


def solved(m: Model, buckling: float = 0.0):
    s = M.SizingSettings(allowable=400.0, buckling_min=buckling, case="ULS")
    return M.analyse(m, [rhs(D, T)], np.zeros(len(m.lines), np.int64), s)


def test_line_energies_of_a_cantilever_match_the_closed_form():
    """Bending energy of a segment a..b of a tip-loaded cantilever (M = P (L - x)):
    P^2 ((L - a)^3 - (L - b)^3) / (6 E I); axial: H^2 l / (2 E A) (shear neglected, the
    elements are Euler-Bernoulli)."""
    P, H, L1, L2 = 50.0, 3000.0, 4.0, 2.0
    L = L1 + L2
    an = solved(cantilever(P, H, L1, L2))
    got = E.case_energies(an, "ULS")
    bend = P**2 / (6 * E_STEEL * I_SQ) * np.array([L**3 - L2**3, L2**3])
    axial = H**2 / (2 * E_STEEL * AREA) * np.array([L1, L2])
    assert got == pytest.approx(bend + axial, rel=1e-6)
    # the whole: 1/2 F . u at the tip
    u = an.results["ULS"].displacements[2]
    assert got.sum() == pytest.approx(0.5 * (P * u[2] + H * u[0]), rel=1e-9)


def test_measures_of_the_cantilever():
    P, H = 50.0, 0.0
    an = solved(cantilever(P, H))
    vm = demand.line_demand(an, "vm")
    # thin-walled bending stress at the clamp: M / W, M = P L, W = I / (D / 2) (kN/m2 -> MPa)
    assert vm[0] == pytest.approx(P * 6.0 / (I_SQ / (D / 2)) / 1000, rel=0.02)
    assert demand.line_demand(an, "util") == pytest.approx(vm / 400.0)
    assert demand.line_demand(an, "treq") == pytest.approx(1000 * T * vm / 400.0)
    sed = demand.line_demand(an, "sed")
    assert sed == pytest.approx(E.case_energies(an, "ULS") / np.array([4.0, 2.0]))
    with pytest.raises(InputError, match="unknown demand"):
        demand.line_demand(an, "nope")
    with pytest.raises(InputError, match="buckling"):
        demand.line_demand(an, "mode")


def test_mode_energy_of_a_pinned_column_sits_in_its_lines():
    """A column of two lines under compression: the first mode's energy shares sum to 1
    and, for the symmetric half-wave of a pinned-pinned column, split evenly."""
    m = Model.from_arrays(
        [1, 2, 3], [[0, 0, 0], [0, 0, 5.0], [0, 0, 10.0]], [[1, 2], [2, 3]], line_ids=[1, 2]
    )
    m.tables["supports"] = Table({"node": [1, 3], "dofs": ["111001", "110000"]})
    m.tables["cases"] = Table({"name": ["ULS"], "kind": ["live"]})
    m.tables["loads"] = Table(
        {
            "case": ["ULS"],
            "node": [3],
            **{
                c: [v]
                for c, v in zip("fx fy fz mx my mz".split(), [0, 0, -1e4, 0, 0, 0], strict=True)
            },
        }
    )
    an = solved(m, buckling=1.0)
    share = E.shares(E.mode_energies(an, "ULS"))
    assert share.sum() == pytest.approx(1.0)
    assert share == pytest.approx([0.5, 0.5], rel=1e-6)


def test_ranks_and_node_values():
    assert demand.ranks(np.array([3.0, 1.0, 2.0, 2.0])) == pytest.approx([1, 0, 0.5, 0.5])
    an = solved(cantilever(50.0, 0.0))
    assert demand.node_values(an, np.array([5.0, 2.0])) == pytest.approx([5.0, 5.0, 2.0])


def test_rules():
    assert demand.rule_text(8, 4.5) == "demand:0:8,1:4.5"
    assert demand.rule_text(9, 4, knee=0.5) == "demand:0:9,0.5:9,1:4"
    with pytest.raises(InputError):
        demand.rule_text(0, 4)
    text = demand.power_rule(6.0, 0.5, 4.0, 12.0)
    key, _, rest = text.partition(":")
    x, h = np.array([[float(v) for v in p.split(":")] for p in rest.split(",")]).T
    assert key == "demand_norm"
    assert h == pytest.approx(np.clip(6.0 / np.sqrt(x), 4.0, 12.0))
    assert h[0] == pytest.approx(12.0) and h[-1] == pytest.approx(4.0)  # ends at the clamps
    with pytest.raises(InputError):
        demand.power_rule(6.0, 0.5, 7.0, 12.0)


def test_demand_model_columns():
    an = solved(cantilever(50.0, 0.0))
    m = demand.demand_model(an, "treq", t_min=0.008)
    treq = demand.node_values(an, demand.line_demand(an, "treq"))
    assert m.nodes["demand_value"] == pytest.approx(treq)
    assert m.nodes["demand_norm"] == pytest.approx(treq / 8.0)
    assert m.nodes["demand"] == pytest.approx(demand.ranks(treq))
    assert "demand" not in an.model.nodes  # the analysed model is left as it was
