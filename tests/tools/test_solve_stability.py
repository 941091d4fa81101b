"""cw-solve with releases, materials, second order and stability diagnostics, end to end.

Closed forms: cantilever tip P L^3 / (3 E I); cantilever column under P and H (Timoshenko
& Gere, Theory of Elastic Stability, sec. 1.11): delta = H L^3/(3EI) 3(tan kL - kL)/(kL)^3,
k = sqrt(P / E I)."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

from cellwall.formats.model import Model, Table
from cellwall.formats.native import dumps, loads

D, T = 0.3, 0.01
I_SQ = (D**4 - (D - 2 * T) ** 4) / 12
E = 210e6
ARGS = ["-", "--D", str(D), "--t", str(T), "--buckling", "none", "--stress", "gsa"]


def run(args, stdin=None):
    return subprocess.run(
        ["cw-solve", *args], input=stdin, capture_output=True, text=True, timeout=300
    )


def model(xyz, lines, supports, loads, ids=None, line_ids=None):
    """Nodes, lines, a supports table [(node, dofs, springs (6,) or None)], one case P."""
    ids = np.arange(1, len(xyz) + 1) if ids is None else np.asarray(ids)
    m = Model.from_arrays(ids, xyz, lines, line_ids=line_ids)
    cols = {"node": [s[0] for s in supports], "dofs": [s[1] for s in supports]}
    if any(s[2] is not None for s in supports):
        k = np.array([s[2] if s[2] is not None else np.zeros(6) for s in supports], float)
        for j, c in enumerate(("kx", "ky", "kz", "krx", "kry", "krz")):
            cols[c] = k[:, j]
    m.tables["supports"] = Table(cols)
    m.tables["cases"] = Table({"name": ["P"], "kind": ["live"]})
    m.tables["loads"] = Table(
        {
            "case": ["P"] * len(loads),
            "node": [a for a, _ in loads],
            **{c: [f[j] for _, f in loads] for j, c in enumerate("fx fy fz mx my mz".split())},
        }
    )
    return m


def disp(text, node, col, case="P"):
    d = loads(text).tables["displacements"]
    return d[col][(d["case"] == case) & (d["node"] == node)][0]


def test_released_end_through_cw_solve_equals_the_api():
    """Cantilever 1-2 (fixed at 1) hinged at 2 (line 10's j-end releases ry, rz) to a
    link 2-3 pinned at 3: a load at 2 bends the cantilever only, tip = P L^3 / (3 E I)."""
    from cellwall.fe import Frame, LoadCase, rhs, solve_static

    P, L1 = 20.0, 3.0
    xyz = [[0, 0, 0], [L1, 0, 0], [L1 + 2.0, 0, 0]]
    m = model(
        xyz,
        [[11, 12], [12, 13]],
        [(11, "111111", None), (13, "111000", None)],
        [(12, [0, 0, -P, 0, 0, 0])],
        ids=[11, 12, 13],
        line_ids=[10, 20],
    )
    m.tables["releases"] = Table({"line": [10], "end": ["j"], "dofs": ["000011"]})
    r = run(ARGS, dumps(m))
    assert r.returncode == 0, r.stderr
    got = disp(r.stdout, 12, "uz")
    fixed = np.zeros((3, 6), bool)
    fixed[0], fixed[2, :3] = True, True
    rel = np.zeros((2, 12), bool)
    rel[0, [10, 11]] = True
    F = np.zeros((3, 6))
    F[1, 2] = -P
    api = solve_static(
        Frame(
            xyz,
            [[0, 1], [1, 2]],
            rhs(D, T),
            fixed=fixed,
            releases=rel,
            load_cases={"P": LoadCase(nodal=F)},
        )
    )["P"].displacements[1, 2]
    assert got == pytest.approx(api, rel=1e-9)
    assert got == pytest.approx(-P * L1**3 / (3 * E * I_SQ), rel=1e-9)
    # without the release the link stiffens the tip: the release is honoured
    m.tables.pop("releases")
    r2 = run(ARGS, dumps(m))
    assert abs(disp(r2.stdout, 12, "uz")) < 0.9 * abs(got)


def bad_release_rows():
    return [
        ({"line": [99], "end": ["j"], "dofs": ["000011"]}, "no line 99"),
        ({"line": [10], "end": ["k"], "dofs": ["000011"]}, "end must be i or j"),
        ({"line": [10], "end": ["i"], "dofs": ["0011"]}, "six 0/1 digits"),
    ]


@pytest.mark.parametrize("rows, words", bad_release_rows())
def test_bad_releases_are_refused(rows, words):
    m = model(
        [[0, 0, 0], [3, 0, 0]],
        [[1, 2]],
        [(1, "111111", None)],
        [(2, [0, 0, -1, 0, 0, 0])],
        line_ids=[10],
    )
    m.tables["releases"] = Table(rows)
    r = run(ARGS, dumps(m))
    assert r.returncode == 2 and words in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def column(P=0.0, H=0.0, n=8, L=5.0):
    z = np.linspace(0, L, n + 1)
    xyz = np.c_[0 * z, 0 * z, z]
    ids = np.arange(1, n + 2)
    return model(
        xyz, np.c_[ids[:-1], ids[1:]], [(1, "111111", None)], [(n + 1, [H, 0, -P, 0, 0, 0])]
    )


def with_material(m, E_kn, name="S"):
    m.tables["sections"] = Table(
        {"name": ["C"], "shape": ["RHS"], "D": [D], "B": [D], "t": [T], "material": [name]}
    )
    m.tables["materials"] = Table(
        {"name": ["S"], "E": [E_kn], "G": [E_kn / 2.6], "density": [7850.0], "fy": [355.0]}
    )
    m.lines["section"] = np.array(["C"] * len(m.lines))
    return m


def test_materials_table_e_200_gpa_changes_the_tip_deflection_by_5_percent():
    H, L = 10.0, 5.0
    r0 = run(ARGS, dumps(column(H=H)))
    assert r0.returncode == 0 and "no materials table" in r0.stderr  # the assumption is said
    r1 = run(ARGS, dumps(with_material(column(H=H), 200e6)))
    assert r1.returncode == 0, r1.stderr
    u0, u1 = disp(r0.stdout, 9, "ux"), disp(r1.stdout, 9, "ux")
    assert u0 == pytest.approx(H * L**3 / (3 * 210e6 * I_SQ), rel=1e-9)
    assert u1 == pytest.approx(H * L**3 / (3 * 200e6 * I_SQ), rel=1e-9)
    assert u1 / u0 == pytest.approx(1.05, rel=1e-9)


@pytest.mark.parametrize(
    "mutate, words",
    [
        (lambda m: m.tables["sections"].__setitem__("material", np.array(["S460"])), "'S460'"),
        (lambda m: m.tables["materials"].__setitem__("E", np.array([200.0])), "implausible"),
        (
            lambda m: m.tables["materials"].__setitem__("G", np.array([-1.0])),
            "[materials] row 1: materials G must be > 0",
        ),
    ],
)
def test_bad_materials_are_refused(mutate, words):
    m = with_material(column(H=1.0), 200e6)
    mutate(m)
    r = run(ARGS, dumps(m))
    assert r.returncode == 2 and words in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_second_order_cantilever_column_through_cw_solve():
    L, n = 5.0, 16
    Pcr = np.pi**2 * E * I_SQ / (4 * L**2)
    P, H = 0.5 * Pcr, 10.0
    kL = np.sqrt(P / (E * I_SQ)) * L
    ref = H * L**3 / (3 * E * I_SQ) * 3 * (np.tan(kL) - kL) / kL**3
    r = run([*ARGS, "--second-order", "P"], dumps(column(P, H, n)))
    assert r.returncode == 0, r.stderr
    tip = disp(r.stdout, n + 1, "ux", "P_2nd")
    assert tip == pytest.approx(ref, rel=1e-2)
    assert "P_2nd" in r.stderr and "max |u|" in r.stderr
    s = loads(r.stdout).tables["summary"]
    amp = s["amplification"][s["case"] == "P_2nd"][0]
    # max |u| (here the tip, with its axial shortening uz) over the linear one's
    tip2 = np.hypot(ref, disp(r.stdout, n + 1, "uz", "P_2nd"))
    tip1 = np.hypot(H * L**3 / (3 * E * I_SQ), disp(r.stdout, n + 1, "uz", "P"))
    assert amp == pytest.approx(tip2 / tip1, rel=1e-2)
    st = loads(r.stdout).tables["stresses"]
    assert (st["case"] == "P_2nd").sum() == n
    # above the critical load: a clear error
    r2 = run([*ARGS, "--second-order", "P"], dumps(column(1.1 * Pcr, H, n)))
    assert r2.returncode == 2 and "critical" in r2.stderr, r2.stderr
    assert len(r2.stderr.strip().splitlines()) == 1


def test_imperfection_mode_scaled_to_span_fraction():
    L, n = 5.0, 16
    Pcr = np.pi**2 * E * I_SQ / (4 * L**2)
    P = 0.5 * Pcr
    args = [*ARGS[:-4], "--stress", "gsa", "--second-order", "P", "--imperfection", "1:L/300"]
    r = run(args, dumps(column(P, 0.0, n)))
    assert r.returncode == 0, r.stderr
    u = loads(r.stdout).tables["displacements"]
    sel = u["case"] == "P_2nd"
    tip = np.hypot(u["ux"][sel], u["uy"][sel]).max()
    # a fixed-free column with a mode-1 bow e0: extra tip sway e0 (P/Pcr)/(1 - P/Pcr)
    e0 = L / 300
    assert tip == pytest.approx(e0, rel=2e-2)
    r2 = run([*args[:-1], "1:L/x"], dumps(column(P, 0.0, n)))
    assert r2.returncode == 2 and "MODE:AMPLITUDE" in r2.stderr


def test_buckling_without_compression_is_a_clear_error():
    r = run([*ARGS[:-3], "P", "--stress", "gsa"], dumps(column(P=-10.0)))  # tension
    assert r.returncode == 2 and "buckling of P" in r.stderr, r.stderr
    assert "Traceback" not in r.stderr


def twist_bar(spring=None):
    xyz = [[0, 0, 0], [4.0, 0, 0]]
    sup = [(11, "111000", None), (12, "111000", spring)]
    return model(xyz, [[11, 12]], sup, [(12, [0, 0, 0, 1.0, 0, 0])], ids=[11, 12])


def hinge(k):
    xyz = [[0, 0, 0], [2, 0, 0], [4, 0, 0]]
    m = model(
        xyz,
        [[11, 12], [12, 13]],
        [(11, "111100", None), (12, "000000", [0, k, k, 0, 0, 0]), (13, "111000", None)],
        [(12, [0, 0, -1.0, 0, 0, 0])],
        ids=[11, 12, 13],
        line_ids=[1, 2],
    )
    m.tables["releases"] = Table({"line": [1], "end": ["j"], "dofs": ["000011"]})
    return m


def test_mechanism_messages_by_id_through_cw_solve():
    r = run(ARGS, dumps(twist_bar()))
    assert r.returncode == 2, r.stderr
    assert "node 11 rx" in r.stderr and "node 12 rx" in r.stderr, r.stderr
    assert "node 0" not in r.stderr and len(r.stderr.strip().splitlines()) == 1
    r = run(ARGS, dumps(hinge(1e-6)))
    assert r.returncode == 2 and "mechanism" in r.stderr and "node 12 u" in r.stderr, r.stderr
    r = run(ARGS, dumps(hinge(1e-3)))
    assert r.returncode == 0, r.stderr
    assert "near-mechanism" in r.stderr and "node 12 u" in r.stderr, r.stderr
    assert "node 12 moves" in r.stderr
    r = run([*ARGS, "--strict"], dumps(hinge(1e-3)))
    assert r.returncode == 2 and "near-mechanism" in r.stderr, r.stderr


def test_a_part_held_only_by_springs_solves():
    sp = [1e6] * 6
    m = model(
        [[0, 0, 0], [4.0, 0, 0]],
        [[1, 2]],
        [(1, "000000", sp), (2, "000000", sp)],
        [(2, [0, 0, -1.0, 0, 0, 0])],
    )
    r = run(ARGS, dumps(m))
    assert r.returncode == 0, r.stderr
    rz = loads(r.stdout).tables["reactions"]
    assert rz["fz"][rz["case"] == "P"].sum() == pytest.approx(1.0, rel=1e-9)


def test_fy_of_the_materials_table_and_the_second_order_stress_are_criteria():
    L, n = 5.0, 8
    Pcr = np.pi**2 * E * I_SQ / (4 * L**2)
    m = with_material(column(0.3 * Pcr, 10.0, n), 210e6)
    m.tables["combinations"] = Table({"name": ["ULS"], "case": ["P"], "factor": [1.0]})
    r = run(
        ["-", "--D", str(D), "--t", str(T), "--stress", "gsa", "--second-order", "ULS"], dumps(m)
    )
    assert r.returncode == 0, r.stderr
    c = loads(r.stdout).tables["criteria"]
    names = c["criterion"].tolist()
    fy_row = [k for k, x in enumerate(names) if x.startswith("von Mises / fy")]
    assert fy_row and c["limit"][fy_row[0]] == 355.0
    so = names.index("von Mises stress, second order [MPa]")
    first = names.index("von Mises stress [MPa]")
    assert c["case"][so] == "ULS_2nd" and c["value"][so] > c["value"][first]
