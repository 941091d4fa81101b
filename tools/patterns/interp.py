"""Linear interpolation of node values over their Delaunay triangulation, nearest node
outside the hull: the triangulation is built once and a query is located from its
nearest node (a KD-tree), so hundreds of thousands of queries take a second, not minutes."""

from __future__ import annotations

from functools import cached_property

import numpy as np


class NodeField:
    """``values`` at points ``xy`` (n, 2): barycentric-linear inside their convex hull,
    the nearest point's value outside (units of ``values``)."""

    def __init__(self, xy: np.ndarray, values: np.ndarray):
        import shapely
        from scipy.spatial import ConvexHull, Delaunay, cKDTree

        self.xy = np.asarray(xy, float)
        self.values = np.asarray(values, float)
        self.tree = cKDTree(self.xy)
        self.tri = Delaunay(self.xy)
        self.transform = _transforms(self.xy[self.tri.simplices])
        self.hull = shapely.Polygon(self.xy[ConvexHull(self.xy).vertices])
        shapely.prepare(self.hull)

    @cached_property
    def around(self) -> np.ndarray:
        """The triangles at each point, padded with -1 (rows of the incidence table)."""
        simp = self.tri.simplices
        v = simp.ravel()
        t = np.repeat(np.arange(len(simp)), 3)
        o = np.argsort(v, kind="stable")
        v, t = v[o], t[o]
        deg = np.bincount(v, minlength=len(self.xy))
        start = np.zeros(len(deg) + 1, np.int64)
        np.cumsum(deg, out=start[1:])
        around = np.full((len(deg), max(int(deg.max()), 1)), -1, np.int64)
        around[v, np.arange(len(v)) - start[v]] = t
        return around

    def _holding(self, q: np.ndarray, cand: np.ndarray) -> np.ndarray:
        """For each row of candidate triangles (-1 = none), the one holding q, else -1."""
        T = self.transform[np.maximum(cand, 0)]  # (m, k, 3, 2)
        dx = q[:, 0, None] - T[:, :, 2, 0]
        dy = q[:, 1, None] - T[:, :, 2, 1]
        b0 = T[:, :, 0, 0] * dx + T[:, :, 0, 1] * dy
        b1 = T[:, :, 1, 0] * dx + T[:, :, 1, 1] * dy
        eps = 1e-12
        inside = (cand >= 0) & (b0 >= -eps) & (b1 >= -eps) & (b0 + b1 <= 1 + eps)
        return np.where(inside.any(axis=1), cand[np.arange(len(q)), inside.argmax(axis=1)], -1)

    def simplex(self, q: np.ndarray) -> np.ndarray:
        """The triangle holding each query point (-1 outside the hull): among those at
        the nearest point (the usual case), then at the 8 nearest points."""
        import shapely

        _, near = self.tree.query(q)
        s = np.full(len(q), -1, np.int64)
        rows = np.arange(len(q))
        width = self.around.shape[1]
        for lo in range(0, width, 12):  # most points have 5-7 triangles
            if len(rows) == 0:
                break
            cut = self.around[near[rows], lo : lo + 12]
            keep = (cut >= 0).any(axis=1)
            rows = rows[keep]
            s[rows] = self._holding(q[rows], cut[keep])
            rows = rows[s[rows] < 0]
        rows = np.flatnonzero(s < 0)
        if len(rows):  # outside the hull, or a triangle off the nearest point
            rows = rows[shapely.intersects_xy(self.hull, q[rows, 0], q[rows, 1])]
        if len(rows):
            _, nb = self.tree.query(q[rows], k=min(8, len(self.xy)))
            cand = self.around[nb.reshape(len(rows), -1)].reshape(len(rows), -1)
            s[rows] = self._holding(q[rows], cand)
            everything = np.arange(len(self.transform))
            for r in rows[s[rows] < 0].tolist():  # left: a handful of points at slivers
                s[r] = self._holding(q[r : r + 1], everything[None, :])[0]
        return s

    def __call__(self, q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, float).reshape(-1, 2)
        s = self.simplex(q)
        out = np.empty(len(q))
        ok = s >= 0
        if ok.any():
            T = self.transform[s[ok]]
            d = q[ok] - T[:, 2, :]
            b0 = T[:, 0, 0] * d[:, 0] + T[:, 0, 1] * d[:, 1]
            b1 = T[:, 1, 0] * d[:, 0] + T[:, 1, 1] * d[:, 1]
            w = np.column_stack([b0, b1, 1.0 - b0 - b1])
            out[ok] = (w * self.values[self.tri.simplices[s[ok]]]).sum(axis=1)
        if (~ok).any():
            _, near = self.tree.query(q[~ok])
            out[~ok] = self.values[near]
        return out

    def on_grid(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """The values at the nodes of the grid ``u`` x ``v`` (uniform steps), shape
        (len(v), len(u)), as ``__call__`` gives them, but found by scanning each
        triangle's grid rows (the nodes between its edges) instead of locating every
        node."""
        import shapely

        u, v = np.asarray(u, float), np.asarray(v, float)
        nu, nv = len(u), len(v)
        du = (u[-1] - u[0]) / max(nu - 1, 1) or 1.0
        dv = (v[-1] - v[0]) / max(nv - 1, 1) or 1.0
        simp = self.tri.simplices
        p = self.xy[simp]  # (t, 3, 2)
        # the grid rows each triangle spans
        j0 = np.clip(np.ceil((p[:, :, 1].min(axis=1) - v[0]) / dv - 1e-9), 0, nv)
        j1 = np.clip(np.floor((p[:, :, 1].max(axis=1) - v[0]) / dv + 1e-9), -1, nv - 1)
        t, jj = _ranges(j0.astype(np.int64), j1.astype(np.int64))
        # the triangle's extent along each row: between its edges' crossings
        y = v[jj]
        xmin = np.full(len(t), np.inf)
        xmax = np.full(len(t), -np.inf)
        for e in range(3):
            xa, ya = p[t, e, 0], p[t, e, 1]
            xb, yb = p[t, (e + 1) % 3, 0], p[t, (e + 1) % 3, 1]
            ylo, yhi = np.minimum(ya, yb), np.maximum(ya, yb)
            tol = 1e-9 * dv
            on = (y >= ylo - tol) & (y <= yhi + tol)
            flat = yhi - ylo <= tol
            with np.errstate(divide="ignore", invalid="ignore"):
                x = xa + (np.clip(y, ylo, yhi) - ya) * (xb - xa) / (yb - ya)
            lo_e = np.where(flat, np.minimum(xa, xb), x)
            hi_e = np.where(flat, np.maximum(xa, xb), x)
            xmin = np.where(on, np.minimum(xmin, lo_e), xmin)
            xmax = np.where(on, np.maximum(xmax, hi_e), xmax)
        ok = xmin <= xmax
        t, jj, xmin, xmax = t[ok], jj[ok], xmin[ok], xmax[ok]
        i0 = np.clip(np.ceil((xmin - u[0]) / du - 1e-9), 0, nu).astype(np.int64)
        i1 = np.clip(np.floor((xmax - u[0]) / du + 1e-9), -1, nu - 1).astype(np.int64)
        r, ii = _ranges(i0, i1)
        t, jj = t[r], jj[r]
        T = self.transform[t]
        dx, dy = u[ii] - T[:, 2, 0], v[jj] - T[:, 2, 1]
        b0 = T[:, 0, 0] * dx + T[:, 0, 1] * dy
        b1 = T[:, 1, 0] * dx + T[:, 1, 1] * dy
        eps = 1e-12
        inside = (b0 >= -eps) & (b1 >= -eps) & (b0 + b1 <= 1 + eps)
        t, b0, b1 = t[inside], b0[inside], b1[inside]
        w = np.column_stack([b0, b1, 1.0 - b0 - b1])
        out = np.full(nu * nv, np.nan)
        out[(jj * nu + ii)[inside]] = (w * self.values[simp[t]]).sum(axis=1)
        left = np.flatnonzero(np.isnan(out))
        if len(left):
            q = np.column_stack([u[left % nu], v[left // nu]])
            held = shapely.intersects_xy(self.hull, q[:, 0], q[:, 1])
            if held.any():  # inside the hull but in no triangle's test: located one by one
                out[left[held]] = self(q[held])
            if (~held).any():  # outside the hull: the nearest point's value
                _, near = self.tree.query(q[~held])
                out[left[~held]] = self.values[near]
        return out.reshape(nv, nu)


def _ranges(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(row, k) for every integer k in [lo[row], hi[row]] (empty where hi < lo)."""
    count = np.maximum(hi - lo + 1, 0)
    row = np.repeat(np.arange(len(lo)), count)
    start = np.cumsum(count) - count
    return row, lo[row] + np.arange(len(row)) - start[row]


def _transforms(p: np.ndarray) -> np.ndarray:
    """Barycentric transforms of triangles p (t, 3, 2), laid out as scipy's
    ``Delaunay.transform``: [:, :2] the inverse of [p0 - p2, p1 - p2], [:, 2] = p2."""
    a = p[:, 0] - p[:, 2]
    b = p[:, 1] - p[:, 2]
    det = a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / det
    out = np.empty((len(p), 3, 2))
    out[:, 0, 0], out[:, 0, 1] = b[:, 1] * inv, -b[:, 0] * inv
    out[:, 1, 0], out[:, 1, 1] = -a[:, 1] * inv, a[:, 0] * inv
    out[:, 2] = p[:, 2]
    bad = ~np.isfinite(out).all(axis=(1, 2))
    out[bad] = np.nan  # a degenerate triangle holds nothing
    return out
