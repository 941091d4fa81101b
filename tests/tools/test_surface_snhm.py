"""The built-in SNHM reconstruction against the thesis's data (7.4 Fig. 7.5, 6.1, 7.5)."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from cellwall.tools.surface import load_surface, snhm_surface

# thesis 7.4, Fig. 7.5: upper-boundary nodes (decimal commas written as points)
THESIS_TOP_NODES = """
255 16.47 21.94 15.56
260 14.97 22.91 15.84
254 10.7 26.16 16.69
256 9.36 27.36 16.97
252 5.66 31.27 17.81
251 3.47 34.13 18.38
253 0.63 38.74 19.22
257 -2.24 45.39 20.34
248 -2.78 47.12 20.63
249 -4.12 53.34 21.61
250 -4.53 60.62 22.73
241 -3.54 68.8 24
258 -1.21 76.25 25.2
247 2.4 83.21 26.39
291 7.54 89.76 27.66
246 13.2 94.57 28.78
243 20.7 98.24 30.05
242 27.11 99.15 31.03
245 34.21 97.29 32.16
244 35.77 96.32 32.44
239 38.49 93.86 33
"""


def dense_top(n: int = 400001):
    s = snhm_surface()
    p = s.top(np.linspace(0, 1, n))
    plan_len = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(p[:, :2], axis=0), axis=1))])
    return p, plan_len


def test_top_edge_passes_the_thesis_nodes_at_the_thesis_law_heights():
    nodes = np.array([list(map(float, r.split())) for r in THESIS_TOP_NODES.strip().splitlines()])
    p, length = dense_top()
    for _, x, y, z in nodes:
        k = int(np.argmin(np.hypot(p[:, 0] - x, p[:, 1] - y)))
        assert math.hypot(p[k, 0] - x, p[k, 1] - y) < 0.01  # the plan passes the node
        law = 15 + 18 * length[k] / 118 if length[k] <= 118 else 33.0
        assert abs(z - law) < 0.2  # thesis heights = the law, L measured along the curve
        assert abs(p[k, 2] - z) < 0.2  # and the reconstruction has them
    # in sequence along the curve
    order = [int(np.argmin(np.hypot(p[:, 0] - x, p[:, 1] - y))) for _, x, y, _ in nodes]
    assert order == sorted(order)


def test_wall_length_heights_and_lean():
    s = snhm_surface()
    p, length = dense_top()
    assert length[-1] == pytest.approx(165.0, abs=0.05)  # thesis 7.4
    b = s.bottom(np.linspace(0, 1, 400001))
    base = np.linalg.norm(np.diff(b[:, :2], axis=0), axis=1).sum()
    assert base == pytest.approx(160.0, abs=0.05)  # thesis 7.5, "circumference of 160m"
    assert np.abs(b[:, 2]).max() < 1e-12  # bottom at z = 0
    assert p[:, 2].min() == pytest.approx(15.0, abs=1e-6)
    assert p[:, 2].max() == pytest.approx(33.0, abs=1e-6)
    assert p[-1, 2] == pytest.approx(33.0, abs=1e-6)
    # leans outward: the horizontal circumference grows with height (6.4.3)
    assert length[-1] > base
    lean = s.lean_deg()
    assert (lean > 0).all() and lean.max() < 10


def test_area_against_a_fine_triangulation():
    s = snhm_surface()
    t = np.linspace(0, 1, 3001)
    f = np.linspace(0, 1, 41)
    b, c = s.bottom(t), s.top(t)
    grid = b[:, None, :] + f[None, :, None] * (c - b)[:, None, :]
    a, bb, cc, d = grid[:-1, :-1], grid[1:, :-1], grid[1:, 1:], grid[:-1, 1:]
    tri = 0.5 * np.linalg.norm(np.cross(bb - a, cc - a), axis=-1)
    tri += 0.5 * np.linalg.norm(np.cross(cc - a, d - a), axis=-1)
    assert s.area() == pytest.approx(tri.sum(), rel=2e-5)


def test_roof_span_law_mean_and_loaded_area():
    s = snhm_surface()
    law = s.span_law
    area = np.sum(np.diff(law[:, 0]) * (law[1:, 1] + law[:-1, 1]) / 2)
    assert law[0, 0] == 0 and law[-1, 0] == pytest.approx(165.0)
    assert area == pytest.approx(3140.0, rel=1e-6)
    assert area / 165.0 == pytest.approx(19.0, abs=0.1)
    assert s.roof_span(np.array([0.0]))[0] == pytest.approx(law[0, 1])
    mid = 0.5 * (law[2, 0] + law[3, 0])
    assert s.roof_span(np.array([mid]))[0] == pytest.approx(0.5 * (law[2, 1] + law[3, 1]))


def test_default_is_cached_and_domain_is_tagged_counter_clockwise():
    assert load_surface(None) is load_surface(None)
    uv, edges = snhm_surface().domain()
    area = 0.5 * np.sum(uv[:, 0] * np.roll(uv[:, 1], -1) - np.roll(uv[:, 0], -1) * uv[:, 1])
    assert area > 0
    assert set(edges) == {"bottom", "right", "top", "left"}
    assert uv[:, 1].min() == 0.0 and uv[:, 1].max() == pytest.approx(33.0, abs=1e-6)


def test_packaged_file_is_the_documented_reconstruction():
    from cellwall.tools.surface.snhm import build_snhm

    rebuilt = build_snhm()
    s = snhm_surface()
    np.testing.assert_allclose(rebuilt.top_poles, s.top_poles, atol=1e-9)
    np.testing.assert_allclose(rebuilt.bottom_poles, s.bottom_poles, atol=1e-9)


def test_cw_loft_verbose_prints_the_figures(tmp_path):
    out = tmp_path / "snhm.txt"
    r = subprocess.run(
        [sys.executable, "-m", "cellwall.tools.loft", "-v", "-o", str(out)],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    err = r.stderr
    assert "wall length 165.00 m along the top, 160.00 m at the base" in err
    assert "height 0.00 to 33.00 m" in err
    s = snhm_surface()
    assert f"area {s.area():.1f} m2" in err
    assert "lean from vertical" in err and "developability" in err
    assert out.read_text().startswith("cellwall-model 1")


def test_top_edge_points_and_their_length_along_the_top():
    s = snhm_surface()
    u = np.linspace(1, s.L_inner - 1, 40)
    uv = np.column_stack([u, s.top_height(u)])
    xyz = s.to_3d(uv)
    p, length = dense_top()
    k = np.array([np.argmin(np.linalg.norm(p - x, axis=1)) for x in xyz])
    assert np.linalg.norm(p[k] - xyz, axis=1).max() < 1e-3  # on the top curve
    np.testing.assert_allclose(s.length_along_top(uv), length[k], atol=2e-3)
    assert s.top_length() == pytest.approx(length[-1], abs=1e-6)


def test_roof_span_table_and_domain_copy():
    from cellwall.formats.model import Model
    from cellwall.tools.surface import model_with_domain

    s = snhm_surface()
    t = s.roof_span_table()
    np.testing.assert_array_equal(t["length"], s.span_law[:, 0])
    m = model_with_domain(Model.from_arrays([1], [[1.0, 1.0, 0.0]]), s)
    uv, edges = s.domain()
    np.testing.assert_array_equal(m.tables["domain"]["u"], uv[:, 0])
    assert list(m.tables["domain"]["edge"]) == edges
    assert "roof_span" in m.tables
