"""The domain <-> surface mapping (thesis 6.4.3) against closed forms and an independent
nearest-point search on the ruled surface."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.interpolate import BSpline, make_lsq_spline
from scipy.optimize import least_squares

from cellwall.formats.model import Model, Ragged
from cellwall.tools.surface import snhm_surface
from cellwall.tools.surface.mapping import map_model, unmap_model
from cellwall.tools.surface.surface import Surface

R1, R2, H, PHI = 10.0, 14.0, 8.0, math.pi


def knots_by_hand(n: int, k: int = 3) -> np.ndarray:
    return np.r_[np.zeros(k), np.linspace(0, 1, n - k + 1), np.ones(k)]


def circle_poles(radius: float, z: float, n: int = 1200) -> np.ndarray:
    t = np.linspace(0, 1, 20 * n)
    pts = np.column_stack([radius * np.cos(PHI * t), radius * np.sin(PHI * t), np.full_like(t, z)])
    return make_lsq_spline(t, pts, knots_by_hand(n), 3).c


@pytest.fixture(scope="module")
def cone() -> Surface:
    return Surface(circle_poles(R1, 0.0), circle_poles(R2, H))


def radius_at(z):
    return R1 + (R2 - R1) * z / H


def test_cone_cut_arc_lengths_follow_the_thesis_formula(cone):
    rng = np.random.default_rng(0)
    u, v = rng.uniform(0, R1 * PHI, 20000), rng.uniform(0, H, 20000)
    xyz = cone.to_3d(np.column_stack([u, v]))
    r = np.hypot(xyz[:, 0], xyz[:, 1])
    angle = np.arctan2(xyz[:, 1], xyz[:, 0])
    assert np.abs(xyz[:, 2] - v).max() == 0.0
    assert np.abs(r - radius_at(v)).max() < 1e-9  # on the frustum
    # thesis: L_scaled = L_inner + (L_outer - L_inner) z / H_max, L_inner = R1 phi,
    # L_outer = R2 phi; length along the cut = u * L_scaled / L_inner
    l_scaled = R1 * PHI + (R2 - R1) * PHI * v / H
    assert np.abs(r * angle - u * l_scaled / (R1 * PHI)).max() < 1e-9


@pytest.mark.parametrize("method", ["thesis", "exact"])
def test_forward_then_inverse_returns_the_domain_points(cone, method):
    rng = np.random.default_rng(1)
    uv0, _ = cone.domain(method=method)
    lo, hi = uv0.min(0), uv0.max(0)
    uv = np.column_stack([rng.uniform(lo[0], hi[0], 5000), rng.uniform(lo[1], hi[1], 5000)])
    if method == "exact":  # keep inside the developed annulus sector
        from matplotlib.path import Path

        uv = uv[Path(uv0).contains_points(uv)]
    back = cone.to_2d(cone.to_3d(uv, method), method)
    assert np.abs(back - uv).max() < 1e-9


def test_snhm_forward_then_inverse():
    s = snhm_surface()
    rng = np.random.default_rng(2)
    uv = np.column_stack([rng.uniform(0, s.L_inner, 20000), rng.uniform(0, 15, 20000)])
    back = s.to_2d(s.to_3d(uv))
    assert np.abs(back - uv).max() < 1e-9


def test_snhm_exact_unrolling_inverse_then_forward():
    s = snhm_surface()
    rng = np.random.default_rng(2)
    t, f = rng.uniform(0, 1, 5000), rng.uniform(0, 1, 5000)
    xyz = s.bottom(t) + f[:, None] * (s.top(t) - s.bottom(t))
    uv = s.to_2d(xyz, "exact")
    assert np.abs(s.to_3d(uv, "exact") - xyz).max() < 1e-9
    assert np.abs(s.to_2d(s.to_3d(uv, "exact"), "exact") - uv).max() < 1e-9


def test_snhm_mapped_points_lie_on_the_ruled_surface():
    """Distance to B(t) + s (C(t) - B(t)), built here from the poles with scipy and
    searched with scipy.optimize, for nodes all over the domain (top edge included)."""
    s = snhm_surface()
    b = BSpline(knots_by_hand(len(s.bottom_poles)), s.bottom_poles, 3)
    c = BSpline(knots_by_hand(len(s.top_poles)), s.top_poles, 3)
    rng = np.random.default_rng(3)
    u = rng.uniform(0, s.L_inner, 60)
    v = rng.uniform(0, 1, 60) * s.top_height(u)
    xyz = s.to_3d(np.column_stack([u, v]))
    tt = np.linspace(0, 1, 4001)
    for p in xyz:
        bt, ct = b(tt), c(tt)
        sz = (p[2] - bt[:, 2]) / (ct[:, 2] - bt[:, 2])
        k = np.argmin(np.linalg.norm(bt + sz[:, None] * (ct - bt) - p, axis=1))

        def gap(x, p=p):
            return b(x[0]) + x[1] * (c(x[0]) - b(x[0])) - p

        fit = least_squares(gap, [tt[k], sz[k]], xtol=1e-15, ftol=1e-15, gtol=1e-15)
        assert np.linalg.norm(fit.fun) < 1e-6


def test_cone_normals_are_the_frustum_outer_normals(cone):
    rng = np.random.default_rng(4)
    uv = np.column_stack([rng.uniform(0, R1 * PHI, 2000), rng.uniform(0, H, 2000)])
    xyz, n = cone.map_points(uv)
    radial = np.column_stack([xyz[:, :2] / np.hypot(xyz[:, 0], xyz[:, 1])[:, None], 0 * uv[:, :1]])
    slant = math.hypot(H, R2 - R1)
    expect = radial * (H / slant) - np.array([0, 0, 1.0]) * ((R2 - R1) / slant)
    assert np.abs(n - expect).max() < 1e-9
    np.testing.assert_allclose(cone.normals(uv), n, atol=1e-12)


def test_snhm_normals_are_unit_perpendicular_and_on_the_lean_side():
    s = snhm_surface()
    rng = np.random.default_rng(5)
    uv = np.column_stack([rng.uniform(1, 159, 500), rng.uniform(0.5, 14.5, 500)])
    n = s.normals(uv)
    assert np.abs(np.linalg.norm(n, axis=1) - 1).max() < 1e-12
    h = 1e-4
    du = s.to_3d(uv + [h, 0]) - s.to_3d(uv - [h, 0])
    dv = s.to_3d(uv + [0, h]) - s.to_3d(uv - [0, h])
    for d in (du, dv):
        cos = np.abs((n * d).sum(1)) / np.linalg.norm(d, axis=1)
        assert cos.max() < 1e-6
    # outer face = the side the wall leans to: the top lies that way from the bottom
    t = np.linspace(0.02, 0.98, 500)
    lean = s.top(t)[:, :2] - s.bottom(t)[:, :2]
    xyz = s.bottom(t)
    n_b = s.normals_at(xyz)
    assert ((n_b[:, :2] * lean).sum(1) > 0).all()
    assert (n_b[:, 2] < 0).all()  # a wall leaning outward faces slightly down


def _domain_model(surface: Surface, n: int = 30) -> Model:
    rng = np.random.default_rng(6)
    u = np.linspace(1, surface.L_inner - 1, n) + rng.uniform(-0.5, 0.5, n)  # a chain of
    v = rng.uniform(0.1, 0.9, n) * surface.top_height(u)  # short members along the wall
    ids = rng.permutation(np.arange(1000, 1000 + 3 * n, 3))  # neither sorted nor dense
    lines = np.column_stack([ids[:-1], ids[1:]])
    cells = [ids[k : k + 4].tolist() for k in range(0, n - 4, 3)]
    m = Model.from_arrays(ids, np.column_stack([u, v, np.zeros(n)]), lines=lines, cells=cells)
    m.meta["space"] = "domain"
    return m


def test_mapping_keeps_ids_order_and_connectivity_byte_identical():
    s = snhm_surface()
    m = _domain_model(s)
    out, report = map_model(m, s)
    back, _ = unmap_model(out, s)
    for model in (out, back):
        assert model.nodes["id"].tobytes() == m.nodes["id"].tobytes()
        for col in ("id", "i", "j"):
            assert model.lines[col].tobytes() == m.lines[col].tobytes()
        rag_a, rag_b = model.cells["nodes"], m.cells["nodes"]
        assert isinstance(rag_a, Ragged)
        assert rag_a.offsets.tobytes() == rag_b.offsets.tobytes()
        assert rag_a.values.tobytes() == rag_b.values.tobytes()
    assert np.abs(back.xyz - m.xyz).max() < 1e-9
    assert out.meta["space"] == "3d" and back.meta["space"] == "domain"
    np.testing.assert_array_equal(out.nodes["u"], m.xyz[:, 0])
    assert any(r.startswith("length distortion") for r in report)


def test_line_orientation_is_normal_to_member_and_close_to_surface_normal():
    s = snhm_surface()
    out, _ = map_model(_domain_model(s), s)
    ij = out.line_nodes()
    e = out.xyz[ij[:, 1]] - out.xyz[ij[:, 0]]
    e /= np.linalg.norm(e, axis=1, keepdims=True)
    vy = np.column_stack([out.lines["vx"], out.lines["vy"], out.lines["vz"]])
    assert np.abs((vy * e).sum(1)).max() < 1e-12
    assert np.abs(np.linalg.norm(vy, axis=1) - 1).max() < 1e-12
    n = np.column_stack([out.nodes["nx"], out.nodes["ny"], out.nodes["nz"]])
    assert ((vy * n[ij[:, 0]]).sum(1) > 0.5).all()


def test_distortion_report_is_3d_over_2d_length(cone):
    # vertical lines on the cone: 3D length = slant/H times the 2D (height) length
    u = np.array([5.0, 5.0, 20.0, 20.0])
    v = np.array([1.0, 6.0, 2.0, 7.0])
    m = Model.from_arrays([1, 2, 3, 4], np.column_stack([u, v, 0 * u]), lines=[[1, 2], [3, 4]])
    _, report = map_model(m, cone)
    ratio = math.hypot(H, R2 - R1) / H
    line = [r for r in report if r.startswith("length distortion")][0]
    assert f"min {ratio:.5f}" in line and f"max {ratio:.5f}" in line


def test_vertical_planar_wall_maps_by_arc_length():
    d = np.array([3.0, 4.0, 0.0]) / 5
    s_b = np.array([0.0, 1.0, 2.5, 4.0, 6.0, 10.0])  # uneven poles on a straight line
    bottom = s_b[:, None] * d
    top = bottom + [0, 0, 12.0]
    wall = Surface(bottom, top)
    assert wall.L_inner == pytest.approx(10.0, abs=1e-12)
    assert wall.L_outer == pytest.approx(10.0, abs=1e-12)
    rng = np.random.default_rng(7)
    uv = np.column_stack([rng.uniform(0, 10, 1000), rng.uniform(0, 12, 1000)])
    xyz = wall.to_3d(uv)
    np.testing.assert_allclose(xyz, uv[:, :1] * d + np.outer(uv[:, 1], [0, 0, 1]), atol=1e-12)
    n = wall.normals(uv)
    assert np.abs(np.abs(n @ np.array([-0.8, 0.6, 0.0])) - 1).max() < 1e-12


def test_vertical_cylinder_keeps_lengths_and_faces_outward():
    r = 20.0
    b = circle_poles_r(r, 0.0)
    wall = Surface(b, b + [0, 0, 9.0])
    rng = np.random.default_rng(8)
    uv = np.column_stack([rng.uniform(0, r * PHI, 2000), rng.uniform(0, 9, 2000)])
    xyz, n = wall.map_points(uv)
    angle = np.arctan2(xyz[:, 1], xyz[:, 0])
    assert np.abs(r * angle - uv[:, 0]).max() < 1e-9
    radial = xyz[:, :2] / r
    assert np.abs(n[:, :2] - radial).max() < 1e-9 and np.abs(n[:, 2]).max() < 1e-12


def circle_poles_r(radius: float, z: float) -> np.ndarray:
    return circle_poles(radius, z)


def test_sloping_bottom_curve():
    """Bottom rising along the wall: the cut at z starts where the ruling reaches z."""
    n = 9
    x = np.linspace(0, 40, n)
    bottom = np.column_stack([x, np.zeros(n), 0.1 * x])  # ground rising 1:10
    top = np.column_stack([x, np.full(n, 2.0), 0.1 * x + 10])  # leaning 2 m over 10 m
    wall = Surface(bottom, top)
    rng = np.random.default_rng(9)
    t, f = rng.uniform(0, 1, 3000), rng.uniform(0, 1, 3000)
    pts = wall.bottom(t) + f[:, None] * (wall.top(t) - wall.bottom(t))
    uv = wall.to_2d(pts)
    assert np.abs(wall.to_3d(uv) - pts).max() < 1e-9
    # plane wall: the cut at height z is the line y = 0.2 (z - 0.1 x); its plan length
    # from the left edge (x0 = 0 on the extended plane) to x, over the cut at z, is
    # x * sqrt(1 + 0.02**2); the thesis scaling is 1 here (cut lengths equal)
    ell = pts[:, 0] * np.hypot(1.0, 0.02)
    l_in = wall.L_inner
    np.testing.assert_allclose(uv[:, 0], ell * l_in / wall.l_scaled(pts[:, 2]), atol=1e-9)


def test_snhm_cut_lengths_against_richardson_polylines():
    """Plan length along the horizontal cut, built here from scipy B-splines of the poles
    (rulings cut at s = (z - Bz) / (Cz - Bz)), by polylines of N and 2N chords
    extrapolated as (4 L_2N - L_N) / 3."""
    s = snhm_surface()
    b = BSpline(knots_by_hand(len(s.bottom_poles)), s.bottom_poles, 3)
    c = BSpline(knots_by_hand(len(s.top_poles)), s.top_poles, 3)

    def polyline(t_end, z, n):
        t = np.linspace(0, t_end, n + 1)
        bt, ct = b(t), c(t)
        q = bt + ((z - bt[:, 2]) / (ct[:, 2] - bt[:, 2]))[:, None] * (ct - bt)
        return np.linalg.norm(np.diff(q[:, :2], axis=0), axis=1).sum()

    for t_end, z in ((0.3, 2.0), (0.61, 14.5), (0.97, 30.0), (1.0, 33.0)):
        n = 200_000
        ref = (4 * polyline(t_end, z, 2 * n) - polyline(t_end, z, n)) / 3
        got = s.ruled.length(np.array([t_end]), np.array([z]))[0]
        assert abs(got - ref) < 1e-11


def test_few_points_find_the_same_nearest_samples_without_a_tree(monkeypatch):
    """Up to NEAREST_BY_SCAN points are located by a scan; the k-d tree finds the same
    samples, so the projection starts (and ends) at the same parameters."""
    from cellwall.tools.surface import ruled

    r = snhm_surface().ruled
    rng = np.random.default_rng(5)
    t = rng.random(ruled.NEAREST_BY_SCAN)
    xyz = r.point(t, rng.uniform(r.z_bottom, r.z_top, len(t))) + rng.normal(0, 0.5, (len(t), 3))
    scanned = r._nearest_sample(xyz)
    monkeypatch.setattr(ruled, "NEAREST_BY_SCAN", 0)
    np.testing.assert_array_equal(r._nearest_sample(xyz), scanned)
    np.testing.assert_array_equal(r.project_t(xyz), r.project_t(xyz, t0=scanned))
