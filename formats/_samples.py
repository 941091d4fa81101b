"""Small and large sample models for the carriers' tests and benchmark."""

from __future__ import annotations

import numpy as np

from .model import Model, Ragged, Table


def grid_model(nx: int, ny: int, spacing: float = 0.75, seed: int = 0) -> Model:
    """A triangulated ``nx`` x ``ny`` grid on a slightly wavy wall (metres).

    ``nx * ny`` nodes, about three lines and two triangles per node, perimeter tags
    ``bottom``/``top``/``left``/``right``, two sections, non-round coordinates, ids that
    do not start at 1 and are not in order.
    """
    rng = np.random.default_rng(seed)
    jj, ii = np.meshgrid(np.arange(ny), np.arange(nx), indexing="ij")
    u = ii.ravel() * spacing + rng.uniform(-0.1, 0.1, nx * ny) * spacing
    z = jj.ravel() * spacing * 0.866 + rng.uniform(-0.1, 0.1, nx * ny) * spacing
    y = 0.3 * np.sin(u / 7.0) + 1e-3 * np.pi
    xyz = np.column_stack([u, y, z])
    n = nx * ny
    node_ids = 1000 + rng.permutation(n)  # unique, unordered
    k = np.arange(n).reshape(ny, nx)
    h = np.column_stack([k[:, :-1].ravel(), k[:, 1:].ravel()])
    v = np.column_stack([k[:-1, :].ravel(), k[1:, :].ravel()])
    d = np.column_stack([k[:-1, :-1].ravel(), k[1:, 1:].ravel()])
    ends = np.concatenate([h, v, d])
    tri = np.concatenate(
        [
            np.column_stack([k[:-1, :-1].ravel(), k[:-1, 1:].ravel(), k[1:, 1:].ravel()]),
            np.column_stack([k[:-1, :-1].ravel(), k[1:, 1:].ravel(), k[1:, :-1].ravel()]),
        ]
    )
    tags = np.full(n, "", dtype=object)
    for name, mask in (
        ("bottom", jj.ravel() == 0),
        ("top", jj.ravel() == ny - 1),
        ("left", ii.ravel() == 0),
        ("right", ii.ravel() == nx - 1),
    ):
        tags[mask] = [t + ("," if t else "") + name for t in tags[mask]]
    tags[tags == ""] = "interior"
    m = len(ends)
    section = np.where(np.arange(m) < len(h), "RHS200x100x8", "RHS200x100x12.5")
    rag = Ragged(np.arange(0, 3 * len(tri) + 1, 3, dtype=np.int64), node_ids[tri.ravel()])
    return Model.from_arrays(
        node_ids,
        xyz,
        lines=node_ids[ends],
        line_ids=5 + np.arange(m)[::-1],
        cells=rag,
        cell_ids=7 + np.arange(len(tri)),
        tags=tags.astype(str),
        section=section,
    )


def tagged_model() -> Model:
    """A small model with tags, odd strings, polygons of 3-7 vertices and results."""
    xyz = [
        (0.0, 0.0, 0.0),
        (1.25, 0.0, 0.0),
        (2.5, 0.1, 0.0),
        (0.1, 0.0, 1.5),
        (1.3, 0.05, 1.6),
        (2.6, 0.1, 1.45),
        (1.9, 0.2, 2.7),
        (0.7, 0.3, 2.9),
        (1.0 / 3.0, 2.0 / 3.0, 1e-12),
    ]
    ids = [10, 11, 12, 20, 21, 22, 31, 30, 99]
    tags = ["bottom,left", "bottom", "bottom,right", "left", "", "right", "top", "top,é-ü", ""]
    lines = [(10, 11), (11, 12), (10, 20), (11, 21), (12, 22), (20, 21), (21, 22), (21, 31)]
    section = ["RHS 200x100", "RHS 200x100", "cold-formed #2", "-", "", "a%b", "RHS", "RHS"]
    cells = [
        [10, 11, 21, 20],
        [11, 12, 22, 21],
        [20, 21, 31, 30],
        [21, 22, 31],
        [10, 11, 12, 22, 31],
    ]
    cells.append([10, 11, 12, 22, 31, 30])
    cells.append([10, 11, 12, 22, 31, 30, 20])
    m = Model.from_arrays(
        ids,
        xyz,
        lines=lines,
        line_ids=[1, 2, 3, 4, 5, 6, 7, 8],
        cells=cells,
        cell_ids=[3, 1, 2, 50, 51, 52, 53],
        tags=tags,
        section=section,
    )
    m.meta["title"] = "sample wall, 'quoted' & <odd> text"
    m.provenance.append("cw-grid --rows 3")
    return m


def results_model() -> Model:
    """:func:`tagged_model` with displacements, reactions, stresses and buckling modes."""
    m = tagged_model()
    nid = m.nodes["id"]
    n = len(nid)
    rng = np.random.default_rng(3)

    def per_node(cases, names):
        case = np.repeat(np.asarray(cases), n)
        cols = {"case": case, "node": np.tile(nid, len(cases))}
        for c in names:
            cols[c] = rng.normal(size=len(case)) * 1e-3
        return Table(cols)

    m.tables["displacements"] = per_node(["SLS 1", "ULS"], "ux uy uz rx ry rz".split())
    sup = np.asarray([10, 11, 12])
    m.tables["reactions"] = Table(
        {"case": np.array(["ULS"] * 3), "node": sup}
        | {c: rng.normal(size=3) * 10 for c in "fx fy fz mx my mz".split()}
    )
    lid = m.lines["id"]
    m.tables["stresses"] = Table(
        {
            "case": np.array(["ULS"] * len(lid)),
            "line": lid,
            "von_mises": rng.uniform(10, 300, len(lid)),
        }
    )
    modes = per_node(["ULS"], "ux uy uz rx ry rz".split())
    modes.columns = {"case": modes["case"], "mode": np.ones(n, np.int64)} | {
        k: v for k, v in modes.columns.items() if k != "case"
    }
    m.tables["modes"] = modes
    return m


def table_differences(a: Table, b: Table, name: str, tol: float = 0.0) -> list[str]:
    """How table ``b`` differs from ``a`` (columns, lengths, values; floats within ``tol``)."""
    out = []
    if a.names != b.names:
        return [f"[{name}] columns {a.names} != {b.names}"]
    if len(a) != len(b):
        return [f"[{name}] {len(a)} rows != {len(b)} rows"]
    for c in a.names:
        x, y = a[c], b[c]
        if isinstance(x, Ragged) or isinstance(y, Ragged):
            if not (isinstance(x, Ragged) and isinstance(y, Ragged) and x == y):
                out.append(f"[{name}] ragged column {c} differs")
            continue
        x, y = np.asarray(x), np.asarray(y)
        if x.dtype.kind == "f" or y.dtype.kind == "f":
            if x.dtype.kind not in "fiu" or y.dtype.kind not in "fiu":
                out.append(f"[{name}] column {c}: kinds {x.dtype} != {y.dtype}")
            elif not np.allclose(x, y, rtol=0.0, atol=tol, equal_nan=True):
                out.append(f"[{name}] column {c}: max error {np.nanmax(np.abs(x - y)):.3g}")
        elif x.dtype.kind != y.dtype.kind:
            out.append(f"[{name}] column {c}: kinds {x.dtype} != {y.dtype}")
        elif not np.array_equal(x, y):
            k = int(np.flatnonzero(x != y)[0])
            out.append(f"[{name}] column {c} row {k}: {x[k]!r} != {y[k]!r}")
    return out


def model_differences(a: Model, b: Model, tables=None, tol: float = 0.0) -> list[str]:
    """How model ``b`` differs from ``a`` over ``tables`` (default: all of ``a``'s)."""
    out = []
    for name in tables or list(a.tables):
        if name not in b.tables:
            out.append(f"[{name}] missing")
            continue
        out += table_differences(a.tables[name], b.tables[name], name, tol)
    return out
