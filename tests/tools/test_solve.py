"""cw-solve: the plumbing from a model to the frame solver and back, end to end."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

from cellwall.formats.model import Model, Table
from cellwall.formats.native import dumps, loads
from cellwall.tools.design import loads as L

from .walls import flat_wall

LAW = (np.array([0.0, 10.0]), np.array([20.0, 20.0]))


def run(args, stdin=None):
    return subprocess.run(
        ["cw-solve", *args], input=stdin, capture_output=True, text=True, timeout=300
    )


def cantilever(n: int = 8, P: float = 10.0, H: float = 5.0) -> Model:
    """A vertical RHS column of n lines, fixed at the base, with a tip load P (kN) along +x."""
    z = np.linspace(0, H, n + 1)
    ids = np.arange(1, n + 2)
    xyz = np.column_stack([np.zeros(n + 1), np.zeros(n + 1), z])
    tags = np.array(["bottom"] + [""] * (n - 1) + ["tip"])
    m = Model.from_arrays(ids, xyz, np.column_stack([ids[:-1], ids[1:]]), tags=tags)
    m.tables["cases"] = Table({"name": ["P"], "kind": ["live"]})
    m.tables["loads"] = Table(
        {
            "case": ["P"],
            "node": [n + 1],
            "fx": [P],
            "fy": [0.0],
            "fz": [0.0],
            "mx": [0.0],
            "my": [0.0],
            "mz": [0.0],
        }
    )
    return m


def test_cantilever_tip_deflection_matches_PL3_over_3EI(tmp_path):
    # Timoshenko & Gere, Mechanics of Materials: cantilever tip load, delta = P L^3 / (3 E I)
    P, H, D, t = 10.0, 5.0, 0.3, 0.01
    args = ["-", "--D", str(D), "--t", str(t), "--buckling", "none", "--stress", "gsa"]
    r = run(args, dumps(cantilever(P=P, H=H)))
    assert r.returncode == 0, r.stderr
    m = loads(r.stdout)
    E = 210e6
    I = (D**4 - (D - 2 * t) ** 4) / 12
    d = m.tables["displacements"]
    tip = d["ux"][(d["case"] == "P") & (d["node"] == 9)][0]
    assert tip == pytest.approx(P * H**3 / (3 * E * I), rel=1e-9)
    # base reaction balances the load; base moment P H (statics)
    re = m.tables["reactions"]
    assert re["fx"][0] == pytest.approx(-P, rel=1e-12)
    assert abs(re["my"][0]) == pytest.approx(P * H, rel=1e-9)
    # GSA's simplified von Mises at the base corner: sigma = M c / I with c = D/2, and the
    # shear V / As with As = A D / (B + D) = A / 2 for a square RHS; no torsion here
    A = D**2 - (D - 2 * t) ** 2
    sigma = P * H * (D / 2) / I
    tau = P / (A / 2)
    s = m.tables["stresses"]
    vm_base = s["von_mises"][(s["case"] == "P") & (s["line"] == 1)][0]
    assert vm_base == pytest.approx(np.sqrt(sigma**2 + 3 * tau**2) / 1000, rel=1e-9)


def loaded_wall():
    m = flat_wall(10, 4, 5, 2)
    L.generate(m, LAW, L.LoadSettings(), "law")
    return m


def test_wall_equilibrium_supports_and_results(tmp_path):
    r = run(["-", "--modes", "3"], dumps(loaded_wall()))
    assert r.returncode == 0, r.stderr
    m = loads(r.stdout)
    sup = m.tables["supports"]
    codes = dict(zip(sup["node"].tolist(), sup["dofs"].tolist(), strict=True))
    tags = dict(zip(m.nodes["id"].tolist(), m.nodes["tags"].tolist(), strict=True))
    for nid, code in codes.items():
        tg = tags[nid].split(",")
        assert code == ("111111" if "bottom" in tg else "110000")
    s = m.tables["summary"]
    for k in range(len(s)):
        applied = np.array([s["applied_fx"][k], s["applied_fy"][k], s["applied_fz"][k]])
        react = np.array([s["reaction_fx"][k], s["reaction_fy"][k], s["reaction_fz"][k]])
        np.testing.assert_allclose(applied + react, 0, atol=1e-6 * max(1, np.abs(applied).max()))
        assert s["equilibrium_error"][k] < 1e-6
    # self-weight total = A L rho g with the default RHS 600 x 20
    A = 0.6**2 - 0.56**2
    total_length = 3 * 10 + 6 * 4
    l1 = s["applied_fz"][s["case"] == "L1"][0]
    assert l1 == pytest.approx(-A * total_length * 7850 * 9.81 / 1000, rel=1e-9)
    assert m.tables["buckling"]["mode"].tolist() == [1, 2, 3]
    assert np.all(np.diff(m.tables["buckling"]["factor"]) >= 0)
    crit = m.tables["criteria"]
    assert "von Mises stress [MPa]" in crit["criterion"].tolist()
    assert "criteria" in r.stderr and "summary" in r.stderr


def test_strict_fails_when_a_criterion_fails():
    r = run(["-", "--allowable", "1", "--strict", "--buckling", "none"], dumps(loaded_wall()))
    assert r.returncode == 1
    assert "no" in r.stderr


@pytest.mark.parametrize(
    "mutate, args, words",
    [
        (lambda m: m.nodes.__setitem__("tags", np.array([""] * len(m.nodes))), [], "no supports"),
        (None, ["--support", "roof=ux,uy"], "tag 'roof'"),
        (None, ["--support", "top=xyz"], "six 0/1 digits"),
        (None, ["--t", "-0.01"], "0 < t"),
        (None, ["--buckling", "ULT"], "'ULT'"),
        (lambda m: m.tables["combinations"]["case"].__setitem__(0, "L7"), [], "'L7'"),
    ],
)
def test_bad_input(tmp_path, mutate, args, words):
    m = loaded_wall()
    if mutate:
        mutate(m)
    out = tmp_path / "o.txt"
    out.write_text("keep")
    r = run(["-", "-o", str(out), *args], dumps(m))
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and words in lines[0], r.stderr
    assert out.read_text() == "keep"


def test_floating_part_is_refused():
    m = loaded_wall()
    # a separate bar far away with no support
    n = len(m.nodes)
    extra = Model.from_arrays(
        [1000, 1001], [[50, 0, 1], [52, 0, 1]], [[1000, 1001]], line_ids=[999]
    )
    m.nodes.columns = {k: np.concatenate([m.nodes[k], extra.nodes[k]]) for k in m.nodes.names}
    m.lines.columns = {k: np.concatenate([m.lines[k], extra.lines[k]]) for k in m.lines.names}
    assert len(m.nodes) == n + 2
    r = run(["-"], dumps(m))
    assert r.returncode == 2 and "no support" in r.stderr and "1000" in r.stderr


def test_members_are_oriented_normal_to_the_cells_when_the_model_has_no_vectors():
    from cellwall.tools.design.analysis import member_orientation
    from cellwall.tools.design.geometry import node_normals_from_cells

    m = flat_wall(10, 4, 5, 2)
    # flip every other cell: the normals must still come out consistent (all along +-y)
    rag = m.cells["nodes"]
    polys = [p[::-1] if k % 2 else p for k, p in enumerate(rag.tolists())]
    from cellwall.formats.model import Ragged

    m.cells["nodes"] = Ragged.from_lists(polys)
    n = node_normals_from_cells(m)
    assert np.allclose(np.abs(n[:, 1]), 1.0)
    assert len(set(np.sign(n[:, 1]).tolist())) == 1
    v = member_orientation(m, m.line_nodes())
    assert np.allclose(np.abs(v[:, 1]) / np.linalg.norm(v, axis=1), 1.0)


def test_member_buckling_with_subdivision_matches_euler():
    # Euler (Timoshenko & Gere, Theory of Elastic Stability): fixed-free column,
    # P_cr = pi^2 E I / (4 L^2); one line split into 8 elements by --subdivide
    P, H, D, t = 100.0, 5.0, 0.3, 0.01
    m = cantilever(n=1, P=P, H=H)
    loads_t = m.tables["loads"]
    loads_t["fx"] = np.array([0.0])
    loads_t["fz"] = np.array([-P])
    I = (D**4 - (D - 2 * t) ** 4) / 12
    expected = np.pi**2 * 210e6 * I / (4 * H**2) / P
    factors = {}
    for k in (1, 8):
        args = ["-", "--D", str(D), "--t", str(t), "--buckling", "P", "--modes", "2"]
        r = run([*args, "--subdivide", str(k)], dumps(m))
        assert r.returncode == 0, r.stderr
        b = loads(r.stdout).tables["buckling"]
        factors[k] = b["factor"][0]
    assert factors[8] == pytest.approx(expected, rel=1e-3)
    assert abs(factors[8] - expected) < abs(factors[1] - expected)
