"""Selections of nodes or cells (by polygon, id list or results field) and the
modifications of thesis 6.3 / 8.1.3 applied to them on a pattern model."""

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
from .steps import arrays, domain_or_hull, need_domain_space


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


def _rebuild(model, dom, xy, lines) -> Model:
    off, cells = faces(xy, lines)
    return pattern_model(dom, xy, lines, off, cells, model)


def insert_triangles_step(model: Model, source: str, mask: np.ndarray, cut: float = 1 / 3):
    """Cut out the selected interior nodes: each becomes a triangle (6.3.1)."""
    from .modify import insert_triangles

    need_domain_space(model, source, "insert-triangles")
    dom = domain_or_hull(model, source)
    xy, lines, _, _, boundary = arrays(model)
    sel = np.flatnonzero(mask & ~boundary)
    if len(sel) == 0:
        raise InputError("the selection has no interior nodes", source)
    xy2, lines2 = insert_triangles(xy, lines, sel, cut)
    return _rebuild(model, dom, xy2, lines2), f"insert-triangles: {len(sel)} nodes cut out"


def double_up_step(model: Model, source: str, mask: np.ndarray):
    """Subdivide the selected cells into hexagons a third the size (6.3.2)."""
    from .modify import double_up

    need_domain_space(model, source, "double-up")
    dom = domain_or_hull(model, source)
    xy, lines, off, cells, _ = arrays(model)
    xy2, lines2 = double_up(xy, lines, off, cells, np.flatnonzero(mask), 1e-7 * dom.scale)
    return _rebuild(model, dom, xy2, lines2), f"double-up: {int(mask.sum())} cells subdivided"


def combine_step(model: Model, source: str, mask: np.ndarray):
    """Voronoi plus the Delaunay segments between selected cells (8.1.3)."""
    from .modify import combine

    need_domain_space(model, source, "combine")
    if "site_x" not in model.cells:
        raise InputError(
            "combine needs the Voronoi cells of cw-mesh voronoi/cvt (cells column site_x)", source
        )
    dom = domain_or_hull(model, source)
    xy, lines, off, cells, _ = arrays(model)
    sites = np.column_stack([model.cells["site_x"], model.cells["site_y"]]).astype(float)
    on_b = dom.near_boundary(sites, 1e-7 * dom.scale)
    xy2, lines2, skipped = combine(xy, lines, off, cells, sites, np.flatnonzero(mask), on_b)
    if len(lines2) == len(lines):
        raise InputError("the selection has no two neighbouring interior cells to connect", source)
    if skipped:
        warnings.warn(
            f"{skipped} site pairs whose segment misses the shared edge were left out",
            stacklevel=2,
        )
    return _rebuild(model, dom, xy2, lines2), f"combine: {int(mask.sum())} cells selected"
