"""VTU / VTK (meshio): the model for ParaView and mesh tools.

Written: points = nodes; a ``line`` block for the lines; ``triangle``, ``quad`` and
``polygon`` blocks (one per vertex count) for the cells. Point data: ``node_id``, one 0/1
array ``tag_<name>`` per tag, ``normal`` (if the nodes have nx ny nz), and per result case
``U_<case>`` / ``R_<case>`` (displacements, rotations), ``F_<case>`` / ``M_<case>``
(reactions), ``mode<k>_<case>`` / ``mode<k>_rot_<case>`` (buckling modes). Cell data:
``line_id`` and ``cell_id`` (-1 where not applicable), ``orientation`` (the lines'
``vx vy vz`` when present), ``section`` (index into the field
data legend ``section:<name>``), ``von_mises_<case>`` (the largest value over a line's
stations, MPa). Names are escaped like native strings (``%20`` for a space, the UTF-8
bytes of any unprintable character, and ``" & ' < >`` as ``%XX``). ``has_U_<case>``,
``has_F_<case>``, ``has_mode<k>_<case>`` (point) and ``has_von_mises_<case>`` (cell)
are 0/1: whether the table has a row there (its values may be NaN or inf).

Read back: ids, tags, normals, lines with sections, cells, and the results above. A mesh
from another program reads too (ids numbered from 1); vertex cells are skipped.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from .errors import InputError
from .model import Model, Ragged, Table, lookup

POLY_TYPES = {3: "triangle", 4: "quad"}
RESULT_VECTORS = {
    "displacements": (("U", ("ux", "uy", "uz")), ("R", ("rx", "ry", "rz"))),
    "reactions": (("F", ("fx", "fy", "fz")), ("M", ("mx", "my", "mz"))),
}
RESERVED = ("node_id", "normal")


def _fmt(path: str) -> str:
    return "vtk" if Path(path).suffix.lower() == ".vtk" else "vtu"


# meshio writes array names into XML attributes as they are
_XML = {c: f"%{ord(c):02X}" for c in "\"&'<>"}


def _esc(name: str) -> str:
    """A name as an array name: native escapes, and the XML markup characters as %XX."""
    from .strings import escape

    s = escape([str(name)])[0]
    return s.translate(str.maketrans(_XML)) if any(c in s for c in _XML) else s


def _unesc(name: str) -> str:
    from .strings import unescape

    return str(unescape([name])[0])


# -- writing -------------------------------------------------------------------------------
def write_mesh(model: Model, path: str) -> None:
    """Write ``model`` as VTU or VTK (by the extension of ``path``)."""
    import meshio

    mesh, legend = to_meshio(model)
    fmt = _fmt(path)
    if fmt == "vtk":
        # meshio writes no legacy field data: the legend rides as 0/1 cell arrays
        sec = mesh.cell_data.get("section", [])
        for k, s in enumerate(legend):
            mesh.cell_data[f"section:{_esc(s)}"] = [(a == k) for a in sec]
        _vtk_integers(mesh)
        meshio.write(path, mesh, file_format="vtk", binary=True)
    else:
        meshio.write(path, mesh, file_format="vtu")
        if legend:
            _add_vtu_legend(path, legend)


def _vtk_integers(mesh) -> None:
    """Integer and 0/1 arrays as 64-bit integers, the one integer type that meshio names
    in a way VTK's legacy reader takes (``vtktypeint64``): VTK refuses meshio's
    ``vtktypeuint8``/``vtktypeint32`` and then loads no array at all."""
    for name, v in mesh.point_data.items():
        if v.dtype.kind in "biu":
            mesh.point_data[name] = v.astype(np.int64)
    for name, blocks in mesh.cell_data.items():
        mesh.cell_data[name] = [b.astype(np.int64) if b.dtype.kind in "biu" else b for b in blocks]
    # VTK decodes %XX in array names: a name's own escapes (%2D, %20 ...) are kept by
    # writing their % as %25 (undone by :func:`_vtk_names` on reading)
    mesh.point_data = {k.replace("%", "%25"): v for k, v in mesh.point_data.items()}
    mesh.cell_data = {k.replace("%", "%25"): v for k, v in mesh.cell_data.items()}


def _vtk_names(mesh) -> None:
    """Array names of a legacy file as VTK reads them (``%25`` is ``%``)."""
    mesh.point_data = {k.replace("%25", "%"): v for k, v in mesh.point_data.items()}
    mesh.cell_data = {k.replace("%25", "%"): v for k, v in mesh.cell_data.items()}


def _add_vtu_legend(path: str, legend: list[str]) -> None:
    """meshio writes no VTU field data: insert the section legend as ``<FieldData>``."""
    from xml.sax.saxutils import quoteattr

    arrays = "".join(
        f'<DataArray type="Int32" Name={quoteattr("section:" + _esc(s))} '
        f'NumberOfTuples="1" format="ascii">{k}</DataArray>'
        for k, s in enumerate(legend)
    )
    data = Path(path).read_bytes()
    tag = b"<UnstructuredGrid>"
    at = data.index(tag) + len(tag)
    Path(path).write_bytes(data[:at] + f"<FieldData>{arrays}</FieldData>".encode() + data[at:])


def to_meshio(model: Model):
    """A ``meshio.Mesh`` of ``model`` and the section legend (index -> name)."""
    import meshio

    nodes, lines, cells = model.nodes, model.lines, model.cells
    n = len(nodes)
    blocks: list[tuple[str, np.ndarray]] = []
    line_id, cell_id, section, von_mises = [], [], [], {}
    legend: list[str] = []
    stress = _line_stresses(model)
    if len(lines):
        blocks.append(("line", model.line_nodes()))
        line_id.append(lines["id"].astype(np.int64))
        cell_id.append(np.full(len(lines), -1, np.int64))
        legend_arr, sec_idx = np.unique(np.asarray(lines["section"], str), return_inverse=True)
        legend = legend_arr.tolist()
        section.append(sec_idx.ravel().astype(np.int32))
    cell_row = None
    if len(cells):
        rag: Ragged = cells["nodes"]
        counts = rag.counts
        order = np.argsort(counts, kind="stable")
        if not np.array_equal(order, np.arange(len(order))):
            cell_row = order
        vidx = model.node_index(rag.values)
        for c in np.unique(counts):
            rows = order[counts[order] == c]
            starts = rag.offsets[rows]
            conn = vidx[starts[:, None] + np.arange(c)]
            blocks.append((POLY_TYPES.get(int(c), "polygon"), conn))
            line_id.append(np.full(len(rows), -1, np.int64))
            cell_id.append(cells["id"][rows].astype(np.int64))
            section.append(np.full(len(rows), -1, np.int32))
    if not blocks and n:  # a point set: vertex cells, so that it shows and reads back
        blocks.append(("vertex", np.arange(n, dtype=np.int64)[:, None]))
        for arrs in (line_id, cell_id):
            arrs.append(np.full(n, -1, np.int64))
        section.append(np.full(n, -1, np.int32))
    cell_data: dict[str, list[np.ndarray]] = {}
    if blocks:
        cell_data = {"line_id": line_id, "cell_id": cell_id, "section": section}
        sizes = [len(b[1]) for b in blocks]
        for case, (vm, has) in stress.items():
            parts = [vm] + [np.full(s, np.nan) for s in sizes[1:]]
            von_mises[f"von_mises_{_esc(case)}"] = parts
            von_mises[f"has_von_mises_{_esc(case)}"] = [has] + [
                np.zeros(s, np.uint8) for s in sizes[1:]
            ]
        cell_data.update(von_mises)
        if len(lines) and all(c in lines for c in ("vx", "vy", "vz")):
            v = np.column_stack([lines["vx"], lines["vy"], lines["vz"]]).astype(float)
            cell_data["orientation"] = [v] + [np.full((s, 3), np.nan) for s in sizes[1:]]
        if cell_row is not None:
            pad = [np.full(sizes[0], -1, np.int64)] if len(lines) else []
            rows = [cell_row[o : o + s] for o, s in _splits(sizes[len(pad) :])]
            cell_data["cell_row"] = pad + [r.astype(np.int64) for r in rows]
    point_data = {"node_id": nodes["id"].astype(np.int64)}
    tags = np.asarray(nodes["tags"], str)
    for t in _tag_order(tags):
        point_data[f"tag_{_esc(t)}"] = _has(tags, t).astype(np.uint8)
    if all(c in nodes for c in ("nx", "ny", "nz")):
        point_data["normal"] = np.column_stack([nodes["nx"], nodes["ny"], nodes["nz"]])
    point_data.update(_node_results(model, n))
    mesh = meshio.Mesh(model.xyz, blocks, point_data=point_data, cell_data=cell_data)
    return mesh, legend


def _splits(sizes):
    o = 0
    for s in sizes:
        yield o, s
        o += s


def _tag_order(tags: np.ndarray) -> list[str]:
    """Tag names in order of first appearance."""
    seen: dict[str, None] = {}
    for s in dict.fromkeys(tags.tolist()):
        for t in s.split(","):
            if t:
                seen.setdefault(t, None)
    return list(seen)


def _has(tags: np.ndarray, tag: str) -> np.ndarray:
    from .model import has_tag

    return has_tag(tags, tag) if len(tags) else np.zeros(0, bool)


def _cases(col) -> list[str]:
    return list(dict.fromkeys(np.asarray(col, str).tolist()))


def _node_results(model: Model, n: int) -> dict[str, np.ndarray]:
    out: dict[str, np.ndarray] = {}
    for table, vectors in RESULT_VECTORS.items():
        t = model.table(table)
        if t is None or not len(t):
            continue
        case = np.asarray(t["case"], str)
        for c in _cases(case):
            sel = case == c
            rows = model.node_index(t["node"][sel])
            for prefix, comps in vectors:
                v = np.full((n, 3), np.nan)
                v[rows] = np.column_stack([t[k][sel] for k in comps])
                out[f"{prefix}_{_esc(c)}"] = v
            out[f"has_{vectors[0][0]}_{_esc(c)}"] = _present(n, rows)
    t = model.table("modes")
    if t is not None and len(t):
        case = np.asarray(t["case"], str)
        key = list(dict.fromkeys(zip(case.tolist(), t["mode"].tolist(), strict=True)))
        for c, k in key:
            sel = (case == c) & (t["mode"] == k)
            rows = model.node_index(t["node"][sel])
            for suffix, comps in (("", ("ux", "uy", "uz")), ("_rot", ("rx", "ry", "rz"))):
                v = np.full((n, 3), np.nan)
                v[rows] = np.column_stack([t[q][sel] for q in comps])
                out[f"mode{k}{suffix}_{_esc(c)}"] = v
            out[f"has_mode{k}_{_esc(c)}"] = _present(n, rows)
    return out


def _present(n: int, rows: np.ndarray) -> np.ndarray:
    """0/1 per node: whether the table has a row for it (its values may be NaN or inf)."""
    has = np.zeros(n, np.uint8)
    has[rows] = 1
    return has


def _line_stresses(model: Model) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Per case, the largest von Mises stress of each line (MPa; NaN where none or
    where one of its rows is NaN) and 0/1 whether the line has a row."""
    t = model.table("stresses")
    lines = model.lines
    if t is None or not len(t) or not len(lines):
        return {}
    case = np.asarray(t["case"], str)
    out = {}
    for c in _cases(case):
        sel = case == c
        pos, ok = lookup(lines["id"], t["line"][sel])
        vm = np.full(len(lines), -np.inf)
        with np.errstate(invalid="ignore"):  # a NaN stress stays NaN
            np.maximum.at(vm, pos[ok], np.asarray(t["von_mises"][sel], float)[ok])
        has = np.zeros(len(lines), np.uint8)
        has[pos[ok]] = 1
        vm[has == 0] = np.nan
        out[c] = (vm, has)
    return out


# -- reading -------------------------------------------------------------------------------
def read_mesh(path: str) -> Model:
    """Read a VTU/VTK file (written here or by another program) into a model."""
    import meshio

    fmt = _fmt(path)
    with open(path, "rb") as f:
        head = f.read(256)
    if fmt == "vtu" and b"<VTKFile" not in head and b"<?xml" not in head:
        raise InputError("not a VTU file (no <VTKFile> XML header)", path, 1)
    if fmt == "vtk" and not head.startswith(b"# vtk DataFile"):
        raise InputError("not a legacy VTK file (first line must be '# vtk DataFile ...')", path, 1)
    try:  # the format's own reader: meshio.read would exit the process on failure
        mesh = (meshio.vtk if fmt == "vtk" else meshio.vtu).read(path)
    except Exception as e:  # meshio raises many kinds for a broken file
        if _no_points(path, fmt):
            return Model()
        line = getattr(e, "position", (None,))[0]
        msg = " ".join(str(e).split()) or type(e).__name__
        raise InputError(f"cannot read this {fmt.upper()} file: {msg}", path, line) from None
    if fmt == "vtk":
        _vtk_names(mesh)
    return from_meshio(mesh, path)


def _no_points(path: str, fmt: str) -> bool:
    """Whether the file is a mesh without points (meshio cannot read one back)."""
    with open(path, "rb") as f:
        data = f.read(4096)
    if fmt == "vtu":
        return b'NumberOfPoints="0"' in data
    return re.search(rb"\nPOINTS 0 ", data) is not None


def from_meshio(mesh, source: str = "<mesh>") -> Model:
    """A model from a ``meshio.Mesh`` (the layout of :func:`to_meshio`, or any mesh)."""
    pts = np.asarray(mesh.points, float)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3):
        raise InputError("points must have 2 or 3 coordinates", source)
    n = len(pts)
    xyz = np.zeros((n, 3))
    xyz[:, : pts.shape[1]] = pts
    pd = {k: np.asarray(v) for k, v in mesh.point_data.items()}
    ids = pd["node_id"].astype(np.int64).ravel() if "node_id" in pd else np.arange(1, n + 1)
    tag_names = [k for k in pd if k.startswith("tag_") and pd[k].ndim == 1]
    tags = _tags_from_bits(n, [(_unesc(k[4:]), pd[k] > 0) for k in tag_names])
    nodes = Table({"id": ids, "x": xyz[:, 0], "y": xyz[:, 1], "z": xyz[:, 2], "tags": tags})
    if "normal" in pd and pd["normal"].shape == (n, 3):
        for k, c in enumerate(("nx", "ny", "nz")):
            nodes[c] = pd["normal"][:, k].astype(float)

    legend = {}
    for k, v in (mesh.field_data or {}).items():
        if k.startswith("section:"):
            legend[int(np.asarray(v).ravel()[0])] = _unesc(k[8:])
    cd = mesh.cell_data
    if not legend and "section" in cd:  # legacy VTK: the legend as 0/1 cell arrays
        for k, arrs in cd.items():
            if k.startswith("section:") and len(arrs):
                hit = np.flatnonzero(np.asarray(arrs[0]).ravel() > 0)
                if len(hit):
                    legend[int(np.asarray(cd["section"][0]).ravel()[hit[0]])] = _unesc(k[8:])
    line_parts, cell_parts = [], []
    for b, block in enumerate(mesh.cells):
        data = np.asarray(block.data)
        if block.type == "line":
            line_parts.append((b, data))
        elif block.type in ("triangle", "quad", "polygon"):
            cell_parts.append((b, data))
        elif block.type != "vertex":
            raise InputError(
                f"cell block {b} has type {block.type!r}, which a cellwall model cannot carry "
                "(lines, triangles, quads and polygons only)",
                source,
            )

    def field(name: str, b: int, m: int, default):
        arrs = cd.get(name)
        if arrs is None:
            return default(m)
        return np.asarray(arrs[b]).ravel()

    tables: dict[str, Table] = {"nodes": nodes}
    if line_parts:
        conn = np.concatenate([d for _, d in line_parts]).astype(np.int64)
        m = len(conn)
        lid = np.concatenate(
            [field("line_id", b, len(d), lambda k: np.full(k, -1)) for b, d in line_parts]
        ).astype(np.int64)
        if "line_id" not in cd:  # a mesh of another program
            lid = np.arange(1, m + 1)
        sidx = np.concatenate(
            [field("section", b, len(d), lambda k: np.full(k, -1)) for b, d in line_parts]
        ).astype(np.int64)
        names = np.array(
            [legend.get(int(s), "-") for s in range(sidx.max(initial=-1) + 1)] or ["-"]
        )
        sec = np.where(sidx >= 0, names[np.clip(sidx, 0, None)], "-").astype(str)
        tables["lines"] = Table(
            {"id": lid, "i": ids[conn[:, 0]], "j": ids[conn[:, 1]], "section": sec}
        )
        if "orientation" in cd:
            v = np.concatenate(
                [np.asarray(cd["orientation"][b]).reshape(-1, 3) for b, _ in line_parts]
            )
            for k, c in enumerate(("vx", "vy", "vz")):
                tables["lines"][c] = v[:, k].astype(float)
        stresses = _stresses_from(cd, [b for b, _ in line_parts], tables["lines"]["id"])
        if stresses is not None:
            tables["stresses"] = stresses
    if cell_parts:
        counts = np.concatenate([np.full(len(d), d.shape[1]) for _, d in cell_parts])
        values = np.concatenate([d.ravel() for _, d in cell_parts]).astype(np.int64)
        cid = np.concatenate(
            [field("cell_id", b, len(d), lambda k: np.full(k, -1)) for b, d in cell_parts]
        ).astype(np.int64)
        if "cell_id" not in cd:
            cid = np.arange(1, len(counts) + 1)
        offsets = np.zeros(len(counts) + 1, np.int64)
        np.cumsum(counts, out=offsets[1:])
        rag = Ragged(offsets, ids[values])
        if "cell_row" in cd:
            row = np.concatenate([np.asarray(cd["cell_row"][b]).ravel() for b, _ in cell_parts])
            inv = np.empty_like(row)
            inv[row] = np.arange(len(row))
            cid = cid[inv]
            rag = _reorder(rag, inv)
        tables["cells"] = Table({"id": cid, "nodes": rag})
    tables.update(_results_from(pd, ids))
    model = Model(tables)
    from ._convert import require_consistent

    return require_consistent(model, lambda t, r: (source, f"{t} row {r + 1}" if r >= 0 else None))


def _reorder(rag: Ragged, order: np.ndarray) -> Ragged:
    counts = rag.counts[order]
    offsets = np.zeros(len(order) + 1, np.int64)
    np.cumsum(counts, out=offsets[1:])
    starts = rag.offsets[order]
    idx = np.repeat(starts - offsets[:-1], counts) + np.arange(offsets[-1])
    return Ragged(offsets, rag.values[idx])


def _tags_from_bits(n: int, bits: list[tuple[str, np.ndarray]]) -> np.ndarray:
    if not bits or n == 0:
        return np.full(n, "", dtype="<U1") if n else np.zeros(0, "<U1")
    mat = np.column_stack([b for _, b in bits]).astype(bool)
    uniq, inv = np.unique(mat, axis=0, return_inverse=True)
    names = [",".join(t for (t, _), on in zip(bits, row, strict=True) if on) for row in uniq]
    return np.asarray(names, dtype=str)[inv.ravel()]


_RESULT = re.compile(r"^(U|R|F|M)_(.+)$")
_MODE = re.compile(r"^mode(\d+)(_rot)?_(.+)$")


def _results_from(pd: dict, ids: np.ndarray) -> dict[str, Table]:
    out: dict[str, Table] = {}
    for table, ((p1, c1), (p2, c2)) in RESULT_VECTORS.items():
        rows = []
        for k, v in pd.items():
            m = _RESULT.match(k)
            if not m or m.group(1) != p1 or f"{p2}_{m.group(2)}" not in pd or v.ndim != 2:
                continue
            w = pd[f"{p2}_{m.group(2)}"]
            ok = _rows_of(pd, f"has_{p1}_{m.group(2)}", v, w)
            rows.append((_unesc(m.group(2)), ids[ok], v[ok], w[ok]))
        if rows:
            cols = {"case": np.concatenate([np.full(len(r[1]), r[0]) for r in rows]).astype(str)}
            cols["node"] = np.concatenate([r[1] for r in rows])
            for q, name in enumerate(c1):
                cols[name] = np.concatenate([r[2][:, q] for r in rows]).astype(float)
            for q, name in enumerate(c2):
                cols[name] = np.concatenate([r[3][:, q] for r in rows]).astype(float)
            out[table] = Table(cols)
    modes = []
    for k, v in pd.items():
        m = _MODE.match(k)
        if m and not m.group(2) and f"mode{m.group(1)}_rot_{m.group(3)}" in pd:
            w = pd[f"mode{m.group(1)}_rot_{m.group(3)}"]
            ok = _rows_of(pd, f"has_mode{m.group(1)}_{m.group(3)}", v, w)
            modes.append((_unesc(m.group(3)), int(m.group(1)), ids[ok], v[ok], w[ok]))
    if modes:
        cols = {"case": np.concatenate([np.full(len(r[2]), r[0]) for r in modes]).astype(str)}
        cols["mode"] = np.concatenate([np.full(len(r[2]), r[1]) for r in modes]).astype(np.int64)
        cols["node"] = np.concatenate([r[2] for r in modes])
        for q, name in enumerate(("ux", "uy", "uz")):
            cols[name] = np.concatenate([r[3][:, q] for r in modes]).astype(float)
        for q, name in enumerate(("rx", "ry", "rz")):
            cols[name] = np.concatenate([r[4][:, q] for r in modes]).astype(float)
        out["modes"] = Table(cols)
    return out


def _rows_of(pd: dict, name: str, v: np.ndarray, w: np.ndarray) -> np.ndarray:
    """The nodes with a result row: the 0/1 array ``name``, else (a file written before
    it, or by another program) those with any non-NaN value."""
    if name in pd:
        return np.asarray(pd[name]).ravel() > 0
    return ~(np.isnan(v).all(axis=1) & np.isnan(w).all(axis=1))


def _stresses_from(cd: dict, blocks: list[int], line_ids: np.ndarray) -> Table | None:
    parts = []
    for k, arrs in cd.items():
        if not k.startswith("von_mises_"):
            continue
        vm = np.concatenate([np.asarray(arrs[b], float).ravel() for b in blocks])
        has = cd.get(f"has_{k}")
        if has is not None:
            ok = np.concatenate([np.asarray(has[b]).ravel() for b in blocks]) > 0
        else:
            ok = ~np.isnan(vm)
        parts.append((_unesc(k[10:]), line_ids[ok], vm[ok]))
    if not parts:
        return None
    return Table(
        {
            "case": np.concatenate([np.full(len(p[1]), p[0]) for p in parts]).astype(str),
            "line": np.concatenate([p[1] for p in parts]).astype(np.int64),
            "von_mises": np.concatenate([p[2] for p in parts]),
        }
    )
