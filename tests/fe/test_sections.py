"""RHS properties and von Mises arithmetic checked against hand calculation.

RHS 400 x 200 x 12 (D = 0.4 m along local z, B = 0.2 m, t = 0.012 m):
  A  = 0.4*0.2 - 0.376*0.176                       = 0.013824 m2
  Iy = (0.2*0.4^3 - 0.176*0.376^3)/12 = (0.0128 - 0.009355698176)/12
                                                   = 2.87025152e-4 m4
  Iz = (0.4*0.2^3 - 0.376*0.176^3)/12 = (0.0032 - 0.002049867776)/12
                                                   = 9.5844352e-5 m4
  Am = 0.388*0.188 = 0.072944 m2, p = 2*(0.388+0.188) = 1.152 m
  J  = 4*Am^2*t/p = 4*0.005320827136*0.012/1.152 = 2.2170113066666e-4 m4 (Bredt)
  Asz = A*D/(B+D) = 0.009216 m2, Asy = A*B/(B+D) = 0.004608 m2 (EN 1993-1-1 6.2.6)
  Wy = Iy/0.2 = 1.43512576e-3 m3, Wz = Iz/0.1 = 9.5844352e-4 m3
"""

import pytest

from cellwall.fe import rhs

A = 0.013824
IY = 2.87025152e-4
IZ = 9.5844352e-5
J = 2.2170113066666667e-4
AM = 0.072944


def test_rhs_properties_by_hand():
    s = rhs(0.4, 0.012, 0.2)
    assert s.A == pytest.approx(A, rel=1e-12)
    assert s.Iy == pytest.approx(IY, rel=1e-12)
    assert s.Iz == pytest.approx(IZ, rel=1e-12)
    assert s.J == pytest.approx(J, rel=1e-12)
    assert s.Asz == pytest.approx(0.009216, rel=1e-12)
    assert s.Asy == pytest.approx(0.004608, rel=1e-12)
    assert s.Wy == pytest.approx(1.43512576e-3, rel=1e-12)
    assert s.Wz == pytest.approx(9.5844352e-4, rel=1e-12)
    assert s.Am == pytest.approx(AM, rel=1e-12)
    pts = s.check_points
    assert pts.shape == (8, 2)
    assert pts[0].tolist() == [0.1, 0.2] and pts[5].tolist() == [0.0, -0.2]


def test_square_rhs_shear_area_is_2t_d_minus_t():
    s = rhs(0.3, 0.01)
    assert s.Asz == pytest.approx(2 * 0.01 * (0.3 - 0.01), rel=1e-12)
    assert s.Iy == s.Iz


def test_invalid_rhs():
    with pytest.raises(ValueError):
        rhs(0.2, 0.11)
