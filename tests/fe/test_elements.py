"""Element matrices: symmetry, rigid-body modes, condensation and Kg.

Sources: Przemieniecki, Theory of Matrix Structural Analysis (1968), eq. 5.116
(3D beam, shear-deformable) and McGuire, Gallagher & Ziemian, Matrix
Structural Analysis, 2nd ed., eq. 9.19 (geometric stiffness); the condensed
pinned-fixed beam stiffness 3EI/L^3, 3EI/L^2, 3EI/L (e.g. Kassimali,
Matrix Analysis of Structures, Table 7.1, MT = 1).
"""

import numpy as np
import pytest

from cellwall.fe import geometric_stiffness, local_stiffness, uniform_load_vector
from cellwall.fe.elements import apply_condensation, condensation_matrices

E, G = 210e6, 210e6 / 2.6
L = np.array([3.0, 4.5])
A = np.array([0.01, 0.02])
IY = np.array([2e-4, 5e-4])
IZ = np.array([1e-4, 3e-4])
J = np.array([1.5e-4, 4e-4])


def rigid_modes(L):
    """Six rigid-body modes (12, 6) of an element along local x from 0 to L."""
    x = np.array([0.0, L])
    modes = np.zeros((12, 6))
    for node in range(2):
        r = np.array([x[node], 0.0, 0.0])
        for d in range(3):
            modes[6 * node + d, d] = 1.0  # translations
        for d in range(3):  # rotation about axis d: u = e_d x r, theta = e_d
            e = np.zeros(3)
            e[d] = 1.0
            modes[6 * node : 6 * node + 3, 3 + d] = np.cross(e, r)
            modes[6 * node + 3 + d, 3 + d] = 1.0
    return modes


@pytest.mark.parametrize("timo", [False, True])
def test_stiffness_symmetric_with_rigid_body_null_space(timo):
    k = local_stiffness(L, E, G, A, IY, IZ, J, A / 2, A / 2, timoshenko=timo)
    assert np.allclose(k, k.transpose(0, 2, 1), rtol=0, atol=1e-6)
    for e in range(2):
        assert np.abs(k[e] @ rigid_modes(L[e])).max() < 1e-6 * np.abs(k[e]).max()
        w = np.linalg.eigvalsh(k[e])
        assert (w > -1e-6 * w.max()).all() and (w > 1e-9 * w.max()).sum() == 6


def test_euler_bernoulli_entries():
    k = local_stiffness(L, E, G, A, IY, IZ, J)[0]
    l = L[0]
    assert k[0, 0] == pytest.approx(E * A[0] / l)
    assert k[3, 3] == pytest.approx(G * J[0] / l)
    assert k[1, 1] == pytest.approx(12 * E * IZ[0] / l**3)
    assert k[1, 5] == pytest.approx(6 * E * IZ[0] / l**2)
    assert k[2, 4] == pytest.approx(-6 * E * IY[0] / l**2)
    assert k[4, 4] == pytest.approx(4 * E * IY[0] / l)
    assert k[4, 10] == pytest.approx(2 * E * IY[0] / l)


def test_timoshenko_phi():
    """Przemieniecki: k22 = 12EI/((1+phi)L^3), k66 = (4+phi)EI/((1+phi)L)."""
    As = A / 2
    k = local_stiffness(L, E, G, A, IY, IZ, J, As, As, timoshenko=True)[0]
    l = L[0]
    phi = 12 * E * IZ[0] / (G * As[0] * l**2)
    assert k[1, 1] == pytest.approx(12 * E * IZ[0] / ((1 + phi) * l**3))
    assert k[5, 5] == pytest.approx((4 + phi) * E * IZ[0] / ((1 + phi) * l))
    assert k[5, 11] == pytest.approx((2 - phi) * E * IZ[0] / ((1 + phi) * l))


def test_condensed_pinned_fixed_beam():
    """Release rz at the i-end: the xy-plane block becomes 3EI/L^3 [1, -1, L; ...]."""
    k = local_stiffness(L, E, G, A, IY, IZ, J)
    rel = np.zeros((2, 12), bool)
    rel[:, 5] = True
    C = condensation_matrices(k, rel)
    kc = apply_condensation(C, k)[0]
    l, ei = L[0], E * IZ[0]
    idx = [1, 7, 11]
    expect = 3 * ei / l**3 * np.array([[1, -1, l], [-1, 1, -l], [l, -l, l * l]])
    assert np.allclose(kc[np.ix_(idx, idx)], expect, rtol=1e-12, atol=1e-6)
    assert np.abs(kc[5]).max() == 0 and np.abs(kc[:, 5]).max() == 0
    # consistent load of a UDL condenses to the propped-cantilever reactions
    p = uniform_load_vector(L, np.array([[0.0, 2.0, 0.0], [0, 0, 0]]))
    pc = apply_condensation(C, p)[0]
    assert pc[1] == pytest.approx(3 * 2.0 * l / 8)
    assert pc[7] == pytest.approx(5 * 2.0 * l / 8)
    assert pc[11] == pytest.approx(-2.0 * l**2 / 8)


def test_geometric_stiffness_terms_and_rigid_translation():
    N = np.array([-100.0, 50.0])
    g = geometric_stiffness(L, N, A, IY, IZ)
    l = L[0]
    c = N[0] / l
    assert g[0, 1, 1] == pytest.approx(c * 6 / 5)
    assert g[0, 1, 5] == pytest.approx(c * l / 10)
    assert g[0, 2, 4] == pytest.approx(-c * l / 10)
    assert g[0, 5, 11] == pytest.approx(-c * l**2 / 30)
    assert g[0, 3, 3] == pytest.approx(c * (IY[0] + IZ[0]) / A[0])
    assert np.allclose(g, g.transpose(0, 2, 1))
    for e in range(2):
        t = rigid_modes(L[e])[:, :3]  # rigid translations carry no geometric work
        assert np.abs(g[e] @ t).max() < 1e-9 * np.abs(g[e]).max()
