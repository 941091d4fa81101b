"""Between the pattern arrays and the cellwall model: the domain from an input, size
fields from the command options, results fields, and pattern models with their tags and
the carried ``domain``/``roof_span`` tables."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cellwall.formats.errors import InputError

from . import sizefield as sf
from .domain import Domain, default_domain, domain_of_model, read_polygon_file

CARRIED = ("domain", "roof_span")


def is_model_file(path: str) -> bool:
    """A cellwall model (native text or another carrier) rather than a polygon file."""
    if path == "-":
        return True
    suffix = Path(path).suffix.lower()
    if suffix in (".dxf", ".xlsx", ".vtu", ".vtk", ".nodes", ".conn"):
        return True
    try:
        with open(path, "rb") as f:
            head = f.read(64)
    except FileNotFoundError:
        raise InputError("no such file", path) from None
    except OSError as e:
        raise InputError(f"cannot read: {e.strerror or e}", path) from None
    return head.lstrip().startswith(b"cellwall-model")


def load_input(path: str | None, read_model):
    """(model or None, domain) from the command's INPUT: a model with a ``domain`` table,
    a polygon file, or nothing (the SNHM default domain)."""
    if path is None:
        return None, default_domain()
    if is_model_file(path):
        model = read_model(path)
        dom = domain_of_model(model, "<stdin>" if path == "-" else path)
        if dom is None:
            raise InputError(
                "the model has no 'domain' table (give a cw-loft surface file, a polygon "
                "file 'u v [edge]' per line, or no input for the SNHM default domain)",
                "<stdin>" if path == "-" else path,
            )
        return model, dom
    return None, read_polygon_file(path)


def pattern_model(
    domain: Domain,
    xy: np.ndarray,
    lines=None,
    offsets=None,
    cells=None,
    source_model=None,
    node_cols: dict | None = None,
    cell_cols: dict | None = None,
    tags: np.ndarray | None = None,
    meta: dict | None = None,
):
    """A model in the domain space: ids from 1, z = 0 (or given 3-D), boundary tags."""
    from cellwall.formats.model import Model, Ragged

    xy = np.asarray(xy, float)
    n = len(xy)
    xyz = xy if xy.shape[1] == 3 else np.column_stack([xy, np.zeros(n)])
    ids = np.arange(1, n + 1)
    if tags is None:
        tags = domain.tags(xyz[:, :2])
    rag = None
    if cells is not None:
        rag = Ragged(np.asarray(offsets, np.int64), ids[np.asarray(cells, np.int64)])
    ln = None if lines is None else ids[np.asarray(lines, np.int64)].reshape(-1, 2)
    m = Model.from_arrays(ids, xyz, lines=ln, cells=rag, tags=tags)
    for k, v in (node_cols or {}).items():
        m.nodes[k] = np.asarray(v)
    for k, v in (cell_cols or {}).items():
        m.cells[k] = np.asarray(v)
    if cell_cols:  # the ragged vertex list stays the last column
        cols = m.cells.columns
        m.cells.columns = {k: c for k, c in cols.items() if k != "nodes"} | {"nodes": cols["nodes"]}
    if source_model is not None:
        m.meta.update(source_model.meta)
        m.provenance.extend(source_model.provenance)
        for name in CARRIED:
            if name in source_model.tables and name != "domain":
                m.tables[name] = source_model.tables[name].copy()
    m.tables["domain"] = domain.to_table()
    m.meta["space"] = "domain"
    m.meta["kind"] = "pattern"  # not the surface it was made on
    m.meta.update(meta or {})
    return m


# -- size fields from options -------------------------------------------------------------
def size_field(
    domain: Domain,
    size: float | None = None,
    size_u: str | None = None,
    size_v: str | None = None,
    regions: list[str] | None = None,
    image: str | None = None,
    image_range: str | None = None,
    results: str | None = None,
    rule: str | None = None,
    results_on: str | None = None,
    grade: float = sf.GRADE,
    read_model=None,
    default: float = 4.0,
) -> sf.SizeField:
    """Build the size field the options describe (see docs/patterns.md)."""
    if not (np.isfinite(grade) and grade >= 0):
        raise InputError(f"--grade must be a number >= 0, got {grade:g}")
    kinds = [x is not None for x in (size_u, size_v, image, results)]
    if sum(kinds) > 1:
        raise InputError("give one of --size-u, --size-v, --image, --from-results")
    base = sf.constant(default if size is None else size)
    raw = base
    if size_u is not None:
        raw = sf.piecewise("u", size_u)
    elif size_v is not None:
        raw = sf.piecewise("v", size_v)
    elif image is not None:
        if image_range is None:
            raise InputError("--image needs --image-range DMIN:DMAX (metres)")
        lo, hi = _pair(image_range, "--image-range")
        raw = sf.image(image, domain, lo, hi)
    elif results is not None:
        if rule is None:
            raise InputError("--from-results needs --rule, e.g. 'vm:100:8,400:4'")
        xy, values, key = results_field(results, rule, read_model, results_on)
        raw = sf.nodal(xy, values, parse_rule(rule)[1:])
    if regions:
        raw = sf.regions(raw, [region_arg(r) for r in regions])
    return sf.build(domain, raw, grade=grade)


def _pair(text: str, what: str) -> tuple[float, float]:
    bits = text.split(":")
    try:
        a, b = float(bits[0]), float(bits[1])
        if len(bits) != 2:
            raise ValueError
    except (ValueError, IndexError):
        raise InputError(f"{what}: expected A:B, got {text!r}") from None
    return a, b


def region_arg(text: str) -> tuple[np.ndarray, float]:
    """'FILE:D' -> (polygon, distance D in m)."""
    path, _, d = text.rpartition(":")
    if not path:
        raise InputError(f"--region: expected FILE:DISTANCE, got {text!r}")
    try:
        dist = float(d)
    except ValueError:
        raise InputError(f"--region: the distance {d!r} is not a number") from None
    if not (np.isfinite(dist) and dist > 0):
        raise InputError(f"--region: the distance must be > 0 m, got {d}", path)
    poly = read_polygon_file(path)
    return poly.uv, dist


def parse_rule(rule: str) -> tuple[str, np.ndarray, np.ndarray]:
    """'vm:100:8,400:4' -> ('vm', values, distances): 8 m at 100, 4 m at 400, linear
    between, clamped outside."""
    key, _, rest = rule.partition(":")
    if not key or not rest:
        raise InputError(f"--rule: expected FIELD:x:d,x:d,..., got {rule!r}")
    x, d = sf.parse_pairs(rest, "--rule")
    sf.checked(d)
    return key, x, d


FIELD_NAMES = {"vm": "von_mises", "von_mises": "von_mises"}


def node_values(model, key: str, source: str) -> np.ndarray:
    """One value per node of ``model``: 'vm' = the largest von Mises stress (MPa) of the
    lines at the node over all cases; a displacement component (ux..rz: the largest
    magnitude over the cases); or a node column."""
    nodes = model.nodes
    col = FIELD_NAMES.get(key, key)
    if col == "von_mises":
        st = model.tables.get("stresses")
        if st is None or len(st) == 0:
            raise InputError("no 'stresses' table for the field 'vm'", source)
        lines = model.lines
        li, ok = _lookup(lines["id"], st["line"])
        vm = np.asarray(st["von_mises"], float)
        per_line = np.full(len(lines), -np.inf)
        np.maximum.at(per_line, li[ok], vm[ok])
        ij = model.line_nodes()
        out = np.full(len(nodes), -np.inf)
        np.maximum.at(out, ij[:, 0], per_line)
        np.maximum.at(out, ij[:, 1], per_line)
        out[~np.isfinite(out)] = 0.0
        return out
    disp = model.tables.get("displacements")
    if disp is not None and col in disp:
        ni, ok = _lookup(nodes["id"], disp["node"])
        out = np.zeros(len(nodes))
        np.maximum.at(out, ni[ok], np.abs(np.asarray(disp[col], float)[ok]))
        return out
    if col in nodes:
        return np.asarray(nodes[col], float)
    raise InputError(f"no field {key!r} (use vm, a displacement column, or a node column)", source)


def _lookup(keys, query):
    from cellwall.formats.model import lookup

    return lookup(np.asarray(keys), np.asarray(query))


def results_field(path: str, rule: str, read_model, results_on: str | None = None):
    """(domain xy of the nodes, values, key) from a results model. Node positions in the
    domain come from the model itself if it is in the domain space, from node columns
    u v, or from ``results_on`` (the domain-space model with the same node ids)."""
    key, _, _ = parse_rule(rule)
    res = read_model(path)
    vals = node_values(res, key, path)
    xy = _domain_xy(res, path, results_on, read_model)
    return xy, vals, key


def _domain_xy(res, path, results_on, read_model):
    if res.meta.get("space") == "domain":
        return res.xyz[:, :2]
    if "u" in res.nodes and "v" in res.nodes:
        return np.column_stack([res.nodes["u"], res.nodes["v"]]).astype(float)
    if results_on is None:
        raise InputError(
            "the results are not in the domain space: give --results-on MODEL (the "
            "unfolded model with the same node ids)",
            path,
        )
    flat = read_model(results_on)
    idx, ok = _lookup(flat.nodes["id"], res.nodes["id"])
    if not ok.all():
        bad = np.asarray(res.nodes["id"])[~ok][0]
        raise InputError(f"node {bad} of the results is not in this model", results_on)
    return flat.xyz[idx, :2]
