"""Selections of nodes or cells (by polygon, id list, results field, or the highest of a
field within a member-length budget) and the modifications of thesis 6.3 / 8.1.3 applied
to them on a pattern model: in the unfolded domain, or on a mapped 3-D model with its
domain coordinates u v (the modifications work in the plan, the new nodes go onto the
3-D cells, so planar panels stay planar). Lengths in m."""

from __future__ import annotations

import operator
import re
import warnings
from pathlib import Path

import numpy as np

from cellwall.formats.errors import InputError
from cellwall.formats.model import Model, lookup

from .graph import faces, polygon_centroids
from .model_io import pattern_model
from .steps import arrays, domain_or_hull


def parse_ids(text: str, what: str) -> np.ndarray:
    """Ids from '3,7,12' or '@file' (one a line)."""
    src = None
    if text.startswith("@"):
        src = text[1:]
        try:
            text = Path(src).read_text(encoding="utf-8").replace("\n", ",")
        except OSError as e:
            raise InputError(f"cannot read the id list: {e.strerror or e}", src) from None
    out = []
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        try:
            out.append(int(part))
        except ValueError:
            raise InputError(f"{what}: {part!r} is not an integer id", src) from None
    return np.array(out, np.int64)


def parse_field(expr: str) -> tuple[str, str, float]:
    """('vm', '>', 300.0) from 'vm>300'."""
    m = re.fullmatch(r"\s*([A-Za-z_][A-Za-z0-9_]*)\s*(>=|<=|>|<)\s*([-+0-9.eE]+)\s*", expr)
    if not m:
        raise InputError(f"--select-field: expected FIELD>VALUE such as 'vm>300', got {expr!r}")
    return m.group(1), m.group(2), float(m.group(3))


def select(
    model: Model,
    source: str,
    what: str,
    region: str | None = None,
    ids: str | None = None,
    field: str | None = None,
    results: Model | None = None,
    results_source: str | None = None,
) -> np.ndarray:
    """Row mask of the selected nodes (``what='nodes'``) or cells (``'cells'``)."""
    given = [x is not None for x in (region, ids, field)]
    if sum(given) != 1:
        raise InputError("give one selection: --select-region, --select-ids or --select-field")
    xy, _, off, cells, _ = arrays(model)
    if mapped(model) and "u" in model.nodes and "v" in model.nodes:  # regions are in u v
        xy = np.column_stack([model.nodes["u"], model.nodes["v"]]).astype(float)
    if what == "cells":
        pts = polygon_centroids(xy[:, :2], off, cells)
        table = model.cells
    else:
        pts = xy[:, :2]
        table = model.nodes
    if region is not None:
        from .domain import read_polygon_file

        mask = read_polygon_file(region).contains(pts)
        place = f"polygon {region}"
    elif ids is not None:
        want = parse_ids(ids, "--select-ids")
        have = np.asarray(table["id"])
        unknown = want[~np.isin(want, have)]
        if len(unknown):
            raise InputError(f"--select-ids: no {what[:-1]} with id {unknown[0]}", source)
        mask = np.isin(have, want)
        place = "the id list"
    else:
        if results is None:
            raise InputError("--select-field needs --results FILE (the analysis results)")
        from .model_io import node_values

        key, op, val = parse_field(field)
        v = node_values(results, key, results_source)
        idx, ok = lookup(np.asarray(results.nodes["id"]), np.asarray(model.nodes["id"]))
        nv = np.where(ok, v[idx], -np.inf)
        f = {">": operator.gt, "<": operator.lt, ">=": operator.ge, "<=": operator.le}[op]
        nmask = f(nv, val) & ok
        if what == "cells":
            counts = np.diff(off)
            row = np.repeat(np.arange(len(counts)), counts)
            mask = np.bincount(row, weights=nmask[cells], minlength=len(counts)) > 0
        else:
            mask = nmask
        place = f"field {field}"
    if not mask.any():
        raise InputError(f"the selection by {place} is empty", source)
    return mask


def mapped(model: Model) -> bool:
    """A model on the wall surface (3-D, not the unfolded domain)."""
    return model.meta.get("space", "domain") != "domain" and not np.allclose(model.xyz[:, 2], 0)


def coords(model: Model, source: str, what: str) -> np.ndarray:
    """The points the modifications work on: the plan (u, v) first, then x y z for a
    mapped model (its u v columns, as cw-uvmap and cw-mesh hex keep them)."""
    if not mapped(model):
        return model.xyz[:, :2].copy()
    if "u" not in model.nodes or "v" not in model.nodes:
        raise InputError(
            f"{what} on a mapped model needs its domain coordinates (node columns u v, "
            "kept by cw-uvmap and cw-mesh hex)",
            source,
        )
    uv = np.column_stack([model.nodes["u"], model.nodes["v"]]).astype(float)
    return np.column_stack([uv, model.xyz])


def total_length(xy: np.ndarray, lines: np.ndarray) -> float:
    """Total member length (m): in 3-D for a mapped model (columns 2..4), else the plan."""
    p = xy[:, 2:5] if xy.shape[1] > 2 else xy
    return float(np.linalg.norm(p[lines[:, 0]] - p[lines[:, 1]], axis=1).sum())


def mapped_tags(model: Model, xyz: np.ndarray, scale: float) -> np.ndarray:
    """Tags of the nodes of a modified mapped wall: a node at an original node keeps its
    tags; a node on an original line gets the tags both ends share (a boundary member's
    points stay on that boundary: the top edge keeps its roof load and support); any
    other node is interior. (The domain's own test would miss the points on a chord of
    a curved edge.)"""
    from scipy.spatial import cKDTree

    old = model.xyz
    tags = np.asarray(model.nodes["tags"], str)
    tol = 1e-7 * scale
    d, k = cKDTree(old).query(xyz)
    out = np.where(d <= tol, tags[k], "interior").astype(object)
    new = np.flatnonzero(d > tol)
    ij = model.line_nodes()
    a, b = old[ij[:, 0]], old[ij[:, 1]]
    ab = b - a
    for r in new:  # a few hundred new nodes against the original lines
        t = np.clip(((xyz[r] - a) * ab).sum(1) / np.maximum((ab * ab).sum(1), 1e-300), 0, 1)
        dist = np.linalg.norm(a + t[:, None] * ab - xyz[r], axis=1)
        j = int(np.argmin(dist))
        if dist[j] <= tol * 10:
            ta = tags[ij[j, 0]].split(",")
            tb = set(tags[ij[j, 1]].split(","))
            common = [x for x in ta if x in tb and x not in ("", "interior")]
            out[r] = ",".join(common) or "interior"
    return out.astype(str)


def parse_top(text: str) -> tuple[str, float]:
    """('vm', 0.08) from 'vm:0.08'."""
    key, _, frac = text.partition(":")
    try:
        f = float(frac)
    except ValueError:
        f = float("nan")
    if not key or not (0 < f < 10):
        raise InputError(f"--select-top: expected FIELD:FRACTION such as 'vm:0.08', got {text!r}")
    return key, f


def top_scores(model, key, results, results_source, what, off, cells) -> np.ndarray:
    """The results field per node (what='nodes') or per cell (its largest vertex value)."""
    from .model_io import node_values

    if results is None:
        raise InputError("--select-top needs --results FILE (the analysis results)")
    v = node_values(results, key, results_source)
    idx, ok = lookup(np.asarray(results.nodes["id"]), np.asarray(model.nodes["id"]))
    nv = np.where(ok, v[idx], -np.inf)
    if what == "nodes":
        return nv
    out = np.full(len(off) - 1, -np.inf)
    np.maximum.at(out, np.repeat(np.arange(len(off) - 1), np.diff(off)), nv[cells])
    return out


def _budget_pick(model, source, selection, results, what, off, cells, cand, added, xy, lines):
    """Rows of ``cand`` picked highest-first by --select-top within its length budget."""
    from .modify import select_by_budget

    if any(selection.get(k) is not None for k in ("region", "ids", "field")):
        raise InputError("give one selection: --select-top or another --select-*")
    key, frac = parse_top(selection["top"])
    score = top_scores(model, key, results, selection.get("results"), what, off, cells)
    total = total_length(xy, lines)
    pick = select_by_budget(score[cand], added, frac * total)
    note = f" (highest {key}, adding {100 * added[pick].sum() / total:.1f} % member length)"
    return pick, note


def _by_options(model, source, what, selection, results) -> np.ndarray:
    sel = {k: selection.get(k) for k in ("region", "ids", "field")}
    return select(
        model, source, what, **sel, results=results, results_source=selection.get("results")
    )


def rebuild(model: Model, dom, xy: np.ndarray, lines: np.ndarray) -> Model:
    """The pattern model of new points and lines, cells traced in the plan; for a mapped
    model the 3-D points, with the plan kept as u v and the boundary tags carried."""
    off, cells = faces(xy[:, :2], lines)
    if xy.shape[1] == 2:
        return pattern_model(dom, xy, lines, off, cells, model)
    m = pattern_model(
        dom,
        xy[:, 2:5],
        lines,
        off,
        cells,
        model,
        tags=mapped_tags(model, xy[:, 2:5], dom.scale),
        node_cols={"u": xy[:, 0], "v": xy[:, 1]},
    )
    m.meta["space"] = model.meta.get("space", "surface")
    return m


def insert_triangles_step(
    model: Model, source: str, selection: dict, results: Model | None = None, cut: float = 1 / 3
):
    """Cut out the selected interior nodes: each becomes a triangle (6.3.1)."""
    from .modify import added_length_insert, insert_triangles

    xy = coords(model, source, "insert-triangles")
    dom = domain_or_hull(model, source)
    _, lines, off, cells, boundary = arrays(model)
    # candidates: interior nodes that are no corner of a triangle already inserted
    counts = np.diff(off)
    in_tri = np.zeros(len(xy), bool)
    in_tri[cells[np.repeat(counts == 3, counts)]] = True
    eligible = ~boundary & ~in_tri
    note = ""
    if selection.get("top") is not None:
        cand = np.flatnonzero(eligible)
        added = added_length_insert(xy[:, 2:] if xy.shape[1] > 2 else xy, lines, cand, cut)
        pick, note = _budget_pick(
            model, source, selection, results, "nodes", off, cells, cand, added, xy, lines
        )
        sel = cand[pick]
        if len(sel) == 0:
            raise InputError(
                f"--select-top {selection['top']}: no node fits the length budget", source
            )
    else:
        sel = np.flatnonzero(_by_options(model, source, "nodes", selection, results) & eligible)
    if len(sel) == 0:
        raise InputError("the selection has no interior nodes", source)
    xy2, lines2 = insert_triangles(xy, lines, sel, cut)
    return rebuild(model, dom, xy2, lines2), f"insert-triangles: {len(sel)} nodes cut out{note}"


def double_up_step(model: Model, source: str, selection: dict, results: Model | None = None):
    """Subdivide the selected cells into hexagons a third the size (6.3.2)."""
    from .graph import polygon_areas
    from .modify import added_length_double, double_up

    xy = coords(model, source, "double-up")
    dom = domain_or_hull(model, source)
    _, lines, off, cells, _ = arrays(model)
    note = ""
    if selection.get("top") is not None:
        # candidates: cells not doubled up already (those have a ninth of the area)
        area = polygon_areas(xy[:, :2], off, cells)
        cand = np.flatnonzero(area >= np.median(area) / 3)
        added = added_length_double(xy[:, 2:] if xy.shape[1] > 2 else xy, off, cells, cand)
        pick, note = _budget_pick(
            model, source, selection, results, "cells", off, cells, cand, added, xy, lines
        )
        mask = np.zeros(len(off) - 1, bool)
        mask[cand[pick]] = True
        if not mask.any():
            raise InputError(
                f"--select-top {selection['top']}: no cell fits the length budget", source
            )
    else:
        mask = _by_options(model, source, "cells", selection, results)
    xy2, lines2 = double_up(xy, lines, off, cells, np.flatnonzero(mask), 1e-7 * dom.scale)
    summary = f"double-up: {int(mask.sum())} cells subdivided{note}"
    return rebuild(model, dom, xy2, lines2), summary


def combine_step(model: Model, source: str, selection: dict, results: Model | None = None):
    """Voronoi plus the Delaunay segments between selected cells (8.1.3)."""
    from .modify import combine, sites_in_cell_planes

    xy = coords(model, source, "combine")
    if "site_x" not in model.cells:
        raise InputError(
            "combine needs the Voronoi cells of cw-mesh voronoi/cvt (cells column site_x)", source
        )
    if selection.get("top") is not None:
        raise InputError("combine takes --select-region, --select-ids or --select-field")
    dom = domain_or_hull(model, source)
    mask = _by_options(model, source, "cells", selection, results)
    _, lines, off, cells, _ = arrays(model)
    sites = np.column_stack([model.cells["site_x"], model.cells["site_y"]]).astype(float)
    on_b = dom.near_boundary(sites, 1e-7 * dom.scale)
    if xy.shape[1] > 2:  # the sites in their cells' planes on the mapped wall
        sites = np.column_stack(
            [sites, sites_in_cell_planes(xy[:, 2:5], xy[:, :2], off, cells, sites)]
        )
    xy2, lines2, skipped = combine(xy, lines, off, cells, sites, np.flatnonzero(mask), on_b)
    if len(lines2) == len(lines):
        raise InputError("the selection has no two neighbouring interior cells to connect", source)
    if skipped:
        warnings.warn(
            f"{skipped} site pairs whose segment misses the shared edge were left out",
            stacklevel=2,
        )
    return rebuild(model, dom, xy2, lines2), f"combine: {int(mask.sum())} cells selected"
