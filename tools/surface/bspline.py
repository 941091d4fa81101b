"""B-spline curves by poles (control points listed in sequence), as GenerativeComponents'
``BSplineCurve.ByPoles``: clamped knots, uniform in the curve parameter ``t`` in [0, 1].

The curves are evaluated by :class:`Curve`, de Boor's recursion in numpy: the same
operations in the same order as scipy's ``BSpline``, so the same numbers to the last bit
(tests/tools/test_surface_curves.py), without the start-up cost of ``scipy.interpolate``
in every command that maps onto a surface. Fitting (:func:`fit_poles`) uses scipy.
"""

from __future__ import annotations

import numpy as np


class Curve:
    """A B-spline curve: knots ``t`` (m,), coefficients ``c`` (n, d), degree ``k``; called
    with parameters x (any shape) it gives the points (x.shape + (d,)) or their ``nu``-th
    derivative. Beyond the knot range it continues the end polynomial pieces (scipy's
    ``extrapolate=True``)."""

    def __init__(self, t: np.ndarray, c: np.ndarray, k: int):
        self.t = np.ascontiguousarray(t, dtype=float)
        self.c = np.ascontiguousarray(c, dtype=float)
        self.k = int(k)
        n = len(self.t) - self.k - 1
        if n < self.k + 1 or len(self.c) < n:
            raise ValueError(f"{len(self.t)} knots and {len(self.c)} coefficients: not degree {k}")

    def __call__(self, x, nu: int = 0) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        shape = x.shape
        x = x.ravel()
        t, k = self.t, self.k
        n = len(t) - k - 1
        # interval ell with t[ell] <= x < t[ell + 1], within [k, n - 1]
        ell = np.clip(np.searchsorted(t, x, side="right") - 1, k, n - 1)
        h = self._basis(x, ell, nu)
        c = self.c.reshape(len(self.c), -1)
        out = np.zeros((len(x), c.shape[1]))
        for a in range(k + 1):  # the sum in scipy's order
            out += np.take(c, ell + (a - k), axis=0) * h[a][:, None]
        out[np.isnan(x)] = np.nan
        return out.reshape(shape + self.c.shape[1:])

    def _basis(self, x: np.ndarray, ell: np.ndarray, nu: int) -> list[np.ndarray]:
        """The k + 1 B-splines not zero at x (or their nu-th derivatives) by de Boor's
        recursion, with scipy's operations in scipy's order (``_deBoor_D``)."""
        t, k = self.t, self.k
        if nu > k:
            return [np.zeros_like(x) for _ in range(k + 1)]
        h = [np.ones_like(x)]
        for j in range(1, k + 1):  # h[m] set at step m is updated at step m + 1
            hh, h = h, [np.zeros_like(x)] * (j + 1)
            for m in range(1, j + 1):
                xb, xa = np.take(t, ell + m), np.take(t, ell + (m - j))
                # a zero-length knot span: w = 0 leaves h[m - 1] as it is and h[m] zero,
                # as scipy's explicit test does (only the sign of a zero may differ,
                # which no sum of the products can show)
                d = xb - xa
                d[d == 0.0] = np.inf
                if j <= k - nu:
                    w = hh[m - 1] / d
                    h[m - 1] = h[m - 1] + w * (xb - x)
                    h[m] = w * (x - xa)
                else:
                    w = j * hh[m - 1] / d
                    h[m - 1] = h[m - 1] - w
                    h[m] = w
        return h

    def derivative(self, nu: int = 1) -> Curve:
        """The ``nu``-th derivative as a curve of degree k - nu (scipy's ``splder``)."""
        t, k = self.t, self.k
        c = self.c
        if len(t) > len(c):
            c = np.concatenate([c, np.zeros((len(t) - len(c),) + c.shape[1:])])
        for _ in range(nu):
            dt = (t[k + 1 : -1] - t[1 : -k - 1]).reshape((-1,) + (1,) * (c.ndim - 1))
            c = (c[1 : -1 - k] - c[: -2 - k]) * k / dt
            c = np.concatenate([c, np.zeros((k,) + c.shape[1:])])
            t = t[1:-1]
            k -= 1
        return Curve(t, c, k)


def clamped_knots(n_poles: int, degree: int) -> np.ndarray:
    """The clamped uniform knot vector on [0, 1] for ``n_poles`` poles of ``degree``."""
    if n_poles < degree + 1:
        raise ValueError(f"{n_poles} poles: a degree-{degree} curve needs at least {degree + 1}")
    inner = np.linspace(0.0, 1.0, n_poles - degree + 1)
    return np.concatenate([np.zeros(degree), inner, np.ones(degree)])


def curve_by_poles(poles: np.ndarray, degree: int = 3) -> Curve:
    """The clamped B-spline curve with ``poles`` (n, d) as control points, t in [0, 1]."""
    poles = np.asarray(poles, dtype=float)
    return Curve(clamped_knots(len(poles), degree), poles, degree)


def fit_poles(t: np.ndarray, points: np.ndarray, n_poles: int, degree: int = 3) -> np.ndarray:
    """Least-squares poles (n_poles, d) of a clamped uniform curve through ``points`` at ``t``."""
    from scipy.interpolate import make_lsq_spline

    knots = clamped_knots(n_poles, degree)
    return make_lsq_spline(np.asarray(t, float), np.asarray(points, float), knots, degree).c


def plan_length(curve: Curve, n: int = 4096) -> np.ndarray:
    """Cumulative horizontal (x, y) length at ``n`` uniform parameters, m (Gauss per step)."""
    t = np.linspace(0.0, 1.0, n)
    g, w = np.polynomial.legendre.leggauss(6)
    a, b = t[:-1, None], t[1:, None]
    tau = (a + b) / 2 + (b - a) / 2 * g
    d = curve.derivative()(tau.ravel())[:, :2].reshape(len(a), len(g), 2)
    seg = (np.linalg.norm(d, axis=2) * w).sum(axis=1) * (b - a).ravel() / 2
    return np.concatenate([[0.0], np.cumsum(seg)])
