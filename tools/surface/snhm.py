"""The built-in SNHM example: a reconstruction of the Shanghai Natural History Museum's
cellular wall from what the thesis gives (see docs/surface.md, "The SNHM reconstruction").

Given by the thesis:
- the plan of the top edge through the upper-boundary nodes of 7.4 / Fig. 7.5
  (``tools/data/snhm_top_nodes.txt``);
- the top heights ``Z = 15 + 18 L / 118`` for L <= 118 m, else 33 m (6.1, L along the top
  edge in plan);
- the wall length along the top edge, 165 m (7.4: the law curve "scaled to 165m");
- a wall "33 m high and of circumference 160 m" (7.5), leaning outward (6.4.3);
- a loaded roof area of about 3,140 m2 (the roof-load totals of 7.4).

Assumed here: the top edge continues past node 239 with its curvature relaxing to
1.2 deg/m; it starts where the height law puts L = 0 (the length origin fitted to the 21
nodes); the wall is a constant-slope (developable) surface whose lean angle is chosen so
that the bottom curve at z = 0 is 160 m long; the roof span law's shape (below) is
invented and scaled to the 3,140 m2 area.
"""

from __future__ import annotations

from importlib import resources

import numpy as np

from .bspline import fit_poles
from .surface import Surface

WALL_LENGTH = 165.0  # m, plan length along the top edge (thesis 7.4)
BOTTOM_LENGTH = 160.0  # m, the wall's circumference at the base (thesis 7.5)
ROOF_AREA = 3140.0  # m2, loaded roof area implied by the thesis's roof loads (7.4)
N_POLES = 120
# Invented roof span shape (length along top edge -> relative span), scaled to ROOF_AREA.
_SPAN_SHAPE = np.array(
    [
        [0.0, 0.62],
        [20.0, 0.85],
        [45.0, 1.10],
        [75.0, 1.20],
        [100.0, 1.12],
        [118.0, 1.00],
        [140.0, 0.90],
        [165.0, 0.80],
    ]
)


def thesis_law(length: np.ndarray) -> np.ndarray:
    """Top-edge height of thesis 6.1: 15 + 18 L / 118 for L <= 118 m, else 33 m."""
    length = np.asarray(length, dtype=float)
    return np.where(length <= 118.0, 15.0 + length * 18.0 / 118.0, 33.0)


THESIS_LAW_TABLE = np.array([[0.0, 15.0], [118.0, 33.0], [WALL_LENGTH, 33.0]])


def top_nodes() -> np.ndarray:
    """The thesis's upper-boundary nodes (id, x, y, z), m."""
    text = resources.files("cellwall.tools").joinpath("data/snhm_top_nodes.txt").read_text()
    return np.loadtxt(text.splitlines())


def _plan_top() -> tuple[np.ndarray, np.ndarray]:
    """Dense plan polyline of the top edge from L = 0 to WALL_LENGTH and its L, m."""
    from scipy.interpolate import make_interp_spline

    d = top_nodes()
    xy, z = d[:, 1:3], d[:, 3]
    back_dir = (xy[0] - xy[1]) / np.linalg.norm(xy[0] - xy[1])
    back = xy[0] + np.outer(np.arange(8.0, 0.0, -2.0), back_dir)
    heading = np.arctan2(*(xy[-1] - xy[-2])[::-1])
    step, p, ahead = 0.5, xy[-1].copy(), []
    for s in np.arange(step, 62.0, step):
        heading -= np.radians(1.2 + 2.3 * np.exp(-s / 6.0)) * step
        p = p + step * np.array([np.cos(heading), np.sin(heading)])
        if round(s / step) % 6 == 0:
            ahead.append(p.copy())
    pts = np.vstack([back, xy, ahead])
    chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    spline = make_interp_spline(chord, pts, k=3)
    c = np.linspace(0.0, chord[-1], 200001)
    q = spline(c)
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))])
    at_nodes = np.interp(chord[len(back) : len(back) + len(xy)], c, arc)
    origin = float(np.mean(at_nodes - (z - 15.0) * 118.0 / 18.0))  # fitted L = 0
    length = np.linspace(0.0, WALL_LENGTH, 33001)
    plan = np.column_stack([np.interp(origin + length, arc, q[:, k]) for k in (0, 1)])
    return plan, length


def _outward(b: np.ndarray) -> np.ndarray:
    g = np.gradient(b, axis=0)
    g /= np.linalg.norm(g, axis=1, keepdims=True)
    return np.column_stack([-g[:, 1], g[:, 0]])  # left of travel: the wall turns clockwise


def _base(plan: np.ndarray, height: np.ndarray, tan_lean: float) -> np.ndarray:
    """Base curve b with b + h tan(lean) n_out(b) = the top plan (constant-slope wall)."""
    b = plan - (height * tan_lean)[:, None] * _outward(plan)
    for _ in range(50):
        nb = plan - (height * tan_lean)[:, None] * _outward(b)
        if np.abs(nb - b).max() < 1e-10:
            return nb
        b = nb
    return b


def _polyline_length(p: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())


def build_snhm(n_poles: int = N_POLES) -> Surface:
    """Rebuild the SNHM reconstruction from the thesis data (the packaged file's source)."""
    plan, length = _plan_top()
    height = thesis_law(length)
    lo, hi = 0.0, 0.1
    for _ in range(60):  # lean for a 160 m base
        mid = (lo + hi) / 2
        if _polyline_length(_base(plan, height, mid)) > BOTTOM_LENGTH:
            lo = mid
        else:
            hi = mid
    tan_lean = (lo + hi) / 2
    base = _base(plan, height, tan_lean)
    t = length / WALL_LENGTH
    top = fit_poles(t, np.column_stack([plan, height]), n_poles)
    top[:, 2] = np.minimum(top[:, 2], 33.0)  # convex hull: no overshoot past the law's kink
    bottom = fit_poles(t, np.column_stack([base, np.zeros_like(t)]), n_poles)
    bottom[:, 2] = 0.0
    span = _SPAN_SHAPE.copy()
    mean_shape = np.trapezoid(span[:, 1], span[:, 0]) / WALL_LENGTH
    span[:, 1] *= ROOF_AREA / WALL_LENGTH / mean_shape
    meta = {
        "name": "SNHM",
        "source": "reconstruction from thesis 6.1, 6.4.3, 7.4, 7.5 (see docs/surface.md)",
        "lean_tan": f"{tan_lean:.9g}",
    }
    return Surface(bottom, top, 3, THESIS_LAW_TABLE.copy(), span, meta)


def load_packaged() -> Surface:
    """The packaged SNHM surface file (``tools/data/snhm_surface.txt``)."""
    from cellwall.formats.native import loads

    from .file import from_model

    name = "data/snhm_surface.txt"
    text = resources.files("cellwall.tools").joinpath(name).read_text()
    return from_model(loads(text, f"<package {name}>"), name)
