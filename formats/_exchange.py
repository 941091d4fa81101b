"""What the analysis-program carriers (GSA text, SAF, IFC) share.

Each of them needs the analysis view of a model: supports (the ``supports`` table, or the
thesis's tag rules when the model has none), each line's section, the steel, the local
axes of the members (local y normal to the surface, thesis 7.5) and the load cases. Each
also drops what its program cannot hold and says so: one ``warnings.warn`` line per
dropped table or column, with its row count. Units here are the model's: m, kN, kNm,
kN/m2, MPa.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from .errors import InputError
from .model import Model, Table
from .sections import SectionSpec, resolve

# the steel of the analysis when the model has no materials table (cellwall.fe.STEEL);
# fy of S355 (EN 1993-1-1 Table 3.1, t <= 40 mm), only where a carrier needs a strength
DEFAULT_STEEL = {"name": "steel", "E": 210e6, "G": 210e6 / 2.6, "density": 7850.0, "fy": 355.0}
DOF_NAMES = ("ux", "uy", "uz", "rx", "ry", "rz")
SPRING_COLUMNS = ("kx", "ky", "kz", "krx", "kry", "krz")


class ExchangeWarning(UserWarning):
    """Something of the model that the target carrier cannot hold, or an assumption."""


def warn(carrier: str, message: str) -> None:
    warnings.warn(f"{carrier}: {message}", ExchangeWarning, stacklevel=3)


@dataclass
class Materials:
    """The steels by name: E, G in kN/m2, density kg/m3, fy MPa (NaN if unknown)."""

    names: list[str]
    E: np.ndarray
    G: np.ndarray
    density: np.ndarray
    fy: np.ndarray

    def index(self, name: str) -> int:
        return self.names.index(name)


def materials(model: Model, specs: list[SectionSpec], carrier: str) -> Materials:
    """The materials table, or the default steel (said on stderr) when there is none.

    A section naming a material the table lacks is an error.
    """
    t = model.tables.get("materials")
    if t is None or len(t) == 0:
        d = DEFAULT_STEEL
        warn(
            carrier,
            f"the model has no materials table: steel E = {d['E'] / 1e6:g} GPa, "
            f"G = E/2.6, density {d['density']:g} kg/m3, fy {d['fy']:g} MPa assumed",
        )
        used = sorted({s.material for s in specs} or {"steel"})
        n = len(used)
        return Materials(
            used,
            np.full(n, d["E"]),
            np.full(n, d["G"]),
            np.full(n, d["density"]),
            np.full(n, d["fy"]),
        )
    names = t["name"].astype(str).tolist()
    for s in specs:
        if s.material not in names:
            raise InputError(
                f"section {s.name} names material {s.material!r}, which the materials "
                f"table lacks (it has {', '.join(names)})"
            )
    fy = np.asarray(t["fy"], float) if "fy" in t else np.full(len(t), np.nan)
    return Materials(
        names,
        np.asarray(t["E"], float),
        np.asarray(t["G"], float),
        np.asarray(t["density"], float),
        fy,
    )


def supports(model: Model, carrier: str) -> Table:
    """The ``supports`` table (node, dofs, springs if any); from the tag rules if absent."""
    t = model.tables.get("supports")
    if t is not None:
        return t
    from cellwall.tools.design.analysis import DEFAULT_SUPPORTS, supports_from_tags

    rules = {k: v for k, v in DEFAULT_SUPPORTS.items() if k in set(model.tag_names())}
    if not rules:
        warn(carrier, "the model has no supports table and no support tags: no supports written")
        return Table({"node": np.zeros(0, np.int64), "dofs": np.zeros(0, "<U6")})
    t = supports_from_tags(model, rules)
    rule_text = ", ".join(f"{k}={v}" for k, v in rules.items())
    warn(
        carrier,
        f"the model has no supports table: {len(t)} supports from the tag rules {rule_text} "
        f"(thesis 7.3)",
    )
    return t


def fixities(model: Model, sup: Table) -> tuple[np.ndarray, np.ndarray]:
    """Per node row: ``fixed`` (n, 6) bool and ``springs`` (n, 6) (kN/m, kNm/rad, 0 none)."""
    n = len(model.nodes)
    fixed = np.zeros((n, 6), bool)
    springs = np.zeros((n, 6))
    if len(sup) == 0:
        return fixed, springs
    rows = model.node_index(sup["node"])
    codes = sup["dofs"].astype(str).tolist()
    for k, c in enumerate(codes):
        if len(c) != 6 or set(c) - {"0", "1"}:
            raise InputError(f"supports row {k + 1}: dofs must be six 0/1 digits, got {c!r}")
    fixed[rows] = np.array([[ch == "1" for ch in c] for c in codes], bool).reshape(-1, 6)
    for k, col in enumerate(SPRING_COLUMNS):
        if col in sup:
            springs[rows, k] = np.nan_to_num(np.asarray(sup[col], float))
    return fixed, springs


def line_axes(model: Model) -> np.ndarray:
    """Local axes of every line (m, 3, 3): rows x, y, z; local y normal to the surface.

    The orientation is the one ``cw-solve`` uses (the lines' ``vx vy vz``, else the node
    normals, else GSA's default axes), so the program receiving the file sees the
    members turned as cellwall analysed them.
    """
    from cellwall.fe.axes import local_axes
    from cellwall.tools.design.analysis import member_orientation

    ends = model.line_nodes()
    v = member_orientation(model, ends) if len(ends) else None
    return local_axes(model.xyz, ends, orientation=v)


def default_axes(model: Model) -> np.ndarray:
    """GSA's default local axes of every line (thesis 7.5), without orientation."""
    from cellwall.fe.axes import local_axes

    return local_axes(model.xyz, model.line_nodes())


def orientation_angles(model: Model, axes: np.ndarray) -> np.ndarray:
    """Angle (deg) about local x that turns GSA's default axes into ``axes``.

    The right-hand rule about local x: GSA's ``orient_angle`` of a beam element.
    """
    base = default_axes(model)
    x, y0, y = base[:, 0], base[:, 1], axes[:, 1]
    s = np.einsum("ij,ij->i", np.cross(y0, y), x)
    c = np.einsum("ij,ij->i", y0, y)
    a = np.degrees(np.arctan2(s, c))
    return np.where(np.abs(a) < 1e-12, 0.0, a)


def section_specs(model: Model) -> tuple[list[SectionSpec], np.ndarray]:
    """Each line's section (the model's default RHS for ``-``) as in ``cw-solve``."""
    return resolve(model)


def case_table(model: Model) -> Table:
    """The ``cases`` table (name kind title); an empty one if the model has none."""
    t = model.tables.get("cases")
    if t is None:
        return Table({"name": np.zeros(0, "<U1"), "kind": np.zeros(0, "<U1")})
    return t


def cases_from(names: list[str], kinds: list[str], titles: list[str]) -> Table:
    """The ``cases`` table of the load cases a reader found."""
    return Table(
        {
            "name": np.array(names, str),
            "kind": np.array(kinds, str),
            "title": np.array(titles, str),
        }
    )


def combinations(model: Model) -> dict[str, list[tuple[str, float]]]:
    """Combination name -> [(case, factor), ...] in the order of the table."""
    t = model.tables.get("combinations")
    out: dict[str, list[tuple[str, float]]] = {}
    if t is None:
        return out
    for name, case, f in zip(
        t["name"].astype(str).tolist(),
        t["case"].astype(str).tolist(),
        np.asarray(t["factor"], float).tolist(),
        strict=True,
    ):
        out.setdefault(name, []).append((case, f))
    return out


def check_case_names(model: Model) -> None:
    """Every load, line load, gravity row and combination term names a known case."""
    names = set(case_table(model)["name"].astype(str).tolist())
    for what in ("loads", "line_loads", "gravity", "combinations"):
        t = model.tables.get(what)
        if t is not None and len(t):
            unknown = sorted(set(t["case"].astype(str).tolist()) - names)
            if unknown:
                raise InputError(f"table {what} names case {unknown[0]!r}, not in the cases table")


def releases(model: Model, carrier: str) -> np.ndarray | None:
    """End releases (m, 2, 6) bool (True = released) from a ``releases`` table, if any.

    The table: ``line``, ``end`` (``i``/``j``, or 1/2) and ``dofs`` (six 0/1 characters,
    ux uy uz rx ry rz, ``1`` released).
    """
    t = model.tables.get("releases")
    if t is None or len(t) == 0:
        return None
    for c in ("line", "end", "dofs"):
        if c not in t:
            raise InputError(f"the releases table needs columns line, end, dofs (lacks {c!r})")
    from .model import lookup

    rows, ok = lookup(model.lines["id"], np.asarray(t["line"]))
    if not ok.all():
        raise InputError(f"releases names unknown line {np.asarray(t['line'])[~ok][0]}")
    out = np.zeros((len(model.lines), 2, 6), bool)
    dofs = np.asarray(t["dofs"])
    # a table the schema does not know has its column kinds inferred: 000011 reads as 11
    codes = [f"{v:06d}" for v in dofs.tolist()] if dofs.dtype.kind in "iu" else dofs.astype(str)
    for k, (e, d) in enumerate(zip(t["end"].astype(str).tolist(), list(codes), strict=True)):
        end = {"i": 0, "1": 0, "j": 1, "2": 1}.get(e.lower())
        if end is None or len(d) != 6 or set(d) - {"0", "1"}:
            raise InputError(
                f"releases row {k + 1}: end must be i or j and dofs six 0/1 digits "
                f"(got {e!r}, {d!r})"
            )
        out[rows[k], end] = [ch == "1" for ch in d]
    return out


def releases_table(rel: np.ndarray, line_ids: np.ndarray) -> Table | None:
    """The ``releases`` table of the rows of ``rel`` (m, 2, 6) that release anything."""
    rows, ends = np.nonzero(rel.any(axis=2))
    if len(rows) == 0:
        return None
    return Table(
        {
            "line": np.asarray(line_ids)[rows],
            "end": np.array(["i" if e == 0 else "j" for e in ends.tolist()], str),
            "dofs": np.array(
                [
                    "".join("1" if b else "0" for b in rel[r, e])
                    for r, e in zip(rows, ends, strict=True)
                ],
                str,
            ),
        }
    )


# what the analysis carriers (GSA, SAF, IFC) carry: table -> its columns (None: all)
ANALYSIS_TABLES: dict[str, set[str] | None] = {
    "nodes": {"id", "x", "y", "z"},
    "lines": {"id", "i", "j", "section", "vx", "vy", "vz"},
    "sections": None,
    "materials": {"name", "E", "G", "density", "fy"},
    "supports": None,
    "releases": None,
    "cases": None,
    "loads": None,
    "line_loads": None,
    "gravity": None,
    "combinations": None,
}


def warn_dropped(model: Model, carrier: str, carried: dict[str, set[str] | None]) -> int:
    """Warn once per table (and per column of a carried table) the carrier cannot hold.

    ``carried`` maps a table name to the set of its columns carried (``None``: all).
    Returns the number of warnings given.
    """
    n = 0
    for name, t in model.tables.items():
        if len(t) == 0:
            continue
        if name not in carried:
            warn(carrier, f"table {name} ({len(t)} rows) not written: {carrier} cannot hold it")
            n += 1
            continue
        cols = carried[name]
        if cols is None:
            continue
        lost = [c for c in t.names if c not in cols]
        if name == "nodes" and "tags" in lost and not np.any(t["tags"].astype(str) != ""):
            lost.remove("tags")
        if lost:
            warn(
                carrier,
                f"table {name}: column{'s' if len(lost) > 1 else ''} {' '.join(lost)} "
                f"not written ({carrier} cannot hold {'them' if len(lost) > 1 else 'it'})",
            )
            n += 1
    if model.meta:
        warn(carrier, f"meta ({len(model.meta)} keys) not written")
        n += 1
    if model.provenance:
        warn(carrier, f"provenance ({len(model.provenance)} commands) not written")
        n += 1
    return n
