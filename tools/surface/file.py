"""The surface file: a native cellwall model with empty nodes/lines/cells and the tables
``curves`` (curve k x y z), ``domain`` (id u v edge), optional ``roof_span``
(length span) and ``top_law`` (length height); meta ``kind surface``, ``degree``, ...
See docs/surface.md."""

from __future__ import annotations

import numpy as np

from cellwall.formats.errors import InputError
from cellwall.formats.model import Model, Table

from .surface import Surface

KIND = "surface"
FIGURES = (
    "L_inner L_outer top_length z_bottom H_max H_min_top area lean_min_deg lean_mean_deg "
    "lean_max_deg twist_max_deg"
).split()


def to_model(surface: Surface) -> Model:
    """The surface as a model (the surface file's content)."""
    tables: dict[str, Table] = {}
    poles = [("bottom", surface.bottom_poles), ("top", surface.top_poles)]
    tables["curves"] = Table(
        {
            "curve": np.array([c for c, p in poles for _ in range(len(p))], dtype=str),
            "k": np.concatenate([np.arange(len(p)) for _, p in poles]).astype(np.int64),
            "x": np.concatenate([p[:, 0] for _, p in poles]),
            "y": np.concatenate([p[:, 1] for _, p in poles]),
            "z": np.concatenate([p[:, 2] for _, p in poles]),
        }
    )
    tables.update(domain_tables(surface))
    if surface.top_law is not None:
        tables["top_law"] = Table(
            {"length": surface.top_law[:, 0].copy(), "height": surface.top_law[:, 1].copy()}
        )
    fig = surface.figures()
    meta = {"kind": KIND, "degree": str(surface.degree), "mapping": "thesis"}
    meta |= {k: f"{v:.9g}" for k, v in fig.items()}
    meta |= {k: v for k, v in surface.meta.items() if k not in meta}
    return Model(tables, meta)


def domain_tables(surface: Surface, method: str = "thesis") -> dict[str, Table]:
    """The ``domain`` (and ``roof_span``) tables to copy into pattern models."""
    uv, edges = surface.domain(method=method)
    out = {
        "domain": Table(
            {
                "id": np.arange(1, len(uv) + 1, dtype=np.int64),
                "u": uv[:, 0].copy(),
                "v": uv[:, 1].copy(),
                "edge": np.array(edges, dtype=str),
            }
        )
    }
    if surface.span_law is not None:
        out["roof_span"] = surface.roof_span_table()
    return out


def model_with_domain(model: Model, surface: Surface, method: str = "thesis") -> Model:
    """A copy of ``model`` carrying the surface's domain (and roof span) tables."""
    out = model.copy()
    out.tables.update(domain_tables(surface, method))
    return out


def from_model(model: Model, source: str = "<surface>") -> Surface:
    """Read a surface from a model holding a ``curves`` table; InputError if not one."""
    curves = model.table("curves")
    if curves is None:
        raise InputError("not a surface file (no [curves] table; make one with cw-loft)", source)
    for col in ("curve", "k", "x", "y", "z"):
        if col not in curves:
            raise InputError(f"[curves] table has no column {col!r}", source)
    try:
        degree = int(model.meta.get("degree", "3"))
    except ValueError:
        raise InputError(
            f"meta degree {model.meta['degree']!r} is not an integer", source
        ) from None
    names = np.asarray(curves["curve"], dtype=str)
    poles = {}
    for name in ("bottom", "top"):
        sel = names == name
        if sel.sum() < degree + 1:
            raise InputError(
                f"[curves] has {int(sel.sum())} {name} poles; degree {degree} needs "
                f"at least {degree + 1}",
                source,
            )
        order = np.argsort(np.asarray(curves["k"])[sel], kind="stable")
        xyz = np.column_stack([curves["x"], curves["y"], curves["z"]]).astype(float)[sel][order]
        poles[name] = xyz
    laws = {}
    for name, cols in (("top_law", ("length", "height")), ("roof_span", ("length", "span"))):
        t = model.table(name)
        if t is not None and len(t):
            if any(c not in t for c in cols):
                raise InputError(f"[{name}] needs columns {' '.join(cols)}", source)
            laws[name] = np.column_stack([t[cols[0]], t[cols[1]]]).astype(float)
    derived = {"kind", "degree", "mapping", "space", *FIGURES}
    keep = {k: v for k, v in model.meta.items() if k not in derived}
    if not 1 <= degree <= 7:
        raise InputError(f"meta degree {degree} is not in 1..7", source)
    for name, p in poles.items():
        if not np.isfinite(p).all():
            raise InputError(f"[curves] {name} poles are not all finite numbers", source)
    surface = Surface(
        poles["bottom"],
        poles["top"],
        degree,
        laws.get("top_law"),
        laws.get("roof_span"),
        keep,
    )
    t = np.linspace(0.0, 1.0, 4097)
    height = surface.top(t)[:, 2] - surface.bottom(t)[:, 2]
    if height.min() <= 1e-6:
        raise InputError(
            f"[curves] top curve is not above the bottom curve (height {height.min():.3f} m "
            f"at t = {t[np.argmin(height)]:.3f})",
            source,
        )
    return surface


def read_surface(path: str) -> Surface:
    """Read a surface file (a native model with a [curves] table)."""
    from cellwall.formats.io import read_model

    return from_model(read_model(path), path)
