"""Mapping whole models between the unfolded domain and the 3D surface (thesis 6.4.3).

Only coordinates change: node ids, node order, lines and cells stay as they are, so the
thesis's connectivity list can be reused (6.4.3, step 3)."""

from __future__ import annotations

import numpy as np

from cellwall.formats.errors import InputError
from cellwall.formats.model import Model, Table

from .file import domain_tables
from .ruled import OutsideSurface
from .surface import Surface

NODE_EXTRA = ("nx", "ny", "nz", "u", "v")
LINE_EXTRA = ("vx", "vy", "vz")


def _drop(table: Table, names) -> Table:
    return Table({k: table[k] for k in table.names if k not in names})


def _outside(model: Model, e: OutsideSurface, uv: np.ndarray, surface: Surface, source: str):
    k = int(e.index[0])
    nid = int(model.nodes["id"][k])
    more = f" ({len(e.index)} nodes in all)" if len(e.index) > 1 else ""
    return InputError(
        f"node {nid} at u = {uv[k, 0]:.6g}, v = {uv[k, 1]:.6g} m lies outside the surface "
        f"(domain u 0..{surface.L_inner:.3f}, v {surface.z_bottom:.3f}..{surface.H_max:.3f} m)"
        f"{more}; is this a 2D pattern made for this surface?",
        source,
        f"[nodes] row {k + 1}",
    )


def map_model(
    model: Model, surface: Surface, method: str = "thesis", source: str = "<model>"
) -> tuple[Model, list[str]]:
    """The model on the surface, and report lines (distortion, warnings)."""
    if model.meta.get("space") == "3d":
        raise InputError("model is already on the surface (meta space 3d); use --inverse", source)
    xyz = model.xyz
    if len(xyz) and np.abs(xyz[:, 2]).max() > 1e-9:
        k = int(np.argmax(np.abs(xyz[:, 2])))
        raise InputError(
            f"node {int(model.nodes['id'][k])} has z = {xyz[k, 2]:.6g}: a 2D pattern has "
            "x = u, y = v, z = 0 (use --inverse for a 3D model)",
            source,
            f"[nodes] row {k + 1}",
        )
    uv = xyz[:, :2].copy()
    report = []
    try:
        p3, normals = surface.map_points(uv, method)
    except OutsideSurface as e:
        raise _outside(model, e, uv, surface, source) from None
    if method == "thesis" and len(uv):
        above = uv[:, 1] > surface.top_height(uv[:, 0]) + 1e-6
        side = (uv[:, 0] < -1e-6) | (uv[:, 0] > surface.L_inner + 1e-6)
        below = uv[:, 1] < surface.z_bottom - 1e-6
        n_out = int((above | side | below).sum())
        if n_out:
            report.append(
                f"warning: {n_out} {'node lies' if n_out == 1 else 'nodes lie'} outside the "
                "domain; mapped onto the surface extended beyond its curves"
            )
    out = model.copy()
    nodes = out.nodes
    nodes["x"], nodes["y"], nodes["z"] = p3[:, 0], p3[:, 1], p3[:, 2]
    nodes["nx"], nodes["ny"], nodes["nz"] = normals[:, 0], normals[:, 1], normals[:, 2]
    nodes["u"], nodes["v"] = uv[:, 0], uv[:, 1]
    ij = model.line_nodes()
    if len(ij):
        # local y: the mean of the end normals, made perpendicular to the member
        mid_n = normals[ij[:, 0]] + normals[ij[:, 1]]
        e = p3[ij[:, 1]] - p3[ij[:, 0]]
        l3 = np.linalg.norm(e, axis=1)
        l2 = np.linalg.norm(uv[ij[:, 1]] - uv[ij[:, 0]], axis=1)
        unit = e / np.where(l3 > 0, l3, 1.0)[:, None]
        vy = mid_n - (mid_n * unit).sum(1, keepdims=True) * unit
        vy /= np.linalg.norm(vy, axis=1, keepdims=True)
        lines = out.lines
        lines["vx"], lines["vy"], lines["vz"] = vy[:, 0], vy[:, 1], vy[:, 2]
        ok = l2 > 0
        if ok.any():
            r = l3[ok] / l2[ok]
            report.append(
                f"length distortion 3D/2D over {int(ok.sum())} lines: min {r.min():.5f}, "
                f"mean {r.mean():.5f}, max {r.max():.5f}"
            )
    for name, table in domain_tables(surface, method).items():
        out.tables.setdefault(name, table)
    out.meta["space"] = "3d"
    out.meta["mapping"] = method
    out.meta["surface"] = surface.meta.get("name", "surface")
    return out, report


def unmap_model(
    model: Model, surface: Surface, method: str = "thesis", *, source: str = "<model>"
) -> tuple[Model, list[str]]:
    """The model unfolded back to the domain (x = u, y = v, z = 0)."""
    if model.meta.get("space") == "domain":
        raise InputError("model is already in the domain (meta space domain)", source)
    xyz = model.xyz
    report = []
    if len(xyz):
        z = xyz[:, 2]
        r = surface.ruled
        bad = (z < r.z_lo) | (z > r.z_hi)
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise InputError(
                f"node {int(model.nodes['id'][k])} at z = {z[k]:.6g} m is outside the "
                f"surface's heights {surface.z_bottom:.3f}..{surface.H_max:.3f} m",
                source,
                f"[nodes] row {k + 1}",
            )
        off = surface.off_surface(xyz)
        if off.max() > 1e-6:
            report.append(
                f"warning: nodes lie off the surface by up to {off.max():.3g} m (unfolded "
                "from their horizontal projection onto it)"
            )
    uv = surface.to_2d(xyz, method) if len(xyz) else np.zeros((0, 2))
    out = model.copy()
    out.tables["nodes"] = _drop(out.nodes, NODE_EXTRA)
    out.tables["lines"] = _drop(out.lines, LINE_EXTRA)
    nodes = out.nodes
    nodes["x"], nodes["y"], nodes["z"] = uv[:, 0], uv[:, 1], np.zeros(len(uv))
    out.meta["space"] = "domain"
    out.meta.pop("mapping", None)
    for name, table in domain_tables(surface, method).items():
        out.tables.setdefault(name, table)
    return out, report
