"""Consistency checks of a model: each problem names its table and row."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import InputError, ModelError, shown
from .model import Model, Ragged, lookup
from .schema import missing_columns

#: the largest plausible coordinate (m): a wall is not a thousand kilometres long, and
#: |x| near 1e308 overflows every length computed from it
MAX_COORD = 1e6

# input columns that must hold finite numbers (NaN: the derived section properties and
# the line orientation, computed when absent; results tables may hold NaN)
FINITE = {
    "loads": ("fx", "fy", "fz", "mx", "my", "mz"),
    "line_loads": ("wx", "wy", "wz"),
    "gravity": ("gx", "gy", "gz"),
    "combinations": ("factor",),
    "sections": ("D", "B", "t"),
    "materials": ("E", "G", "density"),
    "supports": ("kx", "ky", "kz", "krx", "kry", "krz"),
}
NOT_INFINITE = {"sections": ("A", "Iy", "Iz", "J", "Iw"), "materials": ("fy",)}
POSITIVE = {"sections": ("D", "B", "t"), "materials": ("E", "G")}


@dataclass(frozen=True)
class Problem:
    table: str
    row: int  # 0-based row in the table, -1 for the whole table
    message: str


def check(model: Model, zero_length: float = 1e-9) -> list[Problem]:
    """All the problems of ``model`` (empty list when it is consistent).

    Checked: required columns, duplicate node/line/cell ids, non-finite node
    coordinates, lines and cells naming unknown nodes, lines shorter than
    ``zero_length`` metres (including a line from a node to itself), cells with fewer
    than 3 distinct vertices.
    """
    out: list[Problem] = []
    for name, table in model.tables.items():
        miss = missing_columns(name, table.names)
        if miss:
            out.append(Problem(name, -1, f"table [{name}] lacks column(s) {', '.join(miss)}"))
    if out:
        return out

    nodes = model.nodes
    nid = nodes["id"]
    out += _duplicates("nodes", nid, "node")
    xyz = model.xyz
    bad = np.flatnonzero(~np.isfinite(xyz).all(axis=1))
    for r in bad[:1]:
        out.append(Problem("nodes", int(r), f"node {nid[r]} has a non-finite coordinate"))

    lines = model.lines
    if len(lines):
        out += _duplicates("lines", lines["id"], "line")
        ends = np.column_stack([lines["i"], lines["j"]])
        pos, ok = lookup(nid, ends)
        bad = np.flatnonzero(~ok.all(axis=1))
        if len(bad):
            r = int(bad[0])
            missing = ends[r][~ok[r]][0]
            out.append(Problem("lines", r, f"line {lines['id'][r]} names unknown node {missing}"))
        else:
            with np.errstate(over="ignore", invalid="ignore"):  # |x| near 1e308
                d = np.linalg.norm(xyz[pos[:, 0]] - xyz[pos[:, 1]], axis=1)
            short = np.flatnonzero(~(d > zero_length))
            if len(short):
                r = int(short[0])
                out.append(
                    Problem(
                        "lines",
                        r,
                        f"line {lines['id'][r]} has zero length "
                        f"(nodes {lines['i'][r]} and {lines['j'][r]}; {len(short)} such lines)",
                    )
                )
    cells = model.cells
    if len(cells):
        out += _duplicates("cells", cells["id"], "cell")
        rag: Ragged = cells["nodes"]
        _, ok = lookup(nid, rag.values)
        if not ok.all():
            k = int(np.flatnonzero(~ok)[0])
            r = int(rag.row_ids()[k])
            out.append(
                Problem("cells", r, f"cell {cells['id'][r]} names unknown node {rag.values[k]}")
            )
        few = np.flatnonzero(rag.counts < 3)
        if len(few):
            r = int(few[0])
            out.append(Problem("cells", r, f"cell {cells['id'][r]} has fewer than 3 vertices"))
    return out


def implausible(model: Model) -> list[Problem]:
    """Finite but implausible values: coordinates beyond +-:data:`MAX_COORD` m. Readers
    warn about them (a carrier keeps what it is given); an analysis refuses them."""
    xyz = model.xyz
    far = np.flatnonzero((np.abs(xyz) > MAX_COORD).any(axis=1) & np.isfinite(xyz).all(axis=1))
    if not len(far):
        return []
    r = int(far[0])
    c = int(np.argmax(np.abs(xyz[r])))
    more = f" ({len(far)} such nodes)" if len(far) > 1 else ""
    return [
        Problem(
            "nodes",
            r,
            f"node {model.nodes['id'][r]} has {'xyz'[c]} = {xyz[r, c]:g} m, beyond the "
            f"plausible +-{MAX_COORD:g} m{more}",
        )
    ]


def warn_implausible(model: Model, where: str = "") -> None:
    """``warnings.warn`` the first implausible value (see :func:`implausible`)."""
    import warnings

    for p in implausible(model):
        warnings.warn(f"{where}{': ' if where else ''}{p.message}", stacklevel=3)


def _values(model: Model) -> list[Problem]:
    """Non-finite numbers in the input tables, zero or negative dimensions."""
    out: list[Problem] = []
    for name, t in model.tables.items():
        for cols, test, what in (
            (FINITE.get(name, ()), np.isfinite, "must be a finite number"),
            (NOT_INFINITE.get(name, ()), lambda a: ~np.isinf(a), "must not be infinite"),
            (POSITIVE.get(name, ()), lambda a: ~(a <= 0), "must be > 0"),
        ):
            for c in cols:
                if c not in t or t[c].dtype.kind not in "fiu":
                    continue
                a = np.asarray(t[c], float)
                bad = np.flatnonzero(~test(a))
                if len(bad):
                    r = int(bad[0])
                    more = f" ({len(bad)} such rows)" if len(bad) > 1 else ""
                    out.append(Problem(name, r, f"{name} {c} {what}, got {a[r]:g}{more}"))
    return out


def check_analysis(model: Model) -> list[Problem]:
    """What an analysis needs beyond :func:`check`: plausible values, names that name
    something (the first problem of each kind).

    Checked: implausible coordinates, finite loads, factors, section dimensions, materials
    and springs (NaN or inf refused; dimensions, E and G > 0), supports (known nodes,
    dofs six 0/1 digits), sections (RHS 0 < t <
    min(D, B)/2, known material), lines' sections (in the table, ``-``, or an RHS name),
    loads/line loads/gravity (known case, node or line), combinations (known cases).
    """
    from .sections import parse_rhs_name

    out = check(model)
    if out:
        return out
    out += implausible(model) + _values(model)
    tables = model.tables
    nid = model.nodes["id"]

    def unknown(table: str, col: str, known, what: str, where: str) -> None:
        t = tables.get(table)
        if t is None or not len(t) or col not in t:
            return
        vals = t[col]
        bad = np.flatnonzero(~np.isin(vals, np.asarray(known)))
        if len(bad):
            r = int(bad[0])
            head = f"combination {t['name'][r]}" if table == "combinations" else table
            out.append(Problem(table, r, f"{head} names {what} {shown(vals[r])}, not in {where}"))

    unknown("supports", "node", nid, "node", "the nodes")
    sup = tables.get("supports")
    if sup is not None and "dofs" in sup:
        codes = np.asarray(sup["dofs"], str)
        ok = np.char.str_len(codes) == 6
        ok &= np.char.strip(codes, "01") == ""
        for r in np.flatnonzero(~ok)[:1]:
            out.append(
                Problem("supports", int(r), f"dofs must be six 0/1 digits, got {shown(codes[r])}")
            )
    cases = tables.get("cases")
    if cases is not None and "name" in cases:
        for name in ("loads", "line_loads", "gravity", "combinations"):
            unknown(name, "case", cases["name"], "case", "the cases table")
    unknown("loads", "node", nid, "node", "the nodes")
    if len(model.lines):
        unknown("line_loads", "line", model.lines["id"], "line", "the lines")
    loaded = any(len(tables[n]) for n in ("loads", "line_loads", "gravity") if n in tables)
    if cases is None or not len(cases) or not loaded:
        out.append(
            Problem(
                "cases",
                -1,
                "the model has no loads (no load case with nodal, line or gravity loads): "
                "give a model from cw-loads",
            )
        )
    sec = tables.get("sections")
    names: set[str] = set()
    if sec is not None and len(sec) and all(c in sec for c in ("name", "D", "B", "t")):
        names = set(np.asarray(sec["name"], str).tolist())
        d, b, t = (np.asarray(sec[c], float) for c in ("D", "B", "t"))
        rhs = np.char.upper(np.asarray(sec["shape"], str)) == "RHS" if "shape" in sec else True
        thin = rhs & ~(t < np.minimum(d, b) / 2)
        for r in np.flatnonzero(thin)[:1]:
            out.append(
                Problem(
                    "sections",
                    int(r),
                    f"section {sec['name'][r]}: an RHS needs 0 < t < min(D, B)/2 "
                    f"(D = {d[r]:g}, B = {b[r]:g}, t = {t[r]:g} m)",
                )
            )
        mats = tables.get("materials")
        if "material" in sec:  # without a materials table only steel is known
            known = np.asarray(mats["name"], str) if mats is not None else ["steel", "", "-"]
            where = "the materials table" if mats is not None else "the known materials (steel)"
            unknown("sections", "material", known, "material", where)
    if len(model.lines):
        used = np.asarray(model.lines["section"], str)
        uniq, first = np.unique(used, return_index=True)
        for u, r in zip(uniq.tolist(), first.tolist(), strict=True):
            if u not in ("", "-") and u not in names and parse_rhs_name(u) is None:
                out.append(
                    Problem(
                        "lines",
                        int(r),
                        f"line {model.lines['id'][r]} uses section {shown(u)}, which is neither "
                        "in the sections table nor an RHS name like RHS600x20",
                    )
                )
                break
    return out


def require_analysable(model: Model, source: str | None) -> Model:
    """Raise :class:`InputError` at ``source: [table] row N`` for the first problem of
    :func:`check_analysis`."""
    problems = check_analysis(model)
    if problems:
        p = problems[0]
        place = f"[{p.table}] row {p.row + 1}" if p.row >= 0 else None
        raise InputError(p.message, source, place)
    return model


def _duplicates(table: str, ids: np.ndarray, what: str) -> list[Problem]:
    if len(ids) < 2:
        return []
    order = np.argsort(ids, kind="stable")
    s = ids[order]
    dup = np.flatnonzero(s[1:] == s[:-1])
    if not len(dup):
        return []
    r = int(order[dup[0] + 1])
    return [Problem(table, r, f"duplicate {what} id {ids[r]} ({len(dup)} duplicates)")]


def require_valid(model: Model, locate=None) -> Model:
    """Raise :class:`ModelError` for the first problem; ``locate(table, row)`` gives its place."""
    problems = check(model)
    if problems:
        p = problems[0]
        place = locate(p.table, p.row) if locate else None
        raise ModelError(p.message, place=place)
    for p in implausible(model):
        place = locate(p.table, p.row) if locate else None
        warn_implausible(model, str(InputError("", None, place)).rstrip(": ") if place else "")
    return model
