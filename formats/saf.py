"""SAF, the Structural Analysis Format (saf.guide, version 2.2.0): an Excel workbook.

Each SAF object is a sheet of its exact name, one row per item, the columns named as the
SAF tables define them, units in the header (metric: ``Coordinate X [m]``,
``E modulus [MPa]``, ``Value [kN]``, ``Stiffness X [MN/m]``). Written here:

``Model`` (SAF version, Z vertical, LCS of cross-section ZYX, metric),
``StructuralMaterial``, ``StructuralCrossSection`` (parametric ``Box``),
``StructuralPointConnection``, ``StructuralCurveMember`` (local axes ``y by vector``),
``StructuralPointSupport``, ``StructuralLoadGroup``, ``StructuralLoadCase``,
``StructuralLoadCombination``, ``StructuralPointAction``, ``StructuralCurveAction``.

The model's units are m, kN, kN/m2; SAF's metric units are m, kN, MPa, MN/m, mm for
section parameters.
"""

from __future__ import annotations

import re
import uuid

import numpy as np

from . import _exchange as ex
from .errors import InputError
from .model import Model, Table, lookup
from .sections import SectionSpec

CARRIER = "saf"
SAF_VERSION = "2.2.0"
SHEETS = {
    # sheet: [(column header, required on reading)]
    "StructuralMaterial": [
        ("Name", True),
        ("Type", True),
        ("Subtype", False),
        ("Quality", True),
        ("Unit mass [kg/m3]", False),
        ("E modulus [MPa]", False),
        ("G modulus [MPa]", False),
        ("Poisson Coefficient", False),
        ("Thermal expansion [1/K]", False),
        ("Id", False),
    ],
    "StructuralCrossSection": [
        ("Name", True),
        ("Material", True),
        ("Cross-section type", True),
        ("Shape", True),
        ("Parameters [mm]", True),
        ("A [m2]", False),
        ("Iy [m4]", False),
        ("Iz [m4]", False),
        ("It [m4]", False),
        ("Id", False),
    ],
    "StructuralPointConnection": [
        ("Name", True),
        ("Coordinate X [m]", True),
        ("Coordinate Y [m]", True),
        ("Coordinate Z [m]", True),
        ("Id", False),
    ],
    "StructuralCurveMember": [
        ("Name", True),
        ("Type", False),
        ("Cross section", True),
        ("Nodes", True),
        ("Segments", True),
        ("Length [m]", False),
        ("LCS", True),
        ("LCS Rotation [deg]", True),
        ("Coordinate X [m]", True),
        ("Coordinate Y [m]", True),
        ("Coordinate Z [m]", True),
        ("System line", True),
        ("Analysis Y Eccentricity of Beg Node [mm]", False),
        ("Analysis Z Eccentricity of Beg Node [mm]", False),
        ("Analysis Y Eccentricity of End Node [mm]", False),
        ("Analysis Z Eccentricity of End Node [mm]", False),
        ("Behaviour in analysis", True),
        ("Id", False),
    ],
    "StructuralPointSupport": [
        ("Name", True),
        ("Type", False),
        ("Boundary condition", True),
        ("Node", True),
        ("ux", True),
        ("uy", True),
        ("uz", True),
        ("fix", True),
        ("fiy", True),
        ("fiz", True),
        ("Stiffness X [MN/m]", False),
        ("Stiffness Y [MN/m]", False),
        ("Stiffness Z [MN/m]", False),
        ("Stiffness Fix [MNm/rad]", False),
        ("Stiffness Fiy [MNm/rad]", False),
        ("Stiffness Fiz [MNm/rad]", False),
        ("Id", False),
    ],
    "StructuralLoadGroup": [
        ("Name", True),
        ("Load group type", True),
        ("Relation", True),
        ("Load type", False),
        ("Id", False),
    ],
    "StructuralLoadCase": [
        ("Name", True),
        ("Description", False),
        ("Action type", True),
        ("Load group", True),
        ("Load type", True),
        ("Duration", False),
        ("Id", False),
    ],
    "StructuralLoadCombination": [
        ("Name", True),
        ("Description", False),
        ("Category", True),
        ("Type", False),
        ("Id", False),
    ],
    "StructuralPointAction": [
        ("Name", True),
        ("Type", False),
        ("Direction", True),
        ("Force action", True),
        ("Reference node", True),
        ("Value [kN]", True),
        ("Load case", True),
        ("Coordinate system", True),
        ("Id", False),
    ],
    "StructuralCurveAction": [
        ("Name", True),
        ("Type", False),
        ("Force action", True),
        ("Distribution", True),
        ("Direction", True),
        ("Value 1 [kN/m]", True),
        ("Member", True),
        ("Load case", True),
        ("Coordinate system", True),
        ("Location", True),
        ("Coordinate definition", True),
        ("Origin", True),
        ("Extent", True),
        ("Start point [m]", True),
        ("End point [m]", True),
        ("Eccentricity ey [mm]", True),
        ("Eccentricity ez [mm]", True),
        ("Id", False),
    ],
}
# sheets a file must have to be read (the loads may be absent)
REQUIRED_SHEETS = (
    "StructuralMaterial",
    "StructuralCrossSection",
    "StructuralPointConnection",
    "StructuralCurveMember",
)
MODEL_ROWS = [
    ("Name", "cellwall wall"),
    ("Source application", "cellwall"),
    ("SAF Version", SAF_VERSION),
    ("Global coordinate system", "Z vertical"),
    ("LCS of cross-section", "ZYX"),
    ("System of units", "Metric"),
    ("National code", "EC-Standard-EN"),
]
KN_PER_MPA = 1000.0  # kN/m2 per MPa
ACTION = {  # case kind -> (action type, load group type, load case load type, group load type)
    "dead": ("Permanent", "Permanent", "Others", None),
    "live": ("Variable", "Variable", "Static", "Imposed"),
    "imposed": ("Variable", "Variable", "Static", "Imposed"),
    "wind": ("Variable", "Variable", "Wind", "Wind"),
    "snow": ("Variable", "Variable", "Snow", "Snow"),
    "temperature": ("Variable", "Variable", "Temperature", "Temperature"),
    "accidental": ("Accidental", "Accidental", "Others", None),
}
FIX = ("ux", "uy", "uz", "fix", "fiy", "fiz")
STIFF = (
    "Stiffness X [MN/m]",
    "Stiffness Y [MN/m]",
    "Stiffness Z [MN/m]",
    "Stiffness Fix [MNm/rad]",
    "Stiffness Fiy [MNm/rad]",
    "Stiffness Fiz [MNm/rad]",
)


def _uid(*parts) -> str:
    """A stable unique id (same model, same ids: files diff cleanly)."""
    return str(uuid.uuid5(uuid.NAMESPACE_URL, "cellwall:" + ":".join(map(str, parts))))


def box_parameters(s: SectionSpec) -> str:
    """SAF's parametric ``Box``: ``A; tha; B; thb1; thb2`` in mm (A along y, B along z)."""

    def mm(v: float) -> str:  # the shortest mm text the reader (x / 1000) takes back as v
        x = v * 1000
        near = [round(x, 9), x, *(np.nextafter(x, d * np.inf) for d in (1, -1))]
        for r in near:
            text = str(int(r)) if float(r).is_integer() else repr(float(r))
            if float(text) / 1000 == v:
                return text
        return repr(x)

    return "; ".join(mm(v) for v in (s.B, s.t, s.D, s.t, s.t))


def quality(fy: float, name: str) -> str:
    return f"S{fy:g}" if np.isfinite(fy) else name


# -- writing -------------------------------------------------------------------------------
def write_saf(model: Model, path: str) -> None:
    """Write ``model`` as a SAF workbook at ``path`` (through :mod:`formats.workbook`:
    floats with all their digits, text as text)."""
    from .workbook import Column, Sheet, write_tables

    first, rest = MODEL_ROWS[0], MODEL_ROWS[1:]
    out = [Sheet("Model", [Column(first[k], [r[k] for r in rest]) for k in range(2)], False)]
    for name, (header, rows) in saf_sheets(model).items():
        out.append(Sheet(name, [Column(h, [r[k] for r in rows]) for k, h in enumerate(header)]))
    write_tables(path, out, "the SAF workbook")


def saf_sheets(model: Model) -> dict[str, tuple[list[str], list[list]]]:
    """The SAF sheets of ``model``: name -> (header, rows). Warns about what SAF lacks."""
    ex.check_case_names(model)
    ex.warn_dropped(model, CARRIER, ex.ANALYSIS_TABLES)  # moments and releases: said below
    out: dict[str, tuple[list[str], list[list]]] = {}

    def header(sheet: str, extra: list[str] | None = None) -> list[str]:
        return [c for c, _ in SHEETS[sheet]] + (extra or [])

    specs, sec_index = ex.section_specs(model) if len(model.lines) else ([], np.zeros(0, int))
    mats = ex.materials(model, specs, CARRIER)
    rows = []
    for k, name in enumerate(mats.names):
        E, G = mats.E[k] / KN_PER_MPA, mats.G[k] / KN_PER_MPA
        rows.append(
            [
                name,
                "Steel",
                None,
                quality(mats.fy[k], name),
                float(mats.density[k]),
                float(E),
                float(G),
                round(float(E / (2 * G) - 1), 12),
                1.2e-5,
                _uid("material", name),
            ]
        )
    out["StructuralMaterial"] = (header("StructuralMaterial"), rows)

    rows = []
    for s in specs:
        if s.shape.upper() != "RHS":
            raise InputError(f"section {s.name}: only RHS sections can be written to SAF")
        f = s.to_fe()
        rows.append(
            [
                s.name,
                s.material if s.material in mats.names else mats.names[0],
                "Parametric",
                "Box",
                box_parameters(s),
                float(f.A),
                float(f.Iy),
                float(f.Iz),
                float(f.J),
                _uid("section", s.name),
            ]
        )
    out["StructuralCrossSection"] = (header("StructuralCrossSection"), rows)

    n = model.nodes
    ids = n["id"].tolist()
    x, y, z = (np.asarray(n[c], float).tolist() for c in "xyz")
    out["StructuralPointConnection"] = (
        header("StructuralPointConnection"),
        [[f"N{ids[k]}", x[k], y[k], z[k], _uid("node", ids[k])] for k in range(len(n))],
    )

    rows = []
    if len(model.lines):
        axes = ex.line_axes(model)
        L = model.line_lengths()
        lid, li, lj = (model.lines[c].tolist() for c in ("id", "i", "j"))
        for k in range(len(lid)):
            v = axes[k, 1].tolist()
            rows.append(
                [
                    f"B{lid[k]}",
                    "General",
                    specs[sec_index[k]].name,
                    f"N{li[k]}; N{lj[k]}",
                    "Line",
                    float(L[k]),
                    "y by vector",
                    0.0,
                    v[0],
                    v[1],
                    v[2],
                    "Centre",
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                    "Standard",
                    _uid("member", lid[k]),
                ]
            )
    if ex.releases(model, CARRIER) is not None:
        ex.warn(CARRIER, "member end releases not written (RelConnectsStructuralMember is not)")
    out["StructuralCurveMember"] = (header("StructuralCurveMember"), rows)

    sup = ex.supports(model, CARRIER)
    fixed, springs = ex.fixities(model, sup)
    rows = []
    both = 0
    for r in np.flatnonzero(fixed.any(axis=1) | (springs != 0).any(axis=1)).tolist():
        cond = []
        stiff = []
        for d in range(6):
            if fixed[r, d]:
                cond.append("Rigid")
                stiff.append(None)
                both += springs[r, d] != 0
            elif springs[r, d] != 0:
                cond.append("Flexible")
                stiff.append(float(springs[r, d]) / 1000.0)  # kN/m -> MN/m, kNm -> MNm
            else:
                cond.append("Free")
                stiff.append(None)
        kind = (
            "Fixed"
            if all(c == "Rigid" for c in cond)
            else "Hinged"
            if cond == ["Rigid"] * 3 + ["Free"] * 3
            else "Custom"
        )
        nid = ids[r]
        rows.append([f"Sn{nid}", kind, "In node", f"N{nid}", *cond, *stiff, _uid("support", nid)])
    if both:
        ex.warn(CARRIER, f"{both} springs on fixed degrees of freedom not written (Rigid wins)")
    out["StructuralPointSupport"] = (header("StructuralPointSupport"), rows)

    _load_sheets(model, out, header)
    return out


def _load_sheets(model: Model, out: dict, header) -> None:
    t = ex.case_table(model)
    names = t["name"].astype(str).tolist()
    kinds = [k.lower() for k in t["kind"].astype(str).tolist()] if len(t) else []
    titles = t["title"].astype(str).tolist() if "title" in t else [""] * len(names)
    grav = model.tables.get("gravity")
    selfweight = set()
    if grav is not None and len(grav):
        for r in range(len(grav)):
            c = str(grav["case"][r])
            g = [float(grav[a][r]) for a in ("gx", "gy", "gz")]
            if g == [0.0, 0.0, -1.0]:
                selfweight.add(c)
            else:
                ex.warn(
                    CARRIER,
                    f"case {c}: gravity {g} g not written (SAF holds self-weight, 1 g down, "
                    f"as a load type only)",
                )
    groups: dict[str, list] = {}
    cases = []
    variable = 0
    for k, c in enumerate(names):
        act = ACTION.get(kinds[k])
        if act is None:
            ex.warn(CARRIER, f"case {c}: kind {kinds[k]!r} written as a permanent load")
            act = ACTION["dead"]
        action, gtype, ltype, gload = act
        if c in selfweight:
            if action != "Permanent":
                raise InputError(
                    f"case {c} holds the self-weight but is not permanent ({kinds[k]})"
                )
            ltype = "Self weight"
        gname = f"LG_{kinds[k] if kinds[k] in ACTION else 'dead'}"
        if gname not in groups:
            groups[gname] = [
                gname,
                gtype,
                "Standard",
                gload,
                _uid("group", gname),
            ]
        duration = "Short" if action == "Variable" else None
        variable += action == "Variable"
        cases.append([c, titles[k] or None, action, gname, ltype, duration, _uid("case", c)])
    if variable:
        ex.warn(CARRIER, f"{variable} variable load cases written with duration Short (assumed)")
    out["StructuralLoadGroup"] = (header("StructuralLoadGroup"), list(groups.values()))
    out["StructuralLoadCase"] = (header("StructuralLoadCase"), cases)

    combos = ex.combinations(model)
    width = max((len(v) for v in combos.values()), default=0)
    extra = []
    for k in range(1, width + 1):
        extra += [f"Load case name {k}", f"Load factor {k}", f"Multiplier {k}"]
    rows = []
    for name, terms in combos.items():
        up = name.upper()
        cat = "ULS" if up.startswith("ULS") else "SLS" if up.startswith("SLS") else "Not defined"
        row = [name, None, cat, "Linear", _uid("combination", name)]
        for c, f in terms:
            row += [c, f, 1.0]
        row += [None] * (len(extra) - 3 * len(terms))
        rows.append(row)
    out["StructuralLoadCombination"] = (header("StructuralLoadCombination", extra), rows)

    rows = []
    loads = model.tables.get("loads")
    if loads is not None and len(loads):
        model.node_index(loads["node"])
        cs = loads["case"].astype(str).tolist()
        nodes = loads["node"].tolist()
        vals = np.column_stack([np.asarray(loads[c], float) for c in ("fx", "fy", "fz")])
        moments = np.column_stack([np.asarray(loads[c], float) for c in ("mx", "my", "mz")])
        if np.any(moments != 0):
            ex.warn(
                CARRIER,
                f"{int(np.count_nonzero(np.any(moments != 0, axis=1)))} nodal moments not "
                f"written (StructuralPointMoment is not)",
            )
        for r in range(len(loads)):
            for d in np.flatnonzero(vals[r]).tolist():
                nm = f"F{len(rows) + 1}"
                rows.append(
                    [
                        nm,
                        "Standard",
                        "XYZ"[d],
                        "In node",
                        f"N{nodes[r]}",
                        float(vals[r, d]),
                        cs[r],
                        "Global",
                        _uid("point action", cs[r], nodes[r], d),
                    ]
                )
    out["StructuralPointAction"] = (header("StructuralPointAction"), rows)

    rows = []
    ll = model.tables.get("line_loads")
    if ll is not None and len(ll):
        _, ok = lookup(model.lines["id"], ll["line"])
        if not ok.all():
            raise InputError(f"line_loads names unknown line {np.asarray(ll['line'])[~ok][0]}")
        cs = ll["case"].astype(str).tolist()
        lines = ll["line"].tolist()
        axes = ll["axes"].astype(str).tolist()
        vals = np.column_stack([np.asarray(ll[c], float) for c in ("wx", "wy", "wz")])
        for r in range(len(ll)):
            if axes[r] not in ("global", "local"):
                raise InputError(f"line_loads row {r + 1}: axes must be global or local")
            for d in np.flatnonzero(vals[r]).tolist():
                rows.append(
                    [
                        f"LF{len(rows) + 1}",
                        "Standard",
                        "On beam",
                        "Uniform",
                        "XYZ"[d],
                        float(vals[r, d]),
                        f"B{lines[r]}",
                        cs[r],
                        axes[r].capitalize(),
                        "Length",
                        "Relative",
                        "From start",
                        "Full",
                        0.0,
                        1.0,
                        0.0,
                        0.0,
                        _uid("curve action", cs[r], lines[r], d),
                    ]
                )
    out["StructuralCurveAction"] = (header("StructuralCurveAction"), rows)


# -- reading -------------------------------------------------------------------------------
_HEAD = re.compile(r"^\s*(.*?)\s*(?:\[([^\]]*)\])?\s*$")


class _Sheet:
    """One SAF sheet: its rows and where each column is."""

    def __init__(self, name: str, rows: list[tuple], path: str):
        self.name, self.path = name, path
        if not rows or not any(v not in (None, "") for v in rows[0]):
            raise InputError("no header row", path, f"sheet '{name}' cell A1")
        self.col: dict[str, int] = {}
        self.unit: dict[str, str | None] = {}
        for k, h in enumerate(rows[0]):
            if h in (None, ""):
                continue
            m = _HEAD.match(str(h))
            base = " ".join(m.group(1).split())
            self.col[base] = k
            self.unit[base] = m.group(2)
        self.rows = [
            (k + 2, r) for k, r in enumerate(rows[1:]) if any(v not in (None, "") for v in r)
        ]

    def place(self, col: int, row: int) -> str:
        from openpyxl.utils import get_column_letter

        return f"sheet '{self.name}' cell {get_column_letter(col + 1)}{row}"

    def require(self, spec: list[tuple[str, bool]]) -> None:
        for header, required in spec:
            m = _HEAD.match(header)
            base, unit = " ".join(m.group(1).split()), m.group(2)
            if base not in self.col:
                if required:
                    raise InputError(
                        f"missing column '{header}'",
                        self.path,
                        self.place(len(self.col), 1),
                    )
                continue
            got = self.unit[base]
            if unit is not None and got is not None and got.replace(" ", "") != unit:
                raise InputError(
                    f"column '{base}' is in [{got}]; SAF's metric unit is [{unit}] (the "
                    f"reader takes metric SAF)",
                    self.path,
                    self.place(self.col[base], 1),
                )

    def named(self, r: int, row: tuple, base: str, names, sheet: str) -> str:
        """The cell's text if it names a row of ``sheet`` (one of ``names``)."""
        v = self.get(r, row, base)
        if v not in names:
            raise InputError(
                f"{base.lower()} {v!r} is not on {sheet}", self.path, self.where(r, base)
            )
        return v

    def one_of(self, r: int, row: tuple, base: str, allowed: tuple[str, ...], what: str) -> str:
        """The one of ``allowed`` the cell names (in any letter case), else an error saying
        ``what``."""
        v = self.get(r, row, base)
        low = [a.lower() for a in allowed]
        if str(v).lower() not in low:
            raise InputError(f"{base} {v!r}: {what}", self.path, self.where(r, base))
        return allowed[low.index(str(v).lower())]

    def get(self, r: int, row: tuple, base: str, kind: str = "str", required: bool = True):
        k = self.col.get(base)
        v = row[k] if k is not None and k < len(row) else None
        if v in (None, ""):
            if required:
                raise InputError(
                    f"column '{base}': empty cell",
                    self.path,
                    self.place(k if k is not None else 0, r),
                )
            return None
        if kind == "float":
            try:
                x = float(v)
            except (TypeError, ValueError):
                raise InputError(
                    f"column '{base}' must be a number, got {v!r}", self.path, self.place(k, r)
                ) from None
            if not np.isfinite(x):
                raise InputError(f"column '{base}' must be finite", self.path, self.place(k, r))
            return x
        return str(v).strip()

    def where(self, r: int, base: str) -> str:
        return self.place(self.col.get(base, 0), r)


def _ref_id(name: str, prefix: str, sheet: _Sheet, r: int, base: str) -> int:
    m = re.fullmatch(rf"{prefix}(\d+)", name)
    if m is None:
        raise InputError(
            f"{base} {name!r}: this reader numbers items by names like {prefix}12",
            sheet.path,
            sheet.where(r, base),
        )
    return int(m.group(1))


def read_saf(path: str) -> Model:
    """Read a metric SAF workbook (the subset :func:`write_saf` writes) into a model."""
    import zipfile

    import openpyxl

    try:
        wb = openpyxl.load_workbook(path, read_only=True, data_only=True)
    except (zipfile.BadZipFile, KeyError, OSError, ValueError, TypeError) as e:
        raise InputError(f"not an xlsx workbook ({' '.join(str(e).split())})", path) from None
    except Exception as e:  # openpyxl's own exceptions
        raise InputError(f"not an xlsx workbook ({' '.join(str(e).split())})", path) from None
    try:
        names = wb.sheetnames
        for s in REQUIRED_SHEETS:
            if s not in names:
                raise InputError(
                    f"no sheet named '{s}' (sheets: {', '.join(names) or 'none'})",
                    path,
                    f"sheet '{s}'",
                )
        if "Model" in names:
            _check_model_sheet([r for r in wb["Model"].iter_rows(values_only=True)], path)
        sheets = {}
        for s in SHEETS:
            if s in names:
                sh = _Sheet(s, [r for r in wb[s].iter_rows(values_only=True)], path)
                sh.require(SHEETS[s])
                sheets[s] = sh
    finally:
        wb.close()
    return _model_from(sheets, path)


def _check_model_sheet(rows: list[tuple], path: str) -> None:
    required = {"System of units": "Metric", "Global coordinate system": "Z vertical"}
    for k, r in enumerate(rows):
        want = required.get(r[0]) if r else None
        if want is None:
            continue
        v = r[1] if len(r) > 1 else None
        if str(v).strip().lower() != want.lower():
            raise InputError(
                f"{r[0]} is {v!r}; this reader takes {want}", path, f"sheet 'Model' cell B{k + 1}"
            )


def _model_from(sheets: dict[str, _Sheet], path: str) -> Model:
    tables: dict[str, Table] = {}
    sh = sheets["StructuralMaterial"]
    mrows = []
    for r, row in sh.rows:
        name = sh.get(r, row, "Name")
        q = sh.get(r, row, "Quality")
        m = re.fullmatch(r"S(\d+(?:\.\d+)?)\w*", q or "")
        E = sh.get(r, row, "E modulus", "float", False)
        G = sh.get(r, row, "G modulus", "float", False)
        rho = sh.get(r, row, "Unit mass", "float", False)
        for v, what in ((E, "E modulus"), (G, "G modulus"), (rho, "Unit mass")):
            if v is None:
                raise InputError(
                    f"material {name}: '{what}' is needed for the analysis",
                    path,
                    sh.where(r, what),
                )
        mrows.append(
            (name, E * KN_PER_MPA, G * KN_PER_MPA, rho, float(m.group(1)) if m else np.nan)
        )
    tables["materials"] = Table(
        {
            "name": np.array([m[0] for m in mrows], str),
            "E": np.array([m[1] for m in mrows]),
            "G": np.array([m[2] for m in mrows]),
            "density": np.array([m[3] for m in mrows]),
            "fy": np.array([m[4] for m in mrows]),
        }
    )
    mat_names = {m[0] for m in mrows}

    sh = sheets["StructuralCrossSection"]
    srows = []
    for r, row in sh.rows:
        name = sh.get(r, row, "Name")
        mat = sh.named(r, row, "Material", mat_names, "StructuralMaterial")
        ctype = sh.get(r, row, "Cross-section type")
        shape = sh.get(r, row, "Shape")
        if ctype != "Parametric" or shape != "Box":
            raise InputError(
                f"section {name}: {ctype} {shape}; this reader knows Parametric Box sections",
                path,
                sh.where(r, "Shape"),
            )
        par = sh.get(r, row, "Parameters")
        try:
            A, tha, B, thb1, thb2 = (float(p) / 1000 for p in str(par).split(";"))
        except ValueError:
            raise InputError(
                f"Box parameters must be 'A; tha; B; thb1; thb2' in mm, got {par!r}",
                path,
                sh.where(r, "Parameters"),
            ) from None
        if not (abs(tha - thb1) <= 1e-12 and abs(tha - thb2) <= 1e-12):
            raise InputError(
                f"section {name}: the walls differ ({par}); an RHS has one thickness",
                path,
                sh.where(r, "Parameters"),
            )
        srows.append((name, B, A, tha, mat))
    tables["sections"] = Table(
        {
            "name": np.array([s[0] for s in srows], str),
            "shape": np.array(["RHS"] * len(srows), str),
            "D": np.array([s[1] for s in srows], float),
            "B": np.array([s[2] for s in srows], float),
            "t": np.array([s[3] for s in srows], float),
            "material": np.array([s[4] for s in srows], str),
        }
    )
    sec_names = {s[0] for s in srows}

    sh = sheets["StructuralPointConnection"]
    ids, xyz = [], []
    for r, row in sh.rows:
        ids.append(_ref_id(sh.get(r, row, "Name"), "N", sh, r, "Name"))
        xyz.append([sh.get(r, row, f"Coordinate {a}", "float") for a in "XYZ"])
    xyz_a = np.array(xyz, float).reshape(-1, 3)
    tables["nodes"] = Table(
        {
            "id": np.array(ids, np.int64),
            "x": xyz_a[:, 0],
            "y": xyz_a[:, 1],
            "z": xyz_a[:, 2],
            "tags": np.array([""] * len(ids), str) if ids else np.zeros(0, "<U1"),
        }
    )

    sh = sheets["StructuralCurveMember"]
    lrows = []
    for r, row in sh.rows:
        lid = _ref_id(sh.get(r, row, "Name"), "B", sh, r, "Name")
        sec = sh.named(r, row, "Cross section", sec_names, "StructuralCrossSection")
        ends = [p.strip() for p in sh.get(r, row, "Nodes").split(";")]
        if len(ends) != 2 or sh.get(r, row, "Segments") != "Line":
            raise InputError(
                "this reader knows straight members of two nodes (Segments: Line)",
                path,
                sh.where(r, "Nodes"),
            )
        i, j = (_ref_id(e, "N", sh, r, "Nodes") for e in ends)
        lcs = sh.get(r, row, "LCS")
        if lcs != "y by vector":
            raise InputError(
                f"LCS {lcs!r}: this reader knows 'y by vector'", path, sh.where(r, "LCS")
            )
        if sh.get(r, row, "LCS Rotation", "float") != 0:
            raise InputError(
                "this reader knows LCS Rotation 0 only", path, sh.where(r, "LCS Rotation")
            )
        v = [sh.get(r, row, f"Coordinate {a}", "float") for a in "XYZ"]
        lrows.append((lid, i, j, sec, *v))
    lines = Table(
        {
            "id": np.array([x[0] for x in lrows], np.int64),
            "i": np.array([x[1] for x in lrows], np.int64),
            "j": np.array([x[2] for x in lrows], np.int64),
            "section": np.array([x[3] for x in lrows], str) if lrows else np.zeros(0, "<U1"),
        }
    )
    for k, c in enumerate(("vx", "vy", "vz")):
        lines[c] = np.array([x[4 + k] for x in lrows], float)
    tables["lines"] = lines

    if "StructuralPointSupport" in sheets:
        sh = sheets["StructuralPointSupport"]
        nodes, codes, stiff = [], [], []
        for r, row in sh.rows:
            if sh.get(r, row, "Boundary condition") != "In node":
                raise InputError(
                    "this reader knows supports 'In node'", path, sh.where(r, "Boundary condition")
                )
            nodes.append(_ref_id(sh.get(r, row, "Node"), "N", sh, r, "Node"))
            code, k6 = "", []
            for d, c in enumerate(FIX):
                v = sh.get(r, row, c)
                if v not in ("Rigid", "Free", "Flexible"):
                    raise InputError(f"{c} {v!r}: Rigid, Free or Flexible", path, sh.where(r, c))
                code += "1" if v == "Rigid" else "0"
                base = _HEAD.match(STIFF[d]).group(1)
                k6.append(
                    sh.get(r, row, base, "float", v == "Flexible") or 0.0
                    if v == "Flexible"
                    else 0.0
                )
            codes.append(code)
            stiff.append(k6)
        sup = Table(
            {
                "node": np.array(nodes, np.int64),
                "dofs": np.array(codes, str) if codes else np.zeros(0, "<U6"),
            }
        )
        st = np.array(stiff, float).reshape(-1, 6) * 1000.0
        if np.any(st != 0):
            for d, c in enumerate(ex.SPRING_COLUMNS):
                sup[c] = st[:, d]
        if len(sup):
            tables["supports"] = sup
    _read_loads(sheets, tables, path)
    model = Model(tables)
    from ._convert import require_consistent

    return require_consistent(model, lambda table, row: (path, None))


def _read_loads(sheets: dict[str, _Sheet], tables: dict[str, Table], path: str) -> None:
    kind_of_group: dict[str, str] = {}
    if "StructuralLoadGroup" in sheets:
        sh = sheets["StructuralLoadGroup"]
        for r, row in sh.rows:
            kind_of_group[sh.get(r, row, "Name")] = sh.get(r, row, "Load group type")
    names, kinds, titles, grav = [], [], [], []
    if "StructuralLoadCase" in sheets:
        sh = sheets["StructuralLoadCase"]
        for r, row in sh.rows:
            name = sh.get(r, row, "Name")
            action = sh.get(r, row, "Action type")
            ltype = sh.get(r, row, "Load type")
            sh.named(r, row, "Load group", kind_of_group, "StructuralLoadGroup")
            kind = {
                "Permanent": "dead",
                "Accidental": "accidental",
            }.get(action)
            if action == "Variable":
                kind = {"Wind": "wind", "Snow": "snow", "Temperature": "temperature"}.get(
                    ltype, "live"
                )
            if kind is None:
                raise InputError(
                    f"Action type {action!r}: Permanent, Variable or Accidental",
                    path,
                    sh.where(r, "Action type"),
                )
            names.append(name)
            kinds.append(kind)
            titles.append(sh.get(r, row, "Description", required=False) or "")
            if ltype == "Self weight":
                grav.append(name)
    if names:
        tables["cases"] = ex.cases_from(names, kinds, titles)
    if grav:
        n = len(grav)
        tables["gravity"] = Table(
            {
                "case": np.array(grav, str),
                "gx": np.zeros(n),
                "gy": np.zeros(n),
                "gz": np.full(n, -1.0),
            }
        )
    known = set(names)

    def case(sh: _Sheet, r: int, row: tuple) -> str:
        return sh.named(r, row, "Load case", known, "StructuralLoadCase")

    if "StructuralPointAction" in sheets:
        sh = sheets["StructuralPointAction"]
        acc: dict[tuple[str, int], np.ndarray] = {}
        for r, row in sh.rows:
            sh.one_of(r, row, "Force action", ("In node",), "this reader knows 'In node' ones")
            sh.one_of(r, row, "Coordinate system", ("Global",), "this reader knows Global ones")
            d = sh.one_of(r, row, "Direction", ("X", "Y", "Z"), "X, Y or Z")
            node = _ref_id(sh.get(r, row, "Reference node"), "N", sh, r, "Reference node")
            a = acc.setdefault((case(sh, r, row), node), np.zeros(6))
            a["XYZ".index(d)] += sh.get(r, row, "Value", "float")
        if acc:
            keys = list(acc)
            vals = np.array([acc[k] for k in keys])
            t = Table(
                {
                    "case": np.array([k[0] for k in keys], str),
                    "node": np.array([k[1] for k in keys], np.int64),
                }
            )
            for d, c in enumerate(("fx", "fy", "fz", "mx", "my", "mz")):
                t[c] = vals[:, d]
            tables["loads"] = t
    if "StructuralCurveAction" in sheets:
        sh = sheets["StructuralCurveAction"]
        lacc: dict[tuple[str, int, str], np.ndarray] = {}
        for r, row in sh.rows:
            ok = (
                sh.get(r, row, "Force action") == "On beam"
                and sh.get(r, row, "Distribution") == "Uniform"
                and sh.get(r, row, "Location") == "Length"
                and sh.get(r, row, "Extent") == "Full"
            )
            if not ok:
                raise InputError(
                    "this reader knows uniform loads on the full length of a beam",
                    path,
                    sh.where(r, "Force action"),
                )
            rel = sh.get(r, row, "Coordinate definition") == "Relative"
            s0 = sh.get(r, row, "Start point", "float")
            s1 = sh.get(r, row, "End point", "float")
            if not rel or s0 != 0 or s1 != 1:
                raise InputError(
                    "this reader knows loads from relative 0 to 1 (the whole member)",
                    path,
                    sh.where(r, "Start point"),
                )
            cs = ("Global", "Local")
            axes = sh.one_of(r, row, "Coordinate system", cs, "Global or Local").lower()
            d = sh.one_of(r, row, "Direction", ("X", "Y", "Z"), "X, Y or Z")
            line = _ref_id(sh.get(r, row, "Member"), "B", sh, r, "Member")
            a = lacc.setdefault((case(sh, r, row), line, axes), np.zeros(3))
            a["XYZ".index(d)] += sh.get(r, row, "Value 1", "float")
        if lacc:
            keys = list(lacc)
            vals = np.array([lacc[k] for k in keys])
            tables["line_loads"] = Table(
                {
                    "case": np.array([k[0] for k in keys], str),
                    "line": np.array([k[1] for k in keys], np.int64),
                    "wx": vals[:, 0],
                    "wy": vals[:, 1],
                    "wz": vals[:, 2],
                    "axes": np.array([k[2] for k in keys], str),
                }
            )
    if "StructuralLoadCombination" in sheets:
        sh = sheets["StructuralLoadCombination"]
        rows = []
        idx = sorted(
            int(m.group(1)) for h in sh.col if (m := re.fullmatch(r"Load case name (\d+)", h))
        )
        for r, row in sh.rows:
            name = sh.get(r, row, "Name")
            for k in idx:
                c = sh.get(r, row, f"Load case name {k}", required=False)
                if c is None:
                    continue
                if c not in known:
                    raise InputError(
                        f"load case {c!r} is not on StructuralLoadCase",
                        path,
                        sh.where(r, f"Load case name {k}"),
                    )
                f = sh.get(r, row, f"Load factor {k}", "float")
                mult = sh.get(r, row, f"Multiplier {k}", "float", required=False)
                rows.append((name, c, f * (1.0 if mult is None else mult)))
        if rows:
            tables["combinations"] = Table(
                {
                    "name": np.array([x[0] for x in rows], str),
                    "case": np.array([x[1] for x in rows], str),
                    "factor": np.array([x[2] for x in rows]),
                }
            )
