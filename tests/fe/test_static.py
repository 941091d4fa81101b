"""Linear statics against closed-form beam results.

Sources: Roark's Formulas for Stress and Strain (8th ed.), Table 8.1 (beams)
and Table 10.1 (torsion); Timoshenko & Gere, Mechanics of Materials;
Gere & Timoshenko for shear deflection PL/(G As); slope-deflection method
for the fixed-base portal (e.g. Hibbeler, Structural Analysis, ch. 11).
All comparisons are to relative error < 1e-6.
"""

import numpy as np
import pytest

from cellwall.fe import Frame, LoadCase, generic_section, rhs, solve_static

TOL = 1e-6
L = 6.0
P = 25.0  # kN
W = 8.0  # kN/m


def cantilever(h, section, n=4, direction=(1.0, 0.0, 0.0), **kw):
    end = L * np.asarray(direction) / np.linalg.norm(direction)
    fr = h.line_frame((0, 0, 0), end, n, section, **kw)
    fr.fixed[0] = True
    return fr


def test_cantilever_tip_load_both_axes(h, section):
    """Roark T8.1 case 1a: tip deflection P L^3 / (3 E I), slope P L^2 / (2 E I)."""
    fr = cantilever(h, section)
    Pn = np.zeros((5, 6))
    Pn[-1, 2] = -P  # global Z = local z -> bending about local y (Iy)
    Pn[-1, 1] = P  # global Y = local y -> bending about local z (Iz)
    fr.load_cases = {"tip": LoadCase(nodal=Pn)}
    u = solve_static(fr)["tip"].displacements[-1]
    assert h.rel(u[2], -P * L**3 / (3 * h.E * section.Iy)) < TOL
    assert h.rel(u[1], P * L**3 / (3 * h.E * section.Iz)) < TOL
    # ry = -dw/dx = +P L^2 / (2 E Iy) for a downward load; rz = dv/dx
    assert h.rel(u[4], P * L**2 / (2 * h.E * section.Iy)) < TOL
    assert h.rel(u[5], P * L**2 / (2 * h.E * section.Iz)) < TOL
    assert section.Iy != pytest.approx(section.Iz)


def test_cantilever_udl_global_and_local(h, section):
    """Roark T8.1 case 2a: w L^4 / (8 E I) at the tip, root moment w L^2 / 2."""
    fr = cantilever(h, section)
    wg = np.tile([0.0, 0.0, -W], (4, 1))
    wl = np.tile([0.0, W, 0.0], (4, 1))  # local y = global Y for a beam along X
    fr.load_cases = {
        "g": LoadCase(member_uniform=wg),
        "l": LoadCase(member_uniform=wl, member_local=True),
    }
    r = solve_static(fr)
    assert h.rel(r["g"].displacements[-1, 2], -W * L**4 / (8 * h.E * section.Iy)) < TOL
    assert h.rel(r["l"].displacements[-1, 1], W * L**4 / (8 * h.E * section.Iz)) < TOL
    assert h.rel(r["g"].reactions[0, 2], W * L) < TOL
    assert h.rel(r["g"].reactions[0, 4], -W * L**2 / 2) < TOL  # moment about +Y


def simply_supported(h, section, n=2):
    fr = h.line_frame((0, 0, 0), (L, 0, 0), n, section)
    fr.fixed[0, [0, 1, 2, 3]] = True
    fr.fixed[-1, [1, 2]] = True
    return fr


def point_and_udl(fr):
    """Cases 'p' (P down at the middle node) and 'w' (w down on both elements)."""
    Pn = np.zeros((3, 6))
    Pn[1, 2] = -P
    fr.load_cases = {
        "p": LoadCase(nodal=Pn),
        "w": LoadCase(member_uniform=np.tile([0, 0, -W], (2, 1))),
    }
    return fr


def test_simply_supported_point_and_udl(h, section):
    """Roark T8.1 cases 1e / 2e: P L^3 / (48 E I) and 5 w L^4 / (384 E I) at midspan."""
    fr = simply_supported(h, section)
    r = solve_static(point_and_udl(fr))
    assert h.rel(r["p"].displacements[1, 2], -P * L**3 / (48 * h.E * section.Iy)) < TOL
    assert h.rel(r["w"].displacements[1, 2], -5 * W * L**4 / (384 * h.E * section.Iy)) < TOL
    assert h.rel(r["w"].reactions[[0, 2], 2], [W * L / 2, W * L / 2]) < TOL
    # end slope w L^3 / (24 E I)
    assert h.rel(r["w"].displacements[0, 4], W * L**3 / (24 * h.E * section.Iy)) < TOL


def test_fixed_fixed_point_and_udl(h, section):
    """Roark T8.1 cases 1d / 2d: P L^3/(192 EI), w L^4/(384 EI); end moments PL/8, wL^2/12."""
    fr = h.line_frame((0, 0, 0), (L, 0, 0), 2, section)
    fr.fixed[[0, 2]] = True
    r = solve_static(point_and_udl(fr))
    assert h.rel(r["p"].displacements[1, 2], -P * L**3 / (192 * h.E * section.Iy)) < TOL
    assert h.rel(r["w"].displacements[1, 2], -W * L**4 / (384 * h.E * section.Iy)) < TOL
    # hogging end moment: reaction moment at the left support about +Y is -wL^2/12
    assert h.rel(r["w"].reactions[0, 4], -W * L**2 / 12) < TOL
    assert h.rel(r["p"].reactions[2, 4], P * L / 8) < TOL


def test_propped_cantilever(h, section):
    """Roark T8.1 case 2c (fixed / simply supported, UDL): prop reaction 3wL/8,
    fixed-end moment wL^2/8; case 1c, mid point load: prop reaction 5P/16."""
    fr = h.line_frame((0, 0, 0), (L, 0, 0), 2, section)
    fr.fixed[0] = True
    fr.fixed[2, [1, 2]] = True
    Pn = np.zeros((3, 6))
    Pn[1, 2] = -P
    fr.load_cases = {
        "w": LoadCase(member_uniform=np.tile([0, 0, -W], (2, 1))),
        "p": LoadCase(nodal=Pn),
    }
    r = solve_static(fr)
    assert h.rel(r["w"].reactions[2, 2], 3 * W * L / 8) < TOL
    assert h.rel(r["w"].reactions[0, 2], 5 * W * L / 8) < TOL
    assert h.rel(r["w"].reactions[0, 4], -W * L**2 / 8) < TOL
    assert h.rel(r["p"].reactions[2, 2], 5 * P / 16) < TOL
    # midspan deflection 7 P L^3 / (768 E I)
    assert h.rel(r["p"].displacements[1, 2], -7 * P * L**3 / (768 * h.E * section.Iy)) < TOL


def test_axial_and_torsion(h, section):
    """Elementary bar and shaft: PL/(EA) and TL/(GJ) (Roark T10.1 for a closed section)."""
    fr = cantilever(h, section, n=3)
    Pn = np.zeros((4, 6))
    Pn[-1, 0] = 100.0
    Pn[-1, 3] = 7.0
    fr.load_cases = {"a": LoadCase(nodal=Pn)}
    r = solve_static(fr)["a"]
    assert h.rel(r.displacements[-1, 0], 100.0 * L / (h.E * section.A)) < TOL
    assert h.rel(r.displacements[-1, 3], 7.0 * L / (h.G * section.J)) < TOL
    # internal forces: N = +100 (tension), T = +7 in every element
    assert h.rel(-r.end_forces[:, 0], np.full(3, 100.0)) < TOL
    assert h.rel(r.end_forces[:, 9], np.full(3, 7.0)) < TOL


def test_skew_cantilever_along_111(h):
    """Cantilever along (1,1,1), square RHS (Iy = Iz), load -Z at the tip:
    axial part P_a L/(EA) plus transverse part P_t L^3/(3EI) (Roark T8.1 1a)."""
    sec = rhs(0.3, 0.01)
    d = np.ones(3) / np.sqrt(3.0)
    fr = cantilever(h, sec, n=3, direction=d)
    F = np.array([0.0, 0.0, -P])
    Pn = np.zeros((4, 6))
    Pn[-1, :3] = F
    fr.load_cases = {"a": LoadCase(nodal=Pn)}
    u = solve_static(fr)["a"].displacements[-1, :3]
    Fa = F @ d
    Ft = F - Fa * d
    expect = Fa * L / (h.E * sec.A) * d + Ft * L**3 / (3 * h.E * sec.Iy)
    assert h.rel(u, expect) < TOL


def test_l_shaped_grid_with_torsion(h):
    """Right-angled grid (Roark / Timoshenko & Gere bent cantilever): member a
    along X fixed at the root, member b along Y, load P at the free end:
    delta = P b^3/(3EI) + P a^3/(3EI) + P b^2 a/(GJ)."""
    sec = rhs(0.3, 0.01, 0.2)
    a, b = 4.0, 3.0
    nodes = np.array([[0, 0, 0], [a, 0, 0], [a, b, 0]], float)
    fixed = np.zeros((3, 6), bool)
    fixed[0] = True
    Pn = np.zeros((3, 6))
    Pn[2, 2] = -P
    fr = Frame(nodes, [[0, 1], [1, 2]], sec, fixed=fixed, load_cases={"p": LoadCase(nodal=Pn)})
    u = solve_static(fr)["p"].displacements
    EI = h.E * sec.Iy  # both members bend about their local y (local z = +Z)
    expect = P * b**3 / (3 * EI) + P * a**3 / (3 * EI) + P * b**2 * a / (h.G * sec.J)
    assert h.rel(u[2, 2], -expect) < TOL
    # twist of member a: rx = -P b a / (GJ)
    assert h.rel(u[1, 0 + 3], -P * b * a / (h.G * sec.J)) < TOL


def test_fixed_base_portal_sway(h):
    """Fixed-base portal, lateral load H at beam level (slope-deflection, e.g.
    Hibbeler, Structural Analysis): Delta = H h^3/(12 E Ic) (3k+2)/(6k+1),
    k = (Ib/Lb)/(Ic/h); axial deformation suppressed with a very large A."""
    Ic, Ib = 2.0e-4, 5.0e-4
    hc, Lb = 4.0, 6.0
    big = 1e4
    col = generic_section(A=big, Iy=Ic, Iz=Ic, J=1e-3)
    beam = generic_section(A=big, Iy=Ib, Iz=Ib, J=1e-3)
    nodes = np.array([[0, 0, 0], [0, 0, hc], [Lb, 0, hc], [Lb, 0, 0]], float)
    fixed = np.zeros((4, 6), bool)
    fixed[[0, 3]] = True
    fixed[[1, 2], 1] = True  # planar frame in XZ
    fixed[[1, 2], 3] = True
    fixed[[1, 2], 5] = True
    Hn = np.zeros((4, 6))
    Hn[1, 0] = 10.0
    fr = Frame(
        nodes,
        [[0, 1], [1, 2], [3, 2]],
        [col, beam],
        element_section=[0, 1, 0],
        fixed=fixed,
        load_cases={"h": LoadCase(nodal=Hn)},
    )
    u = solve_static(fr)["h"].displacements
    k = (Ib / Lb) / (Ic / hc)
    expect = 10.0 * hc**3 / (12 * h.E * Ic) * (3 * k + 2) / (6 * k + 1)
    assert h.rel(u[1, 0], expect) < TOL
    assert h.rel(u[2, 0], expect) < TOL


def test_tip_spring(h, section):
    """Cantilever on a tip spring k_s: delta = P / (3EI/L^3 + k_s) (springs in parallel)."""
    fr = cantilever(h, section)
    ks = 2000.0
    fr.springs = np.zeros((5, 6))
    fr.springs[-1, 2] = ks
    Pn = np.zeros((5, 6))
    Pn[-1, 2] = -P
    fr.load_cases = {"p": LoadCase(nodal=Pn)}
    r = solve_static(fr)["p"]
    d = -P / (3 * h.E * section.Iy / L**3 + ks)
    assert h.rel(r.displacements[-1, 2], d) < TOL
    assert h.rel(r.reactions[-1, 2], -ks * d) < TOL
    assert r.equilibrium()["relative_error"] < 1e-10


@pytest.mark.parametrize("chunked", [False, True])
def test_releases_turn_fixed_span_into_simple(h, section, chunked, monkeypatch):
    """Fixed-fixed span with ry, rz released at both outer ends behaves as
    simply supported (Roark T8.1 1e: P L^3 / (48 E I)); also with the element
    stiffness not kept and the end forces computed one element at a time."""
    if chunked:
        import cellwall.fe.static as static

        monkeypatch.setattr(static, "ELEMENT_STIFFNESS_KEEP", 0)
        monkeypatch.setattr(static, "FORCE_CHUNK", 1)
    fr = h.line_frame((0, 0, 0), (L, 0, 0), 2, section)
    fr.fixed[[0, 2]] = True
    rel = np.zeros((2, 12), bool)
    rel[0, [4, 5]] = True  # i-end of the first element
    rel[1, [10, 11]] = True  # j-end of the second element
    fr.releases = rel
    Pn = np.zeros((3, 6))
    Pn[1, 2] = -P
    Pn[1, 1] = P
    fr.load_cases = {
        "p": LoadCase(nodal=Pn),
        "w": LoadCase(member_uniform=np.tile([0, 0, -W], (2, 1))),
    }
    r = solve_static(fr)
    u = r["p"].displacements[1]
    assert h.rel(u[2], -P * L**3 / (48 * h.E * section.Iy)) < TOL
    assert h.rel(u[1], P * L**3 / (48 * h.E * section.Iz)) < TOL
    assert np.abs(r["p"].reactions[[0, 2]][:, [4, 5]]).max() < 1e-9
    assert h.rel(r["w"].displacements[1, 2], -5 * W * L**4 / (384 * h.E * section.Iy)) < TOL
    # released end forces are zero, including under member load
    assert np.abs(r["w"].end_forces[0, [4, 5]]).max() < 1e-9
    assert np.abs(r["w"].end_forces[1, [10, 11]]).max() < 1e-9
    # the midspan moment of the simple span, P L / 4 under the point load
    assert h.rel(abs(r["p"].end_forces[0, 10]), P * L / 4) < TOL


def test_self_weight_simply_supported(h, section):
    """Gravity (0,0,-1): w = A rho g; reactions wL/2, midspan 5wL^4/(384EI) (Roark T8.1 2e)."""
    fr = simply_supported(h, section)
    fr.load_cases = {"sw": LoadCase(gravity=(0, 0, -1))}
    r = solve_static(fr)["sw"]
    w = section.A * 7850.0 * 9.81 / 1000.0  # kN/m
    assert h.rel(r.reactions[[0, 2], 2], [w * L / 2, w * L / 2]) < TOL
    assert h.rel(r.displacements[1, 2], -5 * w * L**4 / (384 * h.E * section.Iy)) < TOL
    eq = r.equilibrium()
    assert h.rel(eq["applied"][2], -w * L) < TOL
    assert eq["relative_error"] < 1e-10


def test_factored_combination(h, section):
    """Combination 1.35 G + 1.5 Q of a tip load and a UDL on a cantilever:
    1.35 P L^3/(3EI) + 1.5 w L^4/(8EI) (Roark T8.1 1a + 2a, superposition)."""
    fr = cantilever(h, section)
    Pn = np.zeros((5, 6))
    Pn[-1, 2] = -P
    fr.load_cases = {
        "G": LoadCase(nodal=Pn),
        "Q": LoadCase(member_uniform=np.tile([0, 0, -W], (4, 1))),
    }
    fr.combinations = {"ULS": {"G": 1.35, "Q": 1.5}}
    r = solve_static(fr)
    EI = h.E * section.Iy
    expect = -(1.35 * P * L**3 / (3 * EI) + 1.5 * W * L**4 / (8 * EI))
    assert h.rel(r["ULS"].displacements[-1, 2], expect) < TOL
    assert h.rel(r["ULS"].reactions[0, 2], 1.35 * P + 1.5 * W * L) < TOL
    assert r["ULS"].equilibrium()["relative_error"] < 1e-10


def test_timoshenko_cantilever(h):
    """Timoshenko beam tip deflection P L^3/(3EI) + P L/(G As) (Timoshenko & Gere)."""
    sec = rhs(0.6, 0.02, 0.4)
    Ls = 2.0  # short, so shear deflection matters
    fr = h.line_frame((0, 0, 0), (Ls, 0, 0), 3, sec, timoshenko=True)
    fr.fixed[0] = True
    Pn = np.zeros((4, 6))
    Pn[-1, 2] = -P
    Pn[-1, 1] = P
    fr.load_cases = {"p": LoadCase(nodal=Pn)}
    u = solve_static(fr)["p"].displacements[-1]
    ez = P * Ls**3 / (3 * h.E * sec.Iy) + P * Ls / (h.G * sec.Asz)
    ey = P * Ls**3 / (3 * h.E * sec.Iz) + P * Ls / (h.G * sec.Asy)
    assert h.rel(u[2], -ez) < TOL
    assert h.rel(u[1], ey) < TOL
    assert P * Ls / (h.G * sec.Asz) > 0.05 * ez  # the shear term is not negligible


def test_logan_example_5_8_space_frame():
    """Logan, A First Course in the Finite Element Method, 4th ed., Example 5.8
    (kip, in): three fixed members meeting at node 1, Fy = -50 kip, Mx = -1000
    kip-in. Published node-1 displacements: 7.098e-5, -0.014, -2.352e-3 in;
    -3.996e-3, 1.78e-5, -1.033e-4 rad. Compared to half a unit in the last
    published digit."""
    from cellwall.fe import Material

    nodes = np.array([[0, 0, 0], [-100, 0, 0], [0, 0, -100], [0, -100, 0]], float)
    fixed = np.zeros((4, 6), bool)
    fixed[1:] = True
    Pn = np.zeros((4, 6))
    Pn[0, 1] = -50.0
    Pn[0, 3] = -1000.0
    sec = generic_section(A=10.0, Iy=100.0, Iz=100.0, J=50.0)
    fr = Frame(
        nodes,
        [[1, 0], [2, 0], [3, 0]],
        sec,
        material=Material(E=30000.0, G=10000.0),
        fixed=fixed,
        load_cases={"a": LoadCase(nodal=Pn)},
    )
    u = solve_static(fr)["a"].displacements[0]
    published = [7.098e-5, -0.014, -2.352e-3, -3.996e-3, 1.78e-5, -1.033e-4]
    half_unit = [0.0005e-5, 0.0005, 0.0005e-3, 0.0005e-3, 0.005e-5, 0.0005e-4]
    for got, exp, tol in zip(u, published, half_unit, strict=True):
        assert abs(got - exp) <= tol, (got, exp)
