"""The cw-mesh steps on models: each takes a pattern model (and its source name, for
messages) and returns the new model and a one-line summary.

Lines and cells from points (Delaunay, clipped Voronoi, centroidal Voronoi), hexagons at
the thirds of triangles (2-D or mapped 3-D), the modifications of thesis 6.3 / 8.1.3 on
a selection, and the clean-up of 7.1. The array kernels are in the modules beside this
one; this module only moves between them and the model. Lengths in m.
"""

from __future__ import annotations

import warnings

import numpy as np

from cellwall.formats.errors import InputError
from cellwall.formats.model import Model, Ragged, Table

from . import sizefield as sf
from .domain import Domain, domain_of_model
from .model_io import pattern_model, size_field


# -- the model as arrays -------------------------------------------------------------------
def arrays(model: Model):
    """(xy or xyz, line rows, cell offsets, cell rows, boundary mask) of a model: 2-D
    coordinates for a domain-space model, 3-D for a mapped one."""
    xyz = model.xyz
    planar = np.allclose(xyz[:, 2], 0.0) or model.meta.get("space") == "domain"
    xy = xyz[:, :2] if planar else xyz
    lines = model.line_nodes() if len(model.lines) else np.zeros((0, 2), np.int64)
    rag = model.cells["nodes"] if len(model.cells) else None
    if rag is not None:
        off, cells = rag.offsets, model.node_index(rag.values)
    else:
        off, cells = np.zeros(1, np.int64), np.zeros(0, np.int64)
    tags = np.asarray(model.nodes["tags"], str)
    boundary = ~((tags == "interior") | (tags == ""))
    return xy, lines, off, cells, boundary


def domain_or_hull(model: Model, source: str) -> Domain:
    """The model's ``domain`` table, else the convex hull of its nodes (with a warning)."""
    d = domain_of_model(model, source)
    if d is None:
        from scipy.spatial import ConvexHull

        xy = model.xyz[:, :2]
        if len(xy) < 3:
            raise InputError("fewer than 3 nodes", source)
        hull = ConvexHull(xy)
        warnings.warn("no 'domain' table: using the convex hull of the nodes", stacklevel=2)
        d = Domain.make(xy[hull.vertices], None, source)
    return d


def need_domain_space(model: Model, source: str, what: str) -> None:
    if model.meta.get("space", "domain") != "domain" and not (model.xyz[:, 2] == 0).all():
        raise InputError(f"{what} works in the unfolded domain; give the 2-D model", source)


def nodal_sizes(xy: np.ndarray, h: np.ndarray):
    """The size function through the nodes' sizes ``h``: linear inside their hull,
    nearest node outside (the triangulation built once)."""
    from .interp import NodeField

    return NodeField(xy, h)


def size_field_of(model: Model, dom: Domain, grade: float = sf.GRADE, **options):
    """The size field of the size options, else of the nodes' column ``h`` (or None)."""
    if all(options.get(k) is None for k in ("size", "size_u", "size_v", "image")) and not (
        options.get("regions")
    ):
        if "h" not in model.nodes:
            return None
        h = np.asarray(model.nodes["h"], float)
        return sf.build(dom, nodal_sizes(model.xyz[:, :2], h))
    return size_field(dom, grade=grade, **options)


# -- lines and cells from points -----------------------------------------------------------
def _triangles_model(model, dom, x, h=None):
    from .graph import delaunay, triangle_edges

    t = delaunay(x, dom)
    off = np.arange(0, 3 * len(t) + 1, 3)
    cols = {"h": h} if h is not None else None
    return pattern_model(dom, x, triangle_edges(t), off, t.ravel(), model, node_cols=cols), t


def delaunay_step(model: Model, source: str) -> tuple[Model, str]:
    """Delaunay triangulation (Qhull) of the points, clipped to the domain."""
    dom = domain_or_hull(model, source)
    h = model.nodes["h"] if "h" in model.nodes else None
    m, t = _triangles_model(model, dom, model.xyz[:, :2], h)
    return m, f"delaunay: {len(t)} triangles"


def voronoi_model(model: Model, dom: Domain, sites: np.ndarray, h=None):
    """The clipped Voronoi pattern of ``sites``; cells carry their site (and its h)."""
    from .voronoi import voronoi_mesh

    vm = voronoi_mesh(sites, dom)
    cols = {"site_x": sites[vm.site, 0], "site_y": sites[vm.site, 1]}
    if h is not None:
        cols["h"] = np.asarray(h)[vm.site]
    return pattern_model(dom, vm.xy, vm.lines, vm.offsets, vm.cells, model, cell_cols=cols), vm


def voronoi_step(model: Model, source: str) -> tuple[Model, str]:
    dom = domain_or_hull(model, source)
    h = model.nodes["h"] if "h" in model.nodes else None
    m, vm = voronoi_model(model, dom, model.xyz[:, :2], h)
    return m, f"voronoi: {len(vm.site)} cells, {len(vm.xy)} nodes"


def cvt_step(
    model: Model,
    source: str,
    iterations: int = 30,
    relax: float = 1.7,
    emit: str = "voronoi",
    progress=None,
    grade: float = sf.GRADE,
    **size_options,
) -> tuple[Model, str]:
    """Centroidal Voronoi (over-relaxed Lloyd, density 1/h^4), boundary points fixed;
    emits the Voronoi cells, the Delaunay triangles or the points."""
    from .voronoi import cvt

    dom = domain_or_hull(model, source)
    field = size_field_of(model, dom, grade, **size_options)
    sites = model.xyz[:, :2]
    if field is None:
        spacing = float(np.sqrt(2 * dom.area / (np.sqrt(3) * max(len(sites), 1))))
        field = sf.build(dom, sf.constant(spacing), grade=0)
    boundary = arrays(model)[4]
    x, fixed, it = cvt(
        sites, boundary, dom, field, iterations=iterations, relax=relax, progress=progress
    )
    h = field(x)
    if emit == "voronoi":
        m, _ = voronoi_model(model, dom, x, h)
    elif emit == "points":
        m = pattern_model(dom, x, None, None, None, model, node_cols={"h": h})
    else:
        m, _ = _triangles_model(model, dom, x, h)
    m.meta["pattern"] = "cvt"
    return m, f"cvt: {len(x)} sites, {it} Lloyd steps"


# -- hexagons ------------------------------------------------------------------------------
def hex_step(model: Model, source: str) -> tuple[Model, str]:
    """Hexagons at the thirds of the triangle cells (6.2.2), in 2-D or on a mapped 3-D
    model (planar glass); u v, normals and tags are carried to the new nodes."""
    from .hexagons import carried_node_columns, hexagons, inherit_tags, plan_coordinates

    xy, _, off, cells, _ = arrays(model)
    counts = np.diff(off)
    if len(counts) == 0 or not (counts == 3).any():
        raise InputError(
            "no triangle cells to build hexagons on (run cw-grid tri or cw-mesh delaunay)", source
        )
    tris = cells[off[:-1][counts == 3][:, None] + np.arange(3)]
    # counter-clockwise in the domain (the 2-D coordinates, or the domain table's model)
    p = model.xyz[:, :2] if xy.shape[1] == 2 else plan_coordinates(model, xy)
    a, b, c = p[tris[:, 0]], p[tris[:, 1]], p[tris[:, 2]]
    cr = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    tris[cr < 0] = tris[cr < 0][:, [0, 2, 1]]
    hm = hexagons(xy, tris)
    tags = inherit_tags(np.asarray(model.nodes["tags"], str), hm.parent)
    dom = domain_of_model(model, source) or domain_or_hull(model, source)
    m = pattern_model(
        dom,
        hm.xy,
        hm.lines,
        hm.offsets,
        hm.cells,
        model,
        tags=tags,
        cell_cols={"kind": hm.kind},
        node_cols=carried_node_columns(model, hm.parent),
    )
    if xy.shape[1] == 3:
        m.meta["space"] = model.meta.get("space", "surface")
    if xy.shape[1] == 3 and all(c in model.lines for c in ("vx", "vy", "vz")):
        from .hexagons import carried_line_vectors

        v = np.column_stack([model.lines[c] for c in ("vx", "vy", "vz")])
        v = carried_line_vectors(hm.parent, hm.lines, hm.xy, model.line_nodes(), v)
        m.lines["vx"], m.lines["vy"], m.lines["vz"] = v[:, 0], v[:, 1], v[:, 2]
    summary = (
        f"hex: {int((hm.kind == 'tri').sum())} hexagons on triangles, "
        f"{int((hm.kind == 'vertex').sum())} around grid points"
    )
    return m, summary


# -- clean (thesis 7.1) --------------------------------------------------------------------
def local_size(model, xy, lines, off, cells, size=None) -> np.ndarray:
    """Local size per node (m): ``size``, the nodes' h, the smallest h of the cells at the
    node, or the mean length of the node's lines."""
    n = len(xy)
    if size is not None:
        return np.full(n, float(size))
    if "h" in model.nodes:
        return np.asarray(model.nodes["h"], float)
    if "h" in model.cells and len(off) > 1:
        h = np.full(n, np.inf)
        counts = np.diff(off)
        np.minimum.at(h, cells, np.repeat(np.asarray(model.cells["h"], float), counts))
        if np.isfinite(h).all():
            return h
    L = np.hypot(*(xy[lines[:, 0], :2] - xy[lines[:, 1], :2]).T)
    s = np.bincount(lines.ravel(), weights=np.repeat(L, 2), minlength=n)
    c = np.maximum(np.bincount(lines.ravel(), minlength=n), 1)
    return s / c


def clean_step(
    model: Model, merge: float = 1e-6, collapse: float = 0.25, size: float | None = None
) -> tuple[Model, str, str]:
    """Merge nodes closer than ``merge`` (m), drop repeated and zero-length lines, collapse
    lines shorter than ``collapse`` x the local size; returns (model, merge report,
    summary)."""
    from cellwall.formats.clean import merge_nodes

    from .modify import collapse_short

    model, rep = merge_nodes(model, merge)
    xy, lines, off, cells, boundary = arrays(model)
    local = local_size(model, xy, lines, off, cells, size)
    tags = np.asarray(model.nodes["tags"], str)
    rank = np.where(boundary, 1 + np.char.count(tags, ","), 0)
    xy2, lines2, off2, cells2, mp, n = collapse_short(xy, lines, off, cells, local, collapse, rank)
    used = np.zeros(len(xy2), bool)
    used[lines2.ravel()] = True
    used[cells2] = True
    ids = np.asarray(model.nodes["id"])
    nodes = model.nodes.take(used)
    full = model.xyz.copy()
    full[:, : xy2.shape[1]] = xy2
    nodes["x"], nodes["y"], nodes["z"] = full[used, 0], full[used, 1], full[used, 2]
    m = model.copy()
    m.tables["nodes"] = nodes
    m.tables["lines"] = Table(
        {
            "id": np.arange(1, len(lines2) + 1),
            "i": ids[lines2[:, 0]],
            "j": ids[lines2[:, 1]],
            "section": np.full(len(lines2), "-"),
        }
    )
    if len(off2) == len(off):  # same cells: keep their ids and columns
        ct = model.cells.copy()
        ct["nodes"] = Ragged(off2, ids[cells2])
    else:
        ct = Table({"id": np.arange(1, len(off2)), "nodes": Ragged(off2, ids[cells2])})
    m.tables["cells"] = ct
    return m, str(rep), f"clean: collapsed {n} lines shorter than {collapse:g} x local size"
