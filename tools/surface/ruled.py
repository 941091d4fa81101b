"""The ruled (lofted) surface between a bottom and a top curve, and its horizontal cuts.

A ruling joins ``B(t)`` and ``C(t)`` (same curve parameter ``t``). The horizontal plane at
height ``z`` cuts the ruling at ``s = (z - Bz) / (Cz - Bz)``, so the cut curve is, in plan,

    q(t; z) = P(t) + z Q(t),   P = Bxy - Bz / Dz * Dxy,   Q = Dxy / Dz,   D = C - B

(rulings extended as straight lines beyond the curves where needed). Its plan length from
the left edge is ``l(t; z) = int_0^t |P' + z Q'| dt``. ``P`` and ``Q`` are held as degree-7
polynomials on fine sub-intervals of the knot spans (exact when ``Dz`` is constant);
``l(t_k; z)`` at each break point is a Chebyshev series in ``z``; inside a sub-interval the
length is the quintic Hermite interpolant of the end values, speeds |q'| and their
derivatives. Mapping is vectorised Newton on these.
"""

from __future__ import annotations

import numpy as np
from numpy.polynomial import chebyshev as cheb

from .bspline import Curve

_DEG = 7  # degree of the local polynomials of P and Q
NEAREST_BY_SCAN = 32  # up to this many points, the nearest samples by a scan, not a tree
_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(6)


class OutsideSurface(ValueError):
    """Points that fall outside the (slightly extended) surface; ``index`` names them."""

    def __init__(self, message: str, index: np.ndarray):
        super().__init__(message)
        self.index = index


def _break_points(bottom: Curve, top: Curve, min_pieces: int = 2048) -> np.ndarray:
    knots = np.unique(np.concatenate([bottom.t, top.t]))
    knots = knots[(knots >= 0.0) & (knots <= 1.0)]
    r = max(1, int(np.ceil(min_pieces / (len(knots) - 1))))
    frac = np.arange(r) / r
    inner = (knots[:-1, None] + np.diff(knots)[:, None] * frac).ravel()
    return np.concatenate([inner, [1.0]])


def _columns(coef: np.ndarray) -> list[list[np.ndarray]]:
    """Contiguous 1-D columns [power][component] of a (k, p, 4) coefficient array."""
    return [[np.ascontiguousarray(coef[:, p, c]) for c in range(4)] for p in range(coef.shape[1])]


class RuledSurface:
    """Numerics of the ruled surface ``B(t) + s (C(t) - B(t))``, t, s in [0, 1]; metres."""

    def __init__(self, bottom: Curve, top: Curve):
        self.bottom, self.top = bottom, top
        self.tk = _break_points(bottom, top)
        self.h = np.diff(self.tk)
        k = len(self.h)
        # Chebyshev points inside each sub-interval; fit P, Q there.
        xs = np.cos(np.pi * (np.arange(_DEG + 1) + 0.5) / (_DEG + 1))
        t = (self.tk[:-1, None] + (xs + 1) / 2 * self.h[:, None]).ravel()
        pq = self._pq_exact(t).reshape(k, _DEG + 1, 4)
        vinv = np.linalg.inv(np.polynomial.polynomial.polyvander(xs, _DEG))
        self.coef = np.einsum("pj,kjc->kpc", vinv, pq)  # (k, deg+1, 4) ascending powers
        # derivatives fitted to exact derivatives (d/dx = h/2 d/dt): no round-off growth
        dpq = self._pq_exact(t, nu=1).reshape(k, _DEG + 1, 4) * (self.h[:, None, None] / 2)
        vinv_d = np.linalg.pinv(np.polynomial.polynomial.polyvander(xs, _DEG - 1))
        self.dcoef = np.einsum("pj,kjc->kpc", vinv_d, dpq)  # (k, deg, 4)
        self.ddcoef = self.dcoef[:, 1:, :] * np.arange(1, _DEG)[None, :, None]
        kb = np.arange(k + 1)
        ones = np.ones(k + 1)
        dk = self._horner(self.dcoef, np.minimum(kb, k - 1), np.where(kb < k, -ones, ones))
        self.dk = dk * (2.0 / self.h[np.minimum(kb, k - 1), None])  # dP/dt, dQ/dt at tk
        self.dkT = np.ascontiguousarray(self.dk.T)
        ddk = self._horner(self.ddcoef, np.minimum(kb, k - 1), np.where(kb < k, -ones, ones))
        self.ddkT = np.ascontiguousarray((ddk * (2.0 / self.h[np.minimum(kb, k - 1), None]) ** 2).T)
        dz = self.top(self.tk)[:, 2] - self.bottom(self.tk)[:, 2]
        self.min_height = float(dz.min())
        self.z_bottom = float(self.bottom(self.tk)[:, 2].min())
        self.z_top = float(self.top(self.tk)[:, 2].max())
        pad = 0.05 * (self.z_top - self.z_bottom)
        self.z_lo, self.z_hi = self.z_bottom - pad, self.z_top + pad
        self._build_length_series()
        self.L_inner = float(self.cut_length(np.array([self.z_bottom]))[0])
        self.L_outer = float(self.cut_length(np.array([self.z_top]))[0])
        self._build_guess_table()

    # -- exact quantities from the B-splines -------------------------------------------------
    def _pq_exact(self, t: np.ndarray, nu: int = 0) -> np.ndarray:
        """P, Q (nu = 0) or dP/dt, dQ/dt (nu = 1) from the B-splines, (n, 4)."""
        b, c = self.bottom(t), self.top(t)
        d = c - b
        q = d[:, :2] / d[:, 2:3]
        if nu == 0:
            return np.hstack([b[:, :2] - b[:, 2:3] * q, q])
        db, dc = self.bottom(t, 1), self.top(t, 1)
        dd = dc - db
        dq = (dd[:, :2] - q * dd[:, 2:3]) / d[:, 2:3]
        dp = db[:, :2] - db[:, 2:3] * q - b[:, 2:3] * dq
        return np.hstack([dp, dq])

    # -- local polynomials ----------------------------------------------------------------------
    def _locate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        k = np.clip(np.searchsorted(self.tk, t, side="right") - 1, 0, len(self.h) - 1)
        x = 2.0 * (t - self.tk[k]) / self.h[k] - 1.0
        return k, x

    def _horner(self, coef: np.ndarray, k: np.ndarray, x: np.ndarray) -> np.ndarray:
        """Evaluate the (k, p, 4) polynomials at local x (n,): (n, 4).

        Works on contiguous 1-D coefficient columns (np.take), which is several times
        faster than gathering (n, p, 4) blocks; the columns are kept per surface."""
        cache = self.__dict__.setdefault("_cols", {})
        cols = cache.get(id(coef))
        if cols is None:
            cols = cache[id(coef)] = _columns(coef)
        out = np.empty((len(k), 4))
        for c in range(4):
            acc = np.take(cols[-1][c], k)
            for p in range(len(cols) - 2, -1, -1):
                acc *= x
                acc += np.take(cols[p][c], k)
            out[:, c] = acc
        return out

    @staticmethod
    def _horner_grid(coef: np.ndarray, k: np.ndarray, x: np.ndarray) -> np.ndarray:
        """The same at local x (n, g): (n, g, 4)."""
        out = np.broadcast_to(coef[k, None, -1, :], (*x.shape, 4)).copy()
        for p in range(coef.shape[1] - 2, -1, -1):
            out *= x[..., None]
            out += coef[k, None, p, :]
        return out

    def pq(self, t: np.ndarray, nu: int = 0) -> np.ndarray:
        """(n, 4) = Px, Py, Qx, Qy (or their ``nu``-th t-derivative) at parameters ``t``.

        Beyond t in [0, 1] the surface continues along the end tangents (linearly)."""
        t = np.asarray(t, dtype=float)
        tc = np.clip(t, 0.0, 1.0)
        k, x = self._locate(tc)
        coef = (self.coef, self.dcoef, self.ddcoef)[nu]
        out = self._horner(coef, k, x) * (2.0 / self.h[k, None]) ** nu
        off = t - tc
        if nu == 0 and off.any():
            m = off != 0
            d = self._horner(self.dcoef, k[m], x[m]) * (2.0 / self.h[k[m], None])
            out[m] += off[m, None] * d
        if nu == 2:
            out[off != 0] = 0.0
        return out

    def point(self, t: np.ndarray, z: np.ndarray) -> np.ndarray:
        """(n, 3) surface points on the cut at height ``z`` at parameter ``t``."""
        v = self.pq(t)
        return np.column_stack([v[:, 0] + z * v[:, 2], v[:, 1] + z * v[:, 3], z])

    def tangent(self, t: np.ndarray, z: np.ndarray) -> np.ndarray:
        """(n, 2) plan derivative dq/dt of the cut at height ``z``."""
        d = self.pq(t, 1)
        return np.column_stack([d[:, 0] + z * d[:, 2], d[:, 1] + z * d[:, 3]])

    def speed(self, t: np.ndarray, z: np.ndarray) -> np.ndarray:
        """|dq/dt| of the cut at height z (m per unit t)."""
        return np.linalg.norm(self.tangent(t, z), axis=1)

    def _partial(self, k: np.ndarray, t: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Plan length of the cut at z from break point ``tk[k]`` to ``t`` (Gauss)."""
        a = self.tk[k]
        frac = (t - a) / self.h[k]  # in local units
        x = frac[:, None] * (_GAUSS_X[None, :] + 1.0) - 1.0  # (n, g) local coordinates
        d = self._horner_grid(self.dcoef, k, x)  # (n, g, 4), d/dx
        vx = d[..., 0] + z[:, None] * d[..., 2]
        vy = d[..., 1] + z[:, None] * d[..., 3]
        f = np.sqrt(vx * vx + vy * vy)  # |dq/dx|
        return (f @ _GAUSS_W) * frac  # dx-interval length = 2*frac, Gauss weight half

    # -- cumulative lengths at break points: Chebyshev series in z -------------------------
    def _zeta(self, z: np.ndarray) -> np.ndarray:
        return (2.0 * z - (self.z_lo + self.z_hi)) / (self.z_hi - self.z_lo)

    def _build_length_series(self) -> None:
        k = len(self.h)
        kk = np.repeat(np.arange(k), 1)
        for m in (16, 24, 32, 48, 64):
            nodes = np.cos(np.pi * (np.arange(m) + 0.5) / m)
            zs = self.z_lo + (nodes + 1) / 2 * (self.z_hi - self.z_lo)
            seg = np.empty((k, m))
            for j, z in enumerate(zs):
                seg[:, j] = self._partial(kk, self.tk[1:], np.full(k, z))
            cum = np.vstack([np.zeros((1, m)), np.cumsum(seg, axis=0)])  # (k+1, m)
            coef = np.linalg.solve(cheb.chebvander(nodes, m - 1), cum.T).T  # (k+1, m)
            tail = np.abs(coef[-1, -3:]).max()
            if tail < 1e-13 * max(abs(coef[-1, 0]), 1.0):
                break
        self.lcoef = coef
        self.lcoefT = np.ascontiguousarray(coef.T)
        self.series_tail = float(tail)

    def _series(self, k: np.ndarray, z: np.ndarray) -> np.ndarray:
        """l(tk[k]; z) by Clenshaw on the gathered coefficient rows."""
        x2 = 2.0 * self._zeta(z)
        c = self.lcoefT
        b1 = np.zeros_like(x2)
        b2 = np.zeros_like(x2)
        for j in range(c.shape[0] - 1, 0, -1):
            b1, b2 = x2 * b1 - b2 + np.take(c[j], k), b1
        return 0.5 * x2 * b1 - b2 + np.take(c[0], k)

    def _break_speed(self, k: np.ndarray, z: np.ndarray) -> np.ndarray:
        """|dq/dt| at break point tk[k] on the cut at height z."""
        d = self.dkT
        vx = np.take(d[0], k) + z * np.take(d[2], k)
        vy = np.take(d[1], k) + z * np.take(d[3], k)
        return np.sqrt(vx * vx + vy * vy)

    def _break_jets(self, k: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """dl/dt = |q'| and d2l/dt2 = q'.q''/|q'| at break point tk[k], height z."""
        d, dd = self.dkT, self.ddkT
        vx = np.take(d[0], k) + z * np.take(d[2], k)
        vy = np.take(d[1], k) + z * np.take(d[3], k)
        ax = np.take(dd[0], k) + z * np.take(dd[2], k)
        ay = np.take(dd[1], k) + z * np.take(dd[3], k)
        speed = np.sqrt(vx * vx + vy * vy)
        return speed, (vx * ax + vy * ay) / speed

    def _jets(self, k, z, lk=None, lk1=None):
        """End data of sub-interval k at height z: values, h * slopes, h^2 * curvatures."""
        h = self.h[k]
        if lk is None:
            lk, lk1 = self._series(k, z), self._series(k + 1, z)
        s0, a0 = self._break_jets(k, z)
        s1, a1 = self._break_jets(k + 1, z)
        return lk, lk1, s0 * h, s1 * h, a0 * h * h, a1 * h * h

    def _hermite(self, k, tau, z, jets=None):
        """l(t; z) and dl/dt at t = tk[k] + tau h[k]: the quintic Hermite interpolant of
        the series values and the exact first and second length derivatives at the
        sub-interval's two break points."""
        h = self.h[k]
        lk, lk1, m0, m1, a0, a1 = self._jets(k, z) if jets is None else jets
        t2 = tau * tau
        t3 = t2 * tau
        t4 = t3 * tau
        t5 = t4 * tau
        dp = lk1 - lk
        # l = lk + dp H5 + m0 H1 + m1 H4 + a0 H2 + a1 H3 (H0 + H5 = 1)
        h5 = 10 * t3 - 15 * t4 + 6 * t5
        h1 = tau - 6 * t3 + 8 * t4 - 3 * t5
        h4 = -4 * t3 + 7 * t4 - 3 * t5
        h2 = 0.5 * (t2 - 3 * t3 + 3 * t4 - t5)
        h3 = 0.5 * (t3 - 2 * t4 + t5)
        ell = lk + dp * h5 + m0 * h1 + m1 * h4 + a0 * h2 + a1 * h3
        d5 = 30 * t2 - 60 * t3 + 30 * t4
        d1 = 1 - 18 * t2 + 32 * t3 - 15 * t4
        d4 = -12 * t2 + 28 * t3 - 15 * t4
        d2 = 0.5 * (2 * tau - 9 * t2 + 12 * t3 - 5 * t4)
        d3 = 0.5 * (3 * t2 - 8 * t3 + 5 * t4)
        dl = dp * d5 + m0 * d1 + m1 * d4 + a0 * d2 + a1 * d3
        return ell, dl / h

    def length(self, t: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Plan length l(t; z) along the horizontal cut at height z from t = 0, m."""
        t = np.asarray(t, dtype=float)
        z = np.asarray(z, dtype=float)
        tc = np.clip(t, 0.0, 1.0)
        k, x = self._locate(tc)
        ell = self._hermite(k, (x + 1) / 2, z)[0]
        off = t - tc
        if off.any():  # the surface continues along its end tangents
            end = np.where(off < 0, 0, len(self.h))
            ell = ell + off * self._break_speed(end, z)
        return ell

    def cut_length(self, z: np.ndarray) -> np.ndarray:
        """Plan length of the whole cut (t from 0 to 1) at height z, m."""
        z = np.asarray(z, dtype=float)
        return cheb.chebval(self._zeta(z), self.lcoef[-1])

    # -- inverse of l(.; z) -------------------------------------------------------------------
    def _build_guess_table(self) -> None:
        self.gz = np.linspace(self.z_lo, self.z_hi, 65)
        self.glam = np.linspace(0.0, 1.0, 4097)
        rows = []
        kall = np.arange(len(self.tk))
        for z in self.gz:
            lk = self._series(kall, np.full(len(kall), z))
            rows.append(np.interp(self.glam, lk / lk[-1], self.tk))
        self.gt = np.array(rows)

    def _guess_t(self, ell: np.ndarray, z: np.ndarray) -> np.ndarray:
        lam = ell / self.cut_length(z)
        fj = np.clip((z - self.gz[0]) / (self.gz[1] - self.gz[0]), 0, len(self.gz) - 1.000001)
        j = fj.astype(np.int64)
        wj = fj - j
        fi = np.clip(lam, 0.0, 1.0) * (len(self.glam) - 1)
        i = np.minimum(fi.astype(np.int64), len(self.glam) - 2)
        wi = fi - i
        g = self.gt
        t0 = (1 - wi) * g[j, i] + wi * g[j, i + 1]
        t1 = (1 - wi) * g[j + 1, i] + wi * g[j + 1, i + 1]
        return (1 - wj) * t0 + wj * t1

    def solve_t(self, ell: np.ndarray, z: np.ndarray, tol: float = 1e-12) -> np.ndarray:
        """The parameter t where the cut at height z has plan length ``ell`` from t = 0."""
        ell = np.asarray(ell, dtype=float)
        z = np.asarray(z, dtype=float)
        k, _ = self._locate(self._guess_t(ell, z))
        last = len(self.h) - 1
        lk, lk1 = self._series(k, z), self._series(k + 1, z)
        for _ in range(len(self.h)):  # move to the sub-interval holding ell
            down = (ell < lk) & (k > 0)
            up = (ell > lk1) & (k < last)
            if not (down.any() or up.any()):
                break
            move = down | up
            k = np.where(down, k - 1, np.where(up, k + 1, k))
            km = k[move]
            lk[move], lk1[move] = self._series(km, z[move]), self._series(km + 1, z[move])
        span = np.where(lk1 > lk, lk1 - lk, 1.0)
        tau = (ell - lk) / span
        scale = max(self.L_inner, self.L_outer)
        jets = self._jets(k, z, lk, lk1)
        for _ in range(20):
            f, dl = self._hermite(k, tau, z, jets)
            step = (f - ell) / (dl * self.h[k])
            tau = tau - step
            if np.abs(f - ell).max(initial=0.0) < tol * scale:
                break
        t = self.tk[k] + tau * self.h[k]
        total = lk1  # at the last sub-interval: the whole cut
        lo = ell < 0
        hi = (k == last) & (ell > total)
        if lo.any() or hi.any():
            t = np.where(lo, ell / self._break_speed(np.zeros_like(k), z), t)
            end = np.full_like(k, len(self.h))
            t = np.where(hi, 1.0 + (ell - total) / self._break_speed(end, z), t)
        return t

    # -- plan-nearest parameter of a point on its cut ----------------------------------------
    def project_t(self, xyz: np.ndarray, t0: np.ndarray | None = None) -> np.ndarray:
        """Parameter t of the point of the cut at height z nearest (in plan) to ``xyz``."""
        xyz = np.asarray(xyz, dtype=float)
        z = xyz[:, 2]
        if t0 is None:
            t0 = self._nearest_sample(xyz)
        t = t0
        for _ in range(30):
            v = self.pq(t)
            d1 = self.pq(t, 1)
            d2 = self.pq(t, 2)
            r = np.column_stack(
                [v[:, 0] + z * v[:, 2] - xyz[:, 0], v[:, 1] + z * v[:, 3] - xyz[:, 1]]
            )
            q1 = np.column_stack([d1[:, 0] + z * d1[:, 2], d1[:, 1] + z * d1[:, 3]])
            q2 = np.column_stack([d2[:, 0] + z * d2[:, 2], d2[:, 1] + z * d2[:, 3]])
            g = (r * q1).sum(1)
            gp = (q1 * q1).sum(1) + (r * q2).sum(1)
            step = g / np.where(gp > 0, gp, (q1 * q1).sum(1))
            t = t - step
            if np.abs(step).max(initial=0.0) < 1e-15:
                break
        return t

    def _nearest_sample(self, xyz: np.ndarray) -> np.ndarray:
        if not hasattr(self, "_samples"):
            ts = self.tk
            zs = np.linspace(self.z_lo, self.z_hi, 9)
            tt, zz = np.meshgrid(ts, zs, indexing="ij")
            self._samples = self.point(tt.ravel(), zz.ravel())
            self._tree_t = tt.ravel()
        if len(xyz) <= NEAREST_BY_SCAN:  # a few points: no tree (nor scipy.spatial) needed
            d = xyz[:, None, :] - self._samples[None, :, :]
            idx = np.argmin((d * d).sum(axis=2), axis=1)
            return self._tree_t[idx]
        if not hasattr(self, "_tree"):
            from scipy.spatial import cKDTree

            self._tree = cKDTree(self._samples)
        _, idx = self._tree.query(xyz)
        return self._tree_t[idx]

    # -- normals --------------------------------------------------------------------------------
    def raw_normals(self, t: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Unit normals dp/dt x dp/dz (right of the curve direction, seen from above)."""
        v = self.pq(t)
        d = self.pq(t, 1)
        qx, qy = d[:, 0] + z * d[:, 2], d[:, 1] + z * d[:, 3]
        n = np.column_stack([qy, -qx, qx * v[:, 3] - qy * v[:, 2]])
        return n / np.linalg.norm(n, axis=1, keepdims=True)
