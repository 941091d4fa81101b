"""cw-mesh: lines (beams) and cells (polygons) from grid points; modifications; clean;
the quality check."""

from __future__ import annotations

from typing import Annotated

import typer

from . import cli
from .grid import Grade, ImageRange, Regions, SizeU, SizeV, progress
from .grid import Image as ImageOpt

app = cli.make_app("cw-mesh")
cli.add_group_version(app)
app.info.help = (
    "Lines and cells from the points of cw-grid, in the unfolded domain (thesis 6.2.2, "
    "6.3, 6.4.2, 7.5, 8.1.3): delaunay, voronoi (clipped to the domain), cvt (centroidal "
    "Voronoi), hex (hexagons at the thirds of triangles); insert-triangles, double-up, "
    "combine on a selection; clean; check (quality report)."
)

ModelArg = Annotated[str, typer.Argument(help="Input model (path, or - for stdin).")]
LocalSize = Annotated[
    float | None, typer.Option("--size", "-L", help="Constant target distance (m).")
]
SelRegion = Annotated[
    str | None, typer.Option("--select-region", metavar="FILE", help="Select inside this polygon.")
]
SelIds = Annotated[
    str | None,
    typer.Option("--select-ids", metavar="IDS", help="Select ids: '3,7,12' or @file (one a line)."),
]
SelField = Annotated[
    str | None,
    typer.Option(
        "--select-field", metavar="EXPR", help="Select by a results field: 'vm>300' (MPa)."
    ),
]
SelResults = Annotated[
    str | None,
    typer.Option(
        "--results", metavar="FILE", help="Results model (same node ids) for --select-field."
    ),
]


def _read(input: str):
    return cli.read_input(input)


def _arrays(model):
    """(xy or xyz, line rows, cell offsets, cell rows, boundary mask)."""
    import numpy as np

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


def _domain_of(model, input):
    from cellwall.tools.patterns.domain import Domain, domain_of_model

    d = domain_of_model(model, input)
    if d is None:
        from scipy.spatial import ConvexHull

        from cellwall.formats.errors import InputError

        xy = model.xyz[:, :2]
        if len(xy) < 3:
            raise InputError("fewer than 3 nodes", input)
        hull = ConvexHull(xy)
        cli.warn("no 'domain' table: using the convex hull of the nodes")
        d = Domain.make(xy[hull.vertices], None, input)
    return d


def _need_domain_space(model, input, what):
    from cellwall.formats.errors import InputError

    if model.meta.get("space", "domain") != "domain" and not (model.xyz[:, 2] == 0).all():
        raise InputError(f"{what} works in the unfolded domain; give the 2-D model", input)


def _write(model, output, to, summary):
    cli.info(summary)
    cli.write_output(model, output, to)


def _sizes_from_nodes(model, dom):
    """A size field from the nodes' column h (if any)."""
    import numpy as np

    from cellwall.tools.patterns import sizefield as sf

    if "h" not in model.nodes:
        return None
    h = np.asarray(model.nodes["h"], float)
    xy = model.xyz[:, :2]
    return sf.build(dom, _identity(xy, h))


def _identity(xy, h):
    from scipy.interpolate import LinearNDInterpolator, NearestNDInterpolator

    lin, nn = LinearNDInterpolator(xy, h), NearestNDInterpolator(xy, h)

    def raw(q):
        v = lin(q)
        bad = ~(v == v)
        if bad.any():
            v[bad] = nn(q[bad])
        return v

    return raw


def _field(model, dom, size, size_u, size_v, region, image, image_range, grade):
    from cellwall.tools.patterns.model_io import size_field

    if all(x is None for x in (size, size_u, size_v, image)) and not region:
        return _sizes_from_nodes(model, dom)
    return size_field(dom, size, size_u, size_v, region, image, image_range, grade=grade)


def _pattern(dom, xy, lines, off, cells, src, **kw):
    from cellwall.tools.patterns.model_io import pattern_model

    return pattern_model(dom, xy, lines, off, cells, src, **kw)


@app.command(help="Delaunay triangulation (Qhull) of the points, clipped to the domain.")
@cli.guarded
def delaunay(
    input: ModelArg = "-",
    output: cli.OutputOpt = None,
    to: cli.ToOpt = None,
    quiet: cli.QuietOpt = False,
    verbose: cli.VerboseOpt = False,
    version: cli.VersionOpt = None,
) -> None:
    cli.setup(quiet, verbose)
    import numpy as np

    from cellwall.tools.patterns.graph import delaunay as tri
    from cellwall.tools.patterns.graph import triangle_edges

    model = _read(input)
    dom = _domain_of(model, input)
    xy = model.xyz[:, :2]
    t = tri(xy, dom)
    off = np.arange(0, 3 * len(t) + 1, 3)
    cols = {"h": model.nodes["h"]} if "h" in model.nodes else None
    m = _pattern(dom, xy, triangle_edges(t), off, t.ravel(), model, node_cols=cols)
    _write(m, output, to, f"delaunay: {len(t)} triangles")


def _voronoi_model(model, dom, sites, h=None):
    import numpy as np

    from cellwall.tools.patterns.voronoi import voronoi_mesh

    vm = voronoi_mesh(sites, dom)
    cols = {"site_x": sites[vm.site, 0], "site_y": sites[vm.site, 1]}
    if h is not None:
        cols["h"] = np.asarray(h)[vm.site]
    return _pattern(dom, vm.xy, vm.lines, vm.offsets, vm.cells, model, cell_cols=cols), vm


@app.command(help="Voronoi diagram of the points clipped to the domain (boundary cells closed).")
@cli.guarded
def voronoi(
    input: ModelArg = "-",
    output: cli.OutputOpt = None,
    to: cli.ToOpt = None,
    quiet: cli.QuietOpt = False,
    verbose: cli.VerboseOpt = False,
    version: cli.VersionOpt = None,
) -> None:
    cli.setup(quiet, verbose)
    model = _read(input)
    dom = _domain_of(model, input)
    sites = model.xyz[:, :2]
    h = model.nodes["h"] if "h" in model.nodes else None
    m, vm = _voronoi_model(model, dom, sites, h)
    _write(m, output, to, f"voronoi: {len(vm.site)} cells, {len(vm.xy)} nodes")


@app.command(
    help="Centroidal Voronoi (Lloyd, over-relaxed) with density 1/h^4; boundary points fixed. "
    "Target size h: the nodes' h from cw-grid, or the size options."
)
@cli.guarded
def cvt(
    input: ModelArg = "-",
    size: LocalSize = None,
    size_u: SizeU = None,
    size_v: SizeV = None,
    region: Regions = None,
    image: ImageOpt = None,
    image_range: ImageRange = None,
    grade: Grade = 0.2,
    iterations: Annotated[int, typer.Option("--iterations", help="Most Lloyd steps.")] = 30,
    relax: Annotated[
        float, typer.Option("--relax", help="Over-relaxation (1 = Lloyd, < 2).")
    ] = 1.7,
    emit: Annotated[
        str, typer.Option("--emit", help="voronoi (cells), delaunay (triangles) or points.")
    ] = "voronoi",
    output: cli.OutputOpt = None,
    to: cli.ToOpt = None,
    quiet: cli.QuietOpt = False,
    verbose: cli.VerboseOpt = False,
    version: cli.VersionOpt = None,
) -> None:
    cli.setup(quiet, verbose)
    import numpy as np

    from cellwall.formats.errors import InputError
    from cellwall.tools.patterns import sizefield as sf
    from cellwall.tools.patterns.voronoi import cvt as run

    if emit not in ("voronoi", "delaunay", "points"):
        raise InputError(f"--emit must be voronoi, delaunay or points, not {emit!r}")
    if not 0 < relax < 2:
        raise InputError(f"--relax must be in (0, 2), got {relax:g}")
    model = _read(input)
    dom = _domain_of(model, input)
    field = _field(model, dom, size, size_u, size_v, region, image, image_range, grade)
    sites = model.xyz[:, :2]
    if field is None:
        spacing = float(np.sqrt(2 * dom.area / (np.sqrt(3) * max(len(sites), 1))))
        field = sf.build(dom, sf.constant(spacing), grade=0)
    _, _, _, _, boundary = _arrays(model)
    x, fixed, it = run(
        sites,
        boundary,
        dom,
        field,
        iterations=iterations,
        relax=relax,
        progress=progress("cvt", iterations),
    )
    h = field(x)
    if emit == "voronoi":
        m, vm = _voronoi_model(model, dom, x, h)
    elif emit == "points":
        m = _pattern(dom, x, None, None, None, model, node_cols={"h": h})
    else:
        from cellwall.tools.patterns.graph import delaunay as tri
        from cellwall.tools.patterns.graph import triangle_edges

        t = tri(x, dom)
        off = np.arange(0, 3 * len(t) + 1, 3)
        m = _pattern(dom, x, triangle_edges(t), off, t.ravel(), model, node_cols={"h": h})
    m.meta["pattern"] = "cvt"
    _write(m, output, to, f"cvt: {len(x)} sites, {it} Lloyd steps")


@app.command(help="Hexagons at the thirds of the triangle cells (6.2.2); 2-D or mapped 3-D input.")
@cli.guarded
def hex(
    input: ModelArg = "-",
    output: cli.OutputOpt = None,
    to: cli.ToOpt = None,
    quiet: cli.QuietOpt = False,
    verbose: cli.VerboseOpt = False,
    version: cli.VersionOpt = None,
) -> None:
    cli.setup(quiet, verbose)
    import numpy as np

    from cellwall.formats.errors import InputError
    from cellwall.tools.patterns.hexagons import hexagons

    model = _read(input)
    xy, _, off, cells, _ = _arrays(model)
    counts = np.diff(off)
    if len(counts) == 0 or not (counts == 3).any():
        raise InputError(
            "no triangle cells to build hexagons on (run cw-grid tri or cw-mesh delaunay)", input
        )
    tris = cells[off[:-1][counts == 3][:, None] + np.arange(3)]
    # counter-clockwise in the domain (the 2-D coordinates, or the domain table's model)
    p = model.xyz[:, :2] if xy.shape[1] == 2 else _plan(model, xy)
    a, b, c = p[tris[:, 0]], p[tris[:, 1]], p[tris[:, 2]]
    cr = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    tris[cr < 0] = tris[cr < 0][:, [0, 2, 1]]
    hm = hexagons(xy, tris)
    tags = _inherit_tags(np.asarray(model.nodes["tags"], str), hm.parent)
    from cellwall.tools.patterns.domain import domain_of_model

    dom = domain_of_model(model, input)
    from cellwall.tools.patterns.model_io import pattern_model

    if dom is None:
        dom = _domain_of(model, input)
    m = pattern_model(
        dom,
        hm.xy,
        hm.lines,
        hm.offsets,
        hm.cells,
        model,
        tags=tags,
        cell_cols={"kind": hm.kind},
        node_cols=_carried_node_columns(model, hm.parent),
    )
    if xy.shape[1] == 3:
        m.meta["space"] = model.meta.get("space", "surface")
    _write(
        m,
        output,
        to,
        f"hex: {int((hm.kind == 'tri').sum())} hexagons on triangles, "
        f"{int((hm.kind == 'vertex').sum())} around grid points",
    )


def _carried_node_columns(model, parent):
    """The domain coordinates u v and the surface normals nx ny nz of a mapped model,
    carried to the hexagon nodes: rows of ``parent`` (a, b) in the first two thirds of the
    rows lie at 1/3 and 2/3 of the way from a to b, the rest (a, -1) at grid point a."""
    import numpy as np

    cols = [c for c in ("u", "v", "nx", "ny", "nz") if c in model.nodes]
    if not cols:
        return {}
    n_edge = int((parent[:, 1] >= 0).sum()) // 2
    f = np.zeros(len(parent))
    f[:n_edge] = 1 / 3
    f[n_edge : 2 * n_edge] = 2 / 3
    a = parent[:, 0]
    b = np.where(parent[:, 1] >= 0, parent[:, 1], parent[:, 0])
    out = {}
    for c in cols:
        col = np.asarray(model.nodes[c], float)
        out[c] = col[a] + f * (col[b] - col[a])
    if "nx" in out:
        n = np.column_stack([out["nx"], out["ny"], out["nz"]])
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        out["nx"], out["ny"], out["nz"] = n[:, 0], n[:, 1], n[:, 2]
    return out


def _plan(model, xyz):
    """Plan coordinates to orient the triangles of a 3-D model: the domain coordinates
    u v that cw-uvmap keeps, else the principal plane of the nodes."""
    import numpy as np

    if "u" in model.nodes and "v" in model.nodes:
        return np.column_stack([model.nodes["u"], model.nodes["v"]]).astype(float)
    c = xyz - xyz.mean(axis=0)
    _, _, vt = np.linalg.svd(c, full_matrices=False)
    return c @ vt[:2].T


def _inherit_tags(tags, parent):
    """Tags of the hex nodes: a grid point keeps its own; a third of an edge gets the
    tags both edge ends share (interior if none)."""
    import numpy as np

    a, b = parent[:, 0], parent[:, 1]
    out = np.empty(len(parent), dtype=object)
    own = b < 0
    out[own] = tags[a[own]]
    pa, pb = tags[a[~own]], tags[b[~own]]
    pairs, inv = np.unique(np.char.add(np.char.add(pa, "|"), pb), return_inverse=True)
    lab = []
    for pr in pairs.tolist():
        x, y = pr.split("|")
        sx, sy = x.split(","), set(y.split(","))
        common = [t for t in sx if t in sy and t not in ("", "interior")]
        lab.append(",".join(common) or "interior")
    out[~own] = np.asarray(lab, dtype=object)[inv.ravel()]
    return out.astype(str)


# -- selections and modifications --------------------------------------------------------
def _ids_arg(text, what):
    from pathlib import Path

    import numpy as np

    from cellwall.formats.errors import InputError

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


def _field_arg(expr):
    import re

    from cellwall.formats.errors import InputError

    m = re.fullmatch(r"\s*([A-Za-z_][A-Za-z0-9_]*)\s*(>=|<=|>|<)\s*([-+0-9.eE]+)\s*", expr)
    if not m:
        raise InputError(f"--select-field: expected FIELD>VALUE such as 'vm>300', got {expr!r}")
    return m.group(1), m.group(2), float(m.group(3))


def _select(model, input, what, region, ids, field, results):
    """Row mask of the selected nodes (what='nodes') or cells (what='cells')."""
    import operator

    import numpy as np

    from cellwall.formats.errors import InputError
    from cellwall.tools.patterns.graph import polygon_centroids

    given = [x is not None for x in (region, ids, field)]
    if sum(given) != 1:
        raise InputError("give one selection: --select-region, --select-ids or --select-field")
    xy, _, off, cells, _ = _arrays(model)
    if what == "cells":
        pts = polygon_centroids(xy[:, :2], off, cells)
        table = model.cells
    else:
        pts = xy[:, :2]
        table = model.nodes
    if region is not None:
        from cellwall.tools.patterns.domain import read_polygon_file

        poly = read_polygon_file(region)
        mask = poly.contains(pts)
        place = f"polygon {region}"
    elif ids is not None:
        want = _ids_arg(ids, "--select-ids")
        have = np.asarray(table["id"])
        unknown = want[~np.isin(want, have)]
        if len(unknown):
            raise InputError(f"--select-ids: no {what[:-1]} with id {unknown[0]}", input)
        mask = np.isin(have, want)
        place = "the id list"
    else:
        if results is None:
            raise InputError("--select-field needs --results FILE (the analysis results)")
        from cellwall.tools.patterns.model_io import node_values

        key, op, val = _field_arg(field)
        res = cli.read_input(results)
        v = node_values(res, key, results)
        from cellwall.formats.model import lookup

        idx, ok = lookup(np.asarray(res.nodes["id"]), np.asarray(model.nodes["id"]))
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
        raise InputError(f"the selection by {place} is empty", input)
    return mask


def _rebuild(model, input, dom, xy, lines, summary, output, to):
    from cellwall.tools.patterns.graph import faces

    off, cells = faces(xy, lines)
    m = _pattern(dom, xy, lines, off, cells, model)
    _write(m, output, to, summary)


@app.command(
    name="insert-triangles", help="Cut out the selected nodes: each becomes a triangle (6.3.1)."
)
@cli.guarded
def insert_triangles(
    input: ModelArg = "-",
    select_region: SelRegion = None,
    select_ids: SelIds = None,
    select_field: SelField = None,
    results: SelResults = None,
    cut: Annotated[float, typer.Option("--cut", help="Fraction of each line cut off (0..0.5).")] = 1
    / 3,
    output: cli.OutputOpt = None,
    to: cli.ToOpt = None,
    quiet: cli.QuietOpt = False,
    verbose: cli.VerboseOpt = False,
    version: cli.VersionOpt = None,
) -> None:
    cli.setup(quiet, verbose)
    import numpy as np

    from cellwall.formats.errors import InputError
    from cellwall.tools.patterns.modify import insert_triangles as run

    if not 0 < cut <= 0.5:
        raise InputError(f"--cut must be in (0, 0.5], got {cut:g}")
    model = _read(input)
    _need_domain_space(model, input, "insert-triangles")
    dom = _domain_of(model, input)
    mask = _select(model, input, "nodes", select_region, select_ids, select_field, results)
    xy, lines, _, _, boundary = _arrays(model)
    sel = np.flatnonzero(mask & ~boundary)
    if len(sel) == 0:
        raise InputError("the selection has no interior nodes", input)
    xy2, lines2 = run(xy, lines, sel, cut)
    _rebuild(
        model, input, dom, xy2, lines2, f"insert-triangles: {len(sel)} nodes cut out", output, to
    )


@app.command(
    name="double-up", help="Subdivide the selected cells into hexagons a third the size (6.3.2)."
)
@cli.guarded
def double_up(
    input: ModelArg = "-",
    select_region: SelRegion = None,
    select_ids: SelIds = None,
    select_field: SelField = None,
    results: SelResults = None,
    output: cli.OutputOpt = None,
    to: cli.ToOpt = None,
    quiet: cli.QuietOpt = False,
    verbose: cli.VerboseOpt = False,
    version: cli.VersionOpt = None,
) -> None:
    cli.setup(quiet, verbose)
    import numpy as np

    from cellwall.tools.patterns.modify import double_up as run

    model = _read(input)
    _need_domain_space(model, input, "double-up")
    dom = _domain_of(model, input)
    mask = _select(model, input, "cells", select_region, select_ids, select_field, results)
    xy, lines, off, cells, _ = _arrays(model)
    xy2, lines2 = run(xy, lines, off, cells, np.flatnonzero(mask), 1e-7 * dom.scale)
    _rebuild(
        model, input, dom, xy2, lines2, f"double-up: {int(mask.sum())} cells subdivided", output, to
    )


@app.command(
    help="Voronoi plus the Delaunay segments between selected cells, split at crossings (8.1.3)."
)
@cli.guarded
def combine(
    input: ModelArg = "-",
    select_region: SelRegion = None,
    select_ids: SelIds = None,
    select_field: SelField = None,
    results: SelResults = None,
    output: cli.OutputOpt = None,
    to: cli.ToOpt = None,
    quiet: cli.QuietOpt = False,
    verbose: cli.VerboseOpt = False,
    version: cli.VersionOpt = None,
) -> None:
    cli.setup(quiet, verbose)
    import numpy as np

    from cellwall.formats.errors import InputError
    from cellwall.tools.patterns.modify import combine as run

    model = _read(input)
    _need_domain_space(model, input, "combine")
    if "site_x" not in model.cells:
        raise InputError(
            "combine needs the Voronoi cells of cw-mesh voronoi/cvt (cells column site_x)", input
        )
    dom = _domain_of(model, input)
    mask = _select(model, input, "cells", select_region, select_ids, select_field, results)
    xy, lines, off, cells, _ = _arrays(model)
    sites = np.column_stack([model.cells["site_x"], model.cells["site_y"]]).astype(float)
    on_b = dom.near_boundary(sites, 1e-7 * dom.scale)
    xy2, lines2, skipped = run(xy, lines, off, cells, sites, np.flatnonzero(mask), on_b)
    if len(lines2) == len(lines):
        raise InputError("the selection has no two neighbouring interior cells to connect", input)
    if skipped:
        cli.warn(f"{skipped} site pairs whose segment misses the shared edge were left out")
    _rebuild(
        model, input, dom, xy2, lines2, f"combine: {int(mask.sum())} cells selected", output, to
    )


@app.command(help="Merge coincident nodes, drop repeated/zero-length lines, collapse short lines.")
@cli.guarded
def clean(
    input: ModelArg = "-",
    merge: Annotated[
        float, typer.Option("--merge", help="Merge nodes closer than this (m).")
    ] = 1e-6,
    collapse: Annotated[
        float, typer.Option("--collapse", help="Collapse lines shorter than this x local size.")
    ] = 0.25,
    size: LocalSize = None,
    output: cli.OutputOpt = None,
    to: cli.ToOpt = None,
    quiet: cli.QuietOpt = False,
    verbose: cli.VerboseOpt = False,
    version: cli.VersionOpt = None,
) -> None:
    cli.setup(quiet, verbose)
    import numpy as np

    from cellwall.formats.clean import merge_nodes
    from cellwall.formats.model import Ragged
    from cellwall.tools.patterns.modify import collapse_short

    model = _read(input)
    model, rep = merge_nodes(model, merge)
    cli.info(str(rep))
    xy, lines, off, cells, boundary = _arrays(model)
    local = _local_size(model, xy, lines, off, cells, size)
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
    from cellwall.formats.model import Table

    lt = Table(
        {
            "id": np.arange(1, len(lines2) + 1),
            "i": ids[lines2[:, 0]],
            "j": ids[lines2[:, 1]],
            "section": np.full(len(lines2), "-"),
        }
    )
    m.tables["lines"] = lt
    if len(off2) == len(off):  # same cells: keep their ids and columns
        ct = model.cells.copy()
        ct["nodes"] = Ragged(off2, ids[cells2])
    else:
        ct = Table({"id": np.arange(1, len(off2)), "nodes": Ragged(off2, ids[cells2])})
    m.tables["cells"] = ct
    _write(m, output, to, f"clean: collapsed {n} lines shorter than {collapse:g} x local size")


def _local_size(model, xy, lines, off, cells, size):
    """Local size per node (m): --size, the nodes' h, the smallest h of the cells at the
    node, or the mean length of the node's lines."""
    import numpy as np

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


@app.command(
    help="Quality report (7.5) on stderr; -o FILE.xlsx adds a sheet with every cell's sides, "
    "smallest angle and planarity (3-D); --fail-on gives exit 1."
)
@cli.guarded
def check(
    input: ModelArg = "-",
    size: LocalSize = None,
    fail_on: Annotated[
        str | None,
        typer.Option(
            "--fail-on", metavar="RULES", help="'min_angle_interior<30,hex_fraction<0.7'."
        ),
    ] = None,
    output: cli.OutputOpt = None,
    quiet: cli.QuietOpt = False,
    verbose: cli.VerboseOpt = False,
    version: cli.VersionOpt = None,
) -> None:
    cli.setup(quiet, verbose)
    import sys

    import numpy as np

    from cellwall.formats.errors import InputError
    from cellwall.tools.patterns.quality import report

    rules = _parse_rules(fail_on) if fail_on else []
    model = _read(input)
    xy, lines, off, cells, boundary = _arrays(model)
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
    r = report(xy, lines, off, cells, boundary, node_size, cell_size)
    if "kind" in model.cells and "planarity_max" in r:
        from cellwall.tools.patterns.quality import planarity

        pl = planarity(model.xyz, off, cells)
        on_tri = np.asarray(model.cells["kind"]) == "tri"
        if on_tri.any():
            r["planarity_max_tri"] = float(pl[on_tri].max())
    width = max(len(k) for k in r)
    if not quiet:
        print(f"{'measure':<{width}}  value", file=sys.stderr)
        for k, v in r.items():
            print(f"{k:<{width}}  {v:.6g}", file=sys.stderr)
    if output is not None:
        _write_report(r, output, _per_cell(model, xy, off, cells))
    failed = []
    for name, op, val in rules:
        if name not in r:
            raise InputError(f"--fail-on: no measure {name!r} for this model (see the table)")
        if (op == "<" and r[name] < val) or (op == ">" and r[name] > val):
            failed.append(f"{name} = {r[name]:.6g} ({op} {val:g})")
    if failed:
        cli.fail("quality check failed: " + "; ".join(failed), 1)


def _parse_rules(text):
    import re

    from cellwall.formats.errors import InputError

    out = []
    for part in text.split(","):
        m = re.fullmatch(r"\s*([a-z0-9_]+)\s*([<>])\s*([-+0-9.eE]+)\s*", part)
        if not m:
            raise InputError(f"--fail-on: expected NAME<VALUE or NAME>VALUE, got {part.strip()!r}")
        out.append((m.group(1), m.group(2), float(m.group(3))))
    return out


def _per_cell(model, xy, off, cells):
    """Per cell: id, sides, smallest corner angle (deg), and for a 3-D model the largest
    out-of-plane deviation of its vertices (m, planarity for glass)."""
    import numpy as np

    from cellwall.tools.patterns.quality import cell_angles, planarity

    n = len(off) - 1
    if n == 0:
        return None
    counts = np.diff(off)
    row = np.repeat(np.arange(n), counts)
    ang = np.full(n, 360.0)
    np.minimum.at(ang, row, cell_angles(xy, off, cells))
    cols = {"cell": np.asarray(model.cells["id"]), "sides": counts, "min_angle": ang}
    if xy.shape[1] == 3:
        cols["planarity"] = planarity(xy, off, cells)
    if "kind" in model.cells:
        cols["kind"] = np.asarray(model.cells["kind"])
    return cols


def _write_report(r, output, per_cell=None):
    from pathlib import Path

    from cellwall.formats.errors import InputError
    from cellwall.formats.io import atomic_path

    if Path(output).suffix.lower() == ".xlsx":
        from cellwall.tools.patterns.quality import workbook

        with atomic_path(output) as tmp:
            workbook(r, per_cell).save(tmp)
    elif Path(output).suffix.lower() in (".txt", ".tsv", ".csv"):
        sep = "," if output.endswith(".csv") else "\t"
        with atomic_path(output) as tmp:
            Path(tmp).write_text(
                "measure"
                + sep
                + "value\n"
                + "".join(f"{k}{sep}{float(v)!r}\n" for k, v in r.items()),
                encoding="utf-8",
            )
    else:
        raise InputError("the report goes to .xlsx, .csv, .tsv or .txt", output)
    cli.info(f"wrote {output}")


def main() -> None:
    cli.run(app)


if __name__ == "__main__":
    main()
