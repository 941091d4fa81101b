"""Voronoi walls mapped onto a surface, built with the library calls of cw-grid springs,
cw-mesh cvt and clean and cw-uvmap (for the planarize tests and benchmark)."""

from __future__ import annotations

import math

import numpy as np
from scipy.interpolate import make_lsq_spline

from cellwall.formats.model import Model
from cellwall.tools.patterns.domain import Domain
from cellwall.tools.patterns.model_io import pattern_model, size_field
from cellwall.tools.patterns.steps import clean_step, cvt_step
from cellwall.tools.patterns.unstructured import springs
from cellwall.tools.surface.mapping import map_model
from cellwall.tools.surface.surface import Surface


def circle_poles(radius: float, z: float, angle: float, n: int = 200) -> np.ndarray:
    """Cubic B-spline poles of a horizontal arc of ``angle`` rad about the z axis."""
    t = np.linspace(0, 1, 20 * n)
    pts = np.column_stack(
        [radius * np.cos(angle * t), radius * np.sin(angle * t), np.full_like(t, z)]
    )
    knots = np.r_[np.zeros(3), np.linspace(0, 1, n - 2), np.ones(3)]
    return make_lsq_spline(t, pts, knots, 3).c


def cylinder(radius: float = 20.0, height: float = 8.0, angle: float = math.pi / 2) -> Surface:
    """A vertical circular cylinder wall of ``angle`` rad, m."""
    b = circle_poles(radius, 0.0, angle)
    return Surface(b, b + [0.0, 0.0, height], meta={"name": "cylinder"})


def domain(surface: Surface, patch: tuple[float, float, float, float] | None = None) -> Domain:
    """The surface's domain, or the rectangle ``patch`` = (u0, u1, v0, v1) of it, m."""
    if patch is None:
        uv, edges = surface.domain()
    else:
        u0, u1, v0, v1 = patch
        uv = np.array([[u0, v0], [u1, v0], [u1, v1], [u0, v1]])
        edges = ["bottom", "right", "top", "left"]
    return Domain.make(uv, edges, "<test domain>")


def hex_wall(surface: Surface, size: float, patch=None) -> Model:
    """Hexagons built on the mapped triangles of a tri grid (planar by construction)."""
    from cellwall.tools.patterns.steps import hex_step
    from cellwall.tools.patterns.structured import tri_grid

    dom = domain(surface, patch)
    g = tri_grid(dom, size)
    tri = pattern_model(dom, g.xy, g.lines, g.offsets, g.cells)
    return hex_step(map_model(tri, surface)[0], "<test>")[0]


def voronoi_wall(
    surface: Surface,
    size: float,
    seed: int = 1,
    region: tuple[str, float] | None = None,
    patch: tuple[float, float, float, float] | None = None,
) -> Model:
    """A centroidal Voronoi pattern of cell size ``size`` (m; ``region``: a polygon file
    and its size) in the surface's domain (or its rectangle ``patch``), cleaned and
    mapped onto it."""
    dom = domain(surface, patch)
    regions = [f"{region[0]}:{region[1]}"] if region else None
    sizes = size_field(dom, size=size, regions=regions)
    xy, _, _ = springs(dom, sizes, seed=seed)
    pts = pattern_model(dom, xy, node_cols={"h": sizes(xy)})
    m, _ = cvt_step(pts, "<test>", size=size, regions=regions)
    m, _, _ = clean_step(m)
    return map_model(m, surface)[0]
