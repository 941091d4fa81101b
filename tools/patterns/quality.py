"""The quality report of a pattern (thesis 7.5 'model validity checking').

Measures: line lengths (min/mean/max, coefficient of variation), node valence histogram,
cell side-count histogram, share of hexagons and of 5-7 sided cells in the interior,
minimum cell angle (all and interior), triangle quality 2r/R, size-field fidelity
(actual local spacing / target - 1), short lines relative to the local size, and the
out-of-plane deviation of each cell (planarity, m; and the flatness max and 95th
percentile in mm, the figures cw-mesh planarize works to) for a mapped 3-D model.
"""

from __future__ import annotations

import numpy as np

from .graph import cell_edges


def triangle_quality(xyz: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """2 r / R of each triangle: 1 for equilateral, 0 for degenerate."""
    p = xyz[tris]
    a = np.linalg.norm(p[:, 1] - p[:, 2], axis=1)
    b = np.linalg.norm(p[:, 2] - p[:, 0], axis=1)
    c = np.linalg.norm(p[:, 0] - p[:, 1], axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        q = (b + c - a) * (c + a - b) * (a + b - c) / (a * b * c)
    return np.nan_to_num(q)


def cell_angles(xyz: np.ndarray, offsets: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Interior angle (deg) at every vertex of every cell, in the cell's own order."""
    ab, row = cell_edges(offsets, values)
    counts = np.diff(offsets)
    idx = np.arange(len(values))
    pos = idx - offsets[row]
    prev = np.where(pos == 0, offsets[row + 1] - 1, idx - 1)
    p, q, r = xyz[values[prev]], xyz[values], xyz[ab[:, 1]]
    u, w = p - q, r - q
    nu, nw = np.linalg.norm(u, axis=1), np.linalg.norm(w, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        cosang = np.einsum("ij,ij->i", u, w) / (nu * nw)
    ang = np.degrees(np.arccos(np.clip(np.nan_to_num(cosang, nan=1.0), -1, 1)))
    if xyz.shape[1] == 2 or np.allclose(xyz[:, 2], 0):
        cr = u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0]
        # counter-clockwise cell: the turn at q is convex when (q-p) x (r-q) > 0
        ang = np.where(cr > 0, 360.0 - ang, ang)
    del counts
    return ang


def best_fit_planes(
    xyz: np.ndarray, offsets: np.ndarray, values: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Least-squares plane of every cell: unit normals (c, 3), centroids (c, 3) and the
    largest distance (m) of the cell's vertices from it (0 for triangles)."""
    counts = np.diff(offsets)
    normal = np.zeros((len(counts), 3))
    normal[:, 2] = 1.0
    centre = np.zeros((len(counts), 3))
    dist = np.zeros(len(counts))
    for k in np.unique(counts):  # one batch per vertex count, not one per cell
        rows = np.flatnonzero(counts == k)
        p = xyz[values[offsets[rows][:, None] + np.arange(k)]]
        centre[rows] = p.mean(axis=1)
        p = p - centre[rows][:, None, :]
        _, _, vt = np.linalg.svd(p)
        normal[rows] = vt[:, -1, :]
        if k >= 4:
            dist[rows] = np.abs(np.einsum("ckj,cj->ck", p, normal[rows])).max(axis=1)
    return normal, centre, dist


def planarity(xyz: np.ndarray, offsets: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Largest distance (m) of a cell's vertices from its least-squares plane."""
    return best_fit_planes(xyz, offsets, values)[2]


def report(
    xyz: np.ndarray,
    lines: np.ndarray,
    offsets: np.ndarray,
    cells: np.ndarray,
    boundary: np.ndarray,
    *,
    node_size: np.ndarray | None = None,
    cell_size: np.ndarray | None = None,
) -> dict[str, float]:
    """Quality measures of a pattern; ``boundary`` marks the boundary nodes; target
    sizes per node (triangle meshes) or per cell (polygon meshes) enable the fidelity."""
    xyz = np.asarray(xyz, float)
    if xyz.shape[1] == 2:
        xyz = np.column_stack([xyz, np.zeros(len(xyz))])
    out: dict[str, float] = {"nodes": len(xyz), "lines": len(lines), "cells": len(offsets) - 1}
    if len(lines):
        L = np.linalg.norm(xyz[lines[:, 0]] - xyz[lines[:, 1]], axis=1)
        out |= {
            "length_min": L.min(),
            "length_mean": L.mean(),
            "length_max": L.max(),
            "length_cv": L.std() / L.mean() if L.mean() > 0 else 0.0,
        }
        val = np.bincount(lines.ravel(), minlength=len(xyz))
        for k, c in enumerate(np.bincount(val)):
            if c:
                out[f"valence_{k}"] = c
        if node_size is not None:
            loc = np.minimum(node_size[lines[:, 0]], node_size[lines[:, 1]])
            out["short_line_min"] = float((L / loc).min())
        elif cell_size is not None and len(offsets) > 1:
            ab, row = cell_edges(offsets, cells)
            key = np.sort(ab, axis=1)
            lk = np.sort(lines, axis=1)
            hs = np.full(len(xyz), np.inf)
            np.minimum.at(hs, ab[:, 0], cell_size[row])
            loc = np.minimum(hs[lk[:, 0]], hs[lk[:, 1]])
            ok = np.isfinite(loc)
            if ok.any():
                out["short_line_min"] = float((L[ok] / loc[ok]).min())
            del key
    ncell = len(offsets) - 1
    if ncell:
        counts = np.diff(offsets)
        row = np.repeat(np.arange(ncell), counts)
        on_b = np.bincount(row, weights=boundary[cells], minlength=ncell) > 0
        for k, c in enumerate(np.bincount(counts)):
            if c:
                out[f"sides_{k}"] = c
        inner = ~on_b
        if inner.any():
            ci = counts[inner]
            out["interior_cells"] = int(inner.sum())
            out["hex_fraction"] = float((ci == 6).mean())
            out["sides_5to7_fraction"] = float(((ci >= 5) & (ci <= 7)).mean())
        ang = cell_angles(xyz, offsets, cells)
        out["min_angle"] = float(ang.min())
        if inner.any():
            out["min_angle_interior"] = float(ang[inner[row]].min())
        tri = counts == 3
        if tri.any():
            tris = cells[offsets[:-1][tri][:, None] + np.arange(3)]
            q = triangle_quality(xyz, tris)
            out["tri_quality_mean"] = float(q.mean())
            out["tri_quality_min"] = float(q.min())
        if not np.allclose(xyz[:, 2], xyz[0, 2]):
            pl = planarity(xyz, offsets, cells)
            out["planarity_max"] = float(pl.max())
            out["planarity_mean"] = float(pl.mean())
            out["flatness_max_mm"] = 1e3 * float(pl.max())
            out["flatness_p95_mm"] = 1e3 * float(np.percentile(pl, 95))
    dev = fidelity(xyz, lines, offsets, cells, boundary, node_size, cell_size)
    if dev is not None and len(dev):
        out["fidelity_mean"] = float(np.abs(dev).mean())
        out["fidelity_p95"] = float(np.percentile(np.abs(dev), 95))
        out["fidelity_bias"] = float(dev.mean())
    return out


def fidelity(xyz, lines, offsets, cells, boundary, node_size=None, cell_size=None):
    """Local spacing / target - 1: for triangle meshes the mean length of the lines at an
    interior node against the node's target; for polygon cells the spacing of the
    hexagonal lattice with the same cell area, sqrt(2 A / sqrt(3)), against the cell's."""
    if node_size is not None and len(lines):
        L = np.linalg.norm(xyz[lines[:, 0]] - xyz[lines[:, 1]], axis=1)
        s = np.bincount(lines.ravel(), weights=np.repeat(L, 2), minlength=len(xyz))
        c = np.bincount(lines.ravel(), minlength=len(xyz))
        ok = (c > 0) & ~boundary
        return s[ok] / c[ok] / node_size[ok] - 1.0
    if cell_size is not None and len(offsets) > 1:
        from .graph import polygon_areas

        counts = np.diff(offsets)
        row = np.repeat(np.arange(len(counts)), counts)
        on_b = np.bincount(row, weights=boundary[cells], minlength=len(counts)) > 0
        area = np.abs(polygon_areas(xyz[:, :2], offsets, cells))
        spacing = np.sqrt(2.0 * area / np.sqrt(3.0))
        return (spacing / cell_size - 1.0)[~on_b]
    return None


def parse_rules(text: str) -> list[tuple[str, str, float]]:
    """[('min_angle_interior', '<', 30.0), ...] from 'min_angle_interior<30,...'."""
    import re

    from cellwall.formats.errors import InputError

    out = []
    for part in text.split(","):
        m = re.fullmatch(r"\s*([a-z0-9_]+)\s*([<>])\s*([-+0-9.eE]+)\s*", part)
        if not m:
            raise InputError(f"--fail-on: expected NAME<VALUE or NAME>VALUE, got {part.strip()!r}")
        out.append((m.group(1), m.group(2), float(m.group(3))))
    return out


def failed_rules(r: dict[str, float], rules) -> list[str]:
    """The rules the report breaks, as 'name = value (< limit)'."""
    from cellwall.formats.errors import InputError

    failed = []
    for name, op, val in rules:
        if name not in r:
            raise InputError(f"--fail-on: no measure {name!r} for this model (see the table)")
        if (op == "<" and r[name] < val) or (op == ">" and r[name] > val):
            failed.append(f"{name} = {r[name]:.6g} ({op} {val:g})")
    return failed


def model_report(model, size: float | None = None) -> tuple[dict[str, float], dict | None]:
    """The quality measures of a pattern model and its per-cell table (id, sides,
    smallest corner angle in degrees, planarity in m for a 3-D model, kind)."""
    from .steps import arrays

    xy, lines, off, cells, boundary = arrays(model)
    counts = np.diff(off)
    node_size = cell_size = None
    tri_mesh = len(counts) > 0 and (counts == 3).all()
    if size is not None:
        node_size = np.full(len(xy), size) if tri_mesh else None
        cell_size = None if tri_mesh else np.full(len(counts), size)
    elif tri_mesh and "h" in model.nodes:
        node_size = np.asarray(model.nodes["h"], float)
    elif "h" in model.cells:
        cell_size = np.asarray(model.cells["h"], float)
    elif "h" in model.nodes:
        node_size = np.asarray(model.nodes["h"], float)
    r = report(xy, lines, off, cells, boundary, node_size=node_size, cell_size=cell_size)
    if "kind" in model.cells and "planarity_max" in r:
        pl = planarity(model.xyz, off, cells)
        on_tri = np.asarray(model.cells["kind"]) == "tri"
        if on_tri.any():
            r["planarity_max_tri"] = float(pl[on_tri].max())
    n = len(off) - 1
    if n == 0:
        return r, None
    row = np.repeat(np.arange(n), counts)
    ang = np.full(n, 360.0)
    np.minimum.at(ang, row, cell_angles(xy, off, cells))
    per_cell = {"cell": np.asarray(model.cells["id"]), "sides": counts, "min_angle": ang}
    if xy.shape[1] == 3:
        per_cell["planarity"] = planarity(xy, off, cells)
    if "kind" in model.cells:
        per_cell["kind"] = np.asarray(model.cells["kind"])
    return r, per_cell


def write_report(r: dict[str, float], path: str, per_cell: dict | None = None) -> None:
    """The quality table to .xlsx (sheets quality and cells), .csv, .tsv or .txt."""
    from pathlib import Path

    from cellwall.formats.errors import InputError
    from cellwall.formats.io import atomic_path

    suffix = Path(path).suffix.lower()
    if suffix == ".xlsx":
        with atomic_path(path) as tmp:
            workbook(r, per_cell).save(tmp)
    elif suffix in (".txt", ".tsv", ".csv"):
        sep = "," if suffix == ".csv" else "\t"
        text = f"measure{sep}value\n" + "".join(f"{k}{sep}{float(v)!r}\n" for k, v in r.items())
        with atomic_path(path) as tmp:
            Path(tmp).write_text(text, encoding="utf-8")
    else:
        raise InputError("the report goes to .xlsx, .csv, .tsv or .txt", path)


def measure_unit(name: str) -> str:
    """The unit of a quality measure of :func:`report` (``-`` for counts and ratios)."""
    if name.startswith(("length_min", "length_mean", "length_max", "planarity")):
        return "m"
    if name.startswith("min_angle"):
        return "deg"
    if name.endswith("_mm"):
        return "mm"
    return "-"


def workbook(measures: dict[str, float], per_cell: dict[str, np.ndarray] | None = None):
    """The quality report as a workbook: sheet ``quality`` (measure, value, unit) and,
    given ``per_cell``, sheet ``cells`` (cell, sides, min_angle [deg], planarity [m], kind)."""
    from cellwall.formats.workbook import Column, Workbook

    names = list(measures)
    wb = Workbook()
    wb.add(
        "quality",
        [
            Column("measure", np.array(names, dtype=str)),
            Column("value", np.array([float(measures[k]) for k in names])),
            Column("unit", np.array([measure_unit(k) for k in names], dtype=str)),
        ],
    )
    if per_cell is not None:
        units = {"min_angle": "deg", "planarity": "m"}
        wb.add("cells", [Column(k, v, units.get(k, "-")) for k, v in per_cell.items()])
    return wb
