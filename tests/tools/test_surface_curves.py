"""B-spline curves by poles and the lofted (ruled) surface against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.interpolate import BSpline, make_lsq_spline, splev

from cellwall.tools.surface.bspline import clamped_knots, curve_by_poles
from cellwall.tools.surface.surface import Surface


def knots_by_hand(n: int, k: int) -> np.ndarray:
    """Clamped uniform knots as documented: k zeros, n - k + 1 uniform values, k ones."""
    return np.r_[np.zeros(k), np.linspace(0, 1, n - k + 1), np.ones(k)]


def circle_poles(radius: float, z: float, phi: float, n: int = 1200) -> np.ndarray:
    """Poles of a clamped uniform cubic fitted (by scipy) to a circular arc of angle phi."""
    t = np.linspace(0, 1, 20 * n)
    pts = np.column_stack([radius * np.cos(phi * t), radius * np.sin(phi * t), np.full_like(t, z)])
    return make_lsq_spline(t, pts, knots_by_hand(n, 3), 3).c


def frustum(r1=10.0, r2=14.0, h=8.0, phi=math.pi) -> Surface:
    return Surface(circle_poles(r1, 0.0, phi), circle_poles(r2, h, phi))


@pytest.mark.parametrize("degree", [1, 2, 3, 5])
def test_poles_reproduce_scipy_evaluation(degree):
    rng = np.random.default_rng(3)
    poles = rng.normal(size=(11, 3)) * 10
    t = np.linspace(0, 1, 501)
    knots = knots_by_hand(len(poles), degree)
    expected = BSpline(knots, poles, degree)(t)
    got = curve_by_poles(poles, degree)(t)
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)
    for c in range(3):  # and FITPACK's splev on the same (t, c, k)
        np.testing.assert_allclose(got[:, c], splev(t, (knots, poles[:, c], degree)), atol=1e-12)
    np.testing.assert_array_equal(clamped_knots(len(poles), degree), knots)


@pytest.mark.parametrize("degree", [1, 2, 3, 5])
def test_numpy_evaluation_is_scipys_to_the_last_bit(degree):
    """Points, derivatives (also of order > degree) and derivative curves are exactly
    scipy's, inside the knot range, on the knots and beyond them (extrapolated)."""
    rng = np.random.default_rng(degree)
    poles = rng.normal(size=(13, 3)) * 50
    knots = knots_by_hand(len(poles), degree)
    ours, ref = curve_by_poles(poles, degree), BSpline(knots, poles, degree, extrapolate=True)
    x = np.r_[np.linspace(-0.2, 1.2, 2001), knots, rng.random(500), np.nan]
    for nu in range(degree + 2):
        np.testing.assert_array_equal(ours(x, nu), ref(x, nu))
    d_ours, d_ref = ours.derivative(), ref.derivative()
    np.testing.assert_array_equal(d_ours.t, d_ref.t)
    np.testing.assert_array_equal(d_ours.c, d_ref.c)
    assert d_ours.k == d_ref.k == degree - 1
    np.testing.assert_array_equal(d_ours(x), d_ref(x))
    np.testing.assert_array_equal(ours(x.reshape(-1, 1)), ref(x.reshape(-1, 1)))


def test_surface_mapping_needs_no_scipy_interpolate():
    """Reading the built-in surface and mapping onto it starts no scipy.interpolate."""
    from .cli_runner import modules_loaded

    code = (
        "import numpy as np; from cellwall.tools.surface import snhm_surface; "
        "s = snhm_surface(); s.to_3d(np.array([[10.0, 5.0]]))"
    )
    assert modules_loaded(code, ["scipy.interpolate"]) == []


def test_degree_plus_one_poles_is_the_bezier_curve():
    poles = np.array([[0.0, 0, 0], [1, 3, 0], [4, 3, 1], [5, 0, 2]])
    t = np.linspace(0, 1, 101)[:, None]
    bernstein = (1 - t) ** 3 * poles[0] + 3 * t * (1 - t) ** 2 * poles[1]
    bernstein = bernstein + 3 * t**2 * (1 - t) * poles[2] + t**3 * poles[3]
    np.testing.assert_allclose(curve_by_poles(poles)(t.ravel()), bernstein, atol=1e-13)


def test_clamped_curve_starts_and_ends_on_its_end_poles():
    poles = np.random.default_rng(0).normal(size=(9, 3))
    ends = curve_by_poles(poles)(np.array([0.0, 1.0]))
    np.testing.assert_allclose(ends, poles[[0, -1]], atol=1e-14)


def test_straight_pole_list_gives_a_straight_curve():
    a, d = np.array([1.0, -2.0, 0.5]), np.array([3.0, 1.0, 2.0]) / math.sqrt(14)
    s = np.array([0.0, 0.3, 2.0, 2.1, 5.0, 9.0, 9.5])  # uneven spacing along the line
    curve = curve_by_poles(a + s[:, None] * d)
    p = curve(np.linspace(0, 1, 1001)) - a
    off = p - (p @ d)[:, None] * d
    assert np.abs(off).max() < 1e-12
    tangent = curve.derivative()(np.linspace(0, 1, 101))
    assert np.abs(np.cross(tangent, d)).max() < 1e-11


def test_loft_of_two_circles_is_the_cone_frustum():
    r1, r2, h, phi = 10.0, 14.0, 8.0, math.pi
    surf = frustum(r1, r2, h, phi)
    rng = np.random.default_rng(1)
    t, s = rng.uniform(0, 1, 5000), rng.uniform(0, 1, 5000)
    p = surf.bottom(t) + s[:, None] * (surf.top(t) - surf.bottom(t))
    radius = np.hypot(p[:, 0], p[:, 1])
    assert np.abs(radius - (r1 + (r2 - r1) * p[:, 2] / h)).max() < 1e-9
    # each ruling lies in its meridian plane: both ends at the same polar angle
    a0 = np.arctan2(surf.bottom(t)[:, 1], surf.bottom(t)[:, 0])
    a1 = np.arctan2(surf.top(t)[:, 1], surf.top(t)[:, 0])
    assert np.abs(a1 - a0).max() < 1e-11
    # the horizontal cut at height z, evaluated by the surface's own cut machinery
    z = rng.uniform(0, h, 5000)
    q = surf.ruled.point(t, z)
    assert np.abs(np.hypot(q[:, 0], q[:, 1]) - (r1 + (r2 - r1) * z / h)).max() < 1e-9


def test_frustum_lengths_area_lean_and_developability():
    r1, r2, h, phi = 10.0, 14.0, 8.0, math.pi
    surf = frustum(r1, r2, h, phi)
    assert abs(surf.L_inner - r1 * phi) < 1e-9
    assert abs(surf.L_outer - r2 * phi) < 1e-9
    slant = math.hypot(h, r2 - r1)
    assert surf.area() == pytest.approx(phi / 2 * (r1 + r2) * slant, rel=1e-9)
    assert np.allclose(surf.lean_deg(), math.degrees(math.atan((r2 - r1) / h)), atol=1e-7)
    assert surf.twist_deg().max() < 1e-6  # a cone is developable


def test_a_twisted_loft_is_reported_as_not_developable():
    # Bezier bottom along x, top with y linear in t: at t = 1/2 the ruling is vertical,
    # both tangents have dx/dt = 3 (3/4*3 + 2/4*3 + 1/4*4) = 9.75 and the top has
    # dy/dt = 4: the normal turns from -y to (4, -9.75, 0) along that ruling.
    bottom = np.array([[0.0, 0, 0], [3, 0, 0], [6, 0, 0], [10, 0, 0]])
    top = np.array([[0.0, -2, 5], [3, -2 / 3, 5], [6, 2 / 3, 5], [10, 2, 5]])
    surf = Surface(bottom, top)
    assert abs(surf.top(np.array([0.5]))[0, 1]) < 1e-12
    expect = math.degrees(math.atan2(4.0, 9.75))
    assert surf.twist_deg()[512] == pytest.approx(expect, abs=1e-9)
