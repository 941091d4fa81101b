"""Node-value interpolation of the size fields: exact for a linear field inside the
hull, the nearest node outside, and the same values as scipy's interpolators."""

from __future__ import annotations

import numpy as np
from scipy.interpolate import LinearNDInterpolator, NearestNDInterpolator

from cellwall.tools.patterns.interp import NodeField


def test_a_linear_field_is_reproduced_inside_and_nearest_outside():
    rng = np.random.default_rng(3)
    xy = rng.uniform(0, 10, (400, 2))
    h = 2.0 + 0.3 * xy[:, 0] - 0.1 * xy[:, 1]
    f = NodeField(xy, h)
    q = rng.uniform(-2, 12, (5000, 2))
    v = f(q)
    inside = f.tri.find_simplex(q) >= 0
    np.testing.assert_allclose(v[inside], 2.0 + 0.3 * q[inside, 0] - 0.1 * q[inside, 1])
    near = np.argmin(((q[~inside, None, :] - xy[None]) ** 2).sum(axis=2), axis=1)
    np.testing.assert_array_equal(v[~inside], h[near])


def test_same_values_as_scipy_on_a_lattice_with_collinear_edges():
    # a jittered lattice plus exact rows on its edges (slivers and high-degree points)
    rng = np.random.default_rng(5)
    g = np.stack(np.meshgrid(np.arange(30.0), np.arange(8.0)), -1).reshape(-1, 2)
    xy = np.vstack(
        [
            g + rng.uniform(-0.3, 0.3, g.shape),
            np.c_[np.linspace(0, 29, 300), 7.0 + 0 * np.arange(300)],
        ]
    )
    h = rng.uniform(1, 3, len(xy))
    q = rng.uniform(-1, 30, (4000, 2))
    ref = LinearNDInterpolator(xy, h)(q)
    out = ~np.isfinite(ref)
    ref[out] = NearestNDInterpolator(xy, h)(q[out])
    np.testing.assert_allclose(NodeField(xy, h)(q), ref, rtol=1e-12, atol=1e-12)


def test_values_on_a_grid_equal_scipys_for_a_concave_cloud():
    # an L-shaped cloud: long hull triangles over the notch, grid nodes outside the hull
    rng = np.random.default_rng(7)
    xy = rng.uniform(0, 20, (3000, 2))
    xy = xy[(xy[:, 0] < 8) | (xy[:, 1] < 6)]
    h = 1.0 + 0.05 * xy[:, 0] + np.sin(xy[:, 1])
    u, v = np.linspace(-1, 21, 157), np.linspace(-2, 22, 61)
    uu, vv = np.meshgrid(u, v)
    q = np.column_stack([uu.ravel(), vv.ravel()])
    ref = LinearNDInterpolator(xy, h)(q)
    out = ~np.isfinite(ref)
    ref[out] = NearestNDInterpolator(xy, h)(q[out])
    got = NodeField(xy, h).on_grid(u, v)
    assert got.shape == (len(v), len(u))
    np.testing.assert_allclose(got.ravel(), ref, rtol=1e-12, atol=1e-12)
    assert out.sum() > 500 and (~out).sum() > 3000


def test_a_size_field_from_nodes_samples_them_on_its_grid():
    from cellwall.tools.patterns import sizefield as sf
    from cellwall.tools.patterns.domain import Domain

    rng = np.random.default_rng(1)
    xy = rng.uniform(0, [40, 10], (2000, 2))
    h = 0.5 + 0.01 * xy[:, 0]  # a linear field: reproduced exactly inside the hull
    dom = Domain.make(np.array([[0, 0], [40, 0], [40, 10], [0, 10]], float), None, "box")
    field = sf.build(dom, NodeField(xy, h), grade=0)
    uu, vv = np.meshgrid(field.u, field.v)
    q = np.column_stack([uu.ravel(), vv.ravel()])
    ref = LinearNDInterpolator(xy, h)(q)
    out = ~np.isfinite(ref)
    ref[out] = NearestNDInterpolator(xy, h)(q[out])
    np.testing.assert_allclose(field.h.ravel(), ref, rtol=1e-12)


def test_a_results_rule_field_maps_the_node_values_on_its_grid():
    from cellwall.tools.patterns import sizefield as sf
    from cellwall.tools.patterns.domain import Domain

    rng = np.random.default_rng(6)
    xy = rng.uniform(0, [40, 10], (1500, 2))
    vm = rng.uniform(50, 450, len(xy))  # MPa
    rule = (np.array([100.0, 400.0]), np.array([8.0, 4.0]))
    dom = Domain.make(np.array([[0, 0], [40, 0], [40, 10], [0, 10]], float), None, "box")
    field = sf.build(dom, sf.nodal(xy, vm, rule), grade=0)
    uu, vv = np.meshgrid(field.u, field.v)
    q = np.column_stack([uu.ravel(), vv.ravel()])
    val = LinearNDInterpolator(xy, vm)(q)
    out = ~np.isfinite(val)
    val[out] = NearestNDInterpolator(xy, vm)(q[out])
    np.testing.assert_allclose(field.h.ravel(), np.interp(val, *rule), rtol=1e-12)
