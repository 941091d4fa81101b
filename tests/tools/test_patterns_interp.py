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
