"""The wall surface: two boundary curves by poles, the ruled surface between them, its
unfolded 2D domain (thesis 6.4.3) and the mappings between the two.

Domain coordinates: ``u`` = plan length along the horizontal cut at height ``v``, scaled to
the bottom (inner) length, m; ``v`` = height z, m. The thesis's increment:
``L_scaled(z) = L_inner + (L_outer - L_inner) (z - z_bottom) / (H_max - z_bottom)`` and
``length along the cut = u * L_scaled(z) / L_inner``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .bspline import curve_by_poles
from .ruled import OutsideSurface, RuledSurface

METHODS = ("thesis", "exact")


def _ruled(name: str, doc: str) -> property:
    """A read-only property passing ``name`` of the surface's ruled surface through."""
    return property(lambda self: getattr(self.ruled, name), doc=doc)


@dataclass
class Surface:
    """Bottom and top poles (n, 3), m; optional laws as (k, 2) tables; free meta."""

    bottom_poles: np.ndarray
    top_poles: np.ndarray
    degree: int = 3
    top_law: np.ndarray | None = None  # (length, height) rows, m
    span_law: np.ndarray | None = None  # roof span law: (length along top edge, span), m
    meta: dict[str, str] = field(default_factory=dict)

    # -- geometry -----------------------------------------------------------------------
    @cached_property
    def bottom(self):
        return curve_by_poles(self.bottom_poles, self.degree)

    @cached_property
    def top(self):
        return curve_by_poles(self.top_poles, self.degree)

    @cached_property
    def ruled(self) -> RuledSurface:
        return RuledSurface(self.bottom, self.top)

    L_inner = _ruled("L_inner", "Plan length of the cut at the bottom height (bottom curve), m.")
    L_outer = _ruled("L_outer", "Plan length of the cut at H_max (the top curve if level), m.")
    H_max = _ruled("z_top", "Height of the top of the wall, m.")
    z_bottom = _ruled("z_bottom", "Height of the bottom of the wall, m.")

    def l_scaled(self, z: np.ndarray) -> np.ndarray:
        """The thesis's scaled cut length at height z, m."""
        r = self.ruled
        return r.L_inner + (r.L_outer - r.L_inner) * (np.asarray(z) - r.z_bottom) / (
            r.z_top - r.z_bottom
        )

    @cached_property
    def orientation(self) -> float:
        """+1 if the raw normal (right of the curve direction) is the outer face, else -1.

        Outer face = the side the wall leans towards; for a vertical wall, the side away
        from the centre of curvature of the bottom curve.
        """
        r = self.ruled
        t = np.linspace(0, 1, 257)
        z = np.full_like(t, 0.5 * (r.z_bottom + r.z_top))
        n = r.raw_normals(t, z)
        lean = (n[:, 0] * r.pq(t)[:, 2] + n[:, 1] * r.pq(t)[:, 3]).mean()
        if abs(lean) > 1e-9:
            return 1.0 if lean > 0 else -1.0
        d = r.tangent(t, z)
        turn = (d[:-1, 0] * d[1:, 1] - d[:-1, 1] * d[1:, 0]).sum()
        return 1.0 if turn > 0 else -1.0

    # -- the mapping ---------------------------------------------------------------------
    def locate(self, uv: np.ndarray) -> np.ndarray:
        """Curve parameter t of domain points (thesis method); raises OutsideSurface."""
        uv = np.asarray(uv, dtype=float).reshape(-1, 2)
        r = self.ruled
        v = uv[:, 1]
        bad = (v < r.z_lo) | (v > r.z_hi) | ~np.isfinite(uv).all(axis=1)
        if bad.any():
            raise OutsideSurface("height outside the surface", np.flatnonzero(bad))
        t = r.solve_t(uv[:, 0] * self.l_scaled(v) / r.L_inner, v)
        bad = (t < -0.02) | (t > 1.02)
        if bad.any():
            raise OutsideSurface("length outside the surface", np.flatnonzero(bad))
        return t

    def to_3d(self, uv: np.ndarray, method: str = "thesis") -> np.ndarray:
        """(n, 3) points on the surface of domain points (n, 2), m."""
        if method == "exact":
            return self.development.to_3d(uv)
        _check_method(method)
        uv = np.asarray(uv, dtype=float).reshape(-1, 2)
        return self.ruled.point(self.locate(uv), uv[:, 1])

    def to_2d(self, xyz: np.ndarray, method: str = "thesis") -> np.ndarray:
        """(n, 2) domain points of surface points (n, 3); the exact inverse of to_3d."""
        if method == "exact":
            return self.development.to_2d(xyz)
        _check_method(method)
        xyz = np.asarray(xyz, dtype=float).reshape(-1, 3)
        r = self.ruled
        z = xyz[:, 2]
        t = r.project_t(xyz)
        u = r.length(t, z) * r.L_inner / self.l_scaled(z)
        return np.column_stack([u, z])

    def off_surface(self, xyz: np.ndarray) -> np.ndarray:
        """Plan distance of points to the surface at their own height, m."""
        xyz = np.asarray(xyz, dtype=float).reshape(-1, 3)
        t = self.ruled.project_t(xyz)
        return np.linalg.norm(self.ruled.point(t, xyz[:, 2])[:, :2] - xyz[:, :2], axis=1)

    def map_points(self, uv: np.ndarray, method: str = "thesis") -> tuple[np.ndarray, np.ndarray]:
        """Surface points (n, 3) and outer unit normals (n, 3) of domain points, one solve."""
        uv = np.asarray(uv, dtype=float).reshape(-1, 2)
        if method == "exact":
            t, s = self.development.locate(uv)
            b, c = self.bottom(t), self.top(t)
            xyz = b + s[:, None] * (c - b)
        else:
            _check_method(method)
            t = self.locate(uv)
            xyz = self.ruled.point(t, uv[:, 1])
        return xyz, self.orientation * self.ruled.raw_normals(t, xyz[:, 2])

    def normals(self, uv: np.ndarray, method: str = "thesis") -> np.ndarray:
        """(n, 3) unit normals on the outer face (the side the wall leans to)."""
        return self.map_points(uv, method)[1]

    def normals_at(self, xyz: np.ndarray) -> np.ndarray:
        """(n, 3) outer unit normals at surface points."""
        xyz = np.asarray(xyz, dtype=float).reshape(-1, 3)
        t = self.ruled.project_t(xyz)
        return self.orientation * self.ruled.raw_normals(t, xyz[:, 2])

    @cached_property
    def development(self):
        from .develop import Development

        return Development(self)

    # -- the domain ------------------------------------------------------------------------
    def _edge_uv(self, t: np.ndarray, z: np.ndarray) -> np.ndarray:
        r = self.ruled
        return np.column_stack([r.length(t, z) * r.L_inner / self.l_scaled(z), z])

    @cached_property
    def _top_edge(self) -> np.ndarray:
        """Dense (t, u, v) along the top edge, u increasing."""
        t = np.linspace(0.0, 1.0, 8193)
        uv = self._edge_uv(t, self.top(t)[:, 2])
        return np.column_stack([t, uv])

    def domain(self, n_edge: int = 257, method: str = "thesis") -> tuple[np.ndarray, list[str]]:
        """The domain polygon (k, 2), counter-clockwise, and the tag of each edge
        (from a vertex to the next): bottom, right, top, left."""
        if method == "exact":
            return self.development.domain(n_edge)
        _check_method(method)
        t = np.linspace(0.0, 1.0, n_edge)
        bz = self.bottom(t)[:, 2]
        tz = self.top(t)[:, 2]
        flat_b = np.ptp(bz) < 1e-12
        flat_t = np.ptp(tz) < 1e-12
        tb = t[[0, -1]] if flat_b else t
        bottom = self._edge_uv(tb, self.bottom(tb)[:, 2])
        zr = np.linspace(self.bottom(np.array([1.0]))[0, 2], self.top(np.array([1.0]))[0, 2], 17)
        right = self._edge_uv(np.ones_like(zr), zr)
        tt = t[[-1, 0]] if flat_t else t[::-1]
        top = self._edge_uv(tt, self.top(tt)[:, 2])
        zl = np.linspace(self.top(np.array([0.0]))[0, 2], self.bottom(np.array([0.0]))[0, 2], 17)
        left = self._edge_uv(np.zeros_like(zl), zl)
        parts = [
            (_simplify(bottom)[:-1], "bottom"),
            (_simplify(right)[:-1], "right"),
            (_simplify(top)[:-1], "top"),
            (_simplify(left)[:-1], "left"),
        ]
        uv = np.vstack([p for p, _ in parts])
        edges = [e for p, e in parts for _ in range(len(p))]
        return uv, edges

    def top_height(self, u: np.ndarray) -> np.ndarray:
        """Height v of the domain's top edge at domain length u, m."""
        e = self._top_edge
        return np.interp(u, e[:, 1], e[:, 2])

    @cached_property
    def _top_plan(self) -> np.ndarray:
        from .bspline import plan_length

        return plan_length(self.top, 16385)

    def top_length(self) -> float:
        """Plan length along the top curve, m (the length of the roof span law)."""
        return float(self._top_plan[-1])

    def length_along_top(self, uv: np.ndarray) -> np.ndarray:
        """Plan length along the top curve, from its start, at the t of domain points, m."""
        t = np.clip(self.locate(uv), 0.0, 1.0)
        return np.interp(t, np.linspace(0.0, 1.0, len(self._top_plan)), self._top_plan)

    def roof_span_table(self):
        """The roof span law as a Table (columns length, span; m), or None when absent."""
        from cellwall.formats.model import Table

        if self.span_law is None:
            return None
        return Table({"length": self.span_law[:, 0].copy(), "span": self.span_law[:, 1].copy()})

    def roof_span(self, length: np.ndarray) -> np.ndarray:
        """The roof span law at plan lengths along the top edge, m (constant beyond its
        ends); NaN when the surface has no law."""
        length = np.asarray(length, dtype=float)
        if self.span_law is None:
            return np.full(length.shape, np.nan)
        return np.interp(length, self.span_law[:, 0], self.span_law[:, 1])

    roof_span_at = roof_span

    def model_with_domain(self, model, method: str = "thesis"):
        """A copy of ``model`` carrying this surface's domain (and roof span) tables."""
        from .file import model_with_domain

        return model_with_domain(model, self, method)

    # -- figures ----------------------------------------------------------------------------
    def area(self, n: int = 4096) -> float:
        """Surface area between the curves, m2 (Gauss-Legendre in t and s)."""
        g, w = np.polynomial.legendre.leggauss(8)
        edges = np.linspace(0, 1, n + 1)
        t = ((edges[:-1, None] + edges[1:, None]) / 2 + np.diff(edges)[:, None] / 2 * g).ravel()
        wt = (np.diff(edges)[:, None] / 2 * w).ravel()
        s, ws = (g + 1) / 2, w / 2
        b, c = self.bottom(t), self.top(t)
        db, dc = self.bottom.derivative()(t), self.top.derivative()(t)
        d = c - b
        total = 0.0
        for sj, wj in zip(s, ws, strict=True):
            pt = db + sj * (dc - db)
            total += wj * (np.linalg.norm(np.cross(pt, d), axis=1) * wt).sum()
        return float(total)

    def lean_deg(self) -> np.ndarray:
        """Angle of the rulings from the vertical at 1025 stations, degrees (+ = outward)."""
        t = np.linspace(0, 1, 1025)
        d = self.top(t) - self.bottom(t)
        r = self.ruled
        n = self.orientation * r.raw_normals(t, self.bottom(t)[:, 2])
        sign = np.sign((d[:, :2] * n[:, :2]).sum(1))
        return np.degrees(np.arctan2(np.linalg.norm(d[:, :2], axis=1), d[:, 2])) * sign

    def twist_deg(self) -> np.ndarray:
        """Rotation of the normal along each ruling (0 = developable), 1025 stations, deg."""
        t = np.linspace(0, 1, 1025)
        b, c = self.bottom(t), self.top(t)
        db, dc = self.bottom.derivative()(t), self.top.derivative()(t)
        n0 = np.cross(db, c - b)
        n1 = np.cross(dc, c - b)
        return np.degrees(np.arctan2(np.linalg.norm(np.cross(n0, n1), axis=1), (n0 * n1).sum(1)))

    def figures(self) -> dict[str, float]:
        """The summary numbers printed by ``cw-loft -v`` and written to the meta."""
        return dict(self._figures)

    @cached_property
    def _figures(self) -> dict[str, float]:
        lean = self.lean_deg()
        return {
            "L_inner": self.L_inner,
            "L_outer": self.L_outer,
            "top_length": self.top_length(),
            "z_bottom": self.z_bottom,
            "H_max": self.H_max,
            "H_min_top": float(self.top(np.linspace(0, 1, 4097))[:, 2].min()),
            "area": self.area(),
            "lean_min_deg": float(lean.min()),
            "lean_mean_deg": float(lean.mean()),
            "lean_max_deg": float(lean.max()),
            "twist_max_deg": float(self.twist_deg().max()),
        }


def _check_method(method: str) -> None:
    if method not in METHODS:
        raise ValueError(f"unknown mapping method {method!r} (thesis or exact)")


def _simplify(pts: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Drop interior points of a polyline that lie on the chord of their neighbours."""
    if len(pts) <= 2:
        return pts
    a, b = pts[0], pts[-1]
    d = b - a
    w = pts - a
    off = np.abs(d[0] * w[:, 1] - d[1] * w[:, 0]) / max(np.linalg.norm(d), 1e-300)
    return pts[[0, -1]] if off.max() < tol else pts
