"""Von Mises (thesis 7.6.1) and internal forces checked by hand, on the RHS 400 x 200 x 12
whose section values are derived by hand in test_sections.py (imported from there)."""

import numpy as np
import pytest

from cellwall.fe import Frame, LoadCase, internal_forces, rhs, solve_static, von_mises

from .test_sections import AM, IY, IZ, A, J  # noqa: F401  (the hand-derived values)


def cantilever(tip):
    """One element, L = 2 m along X, fixed at node 0, tip load (6,) at node 1."""
    P = np.zeros((2, 6))
    P[1] = tip
    fixed = np.zeros((2, 6), bool)
    fixed[0] = True
    fr = Frame(
        [[0, 0, 0], [2, 0, 0]],
        [[0, 1]],
        rhs(0.4, 0.012, 0.2),
        fixed=fixed,
        load_cases={"p": LoadCase(nodal=P)},
    )
    return fr, solve_static(fr)["p"]


def test_von_mises_axial_bending_shear_by_hand():
    """Root of the cantilever: N = 100 kN, Vz = 10 kN, My = -20 kNm (an upward
    tip load: tension at the bottom, -z).
    Bottom corner (point 4): sigma = 100/A + 20*0.2/Iy = 7233.796 + 13936.05 kN/m2;
    thin-walled corner shear tau = Vz * (b h / 4) / Iy = 10*0.018236/Iy kN/m2."""
    fr, r = cantilever([100.0, 0, 10.0, 0, 0, 0])
    sig = 100 / A + 20 * 0.2 / IY
    tau = 10 * (0.188 * 0.388 / 4) / IY
    vm = von_mises(fr, r, stations=3)
    assert vm.max[0] == pytest.approx(np.sqrt(sig**2 + 3 * tau**2) / 1000, rel=1e-10)
    assert vm.station[0] == 0 and vm.point[0] in (4, 6)
    # mid-web (point 7, y = +B/2, z = 0): sigma = N/A, tau = Vz (b h/4 + h^2/8)/Iy
    tau_web = 10 * (0.188 * 0.388 / 4 + 0.388**2 / 8) / IY
    assert vm.values[0, 0, 7] == pytest.approx(
        np.sqrt((100 / A) ** 2 + 3 * tau_web**2) / 1000, rel=1e-10
    )
    # free end: only N and Vz remain
    assert vm.values[0, 2, 1] == pytest.approx(100 / A / 1000, rel=1e-10)
    gsa = von_mises(fr, r, stations=3, convention="gsa")
    assert gsa.max[0] == pytest.approx(np.sqrt(sig**2 + 3 * (10 / 0.009216) ** 2) / 1000, rel=1e-10)


def test_von_mises_torsion_bredt():
    """Pure torsion T = 5 kNm: tau = T/(2 Am t) = 5/(2*0.072944*0.012); vm = sqrt(3) tau."""
    fr, r = cantilever([0, 0, 0, 5.0, 0, 0])
    tau = 5 / (2 * AM * 0.012)
    vm = von_mises(fr, r)
    assert np.allclose(vm.values, np.sqrt(3) * tau / 1000, rtol=1e-10)
    assert np.allclose(von_mises(fr, r, convention="gsa").values, 0, atol=1e-9)


def test_von_mises_weak_axis_bending():
    """Tip Fy = 4 kN: root Mz = +8 kNm; sigma at y = -B/2 is +8*0.1/Iz; mid-flange
    thin-walled shear Vy (b h/4 + b^2/8)/Iz."""
    fr, r = cantilever([0, 4.0, 0, 0, 0, 0])
    vm = von_mises(fr, r, stations=2)
    sig = 8 * 0.1 / IZ
    tau_c = 4 * (0.188 * 0.388 / 4) / IZ
    assert vm.values[0, 0, 2] == pytest.approx(np.sqrt(sig**2 + 3 * tau_c**2) / 1000, rel=1e-10)
    tau_f = 4 * (0.188 * 0.388 / 4 + 0.188**2 / 8) / IZ
    assert vm.values[0, 0, 1] == pytest.approx(np.sqrt(3) * tau_f / 1000, rel=1e-10)


def test_internal_forces_under_udl():
    """Cantilever with UDL w downward: Vz(s) = -w (L - s), My(s) = w (L - s)^2 / 2
    (hogging, tension at +z); the j-end value equals +end_forces[:, 6:]."""
    w, L = 3.0, 2.0
    fixed = np.zeros((2, 6), bool)
    fixed[0] = True
    fr = Frame(
        [[0, 0, 0], [L, 0, 0]],
        [[0, 1]],
        rhs(0.4, 0.012, 0.2),
        fixed=fixed,
        load_cases={"w": LoadCase(member_uniform=[[0, 0, -w]])},
    )
    r = solve_static(fr)["w"]
    f = internal_forces(r, np.array([0.0, 0.25, 0.5, 1.0]))[0]
    s = np.array([0.0, 0.25, 0.5, 1.0]) * L
    assert np.allclose(f[:, 2], -w * (L - s), atol=1e-10)
    assert np.allclose(f[:, 4], w * (L - s) ** 2 / 2, atol=1e-10)
    assert np.allclose(f[-1], r.end_forces[0, 6:], atol=1e-10)
    vm = von_mises(fr, r)
    assert vm.station[0] == 0 and vm.point[0] in (0, 1, 2)  # tension at the top, root
