"""Oasys GSA text files (``.gwa``): the wall as GSA 10 reads it, and back.

A GWA file is one record a line, fields separated by tabs, the first field the keyword
with its version (``NODE.3``); ``!`` starts a comment line. The records written, their
field order (as the Speckle GSA connector's schema states it, see ``docs/formats.md``)
and what they carry:

- ``UNIT_DATA.1 | option | name | factor``: SI throughout (N, m, Pa, kg), factor 1;
- ``MAT_STEEL.3 | num | <MAT.10 ...> | fy | fu | eps_p | Eh``: one per material;
- ``SECTION.7 | ref | colour | name | ... | SECTION_COMP.4 ... STD RHS D B tw tf ...``:
  one per section, ``STD%RHS(mm)%D%B%t%t`` (mm);
- ``PROP_SPR.4 | num | name | colour | GENERAL | curve_x | stiff_x | ... | damping``:
  one per distinct spring support (N/m, Nm/rad);
- ``NODE.3 | num | name | colour | x | y | z | restraint | axis | mesh_size | spring``:
  the node's tags are its name;
- ``EL.4 | num | name | colour | BEAM | prop | group | i | j | orient_node | orient_angle
  | is_rls { | rls_1 | rls_2 } | off_x1 | off_x2 | off_y | off_z``;
- ``LOAD_TITLE.2 | case | title | type | source | category | dir | include | bridge``;
- ``LOAD_NODE.2 | name | list | case | axis | dir | value`` (N, Nm);
- ``LOAD_BEAM_UDL.2 | name | list | case | axis | proj | dir | value`` (N/m);
- ``LOAD_GRAVITY.3 | name | elemlist | nodelist | case | x | y | z`` (g);
- ``TASK.2 | task | name | stage | GSS | solution | mode_1 | ...``: static and buckling;
- ``ANAL.1 | case | name | task | desc``: an analysis case per load case (``L1``) and a
  buckling analysis of each case ``cw-solve`` buckles (the ``buckling`` table's, else ULS);
- ``COMBINATION.1 | case | name | desc``: ``1.2A1 + 1.35A3 ...``.

Model units are m, kN, kNm, kN/m2, MPa; the file written is SI; a file read may be in the
units of :data:`READ_UNITS` (by name).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from . import _exchange as ex
from .errors import InputError
from .model import Model, Table, lookup
from .sections import SectionSpec, rhs_name

CARRIER = "gwa"
# keyword -> the version this module writes and reads
VERSIONS = {
    "UNIT_DATA": 1,
    "MAT_STEEL": 3,
    "SECTION": 7,
    "PROP_SPR": 4,
    "NODE": 3,
    "EL": 4,
    "LOAD_TITLE": 2,
    "LOAD_NODE": 2,
    "LOAD_BEAM_UDL": 2,
    "LOAD_GRAVITY": 3,
    "TASK": 2,
    "ANAL": 1,
    "COMBINATION": 1,
}
# the units written (option -> name)
UNITS = {"FORCE": "N", "LENGTH": "m", "DISP": "m", "SECTION": "m", "MASS": "kg", "STRESS": "Pa"}
# the units read, by name, as multiples of the model's units (m, kN, kN/m2, kg); a file in
# a unit not listed is refused; DISP and SECTION carry nothing read here
READ_UNITS = {
    "LENGTH": {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "ft": 0.3048, "in": 0.0254},
    "FORCE": {"N": 1e-3, "kN": 1.0, "MN": 1e3, "lbf": 4.4482216152605e-3, "kip": 4.4482216152605},
    "STRESS": {
        "Pa": 1e-3,
        "kPa": 1.0,
        "MPa": 1e3,
        "N/mm²": 1e3,
        "N/mm2": 1e3,
        "GPa": 1e6,
        "psi": 6.894757293168,
        "ksi": 6894.757293168,
    },
    "MASS": {"kg": 1.0, "t": 1e3, "g": 1e-3, "lb": 0.45359237},
}
KN = 1000.0  # N per kN
KIND_TO_TYPE = {
    "dead": "LC_PERM_SELF",
    "live": "LC_VAR_IMP",
    "imposed": "LC_VAR_IMP",
    "wind": "LC_VAR_WIND",
    "snow": "LC_VAR_SNOW",
    "temperature": "LC_VAR_TEMP",
    "accidental": "LC_ACCIDENTAL",
}
TYPE_TO_KIND = {
    "LC_PERM_SELF": "dead",
    "LC_VAR_IMP": "live",
    "LC_VAR_WIND": "wind",
    "LC_VAR_SNOW": "snow",
    "LC_VAR_TEMP": "temperature",
    "LC_ACCIDENTAL": "accidental",
}
DIRS = ("X", "Y", "Z", "XX", "YY", "ZZ")
BUCKLING_MODES = 6


def _num(v: float) -> str:
    """A float in its shortest round-trip form (integers without ``.0``)."""
    v = float(v)
    if v == 0:
        return "0"
    if v.is_integer() and abs(v) < 1e15:
        return str(int(v))
    return repr(v)


def restraint_code(fixed: np.ndarray) -> str:
    """GSA's restraint text of six fixities (ux uy uz rx ry rz).

    ``free``, ``pin`` (translations), ``fix`` (all), else per axis a, in x y z order:
    ``a`` the translation, ``aa`` the rotation, ``aaa`` both (``xy`` = ux uy fixed).
    """
    f = [bool(b) for b in fixed]
    if not any(f):
        return "free"
    if all(f):
        return "fix"
    if all(f[:3]) and not any(f[3:]):
        return "pin"
    out = ""
    for k, a in enumerate("xyz"):
        out += {(True, True): a * 3, (False, True): a * 2, (True, False): a}.get(
            (f[k], f[k + 3]), ""
        )
    return out


def parse_restraint(code: str) -> list[bool] | None:
    """The six fixities of a GSA restraint text; ``None`` if it is not one."""
    c = code.strip().lower()
    if c in ("", "free"):
        return [False] * 6
    if c == "pin":
        return [True, True, True, False, False, False]
    if c == "fix":
        return [True] * 6
    f = [False] * 6
    for run in re.finditer(r"(x+|y+|z+)", c):
        a, n = "xyz".index(run.group(0)[0]), len(run.group(0))
        if n == 1:
            f[a] = True
        elif n == 2:
            f[a + 3] = True
        elif n == 3:
            f[a] = f[a + 3] = True
        else:
            return None
    if re.sub(r"[xyz]", "", c):
        return None
    return f


# -- writing -------------------------------------------------------------------------------
def write_gwa(model: Model, path: str) -> None:
    """Write ``model`` as GSA 10 text at ``path`` (tab-separated, UTF-8)."""
    text = dumps_gwa(model)
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write(text)


def dumps_gwa(model: Model) -> str:
    """The GWA text of ``model``; what GSA cannot hold is said by ``warnings.warn``."""
    ex.check_case_names(model)
    # GSA keeps the nodes' tags in their names
    ex.warn_dropped(model, CARRIER, ex.ANALYSIS_TABLES | {"nodes": {"id", "x", "y", "z", "tags"}})
    out: list[str] = [
        "! GSA 10 text file written by cellwall: SI units (N, m, Pa, kg)",
    ]
    out += [f"UNIT_DATA.1\t{k}\t{v}\t1" for k, v in UNITS.items()]

    specs, sec_index = ex.section_specs(model) if len(model.lines) else ([], np.zeros(0, int))
    mats = ex.materials(model, specs, CARRIER)
    for k, name in enumerate(mats.names):
        out.append(_mat_steel(k + 1, name, mats, k))
    for k, s in enumerate(specs):
        out.append(
            _section(k + 1, s, mats.index(s.material) + 1 if s.material in mats.names else 1)
        )

    sup = ex.supports(model, CARRIER)
    fixed, springs = ex.fixities(model, sup)
    spring_rows = np.flatnonzero(np.any(springs != 0, axis=1))
    spr_index = np.zeros(len(model.nodes), np.int64)
    if len(spring_rows):
        uniq, inv = np.unique(springs[spring_rows], axis=0, return_inverse=True)
        for k, row in enumerate(uniq):
            pairs = "\t".join(f"0\t{_num(v * KN)}" for v in row)
            out.append(f"PROP_SPR.4\t{k + 1}\tspring {k + 1}\tNO_RGB\tGENERAL\t{pairs}\t0")
        spr_index[spring_rows] = np.asarray(inv).ravel() + 1
    out += _nodes(model, fixed, spr_index)
    if len(model.lines):
        out += _elements(model, sec_index)
    out += _loads(model)
    out.append("END")
    return "\n".join(out) + "\n"


def _mat_steel(num: int, name: str, mats: ex.Materials, k: int) -> str:
    E = mats.E[k] * KN  # kN/m2 -> Pa
    G = mats.G[k] * KN
    rho = mats.density[k]
    fy = mats.fy[k] * 1e6 if np.isfinite(mats.fy[k]) else 0.0
    nu = round(E / (2 * G) - 1, 12) if G > 0 else 0.3
    alpha = 1.2e-5  # EN 1993-1-1 3.2.6: thermal expansion of steel
    curve = "MAT_CURVE_PARAM.3\t\t{}\t0.0018\t0.0018\t0.0018\t0.0018\t0.05\t0.05\t1\t1"
    fields = [
        "MAT_STEEL.3",
        str(num),
        "MAT.10",
        name,
        _num(E),
        _num(fy),
        _num(nu),
        _num(G),
        _num(rho),
        _num(alpha),
        "MAT_ANAL.1",
        name,
        "NO_RGB",
        "MAT_ELAS_ISO",
        "6",
        _num(E),
        _num(nu),
        _num(rho),
        _num(alpha),
        _num(G),
        "0",
        "0",
        "0",
        "0",
        "0",
        "0",
        "0",
        "0.05",
        curve.format("UNDEF"),
        curve.format("ELAS_PLAS"),
        "0",
        "Steel",
        _num(fy),
        "0",
        "0",
        "0",
    ]
    return "\t".join(fields)


def rhs_description(s: SectionSpec) -> str:
    """GSA's catalogue text of an RHS, ``STD RHS D B tw tf`` in mm, as GSA writes it:
    ``%`` between the fields and the unit named, ``STD%RHS(mm)%600%600%20%20``."""

    def mm(v: float) -> str | None:  # the shortest mm text read back (x 1e-3) as v exactly
        for text in (_num(round(v * 1000, 9)), _num(v * 1000)):
            if float(text) * 1e-3 == v:
                return text
        return None

    dims = [mm(s.D), mm(s.B), mm(s.t)]
    if None in dims:  # no mm text reads back exactly: GSA's metre form does
        return f"STD%RHS(m)%{_num(s.D)}%{_num(s.B)}%{_num(s.t)}%{_num(s.t)}"
    return f"STD%RHS(mm)%{dims[0]}%{dims[1]}%{dims[2]}%{dims[2]}"


def _section(num: int, s: SectionSpec, mat: int) -> str:
    if s.shape.upper() != "RHS":
        raise InputError(
            f"section {s.name}: only RHS sections can be written to GSA text (this one is "
            f"{s.shape!r})"
        )
    comp = (
        f"SECTION_COMP.4\t\t0\tSTEEL\t{mat}\t{rhs_description(s)}\t0\t0\t0\tNONE\t0\tNONE\t0"
        "\tSECTION_STEEL.2\t0\t1\t1\t1\t0.4\tNO_LOCK\tUNDEF\tUNDEF"
    )
    return (
        f"SECTION.7\t{num}\tNO_RGB\t{s.name}\t1D_GENERIC\t0\tCENTROID\t0\t0\t0\t1\t0\t0\t0\t0"
        f"\t1\t{comp}\t0\t0\tNO_ENVIRON"
    )


def _gsa_ids(ids: np.ndarray, what: str) -> None:
    bad = np.flatnonzero(np.asarray(ids) <= 0)
    if len(bad):
        raise InputError(f"{what} id {ids[bad[0]]}: GSA numbers must be positive")


def _nodes(model: Model, fixed: np.ndarray, spr: np.ndarray) -> list[str]:
    n = model.nodes
    _gsa_ids(n["id"], "node")
    tags = n["tags"].astype(str).tolist() if len(n) else []
    bad = [t for t in tags if "\t" in t or "\n" in t]
    if bad:
        raise InputError(f"node tag {bad[0]!r} holds a tab or newline, which GSA text cannot")
    ids = n["id"].tolist()
    x, y, z = (np.asarray(n[c], float).tolist() for c in "xyz")
    codes = [restraint_code(f) for f in fixed]
    out = []
    for k in range(len(n)):
        rec = f"NODE.3\t{ids[k]}\t{tags[k]}\tNO_RGB\t{_num(x[k])}\t{_num(y[k])}\t{_num(z[k])}"
        if spr[k]:
            rec += f"\t{codes[k]}\tGLOBAL\t0\t{spr[k]}"
        elif codes[k] != "free":
            rec += f"\t{codes[k]}"
        out.append(rec)
    return out


def _elements(model: Model, sec_index: np.ndarray) -> list[str]:
    lines = model.lines
    _gsa_ids(lines["id"], "line")
    axes = ex.line_axes(model)
    angle = ex.orientation_angles(model, axes)
    rel = ex.releases(model, CARRIER)
    ids, i, j = (lines[c].tolist() for c in ("id", "i", "j"))
    prop = (sec_index + 1).tolist()
    out = []
    for k in range(len(lines)):
        rls = "NO_RLS"
        if rel is not None and rel[k].any():
            r = ["".join("R" if b else "F" for b in rel[k, e]) for e in (0, 1)]
            rls = f"RLS\t{r[0]}\t{r[1]}"
        out.append(
            f"EL.4\t{ids[k]}\t\tNO_RGB\tBEAM\t{prop[k]}\t1\t{i[k]}\t{j[k]}\t0\t{_num(angle[k])}"
            f"\t{rls}\t0\t0\t0\t0"
        )
    return out


def _case_numbers(model: Model) -> tuple[list[str], dict[str, int]]:
    t = ex.case_table(model)
    names = t["name"].astype(str).tolist()
    return names, {c: k + 1 for k, c in enumerate(names)}


def _loads(model: Model) -> list[str]:
    out: list[str] = []
    t = ex.case_table(model)
    names, num = _case_numbers(model)
    kinds = t["kind"].astype(str).tolist() if len(t) else []
    titles = t["title"].astype(str).tolist() if "title" in t else [""] * len(names)
    renamed = 0
    for k, c in enumerate(names):
        gtype = KIND_TO_TYPE.get(kinds[k].lower(), "LC_UNDEF")
        if gtype == "LC_UNDEF" and kinds[k].lower() not in ("", "-", "undefined"):
            ex.warn(CARRIER, f"case {c}: kind {kinds[k]!r} has no GSA load type; LC_UNDEF")
        title = titles[k]
        if c != f"L{k + 1}":  # GSA calls its cases L1, L2, ...: keep the name in the title
            title = f"{c}: {title}" if title else f"{c}:"
            renamed += 1
        if "\t" in title:
            raise InputError(f"case {c}: its title holds a tab, which GSA text cannot")
        out.append(f"LOAD_TITLE.2\t{k + 1}\t{title}\t{gtype}\t1\t~\tNONE\tINC_BOTH\t")
    if renamed:
        ex.warn(
            CARRIER,
            f"{renamed} case names are not GSA's L1, L2, ...: GSA numbers them; each name is "
            f"kept at the start of its title ('name: title')",
        )
    loads = model.tables.get("loads")
    if loads is not None and len(loads):
        model.node_index(loads["node"])
        cols = ("fx", "fy", "fz", "mx", "my", "mz")
        vals = np.column_stack([np.asarray(loads[c], float) for c in cols]) * KN
        cases = loads["case"].astype(str).tolist()
        nodes = loads["node"].tolist()
        for r, d in zip(*np.nonzero(vals), strict=True):
            out.append(
                f"LOAD_NODE.2\t\t{nodes[r]}\t{num[cases[r]]}\tGLOBAL\t{DIRS[d]}\t{_num(vals[r, d])}"
            )
    ll = model.tables.get("line_loads")
    if ll is not None and len(ll):
        rows, ok = lookup(model.lines["id"], ll["line"])
        if not ok.all():
            raise InputError(f"line_loads names unknown line {np.asarray(ll['line'])[~ok][0]}")
        vals = np.column_stack([np.asarray(ll[c], float) for c in ("wx", "wy", "wz")]) * KN
        cases = ll["case"].astype(str).tolist()
        lids = ll["line"].tolist()
        axes = ll["axes"].astype(str).tolist()
        bad = [r for r, a in enumerate(axes) if a not in ("global", "local")]
        if bad:
            raise InputError(f"line_loads row {bad[0] + 1}: axes must be global or local")
        for r, d in zip(*np.nonzero(vals), strict=True):
            out.append(
                f"LOAD_BEAM_UDL.2\t\t{lids[r]}\t{num[cases[r]]}\t{axes[r].upper()}\tNO"
                f"\t{DIRS[d]}\t{_num(vals[r, d])}"
            )
    g = model.tables.get("gravity")
    if g is not None and len(g):
        for r in range(len(g)):
            c = str(g["case"][r])
            gx, gy, gz = (_num(float(g[a][r])) for a in ("gx", "gy", "gz"))
            out.append(f"LOAD_GRAVITY.3\t\tall\tall\t{num[c]}\t{gx}\t{gy}\t{gz}")
    if not names:
        return out
    out.append(
        "TASK.2\t1\tstatic\t0\tGSS\tSTATIC\t1\t0\t128\tSELF\tnone\tnone\tDRCMEFNSBUT\tNONE"
        "\tFATAL\tNONE\tNONE\tRAFT_LO\tRESID_NO\t0\t1\t0\t1000000"
    )
    combos = ex.combinations(model)
    buckle = buckling_cases(model, names, combos)
    if buckle:
        out.append(
            f"TASK.2\t2\tbuckling\t0\tGSS\tBUCKLING\t{BUCKLING_MODES}\t0\t128\tSELF\tnone\tnone"
            "\tDRCMEFNSBUT\tNONE\tFATAL\tNONE\tNONE\tRAFT_LO\tRESID_NO\t0\t1\t0\t1000000"
        )
    for k, c in enumerate(names):
        out.append(f"ANAL.1\t{k + 1}\t{c}\t1\tL{k + 1}")
    for k, (name, terms) in enumerate(combos.items()):
        if "\t" in name:
            raise InputError(f"combination {name!r} holds a tab, which GSA text cannot")
        desc = " + ".join(f"{_num(f)}A{num[c]}" for c, f in terms)
        out.append(f"COMBINATION.1\t{k + 1}\t{name}\t{desc}")
    for k, name in enumerate(buckle):
        terms = combos.get(name, [(name, 1.0)])
        desc = " + ".join(f"{_num(f)}L{num[c]}" for c, f in terms)
        out.append(f"ANAL.1\t{len(names) + k + 1}\tbuckling {name}\t2\t{desc}")
    return out


def buckling_cases(model: Model, cases: list[str], combos: dict) -> list[str]:
    """The cases and combinations given a buckling analysis, as ``cw-solve`` chooses them:
    those of the model's ``buckling`` table (a solved model), else ``ULS`` if there is one."""
    t = model.tables.get("buckling")
    if t is not None and len(t):
        known = set(cases) | set(combos)
        return [c for c in dict.fromkeys(t["case"].astype(str).tolist()) if c in known]
    return ["ULS"] if "ULS" in combos else []


# -- reading -------------------------------------------------------------------------------
class _Rec:
    __slots__ = ("key", "version", "f", "line")

    def __init__(self, key: str, version: int, f: list[str], line: int):
        self.key, self.version, self.f, self.line = key, version, f, line


# minimum field count (after the keyword) of each record read, with the field names
MIN_FIELDS = {
    "UNIT_DATA": ("option", "name", "factor"),
    "NODE": ("num", "name", "colour", "x", "y", "z"),
    "EL": ("num", "name", "colour", "type", "prop", "group", "topo_1", "topo_2"),
    "SECTION": ("ref", "colour", "name", "memb"),
    "MAT_STEEL": ("num", "MAT", "name", "E", "f", "nu", "G", "rho"),
    "PROP_SPR": ("num", "name", "colour", "type"),
    "LOAD_TITLE": ("case", "title", "type"),
    "LOAD_NODE": ("name", "list", "case", "axis", "dir", "value"),
    "LOAD_BEAM_UDL": ("name", "list", "case", "axis", "proj", "dir", "value"),
    "LOAD_GRAVITY": ("name", "elemlist", "nodelist", "case", "x", "y", "z"),
    "ANAL": ("case", "name", "task", "desc"),
    "COMBINATION": ("case", "name", "desc"),
    "TASK": ("task", "name"),
}


def read_gwa(path: str) -> Model:
    """Read a GSA text file (the subset :func:`write_gwa` writes) into a model."""
    try:
        raw = Path(path).read_bytes()
    except OSError as e:
        raise InputError(f"cannot read: {e.strerror or e}", path) from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    return loads_gwa(text, path)


def _split(text: str, source: str) -> list[_Rec]:
    recs: list[_Rec] = []
    seen_record = False
    for n, line in enumerate(text.splitlines(), start=1):
        s = line.rstrip("\r\n")
        if not s.strip() or s.lstrip().startswith("!"):
            continue
        f = s.split("\t")
        if f[0] in ("SET", "SET_AT"):  # records as GSA's COM interface writes them
            f = f[2:] if f[0] == "SET_AT" else f[1:]
        head = f[0].split(":", 1)[0].strip()
        if head == "END":
            break
        m = re.fullmatch(r"([A-Z][A-Z0-9_]*)(?:\.(\d+))?", head)
        if m is None:
            what = "binary data" if "\x00" in s else repr(head[:40])
            raise InputError(
                f"not a GSA text record ({what} where a keyword like NODE.3 is expected)",
                source,
                n,
            )
        seen_record = True
        recs.append(_Rec(m.group(1), int(m.group(2) or 0), f[1:], n))
    if not seen_record:
        raise InputError("no GSA records (an empty or non-GWA file)", source)
    return recs


def _check(r: _Rec, source: str) -> None:
    want = VERSIONS[r.key]
    if r.version != want:
        got = f"{r.key}.{r.version}" if r.version else f"{r.key} without a version"
        raise InputError(f"{got} is not read (this reader knows {r.key}.{want})", source, r.line)
    need = MIN_FIELDS[r.key]
    if len(r.f) < len(need):
        raise InputError(
            f"{r.key}.{r.version} record has {len(r.f)} fields after the keyword, needs "
            f"{len(need)} ({' | '.join(need)}): truncated?",
            source,
            r.line,
        )


def _float(v: str, what: str, r: _Rec, source: str) -> float:
    try:
        x = float(v)
    except ValueError:
        raise InputError(f"{r.key}: {what} must be a number, got {v!r}", source, r.line) from None
    if not np.isfinite(x):
        raise InputError(f"{r.key}: {what} must be finite, got {v!r}", source, r.line)
    return x


def _int(v: str, what: str, r: _Rec, source: str) -> int:
    try:
        return int(v)
    except ValueError:
        raise InputError(f"{r.key}: {what} must be an integer, got {v!r}", source, r.line) from None


def _id_list(text: str, r: _Rec, source: str) -> list[int]:
    """A GSA list of numbers: ``1 2 5 to 9``; ``all`` is refused here."""
    toks = text.split()
    out: list[int] = []
    k = 0
    while k < len(toks):
        t = toks[k]
        if k + 2 < len(toks) and toks[k + 1].lower() == "to":
            a, b = _int(t, "list", r, source), _int(toks[k + 2], "list", r, source)
            out += list(range(a, b + 1))
            k += 3
            continue
        out.append(_int(t, "list", r, source))
        k += 1
    return out


def loads_gwa(text: str, source: str = "<gwa>") -> Model:
    """Parse GWA ``text``; ``source`` names it in errors."""
    recs = _split(text, source)
    skipped: dict[str, int] = {}
    by: dict[str, list[_Rec]] = {}
    for r in recs:
        if r.key not in VERSIONS:
            skipped[r.key] = skipped.get(r.key, 0) + 1
            continue
        _check(r, source)
        by.setdefault(r.key, []).append(r)
    if skipped:
        keys = ", ".join(f"{k} ({n})" for k, n in sorted(skipped.items()))
        ex.warn(CARRIER, f"{sum(skipped.values())} records not read: {keys}")

    u = {k: v[UNITS[k]] for k, v in READ_UNITS.items()}  # GSA's default: SI
    for r in by.get("UNIT_DATA", []):
        opt, name = r.f[0].strip().upper(), r.f[1].strip()
        if opt in READ_UNITS:
            if name not in READ_UNITS[opt]:
                raise InputError(
                    f"UNIT_DATA {opt} is {name!r}, which this reader does not know "
                    f"(it knows {', '.join(READ_UNITS[opt])})",
                    source,
                    r.line,
                )
            u[opt] = READ_UNITS[opt][name]

    tables: dict[str, Table] = {}
    mats = _read_materials(by.get("MAT_STEEL", []), source, u)
    if mats is not None:
        tables["materials"] = mats
    sec_names, sec_tab = _read_sections(by.get("SECTION", []), mats, source)
    springs = _read_springs(by.get("PROP_SPR", []), source, u)
    nodes, supports = _read_nodes(by.get("NODE", []), springs, source, u)
    tables["nodes"] = nodes
    if by.get("EL"):
        tables["lines"] = _read_elements(by["EL"], nodes, sec_names, source, tables)
    if sec_tab is not None:
        tables["sections"] = sec_tab
    if supports is not None:
        tables["supports"] = supports
    _read_loads(by, tables, source, u)
    model = Model(tables)
    from ._convert import require_consistent

    return require_consistent(model, lambda table, row: (source, None))


def _read_materials(recs: list[_Rec], source: str, u: dict[str, float]) -> Table | None:
    if not recs:
        return None
    names, E, G, rho, fy = [], [], [], [], []
    for r in recs:
        f = r.f
        if f[1] != "MAT.10":
            raise InputError(
                f"MAT_STEEL.3 embeds {f[1]!r}; this reader knows MAT.10", source, r.line
            )
        names.append(f[2])
        S = u["STRESS"]
        E.append(_float(f[3], "E", r, source) * S)
        G.append(_float(f[6], "G", r, source) * S)
        rho.append(_float(f[7], "rho", r, source) * u["MASS"] / u["LENGTH"] ** 3)
        fy.append(_float(f[-4], "fy", r, source) * S / 1e3 if len(f) > 12 else np.nan)
    return Table(
        {
            "name": np.array(names, str),
            "E": np.array(E),
            "G": np.array(G),
            "density": np.array(rho),
            "fy": np.array(fy),
        }
    )


_STD = re.compile(r"^STD[ %]+RHS(?:\((mm|cm|m)\))?[ %]+(.+)$", re.I)


def parse_rhs_description(desc: str) -> tuple[float, float, float] | None:
    """``STD RHS D B tw tf`` (mm unless ``RHS(m)``/``RHS(cm)``) -> D, B, t in m."""
    m = _STD.match(desc.strip())
    if not m:
        return None
    scale = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}[(m.group(1) or "mm").lower()]
    parts = re.split(r"[ %]+", m.group(2).strip())
    if len(parts) != 4:
        return None
    try:
        D, B, tw, tf = (float(p) * scale for p in parts)
    except ValueError:
        return None
    if abs(tw - tf) > 1e-12 * max(tw, tf):
        raise ValueError(f"web and flange thicknesses differ ({parts[2]} and {parts[3]})")
    return D, B, tw


def _read_sections(
    recs: list[_Rec], mats: Table | None, source: str
) -> tuple[dict[int, str], Table | None]:
    if not recs:
        return {}, None
    mat_names = mats["name"].astype(str).tolist() if mats is not None else ["steel"]
    num_to_name: dict[int, str] = {}
    rows = {"name": [], "shape": [], "D": [], "B": [], "t": [], "material": []}
    for r in recs:
        ref = _int(r.f[0], "ref", r, source)
        name = r.f[2]
        try:
            k = r.f.index("SECTION_COMP.4")
        except ValueError:
            raise InputError(
                "SECTION.7 without a SECTION_COMP.4 component", source, r.line
            ) from None
        comp = r.f[k + 1 :]
        if len(comp) < 5:
            raise InputError("SECTION_COMP.4 is truncated", source, r.line)
        desc = comp[4]
        try:
            dims = parse_rhs_description(desc)
        except ValueError as e:
            raise InputError(f"section {name}: {e}", source, r.line) from None
        if dims is None:
            raise InputError(
                f"section {name}: {desc!r} is not an RHS catalogue text STD RHS D B t t",
                source,
                r.line,
            )
        mref = _int(comp[3], "matRef", r, source)
        if not 1 <= mref <= len(mat_names):
            raise InputError(
                f"section {name} names material {mref}, which the file lacks", source, r.line
            )
        name = name or rhs_name(dims[0], dims[2], dims[1])
        num_to_name[ref] = name
        for key, v in zip(("D", "B", "t"), dims, strict=True):
            rows[key].append(v)
        rows["name"].append(name)
        rows["shape"].append("RHS")
        rows["material"].append(mat_names[mref - 1])
    t = Table({k: np.array(v, float if k in "DBt" else str) for k, v in rows.items()})
    return num_to_name, t


def _read_springs(recs: list[_Rec], source: str, u: dict[str, float]) -> dict[int, np.ndarray]:
    out = {}
    for r in recs:
        if r.f[3].upper() != "GENERAL":
            raise InputError(
                f"PROP_SPR.4 of type {r.f[3]!r}: this reader knows GENERAL springs",
                source,
                r.line,
            )
        if len(r.f) < 16:
            raise InputError("PROP_SPR.4 GENERAL record is truncated", source, r.line)
        F, L = u["FORCE"], u["LENGTH"]
        scale = [F / L] * 3 + [F * L] * 3  # kN/m, kNm/rad
        k = [_float(r.f[5 + 2 * d], "stiffness", r, source) * scale[d] for d in range(6)]
        out[_int(r.f[0], "num", r, source)] = np.array(k)
    return out


def _read_nodes(
    recs: list[_Rec], springs: dict[int, np.ndarray], source: str, u: dict[str, float]
) -> tuple[Table, Table | None]:
    n = len(recs)
    ids = np.zeros(n, np.int64)
    xyz = np.zeros((n, 3))
    tags = []
    fixed = np.zeros((n, 6), bool)
    k6 = np.zeros((n, 6))
    for k, r in enumerate(recs):
        ids[k] = _int(r.f[0], "num", r, source)
        tags.append(r.f[1])
        xyz[k] = [_float(r.f[3 + a], "xyz"[a], r, source) * u["LENGTH"] for a in range(3)]
        if len(r.f) > 6:
            f = parse_restraint(r.f[6])
            if f is None:
                raise InputError(f"NODE.3: restraint {r.f[6]!r} is not GSA's", source, r.line)
            fixed[k] = f
        if len(r.f) > 7 and r.f[7].strip().upper() not in ("", "GLOBAL"):
            raise InputError(
                f"NODE.3: axis {r.f[7]!r}; this reader knows GLOBAL node axes", source, r.line
            )
        if len(r.f) > 9 and r.f[9].strip() not in ("", "0"):
            s = _int(r.f[9], "spring property", r, source)
            if s not in springs:
                raise InputError(
                    f"NODE.3 names spring property {s}, not in the file", source, r.line
                )
            k6[k] = springs[s]
    nodes = Table(
        {
            "id": ids,
            "x": xyz[:, 0],
            "y": xyz[:, 1],
            "z": xyz[:, 2],
            "tags": np.array(tags, str) if tags else np.zeros(0, "<U1"),
        }
    )
    rows = np.flatnonzero(fixed.any(axis=1) | (k6 != 0).any(axis=1))
    if not len(rows):
        return nodes, None
    sup = Table(
        {
            "node": ids[rows],
            "dofs": np.array(["".join("1" if b else "0" for b in fixed[r]) for r in rows], str),
        }
    )
    if (k6 != 0).any():
        for d, c in enumerate(ex.SPRING_COLUMNS):
            sup[c] = k6[rows, d]
    return nodes, sup


def _read_elements(
    recs: list[_Rec], nodes: Table, sec_names: dict[int, str], source: str, tables: dict
) -> Table:
    m = len(recs)
    ids = np.zeros(m, np.int64)
    ij = np.zeros((m, 2), np.int64)
    section = []
    angle = np.zeros(m)
    onode = np.zeros(m, np.int64)
    rel = np.zeros((m, 2, 6), bool)
    for k, r in enumerate(recs):
        f = r.f
        ids[k] = _int(f[0], "num", r, source)
        if f[3].upper() != "BEAM":
            raise InputError(
                f"EL.4 element {f[0]} of type {f[3]!r}: this reader knows BEAM elements",
                source,
                r.line,
            )
        prop = _int(f[4], "prop", r, source)
        if sec_names and prop not in sec_names:
            raise InputError(
                f"EL.4 element {f[0]} names section {prop}, not in the file", source, r.line
            )
        section.append(sec_names.get(prop, "-"))
        ij[k] = [_int(f[6], "topo", r, source), _int(f[7], "topo", r, source)]
        if len(f) > 8 and f[8].strip():
            onode[k] = _int(f[8], "orient_node", r, source)
        if len(f) > 9 and f[9].strip():
            angle[k] = _float(f[9], "orient_angle", r, source)
        if len(f) > 10 and f[10].strip().upper() == "RLS":
            if len(f) < 13:
                raise InputError("EL.4 release fields are truncated", source, r.line)
            for e in (0, 1):
                code = f[11 + e].strip().upper()
                if len(code) != 6 or set(code) - {"F", "R"}:
                    raise InputError(
                        f"EL.4 release {code!r}: this reader knows six F/R flags", source, r.line
                    )
                rel[k, e] = [ch == "R" for ch in code]
    lines = Table({"id": ids, "i": ij[:, 0], "j": ij[:, 1], "section": np.array(section, str)})
    # local y of each element from GSA's axes: orientation node, then the angle
    from cellwall.fe.axes import local_axes

    xyz = np.column_stack([nodes["x"], nodes["y"], nodes["z"]])
    rows, ok = lookup(nodes["id"], ij)
    if not ok.all():
        k = int(np.flatnonzero(~ok.all(axis=1))[0])
        raise InputError(
            f"EL.4 element {ids[k]} names node {ij[k][~ok[k]][0]}, not in the file",
            source,
            recs[k].line,
        )
    orient = np.full((m, 3), np.nan)
    has = onode > 0
    if has.any():
        orow, ook = lookup(nodes["id"], onode[has])
        if not ook.all():
            k = int(np.flatnonzero(has)[~ook][0])
            raise InputError(
                f"EL.4 orientation node {onode[k]} not in the file", source, recs[k].line
            )
        orient[has] = xyz[orow] - xyz[rows[has, 0]]
    try:
        axes = local_axes(xyz, rows, orientation=orient, angle_deg=angle)
    except ValueError as e:
        raise InputError(f"element axes: {e}", source) from None
    for a, c in enumerate(("vx", "vy", "vz")):
        lines[c] = axes[:, 1, a]
    rt = ex.releases_table(rel, ids)
    if rt is not None:
        tables["releases"] = rt
    return lines


def _read_loads(
    by: dict[str, list[_Rec]], tables: dict[str, Table], source: str, u: dict[str, float]
) -> None:
    F, L = u["FORCE"], u["LENGTH"]
    titles = by.get("LOAD_TITLE", [])
    case_of: dict[int, str] = {}
    names, kinds, ttl = [], [], []
    for r in titles:
        num = _int(r.f[0], "case", r, source)
        title = r.f[1]
        m = re.match(r"^(\S+):\s?(.*)$", title)
        name, title = (m.group(1), m.group(2)) if m else (f"L{num}", title)
        case_of[num] = name
        names.append(name)
        kinds.append(TYPE_TO_KIND.get(r.f[2].strip().upper(), "undefined"))
        ttl.append(title)
    if names:
        tables["cases"] = ex.cases_from(names, kinds, ttl)

    def case(r: _Rec, field: str) -> str:
        c = _int(field, "case", r, source)
        if c not in case_of:
            case_of[c] = f"L{c}"
            names.append(f"L{c}")
            kinds.append("undefined")
            ttl.append("")
            tables["cases"] = Table(
                {
                    "name": np.array(names, str),
                    "kind": np.array(kinds, str),
                    "title": np.array(ttl, str),
                }
            )
        return case_of[c]

    acc: dict[tuple[str, int], np.ndarray] = {}
    for r in by.get("LOAD_NODE", []):
        if r.f[3].strip().upper() != "GLOBAL":
            raise InputError(f"LOAD_NODE.2 axis {r.f[3]!r}: only GLOBAL is read", source, r.line)
        d = r.f[4].strip().upper()
        if d not in DIRS:
            raise InputError(f"LOAD_NODE.2 direction {d!r} is not one of {DIRS}", source, r.line)
        v = _float(r.f[5], "value", r, source) * (F if d in DIRS[:3] else F * L)
        c = case(r, r.f[2])
        if r.f[1].strip().lower() == "all":
            raise InputError("LOAD_NODE.2 on 'all' nodes is not read", source, r.line)
        for node in _id_list(r.f[1], r, source):
            a = acc.setdefault((c, node), np.zeros(6))
            a[DIRS.index(d)] += v
    if acc:
        keys = list(acc)
        vals = np.array([acc[k] for k in keys])
        t = Table(
            {"case": np.array([k[0] for k in keys], str), "node": np.array([k[1] for k in keys])}
        )
        for d, col in enumerate(("fx", "fy", "fz", "mx", "my", "mz")):
            t[col] = vals[:, d]
        tables["loads"] = t

    lacc: dict[tuple[str, int, str], np.ndarray] = {}
    for r in by.get("LOAD_BEAM_UDL", []):
        axis = r.f[3].strip().upper()
        if axis not in ("GLOBAL", "LOCAL"):
            raise InputError(f"LOAD_BEAM_UDL.2 axis {axis!r}: GLOBAL or LOCAL", source, r.line)
        if r.f[4].strip().upper() not in ("NO", ""):
            raise InputError("LOAD_BEAM_UDL.2: projected loads are not read", source, r.line)
        d = r.f[5].strip().upper()
        if d not in DIRS[:3]:
            raise InputError(f"LOAD_BEAM_UDL.2 direction {d!r}: X, Y or Z", source, r.line)
        v = _float(r.f[6], "value", r, source) * F / L
        c = case(r, r.f[2])
        for line in _id_list(r.f[1], r, source):
            a = lacc.setdefault((c, line, axis.lower()), np.zeros(3))
            a[DIRS.index(d)] += v
    if lacc:
        keys = list(lacc)
        vals = np.array([lacc[k] for k in keys])
        tables["line_loads"] = Table(
            {
                "case": np.array([k[0] for k in keys], str),
                "line": np.array([k[1] for k in keys]),
                "wx": vals[:, 0],
                "wy": vals[:, 1],
                "wz": vals[:, 2],
                "axes": np.array([k[2] for k in keys], str),
            }
        )
    grows = []
    for r in by.get("LOAD_GRAVITY", []):
        if r.f[1].strip().lower() != "all":
            raise InputError(
                "LOAD_GRAVITY.3 on a list of elements: only 'all' is read", source, r.line
            )
        g = [_float(r.f[4 + a], "xyz"[a], r, source) for a in range(3)]
        grows.append((case(r, r.f[3]), *g))
    if grows:
        tables["gravity"] = Table(
            {
                "case": np.array([g[0] for g in grows], str),
                "gx": np.array([g[1] for g in grows]),
                "gy": np.array([g[2] for g in grows]),
                "gz": np.array([g[3] for g in grows]),
            }
        )
    # analysis cases of the static task that are one load case: A<k> -> that case
    static_tasks = {
        _int(r.f[0], "task", r, source)
        for r in by.get("TASK", [])
        if len(r.f) > 4 and r.f[4].strip().upper() == "STATIC"
    } or {1}
    a_case: dict[int, str] = {}
    for r in by.get("ANAL", []):
        if _int(r.f[2], "task", r, source) not in static_tasks:
            continue
        m = re.fullmatch(r"\s*L(\d+)\s*", r.f[3])
        if m:
            a_case[_int(r.f[0], "case", r, source)] = case(r, m.group(1))
    rows = []
    for r in by.get("COMBINATION", []):
        name = r.f[1] or f"C{r.f[0]}"
        desc = r.f[2].replace(" ", "")
        if not desc:
            raise InputError("COMBINATION.1 with an empty description", source, r.line)
        for term in re.split(r"\+(?=[-\d.]*[AL]\d)", desc):
            m = re.fullmatch(r"([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)?\*?([AL])(\d+)", term)
            if m is None:
                raise InputError(
                    f"COMBINATION.1 term {term!r}: this reader knows 'factor A<n>' terms",
                    source,
                    r.line,
                )
            f = float(m.group(1)) if m.group(1) not in (None, "", "+", "-") else 1.0
            if m.group(1) == "-":
                f = -1.0
            n = int(m.group(3))
            if m.group(2) == "A":
                if n not in a_case:
                    raise InputError(
                        f"COMBINATION.1 names analysis case A{n}, which is not a static "
                        f"analysis of one load case",
                        source,
                        r.line,
                    )
                c = a_case[n]
            else:
                c = case(r, str(n))
            rows.append((name, c, f))
    if rows:
        tables["combinations"] = Table(
            {
                "name": np.array([x[0] for x in rows], str),
                "case": np.array([x[1] for x in rows], str),
                "factor": np.array([x[2] for x in rows]),
            }
        )
