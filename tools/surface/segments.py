"""Fabrication segments (thesis 6.1, 'Surface information for assembling'): the surface cut
into NU x NV pieces along its rulings (u strips of equal bottom length) and along
s = constant lines (v strips of equal fraction of the wall height), with the geometric
information needed to build the temporary props."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .bspline import plan_length
from .surface import Surface

_G, _W = np.polynomial.legendre.leggauss(8)


@dataclass
class Piece:
    iu: int
    iv: int
    corners: np.ndarray  # (4, 3) m: (t0,s0) (t1,s0) (t1,s1) (t0,s1)
    edges: np.ndarray  # (4,) m: bottom, right, top, left edge lengths along the surface
    area: float  # m2
    origin: np.ndarray  # (3,) m, the surface point at the piece's parameter centre
    frame: np.ndarray  # (3, 3) rows ex (along the curves), ey (up the surface), ez (normal)
    outline: np.ndarray  # (k, 3) boundary points on the surface


def _point(surface: Surface, t, s):
    t = np.atleast_1d(t)
    b, c = surface.bottom(t), surface.top(t)
    return b + np.asarray(s)[..., None] * (c - b)


def _partials(surface: Surface, t, s):
    b, c = surface.bottom(t), surface.top(t)
    db, dc = surface.bottom.derivative()(t), surface.top.derivative()(t)
    s = np.asarray(s)[..., None]
    return db + s * (dc - db), c - b


def _gauss_t(surface: Surface, t0: float, t1: float) -> tuple[np.ndarray, np.ndarray]:
    """Composite Gauss nodes and weights on [t0, t1], split at every knot of both curves."""
    knots = np.unique(np.concatenate([surface.bottom.t, surface.top.t, [t0, t1]]))
    knots = knots[(knots >= t0) & (knots <= t1)]
    mids = (knots[:-1] + knots[1:]) / 2
    edges = np.unique(np.concatenate([knots, mids]))
    a, b = edges[:-1, None], edges[1:, None]
    return ((a + b) / 2 + (b - a) / 2 * _G).ravel(), ((b - a) / 2 * _W).ravel()


def _curve_length(surface: Surface, t0, t1, s) -> float:
    t, w = _gauss_t(surface, t0, t1)
    pt, _ = _partials(surface, t, np.full_like(t, s))
    return float((np.linalg.norm(pt, axis=1) * w).sum())


def _area(surface: Surface, t0, t1, s0, s1) -> float:
    t, w = _gauss_t(surface, t0, t1)
    total = 0.0
    for sj, wj in zip((s0 + s1) / 2 + (s1 - s0) / 2 * _G, _W, strict=True):
        pt, ps = _partials(surface, t, np.full_like(t, sj))
        total += wj * (np.linalg.norm(np.cross(pt, ps), axis=1) * w).sum()
    return float(total * (s1 - s0) / 2)


def u_breaks(surface: Surface, nu: int) -> np.ndarray:
    """Parameters t dividing the bottom curve into nu pieces of equal plan length."""
    n = 8193
    length = plan_length(surface.bottom, n)
    return np.interp(np.linspace(0, length[-1], nu + 1), length, np.linspace(0, 1, n))


def segments(surface: Surface, nu: int, nv: int, n_outline: int = 9) -> list[Piece]:
    """The NU x NV pieces, u index along the wall, v index upwards."""
    tb = u_breaks(surface, nu)
    sb = np.linspace(0.0, 1.0, nv + 1)
    pieces = []
    for iu in range(nu):
        t0, t1 = tb[iu], tb[iu + 1]
        for iv in range(nv):
            s0, s1 = sb[iv], sb[iv + 1]
            corners = np.vstack(
                [_point(surface, t, s) for t, s in ((t0, s0), (t1, s0), (t1, s1), (t0, s1))]
            )
            edges = np.array(
                [
                    _curve_length(surface, t0, t1, s0),
                    np.linalg.norm(corners[2] - corners[1]),
                    _curve_length(surface, t0, t1, s1),
                    np.linalg.norm(corners[3] - corners[0]),
                ]
            )
            tm, sm = (t0 + t1) / 2, (s0 + s1) / 2
            origin = _point(surface, tm, sm)[0]
            pt, ps = _partials(surface, np.array([tm]), np.array([sm]))
            ex = pt[0] / np.linalg.norm(pt[0])
            ez = surface.normals_at(origin[None, :])[0]
            ey = np.cross(ez, ex)
            tt = np.linspace(t0, t1, n_outline)
            outline = np.vstack(
                [
                    _point(surface, tt, np.full_like(tt, s0))[:-1],
                    [corners[1]],
                    _point(surface, tt[::-1], np.full_like(tt, s1))[:-1],
                    [corners[3]],
                ]
            )
            area = _area(surface, t0, t1, s0, s1)
            pieces.append(
                Piece(
                    iu + 1, iv + 1, corners, edges, area, origin, np.vstack([ex, ey, ez]), outline
                )
            )
    return pieces


COLUMNS = (
    ["piece", "iu", "iv"]
    + [f"{a}{k}_m" for k in range(1, 5) for a in "xyz"]
    + ["bottom_m", "right_m", "top_m", "left_m", "area_m2"]
    + ["ox_m", "oy_m", "oz_m"]
    + [f"{e}{a}" for e in ("ex", "ey", "ez") for a in "xyz"]
)


def rows(pieces: list[Piece]) -> list[list]:
    out = []
    for p in pieces:
        out.append(
            [f"S{p.iu:02d}-{p.iv:02d}", p.iu, p.iv]
            + p.corners.ravel().tolist()
            + p.edges.tolist()
            + [p.area]
            + p.origin.tolist()
            + p.frame.ravel().tolist()
        )
    return out


def segments_sheet(pieces: list[Piece]):
    """The pieces as one report table: the ``COLUMNS`` with their units in the header."""
    from cellwall.formats.workbook import Column, Sheet

    data = list(zip(*rows(pieces), strict=True)) if pieces else [()] * len(COLUMNS)
    cols = []
    for k, (name, values) in enumerate(zip(COLUMNS, data, strict=True)):
        base, unit = name, "-"
        for suffix in ("_m2", "_m"):
            if name.endswith(suffix):
                base, unit = name[: -len(suffix)], suffix[1:]
                break
        kind = str if k == 0 else np.int64 if k < 3 else float
        cols.append(Column(base, np.array(values, dtype=kind), unit))
    return Sheet("segments", cols)


def segments_xlsx(pieces: list[Piece], path: str) -> None:
    """One row per piece on sheet 'segments'; corners 1-4 counter-clockwise from
    bottom-left (seen from the outer face when the curves run clockwise). The format
    follows the extension (.xlsx, .csv, .tsv)."""
    from cellwall.formats.workbook import write_tables

    write_tables(path, [segments_sheet(pieces)], "the segments table (--segments-xlsx)")


def segments_table(pieces: list[Piece]):
    """The pieces as a model table ``segments`` (corners p1..p4, as cw-plot draws them)."""
    from cellwall.formats.model import Table

    cols: dict[str, np.ndarray] = {
        "id": np.arange(1, len(pieces) + 1, dtype=np.int64),
        "iu": np.array([p.iu for p in pieces], dtype=np.int64),
        "iv": np.array([p.iv for p in pieces], dtype=np.int64),
    }
    corners = np.array([p.corners for p in pieces]).reshape(len(pieces), 4, 3)
    for c in range(4):
        for a, axis in enumerate("xyz"):
            cols[f"p{c + 1}{axis}"] = corners[:, c, a].copy()
    edges = np.array([p.edges for p in pieces]).reshape(len(pieces), 4)
    for k, name in enumerate(("bottom", "right", "top", "left")):
        cols[name] = edges[:, k].copy()
    cols["area"] = np.array([p.area for p in pieces])
    origin = np.array([p.origin for p in pieces]).reshape(len(pieces), 3)
    frame = np.array([p.frame for p in pieces]).reshape(len(pieces), 3, 3)
    for a, axis in enumerate("xyz"):
        cols[f"o{axis}"] = origin[:, a].copy()
    for e, name in enumerate(("ex", "ey", "ez")):
        for a, axis in enumerate("xyz"):
            cols[f"{name}{axis}"] = frame[:, e, a].copy()
    return Table(cols)
