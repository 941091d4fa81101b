"""The wall surface: B-spline boundary curves by poles, the ruled surface between them, its
unfolded 2D domain (thesis 6.4.3), the mapping and its inverse, fabrication segments (6.1)
and the built-in SNHM reconstruction.

Public API (used by the pattern, mapping and load commands)::

    from cellwall.tools.surface import load_surface
    s = load_surface(None)          # the built-in SNHM default (cached)
    uv, edges = s.domain()          # counter-clockwise polygon, edge tags
    xyz = s.to_3d(uv)               # thesis mapping; s.to_2d(xyz) is its inverse
    n = s.normals(uv)               # unit normals on the outer face
"""

from __future__ import annotations

from functools import lru_cache

from .file import domain_tables, from_model, model_with_domain, read_surface, to_model
from .surface import Surface

__all__ = [
    "Surface",
    "domain_tables",
    "from_model",
    "load_surface",
    "model_with_domain",
    "read_surface",
    "snhm_surface",
    "to_model",
]


@lru_cache(maxsize=1)
def snhm_surface() -> Surface:
    """The built-in SNHM reconstruction (package data ``tools/data/snhm_surface.txt``)."""
    from .snhm import load_packaged

    return load_packaged()


def load_surface(path: str | None) -> Surface:
    """A surface file, or the built-in SNHM default when ``path`` is None."""
    if path is None:
        return snhm_surface()
    return read_surface(path)
