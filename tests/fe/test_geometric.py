"""Full consistent geometric stiffness: lateral-torsional, beam-column and
sway buckling against closed forms.

Sources: Timoshenko & Gere, Theory of Elastic Stability, 2nd ed. (1961):
lateral buckling of a simply supported (fork) beam under uniform moment,
M_cr = (pi/L) sqrt(E Iz G J (1 + pi^2 E Iw / (G J L^2))) (sec. 6.2); of a
cantilever under a tip load at the centroid, P_cr = 4.0126 sqrt(E Iz G J)/L^2
(Prandtl, sec. 6.3); a doubly symmetric beam-column under axial load P and
uniform moment M, M^2 = i_p^2 (P_z - P)(P_T - P) with i_p^2 = (Iy + Iz)/A,
P_z = pi^2 E Iz / L^2 and P_T = (G J + pi^2 E Iw / L^2) / i_p^2 (sec. 6.3,
also Trahair, Flexural-Torsional Buckling of Structures, eq. 6.8). Sway
portal with fixed bases and equal knee loads: kh / tan(kh) = -6 (Ib/Lb) / (Ic/h),
k^2 = P / (E Ic) (the sway alignment-chart equation with G_base = 0).
"""

import numpy as np
import pytest
from scipy.optimize import brentq

from cellwall.fe import (
    BucklingError,
    Frame,
    LoadCase,
    RepeatedFactorWarning,
    generic_section,
    geometric_stiffness,
    geometric_stiffness_full,
    linear_buckling,
    rhs,
)

E, G = 210e6, 210e6 / 2.6
RHS_DEEP = rhs(0.8, 0.008, 0.15)  # RHS 800x150x8: D along local z (strong axis Iy)
# I-like section with the properties of an IPE 300 (A, Iy, Iz, J, Iw of the tables)
I_SEC = generic_section(53.8e-4, 8356e-8, 604e-8, 20.1e-8, Iw=125.9e-9)


def straight_beam(x, sec, fixed, load_cases) -> Frame:
    """Elements between consecutive nodes at x along the global x axis."""
    n = len(x) - 1
    return Frame(
        np.c_[x, 0 * x, 0 * x],
        np.c_[np.arange(n), np.arange(1, n + 1)],
        sec,
        fixed=fixed,
        load_cases=load_cases,
    )


def fork_beam(sec, L, n, M=0.0, P=0.0):
    """Beam along global X (local z = Z): fork supports (uy, uz, rx fixed at both
    ends, ux at node 0), end moments M about local y (uniform), axial compression P."""
    x = np.linspace(0, L, n + 1)
    fixed = np.zeros((n + 1, 6), bool)
    fixed[0, [0, 1, 2, 3]] = True
    fixed[-1, [1, 2, 3]] = True
    loads = np.zeros((n + 1, 6))
    loads[0, 4], loads[-1, 4] = M, -M
    loads[-1, 0] = -P
    return straight_beam(x, sec, fixed, {"c": LoadCase(nodal=loads)})


def m_cr(sec, L):
    return (np.pi / L) * np.sqrt(
        E * sec.Iz * G * sec.J * (1 + np.pi**2 * E * sec.Iw / (G * sec.J * L**2))
    )


def test_full_equals_axial_without_moments():
    """Element level: with axial force only the full matrix is the textbook one."""
    L = np.array([3.0, 4.5])
    A, Iy, Iz = np.array([0.01, 0.02]), np.array([2e-4, 5e-4]), np.array([1e-4, 3e-4])
    N = np.array([-100.0, 50.0])
    f = np.zeros((2, 12))
    f[:, 0], f[:, 6] = -N, N
    a = geometric_stiffness(L, N, A, Iy, Iz)
    b = geometric_stiffness_full(L, f, A, Iy, Iz)
    assert np.abs(a - b).max() < 1e-12 * np.abs(a).max()


@pytest.mark.parametrize(
    "name, sec, L", [("RHS 800x150x8", RHS_DEEP, 8.0), ("I (IPE 300)", I_SEC, 6.0)]
)
def test_lateral_torsional_buckling_uniform_moment(name, sec, L):
    ref = m_cr(sec, L)
    errs = {}
    for n in (4, 8, 16, 32):
        lam = linear_buckling(fork_beam(sec, L, n, M=1.0), "c", n_modes=2).factors[0]
        errs[n] = (lam - ref) / ref
    print(f"LTB {name}: M_cr = {ref:.2f} kNm;", {n: f"{e:+.2e}" for n, e in errs.items()})
    assert abs(errs[16]) < 5e-3
    e = [abs(v) for v in errs.values()]
    assert all(b < a for a, b in zip(e[:-1], e[1:], strict=True))
    assert abs(errs[32]) < 1e-3


def test_axial_option_misses_lateral_torsional_buckling():
    """Pure bending has no axial force: the axial-only matrix is zero -> clear error."""
    with pytest.raises(BucklingError, match="no compression"):
        linear_buckling(fork_beam(RHS_DEEP, 8.0, 8, M=1.0), "c", geometric="axial")


def test_no_compression_no_bending_is_a_clear_error():
    fr = fork_beam(RHS_DEEP, 8.0, 4)
    fr.load_cases["c"].nodal[-1, 0] = 10.0  # tension only: Kg is not zero but positive
    with pytest.raises(BucklingError, match="no positive buckling factor"):
        linear_buckling(fr, "c")
    fr.load_cases["c"].nodal[:] = 0.0
    with pytest.raises(BucklingError, match="zero geometric stiffness"):
        linear_buckling(fr, "c")


def test_prandtl_cantilever_tip_load():
    sec, L = RHS_DEEP, 6.0
    ref = 4.0126 * np.sqrt(E * sec.Iz * G * sec.J) / L**2
    errs = {}
    for n in (4, 8, 16, 32):
        x = np.linspace(0, L, n + 1)
        fixed = np.zeros((n + 1, 6), bool)
        fixed[0] = True
        P = np.zeros((n + 1, 6))
        P[-1, 2] = -1.0
        fr = straight_beam(x, sec, fixed, {"c": LoadCase(nodal=P)})
        lam = linear_buckling(fr, "c", n_modes=2).factors[0]
        errs[n] = (lam - ref) / ref
    print(f"Prandtl: P_cr = {ref:.2f} kN;", {n: f"{e:+.2e}" for n, e in errs.items()})
    assert abs(errs[16]) < 5e-3


@pytest.mark.parametrize("sec, L, ratio", [(RHS_DEEP, 8.0, 0.3), (I_SEC, 6.0, 0.6)])
def test_beam_column_interaction(sec, L, ratio):
    """P and M grow together (factor lam): lam^2 M^2 = i_p^2 (P_z - lam P)(P_T - lam P)."""
    ip2 = (sec.Iy + sec.Iz) / sec.A
    Pz = np.pi**2 * E * sec.Iz / L**2
    PT = (G * sec.J + np.pi**2 * E * sec.Iw / L**2) / ip2
    M = m_cr(sec, L)
    P = ratio * Pz  # load ratio P/P_z at lam = 1 before the moment's share
    a, b, c = M**2 - ip2 * P**2, ip2 * P * (Pz + PT), -ip2 * Pz * PT
    lam_ref = (-b + np.sqrt(b * b - 4 * a * c)) / (2 * a)
    fr = fork_beam(sec, L, 16, M=M, P=P)
    full = linear_buckling(fr, "c", n_modes=2).factors[0]
    axial = linear_buckling(fr, "c", n_modes=2, geometric="axial").factors[0]
    print(f"beam-column: lam ref {lam_ref:.4f}, full {full:.4f}, axial-only {axial:.4f}")
    assert abs(full - lam_ref) / lam_ref < 5e-3
    assert full < axial  # the axial-only matrix overestimates a member in bending


def portal(n, H=0.0, planar=True, h=6.0, Lb=8.0):
    """Fixed-base portal in the XZ plane, RHS 800x150x8 columns (strong axis in
    the plane), RHS 600x200x10 beam, unit knee loads, horizontal knee load H."""
    col, beam = RHS_DEEP, rhs(0.6, 0.01, 0.2)
    pts = [[0, 0, 0], [0, 0, h], [Lb, 0, h], [Lb, 0, 0]]
    nodes, el, sec_of = [np.array(pts[0], float)], [], []
    for s, (a, b) in enumerate([(0, 1), (1, 2), (2, 3)]):
        t = np.linspace(0, 1, n + 1)[1:, None]
        seg = np.array(pts[a]) * (1 - t) + np.array(pts[b]) * t
        base = len(nodes) - 1
        nodes.extend(seg)
        el.extend([(base + k, base + k + 1) for k in range(n)])
        sec_of.extend([0 if s != 1 else 1] * n)
    nodes = np.array(nodes)
    nn = len(nodes)
    fixed = np.zeros((nn, 6), bool)
    fixed[[0, nn - 1]] = True
    if planar:
        fixed[:, [1, 3, 5]] = True
    P = np.zeros((nn, 6))
    P[n, 2] = P[2 * n, 2] = -1.0
    P[n, 0] = H
    return Frame(
        nodes,
        np.array(el),
        [col, beam],
        element_section=np.array(sec_of),
        fixed=fixed,
        load_cases={"c": LoadCase(nodal=P)},
    ), (col, beam, h, Lb)


def test_sway_portal():
    """In the plane: the sway closed form; moments in the plane do not change the
    in-plane factor (full = axial-only). Free out of the plane, with the columns bent
    about their strong axis by H = P, the full factor converges (16 vs 32 elements per
    member) and differs from the axial-only one (printed)."""
    fr, (col, beam, h, Lb) = portal(16)
    r = 6 * (beam.Iy / Lb) / (col.Iy / h)
    kh = brentq(lambda x: x / np.tan(x) + r, np.pi / 2 + 1e-9, np.pi - 1e-9)
    ref = kh**2 * E * col.Iy / h**2
    lam = linear_buckling(fr, "c", n_modes=1).factors[0]
    assert abs(lam - ref) / ref < 5e-3
    frH, _ = portal(16, H=0.2)
    full = linear_buckling(frH, "c", n_modes=1).factors[0]
    axial = linear_buckling(frH, "c", n_modes=1, geometric="axial").factors[0]
    assert abs(full - axial) / axial < 1e-6
    fr3, _ = portal(16, H=1.0, planar=False)
    full3 = linear_buckling(fr3, "c", n_modes=1).factors[0]
    axial3 = linear_buckling(fr3, "c", n_modes=1, geometric="axial").factors[0]
    full32 = linear_buckling(portal(32, H=1.0, planar=False)[0], "c", n_modes=1).factors[0]
    print(
        f"sway portal: closed form {ref:.0f} kN, planar {lam:.0f}; with H = P free "
        f"out of the plane: full {full3:.1f} (32 el. {full32:.1f}), axial-only {axial3:.1f} "
        f"({axial3 / full3 - 1:+.1%})"
    )
    assert abs(full32 - full3) / full32 < 5e-3
    assert abs(full3 - axial3) / axial3 > 1e-3  # the moments matter out of the plane


def test_curved_bar_lateral_buckling_under_uniform_moment():
    """A quarter-circle bar of straight elements (kinked joints carrying moments), fork
    ends, uniform in-plane moment M: Timoshenko & Gere ch. 7 (lateral buckling of a
    curved bar with a circular axis), M_cr = EI/(2R) [-(1 + k) +- sqrt((1 - k)^2 +
    4 k pi^2 / alpha^2)], k = GJ / EI, EI the out-of-plane stiffness. Both signs of M
    are checked: the end terms of the element make the joints consistent."""
    sec = rhs(0.15, 0.008, 0.8)  # D along local z (out of the plane), B in the plane
    R, alpha = 10.0, np.pi / 2
    EI = E * sec.Iy
    k = G * sec.J / EI
    root = np.sqrt((1 - k) ** 2 + 4 * k * np.pi**2 / alpha**2)
    ref = {1.0: EI / (2 * R) * (root - (1 + k)), -1.0: EI / (2 * R) * (root + (1 + k))}

    def arch(n, M):
        phi = np.linspace(0, alpha, n + 1)
        fixed = np.zeros((n + 1, 6), bool)
        fixed[0, [0, 1, 2, 4]] = True  # pinned, twist (about the tangent, global Y) fixed
        fixed[-1, [0, 2, 3]] = True  # roller along Y, twist (about global X) fixed
        P = np.zeros((n + 1, 6))
        P[0, 5], P[-1, 5] = M, -M
        return Frame(
            np.c_[R * np.cos(phi), R * np.sin(phi), 0 * phi],
            np.c_[np.arange(n), np.arange(1, n + 1)],
            sec,
            fixed=fixed,
            load_cases={"c": LoadCase(nodal=P)},
        )

    for M, want in ref.items():
        errs = {}
        for n in (8, 32, 128):
            lam = linear_buckling(arch(n, M), "c", n_modes=1).factors[0]
            errs[n] = (lam - want) / want
        print(
            f"curved bar, M {M:+.0f}: M_cr {want:.1f} kNm;",
            {n: f"{e:+.1e}" for n, e in errs.items()},
        )
        assert abs(errs[32]) < 5e-3 and abs(errs[128]) < 1e-4


def test_shaft_under_end_torque():
    """Pinned shaft under an end torque T (nodal moments act as semitangential torques,
    conjugate to the rotation-vector DOFs). With q = v + i w the continuous problem is
    EI q'''' - i T q''' = 0, q = 0 and EI q'' - i (T/2) q' = 0 at both ends (Ziegler,
    Principles of Structural Stability, semitangential torque); its first root is
    mu = T L / EI with mu + 2 atan(mu / 6) = 2 pi (mu = 4.9113)."""
    sec, L = rhs(0.3, 0.01), 10.0
    mu = brentq(lambda m: m + 2 * np.arctan(m / 6) - 2 * np.pi, 3.0, 6.0)
    ref = mu * E * sec.Iy / L
    n = 32
    x = np.linspace(0, L, n + 1)
    fixed = np.zeros((n + 1, 6), bool)
    fixed[0, [0, 1, 2, 3]] = True
    fixed[-1, [1, 2]] = True
    P = np.zeros((n + 1, 6))
    P[-1, 3] = 1.0
    fr = straight_beam(x, sec, fixed, {"t": LoadCase(nodal=P)})
    with pytest.warns(RepeatedFactorWarning):  # square section: two equal modes
        lam = linear_buckling(fr, "t", n_modes=2).factors[0]
    assert abs(lam - ref) / ref < 1e-3


def test_arpack_failure_is_retried_then_a_clear_error(monkeypatch):
    import scipy.sparse.linalg as sla

    real = sla.eigsh
    calls = []

    def flaky(*a, **kw):
        calls.append(kw.get("ncv"))
        if len(calls) == 1:
            raise sla.ArpackError(-9)  # "Starting vector is zero"
        return real(*a, **kw)

    monkeypatch.setattr(sla, "eigsh", flaky)
    fr = fork_beam(RHS_DEEP, 8.0, 8, M=1.0)
    lam = linear_buckling(fr, "c", n_modes=1).factors[0]
    assert len(calls) == 2 and calls[1] > calls[0]  # retried with more Lanczos vectors
    assert abs(lam - m_cr(RHS_DEEP, 8.0)) / m_cr(RHS_DEEP, 8.0) < 1e-2

    def broken(*a, **kw):
        raise sla.ArpackNoConvergence("no convergence", np.zeros(0), np.zeros((0, 0)))

    monkeypatch.setattr(sla, "eigsh", broken)
    with pytest.raises(BucklingError, match="failed after 3 attempts"):
        linear_buckling(fr, "c", n_modes=1)
