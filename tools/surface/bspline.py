"""B-spline curves by poles (control points listed in sequence), as GenerativeComponents'
``BSplineCurve.ByPoles``: clamped knots, uniform in the curve parameter ``t`` in [0, 1]."""

from __future__ import annotations

import numpy as np
from scipy.interpolate import BSpline, make_lsq_spline


def clamped_knots(n_poles: int, degree: int) -> np.ndarray:
    """The clamped uniform knot vector on [0, 1] for ``n_poles`` poles of ``degree``."""
    if n_poles < degree + 1:
        raise ValueError(f"{n_poles} poles: a degree-{degree} curve needs at least {degree + 1}")
    inner = np.linspace(0.0, 1.0, n_poles - degree + 1)
    return np.concatenate([np.zeros(degree), inner, np.ones(degree)])


def curve_by_poles(poles: np.ndarray, degree: int = 3) -> BSpline:
    """The clamped B-spline curve with ``poles`` (n, d) as control points, t in [0, 1]."""
    poles = np.asarray(poles, dtype=float)
    return BSpline(clamped_knots(len(poles), degree), poles, degree, extrapolate=True)


def fit_poles(t: np.ndarray, points: np.ndarray, n_poles: int, degree: int = 3) -> np.ndarray:
    """Least-squares poles (n_poles, d) of a clamped uniform curve through ``points`` at ``t``."""
    knots = clamped_knots(n_poles, degree)
    return make_lsq_spline(np.asarray(t, float), np.asarray(points, float), knots, degree).c


def plan_length(curve: BSpline, n: int = 4096) -> np.ndarray:
    """Cumulative horizontal (x, y) length at ``n`` uniform parameters, m (Gauss per step)."""
    t = np.linspace(0.0, 1.0, n)
    g, w = np.polynomial.legendre.leggauss(6)
    a, b = t[:-1, None], t[1:, None]
    tau = (a + b) / 2 + (b - a) / 2 * g
    d = curve.derivative()(tau.ravel())[:, :2].reshape(len(a), len(g), 2)
    seg = (np.linalg.norm(d, axis=2) * w).sum(axis=1) * (b - a).ravel() / 2
    return np.concatenate([[0.0], np.cumsum(seg)])
