"""Load cases L1..L5 and combinations of thesis 7.4.

- L1 self-weight: gravity on every line (the solver integrates A x density x g).
- L2/L3 roof dead/live load at the top-edge nodes: V = share x Q x span x tributary length.
- L4 glass weight: thickness = edge length L / 150 (the wall's nominal element length, its
  mean line length unless given; or the longest cell span, or a given thickness), density
  25 kN/m3, facade area per node from the cells or by the thesis's regular-hexagon rule
  A = 3 sqrt(3)/4 L^2 ~ 1.3 L^2.
- L5 wind: pressure x facade area per node, horizontal, in one direction (by default into
  the opening of the wall's plan, :func:`opening_direction`), on the faces the wind meets
  (:func:`exposed_nodes`); no suction.
- SLS = L1+L2+L3+L4+L5; ULS = 1.2 L1 + 1.2 L2 + 1.35 L3 + 1.2 L4 + 1.35 L5.

Forces in kN, lengths in m, pressures in kN/m2.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

from cellwall.formats.errors import InputError
from cellwall.formats.model import Model, Table
from cellwall.formats.textlines import data_lines, numbers

from .geometry import (
    cell_diameters,
    cell_edge_spans,
    node_facade_areas,
    node_mean_line_length,
    node_normals_from_cells,
    order_along_edge,
    tributary_lengths,
)

G = 9.81  # m/s2

SLS = {"L1": 1.0, "L2": 1.0, "L3": 1.0, "L4": 1.0, "L5": 1.0}
ULS = {"L1": 1.2, "L2": 1.2, "L3": 1.35, "L4": 1.2, "L5": 1.35}


@dataclass
class LoadSettings:
    """Every thesis value of 7.4, overridable."""

    roof_dead: float = 24.0  # kN/m2: concrete 15 + light-weight 1 + soil 8
    roof_live: float = 3.0  # kN/m2
    roof_share: float = 0.5  # part of the roof span carried by this wall
    glass_density: float = 25.0  # kN/m3
    glass_ratio: float = 150.0  # maximum unsupported span / thickness
    # nominal: L / ratio with L the edge length (given, else the mean line length);
    # edge: the longest cell edge; diameter: the longest vertex distance of any cell
    glass_span: str = "nominal"
    edge_length: float | None = None  # m; the nominal element/edge length L, None = mean line
    # cells: actual cells; hex: 3 sqrt(3)/4 L^2 per node with the nominal L (thesis 7.4);
    # hex-local: the same with L the mean length of the lines at each node
    glass_area: str = "cells"
    glass_thickness: float | None = None  # m; None = from the span rule
    wind_pressure: float = 1.0  # kN/m2
    # degrees in plan from +x, the direction the wind blows to; None: into the opening
    wind_direction: float | None = None
    # exposed: the nodes whose upwind ray leaves the wall unobstructed (the faces the wind
    # meets); normal: the nodes whose outward normal looks against the wind
    wind_faces: str = "exposed"
    wind_all: bool = False  # load every node, whatever the rule
    span_fit: bool = False  # stretch the span law's length axis to the top edge length
    combinations: dict[str, dict[str, float]] = field(
        default_factory=lambda: {"SLS": dict(SLS), "ULS": dict(ULS)}
    )


@dataclass
class LoadReport:
    totals: dict[str, np.ndarray]  # case -> (fx, fy, fz) in kN
    glass_thickness: float
    largest_span: float
    top_length: float
    top_nodes: int
    roof_area: float
    edge_length: float = float("nan")  # m, the nominal L of the glass rules
    glass_rule: str = ""
    wind_direction: float = float("nan")  # degrees from +x, the direction the wind blows to
    wind_direction_rule: str = ""
    wind_nodes: int = 0
    wind_share: float = float("nan")  # loaded facade area / facade area
    facade_area: float = float("nan")  # m2, the sum of the facade areas per node


def span_law_from_table(table: Table, source: str) -> tuple[np.ndarray, np.ndarray]:
    """``(length, span)`` arrays of a roof span law table, checked."""
    length = np.asarray(table["length"], float)
    span = np.asarray(table["span"], float)
    if len(length) < 2:
        raise InputError("a span law needs at least two (length, span) rows", source)
    if not np.all(np.isfinite(length)) or not np.all(np.isfinite(span)):
        raise InputError("span law values must be finite numbers", source)
    if np.any(np.diff(length) <= 0):
        k = int(np.flatnonzero(np.diff(length) <= 0)[0]) + 1
        raise InputError("span law lengths must increase", source, k + 1)
    if np.any(span < 0):
        k = int(np.flatnonzero(span < 0)[0])
        raise InputError(f"negative roof span {span[k]}", source, k + 1)
    return length, span


def read_span_law(path: str) -> tuple[np.ndarray, np.ndarray]:
    """Read a two-column ``length span`` text file (m); ``#`` comments allowed."""
    rows = []
    for k, line, raw in data_lines(path, "span law"):
        s = line.split()
        if len(s) != 2:
            raise InputError(f"expected 'length span', got {len(s)} values", path, k)
        rows.append((*numbers(s, path, k, raw), k))
    if not rows:
        raise InputError("empty span law", path)
    arr = np.array(rows)
    length, span, lines = arr[:, 0], arr[:, 1], arr[:, 2].astype(int)
    bad = np.flatnonzero(np.diff(length) <= 0)
    if len(bad):
        raise InputError("span law lengths must increase", path, int(lines[bad[0] + 1]))
    neg = np.flatnonzero(~(span >= 0) | ~np.isfinite(length))
    if len(neg):
        raise InputError(f"roof span must be >= 0, got {span[neg[0]]}", path, int(lines[neg[0]]))
    if len(length) < 2:
        raise InputError("a span law needs at least two (length, span) rows", path)
    return length, span


def roof_loads(
    model: Model,
    law: tuple[np.ndarray, np.ndarray],
    s: LoadSettings,
    law_source: str = "span law",
) -> tuple[np.ndarray, np.ndarray, float, float]:
    """Roof dead and live nodal forces (n,) in kN (downwards positive), edge length, area.

    The top-edge nodes (tag ``top``) are ordered along the edge; each carries
    ``share x Q x span(L) x tributary length``. Lengths are measured in plan (the
    edge projected on the ground, as the roof is drawn on the floor plans, thesis 7.4):
    L is the plan length along the edge from its first node, and the tributary length
    half of each neighbouring plan segment, so that span x tributary length is the
    roof area the node carries.
    """
    top = model.has_tag("top")
    if not top.any():
        raise InputError("the model has no node tagged 'top' (the roof edge)")
    if model.meta.get("space") == "domain":
        raise InputError(
            "the model lies in the unfolded domain (meta space domain): map it onto the "
            "wall surface first (cw-uvmap)"
        )
    rows = order_along_edge(model, top)
    length_at, trib = tributary_lengths(model.xyz[rows][:, :2])
    total = float(length_at[-1])
    law_l, law_s = law
    if s.span_fit:
        law_l = law_l[0] + (law_l - law_l[0]) * (total / (law_l[-1] - law_l[0]))
    tol = 1e-6 * max(total, 1.0)
    if law_l[0] > tol or law_l[-1] < total - tol:
        raise InputError(
            f"the span law covers lengths {law_l[0]:g}..{law_l[-1]:g} m but the top edge is "
            f"{total:.3f} m long (use --span-fit to stretch it)",
            law_source,
        )
    span = np.interp(length_at, law_l, law_s)
    area = span * trib
    n = len(model.nodes)
    dead = np.zeros(n)
    live = np.zeros(n)
    dead[rows] = s.roof_share * s.roof_dead * area
    live[rows] = s.roof_share * s.roof_live * area
    return dead, live, total, float(area.sum())


def nominal_edge_length(model: Model, s: LoadSettings) -> float:
    """The wall's nominal element/edge length L (m): the given one, else the mean line
    length (the thesis's "average length" of the beam elements, 7.5.1)."""
    if s.edge_length is not None:
        return float(s.edge_length)
    ends = model.line_nodes()
    if len(ends) == 0:
        raise InputError("the model has no lines to measure an edge length: give --edge-length")
    xyz = model.xyz
    return float(np.linalg.norm(xyz[ends[:, 1]] - xyz[ends[:, 0]], axis=1).mean())


def glass_thickness(model: Model, s: LoadSettings) -> tuple[float, float]:
    """One glass thickness for the model (m) and the span (m) it follows.

    Thesis 7.4: thickness = span / 150. ``glass_span`` 'nominal' takes the span as the
    nominal edge length L (the input the thesis lists, and its design cases' 4.0 m / 150 =
    26.7 mm); 'edge' / 'diameter' take the largest cell span ("estimation should be done
    by the largest cell span"). A given ``glass_thickness`` wins over both.
    """
    if s.glass_span == "nominal":
        span = nominal_edge_length(model, s)
    else:
        cells = model.cells["nodes"]
        rows = model.node_index(cells.values)
        f = cell_edge_spans if s.glass_span == "edge" else cell_diameters
        span = float(f(model.xyz, cells, rows).max())
    if s.glass_thickness is not None:
        return s.glass_thickness, span
    return span / s.glass_ratio, span


HEX_AREA = 3 * np.sqrt(3) / 4  # per node of a regular hexagon grid, x L^2 (~1.3)


def facade_areas(model: Model, s: LoadSettings) -> np.ndarray:
    """Facade area per node (m2): the cells shared among their vertices, or the thesis's
    regular-hexagon rule A = 3 sqrt(3)/4 L^2 ~ 1.3 L^2 (7.4) with the nominal L ('hex')
    or the mean length of the lines at the node ('hex-local')."""
    if s.glass_area == "hex":
        return np.full(len(model.nodes), HEX_AREA * nominal_edge_length(model, s) ** 2)
    if s.glass_area == "hex-local":
        return HEX_AREA * node_mean_line_length(model) ** 2
    return node_facade_areas(model)


def wall_ends(model: Model) -> tuple[np.ndarray, np.ndarray]:
    """Plan positions (x, y) of the wall's two ends: the mean of the nodes tagged left and
    right, else the two ends of the bottom edge."""
    xy = model.xyz[:, :2]
    left, right = model.has_tag("left"), model.has_tag("right")
    if left.any() and right.any():
        return xy[left].mean(axis=0), xy[right].mean(axis=0)
    bottom = model.has_tag("bottom")
    if bottom.sum() < 2:
        raise InputError("the wall's ends are unknown (no nodes tagged left/right or bottom)")
    rows = order_along_edge(model, bottom)
    return xy[rows[0]], xy[rows[-1]]


def opening_direction(model: Model, area: np.ndarray) -> tuple[float, str]:
    """Default wind direction (degrees from +x, the direction the wind blows to) into the
    opening of the wall's plan, and how it was found.

    The wall's plan is a curve between its two ends; the opening is the chord between
    them. The wind blows from outside through the opening onto the wall: from the chord's
    midpoint towards the facade's centroid (nodes weighted by their facade area). For a
    C-shaped plan this is along the axis of the C, into its concave side. For a wall with
    no opening (centroid on the chord), the chord rotated by +90 degrees, with a warning.
    """
    import warnings

    a, b = wall_ends(model)
    mid = 0.5 * (a + b)
    w = area if area.sum() > 0 else np.ones(len(area))
    centre = (model.xyz[:, :2] * w[:, None]).sum(axis=0) / w.sum()
    d = centre - mid
    chord = float(np.linalg.norm(b - a))
    scale = max(chord, float(np.ptp(model.xyz[:, :2], axis=0).max()), 1e-12)
    if np.linalg.norm(d) > 1e-6 * scale:
        ang = float(np.degrees(np.arctan2(d[1], d[0])))
        return ang, "into the opening (chord midpoint -> facade centroid)"
    c = b - a
    ang = float(np.degrees(np.arctan2(c[0], -c[1])))  # the chord rotated by +90 degrees
    warnings.warn(
        f"the wall's plan has no opening (its centroid lies on the chord between its ends): "
        f"wind assumed perpendicular to the chord, towards {ang:.1f} degrees",
        stacklevel=2,
    )
    return ang, "perpendicular to the chord (no opening)"


def _fan_triangles(model: Model) -> tuple[np.ndarray, np.ndarray]:
    """Triangles (t, 3) of node rows fanning every cell from its first vertex, and the
    cell row of each."""
    cells = model.cells["nodes"]
    rows = model.node_index(cells.values)
    per = np.maximum(cells.counts - 2, 0)  # triangles per cell
    cell = np.repeat(np.arange(len(per)), per)
    j = np.arange(len(cell)) - np.repeat(np.cumsum(per) - per, per)  # 0..per-1 in a cell
    first = cells.offsets[:-1][cell]
    tri = np.column_stack([rows[first], rows[first + j + 1], rows[first + j + 2]])
    return tri, cell


def exposed_nodes(model: Model, direction: np.ndarray, chunk: int = 2_000_000) -> np.ndarray:
    """Mask of the nodes the wind meets: the ray from the node against the wind
    (``-direction``, a unit vector) leaves without crossing a cell of the wall other than
    the node's own cells (Moller-Trumbore on the cells' fan triangles). On a single flat
    or convex wall every node is met on one of its faces; on a C-shaped plan the parts
    behind the arms (seen from the wind) are in their shade.

    Only the triangles whose outline, seen along the wind, holds a node can stop its ray:
    nodes and triangles are projected onto the plane across the wind and binned in a grid
    of about one triangle's size there, and the exact test runs on the (node, triangle)
    pairs sharing a bin, ``chunk`` pairs at a time.
    """
    tri, cell = _fan_triangles(model)
    n = len(model.nodes)
    if len(tri) == 0:
        return np.ones(n, bool)
    cells = model.cells["nodes"]
    own = np.unique(model.node_index(cells.values) * np.int64(len(cells)) + cells.row_ids())
    x = model.xyz
    a = x[tri[:, 0]]
    e1 = x[tri[:, 1]] - a
    e2 = x[tri[:, 2]] - a
    w = -np.asarray(direction, float)
    h = np.cross(w, e2)
    det = (e1 * h).sum(axis=1)
    ok = np.abs(det) > 1e-12 * (np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1) + 1e-300)
    tri, a, e1, e2, h, det, tcell = tri[ok], a[ok], e1[ok], e2[ok], h[ok], det[ok], cell[ok]
    out = np.ones(n, bool)
    if len(tri) == 0:
        return out
    scale = float(np.ptp(x, axis=0).max()) or 1.0
    # the plane across the wind, and the projected outlines' boxes (a margin for rounding)
    u0 = np.cross(w, [1.0, 0.0, 0.0] if abs(w[0]) < 0.9 else [0.0, 1.0, 0.0])
    u0 /= np.linalg.norm(u0)
    basis = np.column_stack([u0, np.cross(w, u0)])
    p2 = x @ basis
    t2 = p2[tri]  # (t, 3, 2)
    pad = 1e-9 * scale
    lo, hi = t2.min(axis=1) - pad, t2.max(axis=1) + pad
    size = float(np.median((hi - lo).max(axis=1)))
    origin = p2.min(axis=0) - 2 * pad
    if not size > 0:
        size = scale
    nb = np.maximum(np.ceil((p2.max(axis=0) + 2 * pad - origin) / size).astype(np.int64), 1)
    b0 = np.clip(((lo - origin) // size).astype(np.int64), 0, nb - 1)
    b1 = np.clip(((hi - origin) // size).astype(np.int64), 0, nb - 1)
    span = b1 - b0 + 1
    per = span[:, 0] * span[:, 1]  # bins each triangle's box covers
    tid = np.repeat(np.arange(len(tri)), per)
    k = np.arange(len(tid)) - np.repeat(np.cumsum(per) - per, per)
    bx = b0[tid, 0] + k % span[tid, 0]
    by = b0[tid, 1] + k // span[tid, 0]
    key = bx * nb[1] + by
    order = np.argsort(key, kind="stable")
    tid, key = tid[order], key[order]
    start = np.searchsorted(key, np.arange(nb[0] * nb[1] + 1))
    pb = np.clip(((p2 - origin) // size).astype(np.int64), 0, nb - 1)
    pkey = pb[:, 0] * nb[1] + pb[:, 1]
    counts = start[pkey + 1] - start[pkey]
    ends = np.cumsum(counts)
    node0 = 0
    while node0 < n:  # nodes in groups of about ``chunk`` candidate pairs
        node1 = int(np.searchsorted(ends, (ends[node0 - 1] if node0 else 0) + chunk, "right"))
        node1 = min(max(node1, node0 + 1), n)
        c = counts[node0:node1]
        pi = np.repeat(np.arange(node0, node1), c)
        first = start[pkey[node0:node1]]
        ti = tid[np.repeat(first, c) + np.arange(len(pi)) - np.repeat(np.cumsum(c) - c, c)]
        node0 = node1
        sv = x[pi] - a[ti]
        d = det[ti]
        u = (sv * h[ti]).sum(-1) / d
        q = np.cross(sv, e1[ti])
        v = (q @ w) / d
        t = (q * e2[ti]).sum(-1) / d
        hit = (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 1e-9 * scale)
        pi, ti = pi[hit], ti[hit]
        mine = np.isin(pi * np.int64(len(cells)) + tcell[ti], own)
        out[pi[~mine]] = False
    return out


def generate(model: Model, law: tuple[np.ndarray, np.ndarray], s: LoadSettings, law_source: str):
    """Add the cases L1..L5 and the combinations to ``model`` (in place); return a report."""
    _check_settings(s)
    if len(model.cells) == 0 and s.glass_area == "cells":
        raise InputError("the model has no cells: the facade loads need them (or --glass-area hex)")
    n = len(model.nodes)
    ids = model.nodes["id"]
    dead, live, top_len, roof_area = roof_loads(model, law, s, law_source)
    if len(model.cells) or s.glass_span == "nominal":
        t_glass, span = glass_thickness(model, s)
    else:
        t_glass, span = s.glass_thickness, 0.0
    if t_glass is None:
        raise InputError("no cells to size the glass: give --glass-thickness")
    area = facade_areas(model, s)
    glass = area * t_glass * s.glass_density
    if s.wind_direction is None:
        wang, wrule = opening_direction(model, area)
    else:
        wang, wrule = float(s.wind_direction), "given"
    a = np.radians(wang)
    wdir = np.array([np.cos(a), np.sin(a), 0.0])
    if s.wind_all:
        windward = np.ones(n, bool)
    elif s.wind_faces == "normal":
        normals = _normals(model)
        windward = normals @ wdir < 0  # the face looks against the wind
    else:
        if len(model.cells) == 0:
            raise InputError("the exposed faces need the model's cells (or --wind-faces normal)")
        windward = exposed_nodes(model, wdir)
    wind = np.where(windward, s.wind_pressure * area, 0.0)

    cases = ["L1", "L2", "L3", "L4", "L5"]
    kinds = ["dead", "dead", "live", "dead", "wind"]
    titles = ["self-weight", "roof dead load", "roof live load", "glass weight", "wind"]
    model.tables["cases"] = Table(
        {"name": np.array(cases), "kind": np.array(kinds), "title": np.array(titles)}
    )
    model.tables["gravity"] = Table(
        {"case": np.array(["L1"]), "gx": [0.0], "gy": [0.0], "gz": [-1.0]}
    )
    blocks = []
    for case, fz in (("L2", -dead), ("L3", -live), ("L4", -glass)):
        k = np.flatnonzero(fz)
        blocks.append((case, k, np.zeros(len(k)), np.zeros(len(k)), fz[k]))
    k = np.flatnonzero(wind)
    blocks.append(("L5", k, wind[k] * wdir[0], wind[k] * wdir[1], np.zeros(len(k))))
    model.tables["loads"] = Table(
        {
            "case": np.concatenate([np.full(len(b[1]), b[0]) for b in blocks]).astype(str),
            "node": np.concatenate([ids[b[1]] for b in blocks]),
            "fx": np.concatenate([b[2] for b in blocks]),
            "fy": np.concatenate([b[3] for b in blocks]),
            "fz": np.concatenate([b[4] for b in blocks]),
            "mx": np.zeros(sum(len(b[1]) for b in blocks)),
            "my": np.zeros(sum(len(b[1]) for b in blocks)),
            "mz": np.zeros(sum(len(b[1]) for b in blocks)),
        }
    )
    set_combinations(model, s.combinations)
    model.meta["glass_thickness"] = repr(float(t_glass))
    totals = case_totals(model)
    total_area = float(area.sum())
    return LoadReport(
        totals,
        float(t_glass),
        span,
        top_len,
        int(model.has_tag("top").sum()),
        roof_area,
        edge_length=nominal_edge_length(model, s) if len(model.lines) else float("nan"),
        glass_rule=s.glass_span,
        wind_direction=wang,
        wind_direction_rule=wrule,
        wind_nodes=int(windward.sum()),
        wind_share=float(area[windward].sum() / total_area) if total_area > 0 else float("nan"),
        facade_area=total_area,
    )


def _normals(model: Model) -> np.ndarray:
    if "nx" in model.nodes:
        return np.column_stack([model.nodes["nx"], model.nodes["ny"], model.nodes["nz"]])
    return node_normals_from_cells(model)


def _check_settings(s: LoadSettings) -> None:
    for name in ("roof_dead", "roof_live", "roof_share", "glass_density", "wind_pressure"):
        v = getattr(s, name)
        if not (np.isfinite(v) and v >= 0):
            raise InputError(f"--{name.replace('_', '-')} must be >= 0, got {v}")
    if not s.glass_ratio > 0:
        raise InputError(f"--glass-ratio must be > 0, got {s.glass_ratio}")
    if s.glass_thickness is not None and not s.glass_thickness > 0:
        raise InputError(f"--glass-thickness must be > 0, got {s.glass_thickness}")
    if s.edge_length is not None and not (np.isfinite(s.edge_length) and s.edge_length > 0):
        raise InputError(f"--edge-length must be > 0, got {s.edge_length}")
    for name, v, allowed in (
        ("--glass-span", s.glass_span, ("nominal", "edge", "diameter")),
        ("--glass-area", s.glass_area, ("cells", "hex", "hex-local")),
        ("--wind-faces", s.wind_faces, ("exposed", "normal")),
    ):
        if v not in allowed:
            raise InputError(f"{name} must be one of {', '.join(allowed)}, got {v!r}")


def set_combinations(model: Model, combos: dict[str, dict[str, float]]) -> None:
    """Write the ``combinations`` table; every case named must exist."""
    known = set(model.tables["cases"]["name"].tolist()) if "cases" in model.tables else set()
    names, cases, factors = [], [], []
    for name, terms in combos.items():
        for case, f in terms.items():
            if case not in known:
                raise InputError(
                    f"combination {name} names case {case!r}, which the model does not have "
                    f"(cases: {', '.join(sorted(known))})"
                )
            names.append(name)
            cases.append(case)
            factors.append(float(f))
    model.tables["combinations"] = Table(
        {"name": np.array(names, str), "case": np.array(cases, str), "factor": np.array(factors)}
    )


_TERM = re.compile(r"^\s*(?:([-+]?\d*\.?\d+(?:[eE][-+]?\d+)?)\s*\*?\s*)?([A-Za-z_]\w*)\s*$")


def parse_combination(text: str) -> tuple[str, dict[str, float]]:
    """``"NAME=1.2*L1+1.35*L3"`` -> ``("NAME", {"L1": 1.2, "L3": 1.35})``."""
    if "=" not in text:
        raise InputError(f"combination {text!r} must look like NAME=1.2*L1+1.35*L3")
    name, expr = (x.strip() for x in text.split("=", 1))
    if not re.fullmatch(r"[A-Za-z_]\w*", name):
        raise InputError(f"combination name {name!r} must be a word")
    terms: dict[str, float] = {}
    for raw in re.split(r"(?=[+-])", expr.replace(" ", "")):
        if not raw or raw in "+-":
            continue
        sign = -1.0 if raw.startswith("-") else 1.0
        m = _TERM.match(raw.lstrip("+-"))
        if not m:
            raise InputError(f"cannot read the term {raw!r} of combination {name}")
        f = float(m.group(1)) if m.group(1) else 1.0
        terms[m.group(2)] = terms.get(m.group(2), 0.0) + sign * f
    if not terms:
        raise InputError(f"combination {name} has no terms")
    return name, terms


def case_totals(model: Model, self_weight: float | None = None) -> dict[str, np.ndarray]:
    """Total applied force (fx, fy, fz) in kN of every case and combination.

    Gravity cases need ``self_weight`` (kN); without it their total is NaN.
    """
    out: dict[str, np.ndarray] = {}
    cases = model.tables["cases"]["name"].tolist()
    loads = model.tables.get("loads")
    grav = model.tables.get("gravity")
    for c in cases:
        f = np.zeros(3)
        if loads is not None and len(loads):
            sel = loads["case"] == c
            f += [loads["fx"][sel].sum(), loads["fy"][sel].sum(), loads["fz"][sel].sum()]
        if grav is not None and len(grav):
            sel = grav["case"] == c
            if sel.any():
                g = np.array([grav["gx"][sel].sum(), grav["gy"][sel].sum(), grav["gz"][sel].sum()])
                f += g * (self_weight if self_weight is not None else np.nan)
        out[c] = f
    comb = model.tables.get("combinations")
    if comb is not None:
        for name in dict.fromkeys(comb["name"].tolist()):
            sel = comb["name"] == name
            out[name] = sum(
                (f * out[c] for c, f in zip(comb["case"][sel], comb["factor"][sel], strict=True)),
                np.zeros(3),
            )
    return out
