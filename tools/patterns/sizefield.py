"""Size fields: the designer's local point distance h(u, v) in metres (thesis 6.4.1).

A raw field (constant, regions, a piecewise function of height or length, a grayscale
image, or a node field from analysis results through a rule) is sampled on a background
grid, its gradient limited to ``grade`` (|grad h| <= grade, so neighbouring cells differ
by at most a factor 1 + grade) and read back by bilinear interpolation. The limited field
keeps the unstructured generators stable where the raw field jumps (region borders).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from cellwall.formats.errors import InputError

from .domain import Domain

GRADE = 0.2  # default gradient limit: neighbours differ by <= 20 %
RAW = Callable[[np.ndarray], np.ndarray]


@dataclass
class SizeField:
    """A gradient-limited size field on a regular background grid over the domain."""

    u: np.ndarray  # grid node coordinates along u (m)
    v: np.ndarray
    h: np.ndarray  # (len(v), len(u)) sizes (m)
    grade: float

    def __call__(self, xy: np.ndarray) -> np.ndarray:
        """Bilinear interpolation on the (uniform) background grid, clamped at its edges."""
        xy = np.asarray(xy, float).reshape(-1, 2)
        nu, nv = len(self.u), len(self.v)
        fu = np.clip((xy[:, 0] - self.u[0]) / (self.u[-1] - self.u[0]) * (nu - 1), 0, nu - 1)
        fv = np.clip((xy[:, 1] - self.v[0]) / (self.v[-1] - self.v[0]) * (nv - 1), 0, nv - 1)
        i = np.minimum(fu.astype(np.int64), nu - 2)
        j = np.minimum(fv.astype(np.int64), nv - 2)
        tu, tv = fu - i, fv - j
        h = self.h
        return (1 - tv) * ((1 - tu) * h[j, i] + tu * h[j, i + 1]) + tv * (
            (1 - tu) * h[j + 1, i] + tu * h[j + 1, i + 1]
        )

    @property
    def hmin(self) -> float:
        return float(self.h.min())

    @property
    def hmax(self) -> float:
        return float(self.h.max())

    def count_estimate(self, domain: Domain) -> float:
        """Number of points a hexagonal (equilateral-triangle) arrangement at spacing h puts
        in the domain: the integral of 2 / (sqrt(3) h^2) over the area."""
        cu = 0.5 * (self.u[1:] + self.u[:-1])
        cv = 0.5 * (self.v[1:] + self.v[:-1])
        uu, vv = np.meshgrid(cu, cv)
        c = np.column_stack([uu.ravel(), vv.ravel()])
        da = np.outer(np.diff(self.v), np.diff(self.u)).ravel()
        inside = domain.contains(c)
        dens = 2.0 / (np.sqrt(3.0) * self(c) ** 2)
        du = dv = 1.0
        dens = dens * da
        return float((dens * inside).sum() * du * dv)


def build(domain: Domain, raw: RAW, grade: float = GRADE, cells: int = 400_000) -> SizeField:
    """Sample ``raw`` on a background grid (about ``cells`` nodes, finer than h/2) and
    limit its gradient."""
    u0, v0, u1, v1 = domain.bounds
    hp = checked(_on_grid(raw, np.linspace(u0, u1, 200), np.linspace(v0, v1, 60)))
    step = max(hp.min() / 2.0, np.sqrt((u1 - u0) * (v1 - v0) / cells))
    nu = int(np.ceil((u1 - u0) / step)) + 1
    nv = int(np.ceil((v1 - v0) / step)) + 1
    u = np.linspace(u0, u1, max(nu, 2))
    v = np.linspace(v0, v1, max(nv, 2))
    h = checked(_on_grid(raw, u, v))
    if grade > 0:
        h = limit_gradient(h, u[1] - u[0], v[1] - v[0], grade)
    return SizeField(u, v, h, grade)


def _on_grid(raw: RAW, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``raw`` at the nodes of the grid u x v, (len(v), len(u)); through the field's own
    ``on_grid`` when it has one (a node field: much faster than point by point)."""
    if hasattr(raw, "on_grid"):
        return raw.on_grid(u, v)
    uu, vv = np.meshgrid(u, v)
    return raw(np.column_stack([uu.ravel(), vv.ravel()])).reshape(uu.shape)


def checked(h: np.ndarray) -> np.ndarray:
    h = np.asarray(h, float)
    if not np.isfinite(h).all():
        raise InputError("the size field is not a finite number everywhere (NaN or inf)")
    if (h <= 0).any():
        raise InputError(f"the size field must be > 0 m everywhere (minimum {h.min():g})")
    return h


def limit_gradient(h: np.ndarray, du: float, dv: float, grade: float) -> np.ndarray:
    """Smallest field <= h with |grad h| <= grade (on the 8-neighbour grid), by repeated
    relaxation h_ij = min(h_ij, h_nb + grade * dist) until nothing changes."""
    h = h.copy()
    dd = np.hypot(du, dv)
    steps = [((0, 1), du), ((0, -1), du), ((1, 0), dv), ((-1, 0), dv)]
    steps += [((1, 1), dd), ((1, -1), dd), ((-1, 1), dd), ((-1, -1), dd)]
    for _ in range(10 * sum(h.shape)):
        old = h.copy()
        for (di, dj), dist in steps:
            src = h[max(0, -di) : h.shape[0] - max(0, di), max(0, -dj) : h.shape[1] - max(0, dj)]
            dst = h[max(0, di) : h.shape[0] - max(0, -di), max(0, dj) : h.shape[1] - max(0, -dj)]
            np.minimum(dst, src + grade * dist, out=dst)
        if np.array_equal(old, h):
            break
    return h


# -- raw fields -------------------------------------------------------------------------
def constant(d: float) -> RAW:
    if not (np.isfinite(d) and d > 0):
        raise InputError(f"the size must be a number > 0 m, got {d:g}")
    return lambda xy: np.full(len(xy), float(d))


def parse_pairs(text: str, what: str) -> tuple[np.ndarray, np.ndarray]:
    """'x1:d1,x2:d2,...' -> (x, d) sorted by x."""
    xs, ds = [], []
    for part in text.split(","):
        bits = part.strip().split(":")
        if len(bits) != 2:
            raise InputError(f"{what}: expected 'x:d,x:d,...', got {part.strip()!r}")
        try:
            x, d = float(bits[0]), float(bits[1])
        except ValueError:
            raise InputError(f"{what}: not a number in {part.strip()!r}") from None
        xs.append(x)
        ds.append(d)
    x, d = np.array(xs), np.array(ds)
    if not np.isfinite(x).all():
        raise InputError(f"{what}: non-finite position")
    o = np.argsort(x, kind="stable")
    return x[o], d[o]


def piecewise(axis: str, text: str) -> RAW:
    """Piecewise-linear size along ``u`` (length) or ``v`` (height), clamped at the ends:
    '0:8,15:5,33:4' = 8 m at v = 0, 5 m at 15 m, 4 m at 33 m."""
    x, d = parse_pairs(text, f"--size-{axis}")
    checked(d)
    k = 0 if axis == "u" else 1
    return lambda xy: np.interp(xy[:, k], x, d)


def regions(base: RAW, polys: list[tuple[np.ndarray, float]]) -> RAW:
    """``base`` everywhere, overridden inside each polygon by its distance (later wins)."""
    import shapely

    shapes = [(shapely.Polygon(p), float(d)) for p, d in polys]

    def f(xy):
        h = base(xy)
        for shp, d in shapes:
            h[shapely.intersects_xy(shp, xy[:, 0], xy[:, 1])] = d
        return h

    return f


def image(path: str, domain: Domain, dmin: float, dmax: float) -> RAW:
    """A grayscale image stretched over the domain's bounding box: black -> ``dmin``,
    white -> ``dmax`` (linear in the gray value), the image's top row at the top."""
    try:
        from PIL import Image, UnidentifiedImageError
    except ImportError:  # pragma: no cover
        raise InputError("reading images needs Pillow (pip install pillow)", path) from None
    try:
        with Image.open(path) as im:
            g = np.asarray(im.convert("L"), dtype=float) / 255.0
    except FileNotFoundError:
        raise InputError("no such file", path) from None
    except (UnidentifiedImageError, OSError, ValueError) as e:
        raise InputError(f"cannot read the image ({e.__class__.__name__})", path) from None
    if g.size == 0:
        raise InputError("the image is empty", path)
    checked(np.array([dmin, dmax]))
    u0, v0, u1, v1 = domain.bounds
    ny, nx = g.shape
    from scipy.interpolate import RegularGridInterpolator

    cu = u0 + (np.arange(nx) + 0.5) * (u1 - u0) / nx
    cv = v1 - (np.arange(ny) + 0.5) * (v1 - v0) / ny
    f = RegularGridInterpolator((cv[::-1], cu), g[::-1], bounds_error=False, fill_value=None)

    def raw(xy):
        q = np.column_stack([np.clip(xy[:, 1], cv[-1], cv[0]), np.clip(xy[:, 0], cu[0], cu[-1])])
        return dmin + (dmax - dmin) * np.clip(f(q), 0.0, 1.0)

    return raw


def nodal(xy: np.ndarray, values: np.ndarray, rule: tuple[np.ndarray, np.ndarray]) -> RAW:
    """A node field (values at points ``xy``) interpolated linearly over the domain
    (nearest value outside the points' hull), mapped to a distance by ``rule`` (x, d):
    piecewise linear, clamped."""
    from .interp import NodeField

    return _Mapped(NodeField(xy, values), *rule)


class _Mapped:
    """A node field mapped to distances by a piecewise-linear rule (x, d), clamped."""

    def __init__(self, field, x: np.ndarray, d: np.ndarray):
        self.field, self.x, self.d = field, x, d

    def __call__(self, q: np.ndarray) -> np.ndarray:
        return np.interp(self.field(q), self.x, self.d)

    def on_grid(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        return np.interp(self.field.on_grid(u, v), self.x, self.d)
