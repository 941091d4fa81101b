"""Delaunay triangulations kept up to date while their points move (Lloyd, springs):
Lawson's edge flips from the previous triangulation instead of a new Qhull run.

After a small move most triangles are still Delaunay; the few edges whose opposite
vertex has entered the circumcircle are flipped, in vectorised rounds of independent
flips (no two flipped pairs touch), until none is left. That is the Delaunay
triangulation again (Lawson's theorem), found in a fraction of Qhull's time. A triangle
turned over by the move (a large step) cannot be repaired by flips: then ``moved``
returns None and the caller triangulates anew.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# a quadrilateral is flipped when the incircle determinant exceeds this fraction of its
# magnitude (the rounding error bound of the determinant is about 1e-15 of it)
EPS = 1e-12


@dataclass
class Triangulation:
    """Counter-clockwise triangles of ``points`` and their neighbours: ``neighbors[t, k]``
    is the triangle across the edge opposite vertex k of triangle t (-1: none)."""

    points: np.ndarray  # (n, 2)
    simplices: np.ndarray  # (t, 3) rows of points, counter-clockwise
    neighbors: np.ndarray  # (t, 3)


def triangulate(points: np.ndarray) -> Triangulation:
    """The Delaunay triangulation of ``points`` (Qhull), turned counter-clockwise."""
    from scipy.spatial import Delaunay

    p = np.asarray(points, float)
    d = Delaunay(p)
    s = d.simplices.astype(np.int64)
    nb = d.neighbors.astype(np.int64)
    cw = _cross(p, s) < 0
    s[cw] = s[cw][:, [0, 2, 1]]
    nb[cw] = nb[cw][:, [0, 2, 1]]
    return Triangulation(p, s, nb)


def _cross(p: np.ndarray, s: np.ndarray) -> np.ndarray:
    a, b, c = p[s[:, 0]], p[s[:, 1]], p[s[:, 2]]
    return (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])


def _illegal(p, a, b, c, d) -> np.ndarray:
    """Vertex d strictly inside the circumcircle of the counter-clockwise (a, b, c)."""
    ad, bd, cd = p[a] - p[d], p[b] - p[d], p[c] - p[d]
    la = ad[:, 0] ** 2 + ad[:, 1] ** 2
    lb = bd[:, 0] ** 2 + bd[:, 1] ** 2
    lc = cd[:, 0] ** 2 + cd[:, 1] ** 2
    x1, x2 = bd[:, 0] * cd[:, 1], cd[:, 0] * bd[:, 1]
    y1, y2 = cd[:, 0] * ad[:, 1], ad[:, 0] * cd[:, 1]
    z1, z2 = ad[:, 0] * bd[:, 1], bd[:, 0] * ad[:, 1]
    det = la * (x1 - x2) + lb * (y1 - y2) + lc * (z1 - z2)
    mag = la * (abs(x1) + abs(x2)) + lb * (abs(y1) + abs(y2)) + lc * (abs(z1) + abs(z2))
    return det > EPS * mag


def moved(tri: Triangulation, points: np.ndarray, max_rounds: int = 200) -> Triangulation | None:
    """The Delaunay triangulation of ``points`` (the same points as ``tri``'s, moved), by
    edge flips from ``tri``; None when the move turned a triangle over or the flips did
    not finish within ``max_rounds`` rounds."""
    p = np.asarray(points, float)
    if p.shape != tri.points.shape:
        return None
    s, nb = tri.simplices.copy(), tri.neighbors.copy()
    if (_cross(p, s) <= 0).any():
        return None
    rng = np.random.default_rng(0)  # priorities of the flips: the same result every run
    dirty = np.arange(len(s))
    for _ in range(max_rounds):
        i, k, j, m = _candidates(p, s, nb, dirty)
        if len(i) == 0:
            return Triangulation(p, s, nb)
        pick = _independent(s, nb, i, k, j, m, rng)
        _flip(s, nb, i[pick], k[pick], j[pick], m[pick])
        dirty = np.unique(np.concatenate([i, j]))
    return None


def _candidates(p, s, nb, dirty):
    """The illegal edges at the ``dirty`` triangles, each once: (i, k, j, m) with triangle
    j across the edge opposite vertex k of triangle i, and m the position of i in j."""
    t = np.repeat(dirty, 3)
    k = np.tile(np.arange(3), len(dirty))
    u = nb[t, k]
    ok = u >= 0
    mark = np.zeros(len(s), bool)
    mark[dirty] = True
    ok &= ~mark[np.maximum(u, 0)] | (t < u)  # an edge between two dirty triangles once
    t, k, u = t[ok], k[ok], u[ok]
    m = np.argmax(nb[u] == t[:, None], axis=1)
    a = s[t, k]
    b = s[t, (k + 1) % 3]
    c = s[t, (k + 2) % 3]
    d = s[u, m]
    bad = _illegal(p, a, b, c, d)
    return t[bad], k[bad], u[bad], m[bad]


def _independent(s, nb, i, k, j, m, rng) -> np.ndarray:
    """A set of the candidate flips of which no two share or touch a triangle: each is
    taken when its random priority is the highest among the candidates at its two
    triangles and their four outer neighbours."""
    prio = rng.permutation(len(i)).astype(np.int64)
    best = np.full(len(s) + 1, -1, np.int64)  # the last entry stands for 'no triangle'
    np.maximum.at(best, i, prio)
    np.maximum.at(best, j, prio)
    outer = np.column_stack(
        [nb[i, (k + 1) % 3], nb[i, (k + 2) % 3], nb[j, (m + 1) % 3], nb[j, (m + 2) % 3]]
    )
    outer[outer < 0] = len(s)
    top = np.maximum(np.maximum(best[i], best[j]), best[outer].max(axis=1))
    return prio >= top


def _flip(s, nb, i, k, j, m) -> None:
    """Flip the shared edge of each pair (i, j) in place (the pairs do not touch)."""
    if len(i) == 0:
        return
    k1, k2 = (k + 1) % 3, (k + 2) % 3
    m1, m2 = (m + 1) % 3, (m + 2) % 3
    a, b, c, d = s[i, k], s[i, k1], s[i, k2], s[j, m]
    ni_c, ni_b = nb[i, k2], nb[i, k1]  # across a-b and c-a
    nj_c, nj_b = nb[j, m1], nb[j, m2]  # across b-d and d-c
    s[i] = np.column_stack([a, b, d])
    s[j] = np.column_stack([a, d, c])
    nb[i] = np.column_stack([nj_c, j, ni_c])
    nb[j] = np.column_stack([nj_b, ni_b, i])
    # the outer triangles that changed partner: across b-d (now i), across c-a (now j)
    for o, old, new in ((nj_c, j, i), (ni_b, i, j)):
        ok = o >= 0
        o, old, new = o[ok], old[ok], new[ok]
        pos = np.argmax(nb[o] == old[:, None], axis=1)
        nb[o, pos] = new
