"""From a model to a frame analysis and back: supports, frame, runs, result tables.

Supports by tag rules (thesis 7.3), sections per line (7.2), orientation of the members
from the model's vectors (7.5), linear statics of every case and combination, linear
buckling of chosen combinations, and the simplified von Mises stress (7.6.1).
Forces kN, moments kNm, lengths m, stresses MPa.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cellwall.formats.errors import InputError
from cellwall.formats.model import Model, Table
from cellwall.formats.sections import SectionSpec, resolve, sections_table

DOFS = "ux uy uz rx ry rz".split()
# thesis 7.3: foundation fixed; side edges and roof edge Fx Fy fixed
DEFAULT_SUPPORTS = {"bottom": "111111", "left": "110000", "right": "110000", "top": "110000"}


def parse_support_rule(text: str) -> tuple[str, str]:
    """``TAG=DOFS`` with DOFS six 0/1 characters (ux uy uz rx ry rz) or names like
    ``ux,uy`` / ``all`` / ``free``."""
    if "=" not in text:
        raise InputError(f"support rule {text!r} must look like TAG=110000 or TAG=ux,uy")
    tag, dofs = (x.strip() for x in text.split("=", 1))
    low = dofs.lower()
    if low in ("all", "fixed"):
        return tag, "111111"
    if low in ("free", "none"):
        return tag, "000000"
    if len(dofs) == 6 and set(dofs) <= {"0", "1"}:
        return tag, dofs
    names = [d.strip() for d in low.split(",") if d.strip()]
    if names and all(d in DOFS for d in names):
        return tag, "".join("1" if d in names else "0" for d in DOFS)
    raise InputError(f"support rule {text!r}: DOFS must be six 0/1 digits or names like ux,uy")


def supports_from_tags(model: Model, rules: dict[str, str]) -> Table:
    """The ``supports`` table: each tagged node gets the union of its tags' fixities."""
    known = set(model.tag_names())
    for tag in rules:
        if tag not in known:
            raise InputError(
                f"support rule names tag {tag!r}, which no node carries "
                f"(tags: {', '.join(sorted(known)) or 'none'})"
            )
    n = len(model.nodes)
    fixed = np.zeros((n, 6), bool)
    for tag, dofs in rules.items():
        mask = model.has_tag(tag)
        fixed[mask] |= np.array([c == "1" for c in dofs])
    rows = np.flatnonzero(fixed.any(axis=1))
    codes = np.array(["".join("1" if b else "0" for b in r) for r in fixed[rows]], dtype=str)
    return Table({"node": model.nodes["id"][rows], "dofs": codes})


def prepare_supports(model: Model, rules: list[str] | None = None) -> None:
    """Apply the tag rules (defaults of thesis 7.3, overridden by ``TAG=DOFS`` rules)
    unless the model keeps its own supports table and no rule is given (in place)."""
    if not rules and "supports" in model.tables and len(model.tables["supports"]):
        return
    chosen = {k: v for k, v in DEFAULT_SUPPORTS.items() if k in set(model.tag_names())}
    for r in rules or []:
        tag, dofs = parse_support_rule(r)
        chosen[tag] = dofs
    table = supports_from_tags(model, chosen)
    if len(table) == 0:
        raise InputError(
            "the model has no supports: no node carries the tags of the support rules "
            f"({', '.join(DEFAULT_SUPPORTS)}); tag the boundary or give --support TAG=DOFS"
        )
    model.tables["supports"] = table


def support_arrays(model: Model) -> tuple[np.ndarray, np.ndarray | None]:
    """``fixed`` (n, 6) bool and ``springs`` (n, 6) from the model's supports table."""
    t = model.tables.get("supports")
    n = len(model.nodes)
    fixed = np.zeros((n, 6), bool)
    if t is None or len(t) == 0:
        raise InputError(
            "the model has no supports (no supports table, and no node carries a support tag)"
        )
    rows = model.node_index(t["node"])
    codes = t["dofs"].astype(str)
    bad = [k for k, c in enumerate(codes.tolist()) if len(c) != 6 or set(c) - {"0", "1"}]
    if bad:
        raise InputError(
            f"supports row {bad[0] + 1}: dofs must be six 0/1 digits, got {codes[bad[0]]!r}"
        )
    fixed[rows] = np.array([[c == "1" for c in s] for s in codes.tolist()], bool).reshape(-1, 6)
    springs = None
    names = ["kx", "ky", "kz", "krx", "kry", "krz"]
    if any(c in t for c in names):
        springs = np.zeros((n, 6))
        for k, c in enumerate(names):
            if c in t:
                springs[rows, k] = np.asarray(t[c], float)
    return fixed, springs


@dataclass
class Analysis:
    """A frame built from a model, and everything solved on it."""

    model: Model
    frame: object
    specs: list[SectionSpec]
    section_index: np.ndarray
    static: object = None
    results: object = None
    buckling: dict[str, object] = field(default_factory=dict)
    stresses: dict[str, object] = field(default_factory=dict)
    stations: int = 5
    convention: str = "thin_walled"
    geometric: str = "full"
    amplification: dict[str, float] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)


def build_frame(
    model: Model,
    default: SectionSpec,
    timoshenko: bool = False,
    material=None,
) -> Analysis:
    """A :class:`cellwall.fe.Frame` of the model's lines, supports, sections, materials,
    end releases and loads (``material``: a Material for every section, else the
    materials table; see :mod:`.stability`)."""
    from cellwall.fe import STEEL, Frame

    from .stability import release_array, section_materials

    if len(model.lines) == 0:
        raise InputError("the model has no lines to analyse")
    specs, index = resolve(model, default)
    ends = model.line_nodes()
    fixed, springs = support_arrays(model)
    orient = member_orientation(model, ends)
    cases = _load_cases(model)
    combos = _combinations(model, set(cases))
    notes: list[str] = []
    if material is None:
        mats, notes = section_materials(model, specs)
    else:
        mats = [material] * len(specs)
    frame = Frame(
        nodes=model.xyz,
        elements=ends,
        sections=[s.to_fe(m) for s, m in zip(specs, mats, strict=True)],
        element_section=index,
        material=material or STEEL,
        orientation=orient,
        releases=release_array(model),
        fixed=fixed,
        springs=springs,
        load_cases=cases,
        combinations=combos,
        timoshenko=timoshenko,
        node_ids=model.nodes["id"],
    )
    return Analysis(model, frame, specs, index, notes=notes)


def member_orientation(model: Model, ends: np.ndarray) -> np.ndarray | None:
    """Orientation vectors (m, 3) putting local y normal to the surface (thesis 7.5).

    The lines' ``vx vy vz`` when the model has them (cw-uvmap writes them); otherwise,
    for a model with cells, the mean of the end nodes' normals (from the nodes' ``nx ny
    nz``, else from the cells) made perpendicular to the line. NaN rows (no vector, or one
    along the line) fall back to the GSA default axes.
    """
    if "vx" in model.lines:
        v = np.column_stack([model.lines["vx"], model.lines["vy"], model.lines["vz"]])
    elif "nx" in model.nodes or len(model.cells):
        from .geometry import node_normals_from_cells

        if "nx" in model.nodes:
            n = np.column_stack([model.nodes["nx"], model.nodes["ny"], model.nodes["nz"]])
        else:
            n = node_normals_from_cells(model)
        xyz = model.xyz
        e = xyz[ends[:, 1]] - xyz[ends[:, 0]]
        e /= np.linalg.norm(e, axis=1, keepdims=True)
        v = n[ends[:, 0]] + n[ends[:, 1]]
        v -= np.sum(v * e, axis=1, keepdims=True) * e
    else:
        return None
    v = np.where(np.isfinite(v), v, np.nan)
    norm = np.linalg.norm(np.nan_to_num(v), axis=1)
    v[norm < 1e-9] = np.nan
    return v


def _load_cases(model: Model) -> dict:
    from cellwall.fe import LoadCase

    n, m = len(model.nodes), len(model.lines)
    names: list[str] = []
    if "cases" in model.tables:
        names = model.tables["cases"]["name"].astype(str).tolist()
    out = {}
    loads = model.tables.get("loads")
    lload = model.tables.get("line_loads")
    grav = model.tables.get("gravity")
    for t, what in ((loads, "loads"), (lload, "line_loads"), (grav, "gravity")):
        if t is not None and len(t):
            unknown = sorted(set(t["case"].astype(str).tolist()) - set(names))
            if unknown:
                raise InputError(f"table {what} names case {unknown[0]!r}, not in the cases table")
    for c in names:
        nodal = None
        if loads is not None and len(loads):
            sel = loads["case"] == c
            if sel.any():
                nodal = np.zeros((n, 6))
                rows = model.node_index(loads["node"][sel])
                for k, col in enumerate(("fx", "fy", "fz", "mx", "my", "mz")):
                    np.add.at(nodal[:, k], rows, np.asarray(loads[col][sel], float))
        member, local = None, False
        if lload is not None and len(lload):
            sel = lload["case"] == c
            if sel.any():
                axes = set(lload["axes"][sel].astype(str).tolist())
                if len(axes) > 1:
                    raise InputError(f"case {c}: line loads mix local and global axes")
                local = axes == {"local"}
                lid = lload["line"][sel]
                from cellwall.formats.model import lookup

                rows, ok = lookup(model.lines["id"], lid)
                if not ok.all():
                    raise InputError(f"line_loads names unknown line {lid[~ok][0]}")
                member = np.zeros((m, 3))
                for k, col in enumerate(("wx", "wy", "wz")):
                    np.add.at(member[:, k], rows, np.asarray(lload[col][sel], float))
        g = None
        if grav is not None and len(grav):
            sel = grav["case"] == c
            if sel.any():
                g = [float(grav[col][sel].sum()) for col in ("gx", "gy", "gz")]
        out[c] = LoadCase(nodal=nodal, member_uniform=member, member_local=local, gravity=g)
    return out


def _combinations(model: Model, cases: set[str]) -> dict[str, dict[str, float]]:
    t = model.tables.get("combinations")
    out: dict[str, dict[str, float]] = {}
    if t is None:
        return out
    for name, case, f in zip(
        t["name"].astype(str).tolist(),
        t["case"].astype(str).tolist(),
        t["factor"].tolist(),
        strict=True,
    ):
        if case not in cases:
            raise InputError(f"combination {name} names case {case!r}, which the model lacks")
        out.setdefault(name, {})
        out[name][case] = out[name].get(case, 0.0) + float(f)
    return out


def solve(
    an: Analysis,
    buckling: list[str],
    n_modes: int = 6,
    subdivide: int = 1,
    stations: int = 5,
    convention: str = "thin_walled",
    backend: str = "auto",
    geometric: str = "full",
    strict: bool = False,
    reuse: Analysis | None = None,
) -> Analysis:
    """Run linear statics of every case and combination, stresses and buckling.

    geometric: "full" or "axial" geometric stiffness for buckling; strict: near-mechanism
    and large-displacement warnings are errors; reuse: an earlier analysis of the same
    wall with other sections, whose DOF numbering and symbolic factorisation are kept.
    Warnings go to ``an.notes``."""
    import warnings

    from cellwall.fe import LinearStatic, UnstableModelError, von_mises

    from .stability import caught_messages, unstable_message

    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            prev = reuse.static if reuse is not None else None
            st = LinearStatic(an.frame, backend=backend, strict=strict, reuse=prev)
            res = st.run()
    except UnstableModelError as e:
        raise InputError(unstable_message(e)) from None
    an.notes.extend(caught_messages(caught))
    an.static, an.results = st, res
    an.stations, an.convention, an.geometric = stations, convention, geometric
    for name in res.names():
        an.stresses[name] = von_mises(an.frame, res[name], stations, convention)
    for name in buckling:
        if name not in res.names():
            raise InputError(
                f"buckling asked for {name!r}, which is neither a case nor a combination "
                f"(have: {', '.join(res.names())})"
            )
        an.buckling[name] = _buckle(an, name, n_modes, subdivide, backend)
    return an


def _buckle(an: Analysis, name: str, n_modes: int, subdivide: int, backend: str):
    import warnings

    from cellwall.fe import BucklingError, LinearStatic, RepeatedFactorWarning, linear_buckling
    from cellwall.fe import subdivide as sub

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", RepeatedFactorWarning)
        try:
            if subdivide > 1:
                rf = sub(an.frame, subdivide)
                st = LinearStatic(rf.frame, backend=backend)
                b = linear_buckling(rf.frame, name, n_modes, static=st, geometric=an.geometric)
                b.modes = b.modes[:, : an.frame.n_nodes]  # original nodes come first
            else:
                b = linear_buckling(
                    an.frame, name, n_modes, static=an.static, geometric=an.geometric
                )
        except BucklingError as e:
            raise InputError(f"buckling of {name}: {e}") from None
    an.notes.extend(f"{name}: {w.message}" for w in caught)
    return b


# -- results into tables ---------------------------------------------------------------------
def result_tables(an: Analysis) -> dict[str, Table]:
    """displacements, reactions, forces, stresses, buckling and modes tables."""
    from cellwall.fe import internal_forces

    m = an.model
    ids = m.nodes["id"]
    lids = m.lines["id"]
    n, nl = len(ids), len(lids)
    names = an.results.names()
    fixed = an.frame.fixed.any(axis=1) | (
        an.frame.springs.any(axis=1) if an.frame.springs is not None else False
    )
    sup = np.flatnonzero(fixed)
    disp, reac, forc, strs = [], [], [], []
    for name in names:
        r = an.results[name]
        disp.append((np.full(n, name), ids, r.displacements))
        reac.append((np.full(len(sup), name), ids[sup], r.reactions[sup]))
        f = internal_forces(r, np.array([0.0, 1.0]))  # (m, 2, 6)
        forc.append(
            (
                np.repeat(np.full(nl, name), 2),
                np.repeat(lids, 2),
                np.tile(np.array(["i", "j"]), nl),
                f.reshape(-1, 6),
            )
        )
        s = an.stresses[name]
        strs.append((np.full(nl, name), lids, s.max, s.xi[s.station], s.point))
    out = {
        "displacements": _six(disp, "node", DOFS),
        "reactions": _six(reac, "node", "fx fy fz mx my mz".split()),
        "forces": Table(
            {
                "case": np.concatenate([a[0] for a in forc]).astype(str),
                "line": np.concatenate([a[1] for a in forc]),
                "end": np.concatenate([a[2] for a in forc]).astype(str),
                **{
                    c: np.concatenate([a[3][:, k] for a in forc])
                    for k, c in enumerate("N Vy Vz T My Mz".split())
                },
            }
        ),
        "stresses": Table(
            {
                "case": np.concatenate([a[0] for a in strs]).astype(str),
                "line": np.concatenate([a[1] for a in strs]),
                "von_mises": np.concatenate([a[2] for a in strs]),
                "station": np.concatenate([a[3] for a in strs]),
                "point": np.concatenate([a[4] for a in strs]).astype(np.int64),
            }
        ),
    }
    if an.buckling:
        bc, bm, bf, mc, mm, mn, mv = [], [], [], [], [], [], []
        for name, b in an.buckling.items():
            k = len(b.factors)
            bc.append(np.full(k, name))
            bm.append(np.arange(1, k + 1))
            bf.append(b.factors)
            for j in range(k):
                mc.append(np.full(n, name))
                mm.append(np.full(n, j + 1))
                mn.append(ids)
                mv.append(b.modes[j][:n])
        out["buckling"] = Table(
            {
                "case": np.concatenate(bc).astype(str),
                "mode": np.concatenate(bm).astype(np.int64),
                "factor": np.concatenate(bf),
            }
        )
        mv_all = np.concatenate(mv) if mv else np.zeros((0, 6))
        out["modes"] = Table(
            {
                "case": np.concatenate(mc).astype(str),
                "mode": np.concatenate(mm).astype(np.int64),
                "node": np.concatenate(mn),
                **{c: mv_all[:, k] for k, c in enumerate(DOFS)},
            }
        )
    return out


def _six(parts, key: str, cols: list[str]) -> Table:
    vals = np.concatenate([p[2] for p in parts]) if parts else np.zeros((0, 6))
    return Table(
        {
            "case": np.concatenate([p[0] for p in parts]).astype(str),
            key: np.concatenate([p[1] for p in parts]).astype(np.int64),
            **{c: vals[:, k] for k, c in enumerate(cols)},
        }
    )


def line_masses(an: Analysis) -> np.ndarray:
    """Steel mass of every line in tonnes (A x length x its material's density)."""
    p = an.frame.section_properties()
    return p["A"] * an.model.line_lengths() * p["density"] / 1000.0


def steel_weight(an: Analysis) -> float:
    """Steel mass of the lines in tonnes."""
    return float(line_masses(an).sum())


def summary_table(an: Analysis) -> Table:
    """One row per case/combination: totals, equilibrium, extremes, buckling, weight."""
    lids = an.model.lines["id"]
    rows: dict[str, list] = {c: [] for c in SUMMARY_COLUMNS}
    weight = steel_weight(an)
    for name in an.results.names():
        r = an.results[name]
        eq = r.equilibrium()
        u = r.displacements[:, :3]
        s = an.stresses[name].max
        k = int(np.nanargmax(s)) if np.isfinite(s).any() else 0
        b = an.buckling.get(name)
        vals = [
            name,
            *eq["applied"][:3],
            *eq["reactions"][:3],
            eq["relative_error"],
            float(np.linalg.norm(u, axis=1).max()),
            float(np.abs(u[:, 2]).max()),
            float(s[k]) if len(s) else np.nan,
            int(lids[k]) if len(lids) else -1,
            float(b.factors[0]) if b is not None and len(b.factors) else np.nan,
            weight,
        ]
        for c, v in zip(SUMMARY_COLUMNS, vals, strict=True):
            rows[c].append(v)
    t = Table({c: np.asarray(v) for c, v in rows.items()})
    t["case"] = t["case"].astype(str)
    t["max_vm_line"] = t["max_vm_line"].astype(np.int64)
    if an.amplification:  # second-order rows: max |u| over the linear one's
        t["amplification"] = np.array(
            [an.amplification.get(c, np.nan) for c in an.results.names()], float
        )
    return t


SUMMARY_COLUMNS = [
    "case",
    "applied_fx",
    "applied_fy",
    "applied_fz",
    "reaction_fx",
    "reaction_fy",
    "reaction_fz",
    "equilibrium_error",
    "max_u",
    "max_uz",
    "max_von_mises",
    "max_vm_line",
    "buckling_factor",
    "steel_t",
]


def write_results(an: Analysis, criteria: Table) -> Model:
    """The model with sections, results, summary and criteria tables (in place)."""
    m = an.model
    used = sorted(set(an.section_index.tolist()))
    m.tables["sections"] = sections_table([an.specs[k] for k in used])
    m.lines["section"] = np.array([an.specs[k].name for k in an.section_index.tolist()], str)
    for k, v in result_tables(an).items():
        m.tables[k] = v
    m.tables["summary"] = summary_table(an)
    m.tables["criteria"] = criteria
    return m
