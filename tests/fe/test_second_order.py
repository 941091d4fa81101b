"""Second-order analysis against closed forms (Timoshenko & Gere, Theory of
Elastic Stability, 2nd ed., sec. 1.11 and 1.12): a cantilever column under
axial P and tip load H has the tip deflection
delta = H L^3 / (3 E I) * 3 (tan kL - kL) / (kL)^3, k = sqrt(P / E I);
a pinned column with a sinusoidal imperfection of amplitude e0 deflects
further by e0 (P/P_E) / (1 - P/P_E)."""

import numpy as np
import pytest

from cellwall.fe import (
    Frame,
    LoadCase,
    SecondOrderError,
    linear_buckling,
    mode_imperfection,
    rhs,
    second_order,
)

E = 210e6
SEC = rhs(0.3, 0.008, 0.2)  # local y = global Y for a vertical column: Iz bends in Y
L = 5.0


def column(n, P, H=0.0, pinned=False):
    z = np.linspace(0, L, n + 1)
    fixed = np.zeros((n + 1, 6), bool)
    if pinned:
        fixed[0, [0, 1, 2, 5]] = True
        fixed[-1, [0, 1]] = True
    else:
        fixed[0] = True
    F = np.zeros((n + 1, 6))
    F[-1, 2] = -P
    F[-1, 1] = H
    return Frame(
        np.c_[0 * z, 0 * z, z],
        np.c_[np.arange(n), np.arange(1, n + 1)],
        SEC,
        fixed=fixed,
        load_cases={"P": LoadCase(nodal=F)},
    )


@pytest.mark.parametrize("geometric", ["full", "axial"])
def test_cantilever_column_tip_deflection(geometric):
    EI = E * SEC.Iz
    Pcr = np.pi**2 * EI / (4 * L**2)
    P, H = 0.6 * Pcr, 10.0
    kL = np.sqrt(P / EI) * L
    ref = H * L**3 / (3 * EI) * 3 * (np.tan(kL) - kL) / kL**3
    errs = {}
    for n in (4, 8, 16, 32):
        r = second_order(column(n, P, H), "P", geometric=geometric)
        errs[n] = (r.result.displacements[n, 1] - ref) / ref
        if n == 16:
            hist, amp = r.changes, r.amplification
    print(
        f"cantilever P = 0.6 P_cr ({geometric}): tip error by elements",
        {n: f"{e:+.1e}" for n, e in errs.items()},
        "; iteration changes at 16:",
        [f"{c:.0e}" for c in hist],
        f"; amplification {amp:.3f}",
    )
    assert abs(errs[16]) < 1e-2
    assert abs(amp - ref / (H * L**3 / (3 * EI))) < 1e-2 * amp
    assert hist[-1] < 1e-8


def test_load_above_critical_is_an_error():
    Pcr = np.pi**2 * E * SEC.Iz / (4 * L**2)
    with pytest.raises(SecondOrderError, match="critical"):
        second_order(column(8, 1.2 * Pcr, 10.0), "P")


def test_mode_imperfection_amplified():
    """Pinned column, imperfection = mode 1 scaled to e0 = L/300."""
    n = 16
    PE = np.pi**2 * E * SEC.Iz / L**2
    P = 0.5 * PE
    fr = column(n, P, pinned=True)
    b = linear_buckling(fr, "P", n_modes=1)
    e0 = L / 300
    imp = mode_imperfection(b, 1, e0)
    assert np.abs(imp).max() == pytest.approx(e0)
    r = second_order(fr, "P", imperfection=imp, critical_factor=float(b.factors[0]))
    mid = np.argmin(np.abs(fr.nodes[:, 2] - L / 2))
    ref = e0 * (P / PE) / (1 - P / PE)
    got = abs(r.result.displacements[mid, 1])
    assert abs(got - ref) / ref < 1e-2, (got, ref)
