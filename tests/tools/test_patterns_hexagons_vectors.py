"""Member orientation vectors carried from a triangle grid to its hexagons."""

from __future__ import annotations

import numpy as np

from cellwall.tools.patterns.hexagons import carried_line_vectors, hexagons


def tilted_grid(nx: int = 4, ny: int = 3):
    """A triangulated rectangle in the plane through the origin with normal ``n``."""
    u = np.array([1.0, 0.0, 1.0]) / np.sqrt(2)
    w = np.array([0.0, 1.0, 0.0])
    n = np.cross(u, w)
    ii, jj = np.meshgrid(np.arange(nx + 1), np.arange(ny + 1), indexing="ij")
    uv = np.column_stack([ii.ravel(), jj.ravel()]).astype(float)
    xyz = uv[:, :1] * u + uv[:, 1:] * w
    k = lambda i, j: i * (ny + 1) + j  # noqa: E731
    tris = []
    for i in range(nx):
        for j in range(ny):
            tris += [
                (k(i, j), k(i + 1, j), k(i + 1, j + 1)),
                (k(i, j), k(i + 1, j + 1), k(i, j + 1)),
            ]
    tris = np.array(tris)
    edges = np.unique(
        np.sort(np.vstack([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), 1), axis=0
    )
    return xyz, tris, edges, n


def test_plane_normal_is_kept_on_every_hexagon_line():
    xyz, tris, edges, n = tilted_grid()
    hm = hexagons(xyz, tris)
    # every grid line's vector is the plane's normal (perpendicular to any line in it)
    v = carried_line_vectors(hm.parent, hm.lines, hm.xy, edges, np.tile(n, (len(edges), 1)))
    assert len(v) == len(hm.lines) and not np.isnan(v).any()
    np.testing.assert_allclose(v, np.tile(n, (len(v), 1)), atol=1e-12)


def test_a_line_on_a_grid_edge_takes_its_vector_made_perpendicular():
    xyz, tris, edges, n = tilted_grid(2, 2)
    hm = hexagons(xyz, tris)
    rng = np.random.default_rng(4)
    src = rng.normal(size=(len(edges), 3))
    v = carried_line_vectors(hm.parent, hm.lines, hm.xy, edges, src)
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), 1.0, atol=1e-12)
    e = hm.xy[hm.lines[:, 1]] - hm.xy[hm.lines[:, 0]]
    np.testing.assert_allclose(np.sum(v * e, axis=1), 0.0, atol=1e-12)
    # middle thirds: both ends on the same grid edge
    pa, pb = np.sort(hm.parent[hm.lines[:, 0]], 1), np.sort(hm.parent[hm.lines[:, 1]], 1)
    same = (pa == pb).all(axis=1) & (pa[:, 0] >= 0)
    assert same.sum() == len(edges)
    for r in np.flatnonzero(same):
        k = np.flatnonzero((edges == pa[r]).all(axis=1))[0]
        d = e[r] / np.linalg.norm(e[r])
        want = src[k] - (src[k] @ d) * d
        np.testing.assert_allclose(v[r], want / np.linalg.norm(want), atol=1e-12)
