"""Reading boundary curves: control-point files (one ``x y z`` per line, in sequence along
the curve, as Rhino exports them) and DXF curves (SPLINE, POLYLINE/LWPOLYLINE, LINE
chains) by layer. Every problem is an InputError naming the file and line or entity."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cellwall.formats.errors import InputError
from cellwall.formats.textlines import data_lines, numbers


@dataclass
class CurvePoints:
    """Poles of one curve, where they came from, and the place of each pole."""

    points: np.ndarray  # (n, 3), m
    source: str
    places: list  # line number (int) or entity description (str) of each pole
    note: str | None = None  # e.g. how a CAD spline was refitted

    def place_of(self, k: int):
        return self.places[min(max(k, 0), len(self.places) - 1)]


def read_point_file(path: str) -> CurvePoints:
    """``x y z`` per line (spaces, tabs or commas; ``#`` comments; decimal commas when
    the fields are space-separated, as in '16,47 21,94 15,56')."""
    pts, lines = [], []
    for no, line, _ in data_lines(path, "file of x y z control points"):
        fields = line.replace("\t", " ").split()
        if len(fields) == 3 and all(f.count(",") == 1 and "." not in f for f in fields):
            fields = [f.replace(",", ".") for f in fields]  # decimal commas
        elif len(fields) == 1 or "," in line:
            fields = [f for f in line.replace(",", " ").split()]
        if len(fields) != 3:
            raise InputError(
                f"expected 3 numbers x y z, found {len(fields)} fields: {line[:40]!r}", path, no
            )
        xyz = numbers(fields, path, no, line)
        pts.append(xyz)
        lines.append(no)
    if not pts:
        raise InputError("no control points (expected one x y z per line)", path)
    return CurvePoints(np.array(pts, dtype=float), path, lines)


CURVE_KINDS = ("SPLINE", "POLYLINE", "LWPOLYLINE", "LINE", "ARC", "ELLIPSE")


def read_dxf_curves(
    path: str,
    bottom_layer: str,
    top_layer: str,
    degree: int = 3,
    units: str | None = None,
    chord: float | None = None,
) -> tuple[CurvePoints, ...]:
    """The bottom and top curves of a DXF, each the single curve on its layer, in metres
    (``units`` overrides the drawing's ``$INSUNITS``); an ARC or ELLIPSE becomes the
    points of its chords within ``chord`` metres (default 1 mm)."""
    from cellwall.formats.dxf import _open
    from cellwall.formats.dxf_drawing import CHORD_M
    from cellwall.formats.dxf_units import check_extent, drawing_scale

    doc = _open(path)
    scale, unit = drawing_scale(doc.header.get("$INSUNITS"), units, path)
    chord_units = (CHORD_M if chord is None else chord) / scale
    msp = _exploded(doc.modelspace(), path)
    found = {}
    layers = sorted({e.dxf.layer for e in msp})
    for role, layer in (("bottom", bottom_layer), ("top", top_layer)):
        ents = [e for e in msp if e.dxf.layer.lower() == layer.lower()]
        ents = [e for e in ents if e.dxftype() in CURVE_KINDS]
        if not ents:
            raise InputError(
                f"no {role} curve: no SPLINE, POLYLINE, ARC or LINE on layer {layer!r} "
                f"(layers present: {', '.join(layers) or 'none'}; "
                f"choose with --{role}-layer)",
                path,
            )
        found[role] = _entities_to_points(ents, path, degree, scale, chord_units)
    both = np.vstack([found["bottom"].points, found["top"].points])
    check_extent(float(np.linalg.norm(np.ptp(both, axis=0))), unit, path)
    return found["bottom"], found["top"]


def _entity_name(e) -> str:
    """'SPLINE entity #2A', or 'SPLINE in a block' for a block's (exploded) entity."""
    h = e.dxf.get("handle")
    return f"{e.dxftype()} entity #{h}" if h else f"{e.dxftype()} in a block"


def _exploded(entities, path: str, depth: int = 0, insert=None) -> list:
    """The entities with every INSERTed block exploded into its own (nested blocks too);
    an entity on layer 0 inside a block takes the INSERT's layer."""
    from cellwall.formats.dxf_drawing import MAX_NESTING

    out = []
    for e in entities:
        if e.dxftype() != "INSERT":
            out.append(e)
            continue
        root = insert or e
        if depth >= MAX_NESTING:
            raise InputError(
                f"blocks nested deeper than {MAX_NESTING}",
                path,
                f"INSERT entity #{root.dxf.handle}",
            )
        parts = list(e.virtual_entities())
        for v in parts:
            if v.dxf.get("layer", "0") == "0":
                v.dxf.layer = e.dxf.layer
        out += _exploded(parts, path, depth + 1, root)
    return out


def _entities_to_points(
    ents, path: str, degree: int = 3, scale: float = 1.0, chord: float = 1e-3
) -> CurvePoints:
    """The poles of the curve ``ents`` (drawing units times ``scale``: metres)."""
    c = _unscaled_points(ents, path, degree, scale, chord)
    c.points = c.points * scale
    return c


def _unscaled_points(ents, path: str, degree: int, scale: float, chord: float) -> CurvePoints:
    kinds = {e.dxftype() for e in ents}
    if kinds != {"LINE"} and len(ents) > 1:
        names = ", ".join(_entity_name(e) for e in ents[:4])
        raise InputError(f"several curves on one layer ({names}); keep one per layer", path)
    e = ents[0]
    where = _entity_name(e)
    if e.dxftype() == "SPLINE":
        return _spline_poles(e, path, where, degree, 1e-4 / scale)
    elif e.dxftype() in ("ARC", "ELLIPSE"):
        import warnings

        pts = np.array([tuple(p) for p in e.flattening(chord)], dtype=float)
        warnings.warn(
            f"{where}: read as {len(pts) - 1} chords within {chord * scale:.3g} m (--chord)",
            stacklevel=2,
        )
    elif e.dxftype() == "LWPOLYLINE":
        z = float(e.dxf.elevation)
        pts = np.array([(p[0], p[1], z) for p in e.get_points("xy")], dtype=float)
    elif e.dxftype() == "POLYLINE":
        pts = np.array([tuple(v.dxf.location) for v in e.vertices], dtype=float)
    else:
        return _line_chain(ents, path)
    return CurvePoints(pts, path, [where] * len(pts))


def _line_chain(ents, path: str, tol: float = 1e-6) -> CurvePoints:
    """Order LINE entities into one open chain by matching end points."""
    seg = np.array([(tuple(e.dxf.start), tuple(e.dxf.end)) for e in ents], dtype=float)
    names = [_entity_name(e) for e in ents]
    ends = seg.reshape(-1, 3)
    from scipy.spatial import cKDTree

    tree = cKDTree(ends)
    pairs = tree.query_pairs(tol, output_type="ndarray")
    degree = np.zeros(len(ends), dtype=int)
    partner = np.full(len(ends), -1)
    for a, b in pairs:
        if a // 2 != b // 2:
            degree[a] += 1
            degree[b] += 1
            partner[a], partner[b] = b, a
    if (degree > 1).any():
        k = int(np.flatnonzero(degree > 1)[0]) // 2
        raise InputError("LINE chain branches here; a curve must be one open chain", path, names[k])
    free = np.flatnonzero(degree == 0)
    if len(free) != 2:
        k = int(free[2]) // 2 if len(free) > 2 else 0
        raise InputError("LINE entities do not form one open chain", path, names[k])
    cur = int(free[0])
    pts, places = [], []
    for _ in range(len(ents)):
        s = cur // 2
        pts.append(ends[cur])
        places.append(names[s])
        other = cur ^ 1
        cur = partner[other]
        if cur < 0:
            pts.append(ends[other])
            places.append(names[s])
            break
    return CurvePoints(np.array(pts), path, places)


def check_poles(curve: CurvePoints, degree: int, role: str) -> None:
    """Enough poles, no repeated pole, no self-crossing in plan."""
    n = len(curve.points)
    if n < degree + 1:
        raise InputError(
            f"{role} curve has {n} control points; a degree-{degree} curve needs at least "
            f"{degree + 1}",
            curve.source,
        )
    gap = np.linalg.norm(np.diff(curve.points, axis=0), axis=1)
    if (gap < 1e-9).any():
        k = int(np.flatnonzero(gap < 1e-9)[0]) + 1
        raise InputError(
            f"{role} control point repeats the one before it", curve.source, curve.place_of(k)
        )
    crossing = _self_crossing(curve.points, degree)
    if crossing is not None:
        raise InputError(
            f"{role} curve crosses itself in plan here: are the points listed in sequence "
            "along the curve?",
            curve.source,
            curve.place_of(crossing),
        )


def _self_crossing(poles: np.ndarray, degree: int) -> int | None:
    """Index of the pole nearest the first plan self-crossing of the curve, or None."""
    from scipy.spatial import cKDTree

    from .bspline import curve_by_poles

    c = curve_by_poles(poles, degree)
    p = c(np.linspace(0.0, 1.0, max(400, 16 * len(poles))))[:, :2]
    a, b = p[:-1], p[1:]
    mid = (a + b) / 2
    half = np.linalg.norm(b - a, axis=1).max()
    pairs = cKDTree(mid).query_pairs(2 * half + 1e-12, output_type="ndarray")
    if len(pairs) == 0:
        return None
    i, j = pairs.min(axis=1), pairs.max(axis=1)
    keep = j - i > 1
    i, j = i[keep], j[keep]

    def orient(p, q, r):
        return np.sign(
            (q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0])
        )

    hit = (orient(a[i], b[i], a[j]) * orient(a[i], b[i], b[j]) < 0) & (
        orient(a[j], b[j], a[i]) * orient(a[j], b[j], b[i]) < 0
    )
    if not hit.any():
        return None
    where = mid[i[hit][0]]
    return int(np.argmin(np.linalg.norm(poles[:, :2] - where, axis=1)))


def reversed_against(bottom: CurvePoints, top: CurvePoints) -> bool:
    """True when the top curve's ends lie the other way round from the bottom's (plan)."""
    b, t = bottom.points[[0, -1], :2], top.points[[0, -1], :2]
    same = np.linalg.norm(b[0] - t[0]) + np.linalg.norm(b[1] - t[1])
    swapped = np.linalg.norm(b[0] - t[1]) + np.linalg.norm(b[1] - t[0])
    return bool(swapped < same)


def reverse(curve: CurvePoints) -> CurvePoints:
    return CurvePoints(curve.points[::-1].copy(), curve.source, curve.places[::-1])


def _spline_poles(e, path: str, where: str, degree: int, within: float = 1e-4) -> CurvePoints:
    """Poles of a DXF SPLINE: its control points when it is already a clamped uniform
    B-spline of ``degree``; else a least-squares refit of the exact curve (NURBS, other
    knots or degree) on clamped uniform knots, with the deviation in ``note``."""
    from .bspline import clamped_knots, curve_by_poles, fit_poles

    try:
        ct = e.construction_tool()
    except Exception as err:  # ezdxf raises various errors for broken splines
        raise InputError(f"unusable SPLINE ({err})", path, where) from None
    ctrl = np.array([tuple(p) for p in ct.control_points], dtype=float)
    knots = np.asarray(ct.knots(), dtype=float)
    weights = np.asarray(ct.weights(), dtype=float) if len(ct.weights()) else None
    n = len(ctrl)
    if n < degree + 1:
        raise InputError(
            f"SPLINE has {n} control points; a degree-{degree} curve needs at least {degree + 1}",
            path,
            where,
        )
    span = knots[-1] - knots[0]
    uniform = (
        ct.degree == degree
        and len(knots) == n + degree + 1
        and span > 0
        and np.allclose((knots - knots[0]) / span, clamped_knots(n, degree), atol=1e-9)
        and (weights is None or np.allclose(weights, weights[0]))
    )
    if uniform:
        return CurvePoints(ctrl, path, [where] * n)
    u = np.linspace(knots[0], knots[-1], 64 * n)
    exact = np.array([tuple(p) for p in ct.points(u)], dtype=float)
    chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(exact, axis=0), axis=1))])
    t = chord / chord[-1]
    m = max(2 * n, degree + 1, 16)
    while True:  # more poles until the refit is within 0.1 mm (or the samples run out)
        poles = fit_poles(t, exact, m, degree)
        dev = float(np.linalg.norm(curve_by_poles(poles, degree)(t) - exact, axis=1).max())
        if dev < within or 2 * m > len(t) // 8:
            break
        m *= 2
    note = (
        f"{where} on layer {e.dxf.layer!r} is not a clamped uniform degree-{degree} B-spline: "
        f"refitted with {m} poles (largest deviation {dev * 1e-4 / within:.2g} m)"
    )
    return CurvePoints(poles, path, [where] * m, note)
