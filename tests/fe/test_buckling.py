"""Euler buckling of a column, P_cr = pi^2 E I / (K L)^2 (Timoshenko & Gere,
Theory of Elastic Stability, 2nd ed., ch. 2): K = 1 pinned-pinned, 2
fixed-free, 0.5 fixed-fixed, 0.699156 fixed-pinned (root of tan(kL) = kL,
kL = 4.493409457909064)."""

import warnings

import numpy as np
import pytest

from cellwall.fe import (
    Frame,
    LoadCase,
    RepeatedFactorWarning,
    linear_buckling,
    rhs,
    subdivide,
)

L = 5.0
SEC = rhs(0.3, 0.008, 0.2)  # Iz < Iy: the weak axis governs
K_FIXED_PINNED = np.pi / 4.493409457909064


def column(condition: str, n_lines: int = 1) -> Frame:
    nodes = np.array([[0, 0, 0], [0, 0, L]], float)
    fixed = np.zeros((2, 6), bool)
    if condition == "pinned-pinned":
        fixed[0, [0, 1, 2, 5]] = True  # rz = torsion of a vertical column
        fixed[1, [0, 1]] = True
    elif condition == "fixed-free":
        fixed[0] = True
    elif condition == "fixed-fixed":
        fixed[0] = True
        fixed[1, [0, 1, 3, 4, 5]] = True
    elif condition == "fixed-pinned":
        fixed[0] = True
        fixed[1, [0, 1]] = True
    P = np.zeros((2, 6))
    P[1, 2] = -1.0  # unit compression
    return Frame(nodes, [[0, 1]], SEC, fixed=fixed, load_cases={"P": LoadCase(nodal=P)})


K_FACTOR = {
    "pinned-pinned": 1.0,
    "fixed-free": 2.0,
    "fixed-fixed": 0.5,
    "fixed-pinned": K_FIXED_PINNED,
}


def euler(condition: str) -> float:
    return np.pi**2 * 210e6 * SEC.Iz / (K_FACTOR[condition] * L) ** 2


@pytest.mark.parametrize("condition", list(K_FACTOR))
def test_euler_column_8_elements(condition):
    fr = subdivide(column(condition), 8).frame
    res = linear_buckling(fr, "P", n_modes=3)
    err = abs(res.factors[0] - euler(condition)) / euler(condition)
    assert err < 1e-3, err
    # mode shape: lateral (local y = global Y for a vertical member, weak axis Iz)
    mode = res.modes[0]
    assert np.abs(mode[:, 1]).max() == pytest.approx(1.0)
    assert np.abs(mode[:, 0]).max() < 1e-6


@pytest.mark.parametrize("condition", list(K_FACTOR))
def test_euler_convergence_with_subdivision(condition):
    """Error falls monotonically with k elements per member (h^4-type convergence)."""
    errs = []
    for k in (2, 4, 8, 16):
        lam = linear_buckling(subdivide(column(condition), k).frame, "P", n_modes=2).factors[0]
        errs.append(abs(lam - euler(condition)) / euler(condition))
    print(condition, [f"{e:.2e}" for e in errs])
    assert all(b < a for a, b in zip(errs[:-1], errs[1:], strict=True))
    assert errs[2] < 1e-3 and errs[3] < 1e-4


def test_second_factor_strong_axis():
    """Pinned-pinned: the strong-axis factor pi^2 E Iy / L^2 also appears."""
    fr = subdivide(column("pinned-pinned"), 16).frame
    lam = linear_buckling(fr, "P", n_modes=4).factors
    strong = np.pi**2 * 210e6 * SEC.Iy / L**2
    assert np.min(np.abs(lam - strong)) / strong < 1e-4


def test_repeated_factors_warn():
    """A square section has equal factors about both axes -> warning."""
    fr = subdivide(column("pinned-pinned"), 8).frame
    fr.sections = [rhs(0.3, 0.008)]
    with pytest.warns(RepeatedFactorWarning):
        res = linear_buckling(fr, "P", n_modes=2)
    assert res.factors[1] / res.factors[0] - 1 < 1e-6


def test_subdivide_keeps_map_and_loads():
    base = column("fixed-free")
    base.load_cases["w"] = LoadCase(member_uniform=np.array([[1.0, 0.0, 0.0]]))
    rf = subdivide(base, 4)
    assert rf.frame.n_elements == 4 and rf.frame.n_nodes == 5
    assert rf.element_line.tolist() == [0, 0, 0, 0]
    assert rf.line_nodes.tolist() == [[0, 2, 3, 4, 1]]
    assert np.allclose(rf.frame.nodes[rf.line_nodes[0], 2], np.linspace(0, L, 5))
    assert rf.frame.load_cases["w"].member_uniform.shape == (4, 3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        subdivide(base, 1)


def test_subdivisions_option_matches_refined_frame():
    """linear_buckling(subdivisions=k) equals solving subdivide(frame, k)."""
    base = column("fixed-pinned")
    a = linear_buckling(base, "P", n_modes=2, subdivisions=8)
    b = linear_buckling(subdivide(base, 8).frame, "P", n_modes=2)
    assert np.allclose(a.factors, b.factors, rtol=1e-9)
    assert a.refined is not None and a.modes.shape[1] == a.refined.frame.n_nodes
    assert abs(a.factors[0] - euler("fixed-pinned")) / euler("fixed-pinned") < 1e-3


def test_pinned_column_by_member_end_releases():
    """Both nodes fully fixed except the axial DOF at the top; the member has
    ry, rz released at both ends, so it is pinned-pinned (K = 1). The released
    ends carry the condensed geometric stiffness; with 8 pieces the error is
    below 0.1 % (Timoshenko & Gere, pi^2 E I / L^2)."""
    fixed = np.ones((2, 6), bool)
    fixed[1, 2] = False
    rel = np.zeros((1, 12), bool)
    rel[0, [4, 5, 10, 11]] = True
    P = np.zeros((2, 6))
    P[1, 2] = -1.0
    fr = Frame(
        [[0, 0, 0], [0, 0, L]],
        [[0, 1]],
        SEC,
        fixed=fixed,
        releases=rel,
        load_cases={"P": LoadCase(nodal=P)},
    )
    lam = linear_buckling(fr, "P", n_modes=2, subdivisions=8).factors[0]
    assert abs(lam - euler("pinned-pinned")) / euler("pinned-pinned") < 1e-3
