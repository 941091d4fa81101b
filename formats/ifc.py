"""IFC4 structural analysis view (``.ifc``) through ifcopenshell (the optional extra ``ifc``).

Written:

- ``IfcProject`` with the units kN, m, rad (and kN/m, kNm, kN/m2, kg/m3, kN/m, kNm/rad);
- one ``IfcStructuralAnalysisModel`` (``LOADING_3D``) grouping everything below;
- a node: ``IfcStructuralPointConnection`` named ``N<id>`` with an ``IfcVertexPoint``
  (topology representation ``Reference``/``Vertex``); a support or spring as its
  ``IfcBoundaryNodeCondition`` (``IfcBoolean`` fixed/free, ``IfcLinearStiffnessMeasure``
  / ``IfcRotationalStiffnessMeasure`` springs);
- a line: ``IfcStructuralCurveMember`` (``RIGID_JOINED_MEMBER``) named ``B<id>`` with an
  ``IfcEdge`` between the nodes' vertices, ``Axis`` = its local z; its section an
  ``IfcRectangleHollowProfileDef`` (XDim = B along local y, YDim = D along local z,
  WallThickness t) in an ``IfcMaterialProfileSetUsage``; an ``IfcRelConnectsStructuralMember``
  per end, with an ``IfcBoundaryNodeCondition`` where the end is released;
- a load case: ``IfcStructuralLoadCase`` (``SelfWeightCoefficients`` = the gravity in g);
  nodal loads ``IfcStructuralPointAction`` with ``IfcStructuralLoadSingleForce``; line
  loads ``IfcStructuralCurveAction`` with ``IfcStructuralLoadLinearForce``;
- a combination: ``IfcStructuralLoadGroup`` (``LOAD_COMBINATION``) with one
  ``IfcRelAssignsToGroupByFactor`` per term.

The file is checked by ``ifcopenshell.validate`` in the tests.
"""

from __future__ import annotations

import uuid

import numpy as np

from . import _exchange as ex
from .errors import InputError
from .model import Model, Table, lookup

CARRIER = "ifc"
KIND_TO_ACTION = {
    "dead": ("PERMANENT_G", "DEAD_LOAD_G"),
    "live": ("VARIABLE_Q", "LIVE_LOAD_Q"),
    "imposed": ("VARIABLE_Q", "LIVE_LOAD_Q"),
    "wind": ("VARIABLE_Q", "WIND_W"),
    "snow": ("VARIABLE_Q", "SNOW_S"),
    "temperature": ("VARIABLE_Q", "TEMPERATURE_T"),
    "accidental": ("EXTRAORDINARY_A", "NOTDEFINED"),
}
SOURCE_TO_KIND = {
    "DEAD_LOAD_G": "dead",
    "LIVE_LOAD_Q": "live",
    "WIND_W": "wind",
    "SNOW_S": "snow",
    "TEMPERATURE_T": "temperature",
}


def _ifcopenshell():
    try:
        import ifcopenshell
    except ImportError:
        raise InputError(
            "the IFC carrier needs ifcopenshell: pip install 'cellwall[ifc]'"
        ) from None
    return ifcopenshell


def _guid(ifcopenshell, *parts) -> str:
    u = uuid.uuid5(uuid.NAMESPACE_URL, "cellwall-ifc:" + ":".join(map(str, parts)))
    return ifcopenshell.guid.compress(u.hex)


# -- writing -------------------------------------------------------------------------------
def write_ifc(model: Model, path: str) -> None:
    """Write ``model`` as an IFC4 structural analysis model at ``path``."""
    f = ifc_file(model)
    f.write(path)


def ifc_file(model: Model):
    """The ``ifcopenshell.file`` of ``model`` (IFC4)."""
    ifcopenshell = _ifcopenshell()
    ex.check_case_names(model)
    ex.warn_dropped(model, CARRIER, ex.ANALYSIS_TABLES)
    f = ifcopenshell.file(schema="IFC4")
    f.header.file_name.name = "cellwall wall"
    f.header.file_description.description = ("ViewDefinition [StructuralAnalysisView]",)

    def guid(*p):
        return _guid(ifcopenshell, *p)

    def new(kind, *a, **k):
        return f.create_entity(kind, *a, **k)

    kn = new("IfcSIUnit", UnitType="FORCEUNIT", Prefix="KILO", Name="NEWTON")
    m = new("IfcSIUnit", UnitType="LENGTHUNIT", Name="METRE")
    kg = new("IfcSIUnit", UnitType="MASSUNIT", Prefix="KILO", Name="GRAM")
    rad = new("IfcSIUnit", UnitType="PLANEANGLEUNIT", Name="RADIAN")
    mpa = new("IfcSIUnit", UnitType="PRESSUREUNIT", Prefix="MEGA", Name="PASCAL")

    def derived(kind, *powers):
        els = [new("IfcDerivedUnitElement", Unit=u, Exponent=e) for u, e in powers]
        return new("IfcDerivedUnit", Elements=els, UnitType=kind)

    units = new(
        "IfcUnitAssignment",
        Units=[
            kn,
            m,
            kg,
            rad,
            mpa,
            derived("LINEARFORCEUNIT", (kn, 1), (m, -1)),
            derived("TORQUEUNIT", (kn, 1), (m, 1)),
            derived("LINEARMOMENTUNIT", (kn, 1), (m, 1), (m, -1)),
            derived("MODULUSOFELASTICITYUNIT", (kn, 1), (m, -2)),
            derived("SHEARMODULUSUNIT", (kn, 1), (m, -2)),
            derived("MASSDENSITYUNIT", (kg, 1), (m, -3)),
            derived("LINEARSTIFFNESSUNIT", (kn, 1), (m, -1)),
            derived("ROTATIONALSTIFFNESSUNIT", (kn, 1), (m, 1), (rad, -1)),
        ],
    )
    origin = new("IfcCartesianPoint", Coordinates=(0.0, 0.0, 0.0))
    world = new("IfcAxis2Placement3D", Location=origin)
    ctx = new(
        "IfcGeometricRepresentationContext",
        ContextType="Model",
        CoordinateSpaceDimension=3,
        Precision=1e-6,
        WorldCoordinateSystem=world,
    )
    project = new(
        "IfcProject",
        GlobalId=guid("project"),
        Name="cellwall wall",
        RepresentationContexts=[ctx],
        UnitsInContext=units,
    )
    placement = new("IfcLocalPlacement", RelativePlacement=world)
    sam = new(
        "IfcStructuralAnalysisModel",
        GlobalId=guid("analysis model"),
        Name="cellwall wall",
        PredefinedType="LOADING_3D",
        SharedPlacement=placement,
    )
    new(
        "IfcRelDeclares",
        GlobalId=guid("declares"),
        RelatingContext=project,
        RelatedDefinitions=[sam],
    )

    specs, sec_index = ex.section_specs(model) if len(model.lines) else ([], np.zeros(0, int))
    mats = ex.materials(model, specs, CARRIER)
    members = _nodes_and_members(model, f, new, guid, ctx, placement, specs, sec_index, mats)
    point_conns, curve_members = members
    groups = _loads(model, f, new, guid, ctx, placement, point_conns, curve_members)
    items = list(point_conns.values()) + list(curve_members.values())
    if items:
        new(
            "IfcRelAssignsToGroup",
            GlobalId=guid("model items"),
            RelatedObjects=items,
            RelatingGroup=sam,
        )
    if groups:
        sam.LoadedBy = groups
    return f


def _bool_or(f, fixed: bool, k: float, measure: str):
    if fixed:
        return f.create_entity("IfcBoolean", True)
    if k != 0:
        return f.create_entity(measure, float(k))
    return f.create_entity("IfcBoolean", False)


def _topology(new, ctx, kind: str, item):
    """The reference representation (a vertex or an edge) of a structural item."""
    topo = new(
        "IfcTopologyRepresentation",
        ContextOfItems=ctx,
        RepresentationIdentifier="Reference",
        RepresentationType=kind,
        Items=[item],
    )
    return new("IfcProductDefinitionShape", Representations=[topo])


def _nodes_and_members(model, f, new, guid, ctx, placement, specs, sec_index, mats):
    sup = ex.supports(model, CARRIER)
    fixed, springs = ex.fixities(model, sup)
    n = model.nodes
    ids = n["id"].tolist()
    xyz = model.xyz.tolist()
    vertices = []
    conns = {}
    for k, nid in enumerate(ids):
        v = new("IfcVertexPoint", VertexGeometry=new("IfcCartesianPoint", Coordinates=xyz[k]))
        vertices.append(v)
        rep = _topology(new, ctx, "Vertex", v)
        cond = None
        if fixed[k].any() or springs[k].any():
            meas = ["IfcLinearStiffnessMeasure"] * 3 + ["IfcRotationalStiffnessMeasure"] * 3
            vals = [_bool_or(f, fixed[k, d], springs[k, d], meas[d]) for d in range(6)]
            cond = new("IfcBoundaryNodeCondition", f"support N{nid}", *vals)
        conns[nid] = new(
            "IfcStructuralPointConnection",
            GlobalId=guid("node", nid),
            Name=f"N{nid}",
            ObjectPlacement=placement,
            Representation=rep,
            AppliedCondition=cond,
        )
    members = {}
    if not len(model.lines):
        return conns, members
    axes = ex.line_axes(model)
    rel = ex.releases(model, CARRIER)
    usages = []
    for s in specs:
        if s.shape.upper() != "RHS":
            raise InputError(f"section {s.name}: only RHS sections can be written to IFC")
        mname = s.material if s.material in mats.names else mats.names[0]
        prof = new(
            "IfcRectangleHollowProfileDef",
            ProfileType="AREA",
            ProfileName=s.name,
            XDim=float(s.B),
            YDim=float(s.D),
            WallThickness=float(s.t),
        )
        usages.append((prof, mname))
    materials = {}

    def value(prop: str, measure: str, v: float):
        return new("IfcPropertySingleValue", Name=prop, NominalValue=new(measure, float(v)))

    for j, name in enumerate(mats.names):
        mat = new("IfcMaterial", Name=name, Category="Steel")
        psets = [  # each property set made right after its values, in this order
            (
                "Pset_MaterialMechanical",
                [
                    ("YoungModulus", "IfcModulusOfElasticityMeasure", mats.E[j]),
                    ("ShearModulus", "IfcModulusOfElasticityMeasure", mats.G[j]),
                ],
            ),
            ("Pset_MaterialCommon", [("MassDensity", "IfcMassDensityMeasure", mats.density[j])]),
        ]
        if np.isfinite(mats.fy[j]):
            psets.append(
                ("Pset_MaterialSteel", [("YieldStress", "IfcPressureMeasure", mats.fy[j])])
            )
        for pset, props in psets:
            values = [value(*p) for p in props]
            new("IfcMaterialProperties", Name=pset, Properties=values, Material=mat)
        materials[name] = mat
    usage_ents = []
    for k, (prof, mname) in enumerate(usages):
        mp = new("IfcMaterialProfile", Name=specs[k].name, Material=materials[mname], Profile=prof)
        pset = new("IfcMaterialProfileSet", Name=specs[k].name, MaterialProfiles=[mp])
        usage_ents.append(new("IfcMaterialProfileSetUsage", ForProfileSet=pset, CardinalPoint=5))
    row_of = {nid: k for k, nid in enumerate(ids)}
    lid, li, lj = (model.lines[c].tolist() for c in ("id", "i", "j"))
    by_section: dict[int, list] = {}
    for k in range(len(lid)):
        e = new("IfcEdge", EdgeStart=vertices[row_of[li[k]]], EdgeEnd=vertices[row_of[lj[k]]])
        rep = _topology(new, ctx, "Edge", e)
        mem = new(
            "IfcStructuralCurveMember",
            GlobalId=guid("line", lid[k]),
            Name=f"B{lid[k]}",
            ObjectPlacement=placement,
            Representation=rep,
            PredefinedType="RIGID_JOINED_MEMBER",
            Axis=new("IfcDirection", DirectionRatios=axes[k, 2].tolist()),
        )
        members[lid[k]] = mem
        by_section.setdefault(int(sec_index[k]), []).append(mem)
        for end, nid in ((0, li[k]), (1, lj[k])):
            cond = None
            if rel is not None and rel[k, end].any():
                vals = [f.create_entity("IfcBoolean", not bool(b)) for b in rel[k, end]]
                cond = new("IfcBoundaryNodeCondition", f"release B{lid[k]} {'ij'[end]}", *vals)
            new(
                "IfcRelConnectsStructuralMember",
                GlobalId=guid("connects", lid[k], end),
                RelatingStructuralMember=mem,
                RelatedStructuralConnection=conns[nid],
                AppliedCondition=cond,
            )
    for s, mems in by_section.items():
        new(
            "IfcRelAssociatesMaterial",
            GlobalId=guid("section", specs[s].name),
            RelatedObjects=mems,
            RelatingMaterial=usage_ents[s],
        )
    return conns, members


def _loads(model, f, new, guid, ctx, placement, conns, members) -> list:
    t = ex.case_table(model)
    names = t["name"].astype(str).tolist()
    kinds = [k.lower() for k in t["kind"].astype(str).tolist()] if len(t) else []
    titles = t["title"].astype(str).tolist() if "title" in t else [""] * len(names)
    grav = {}
    g = model.tables.get("gravity")
    if g is not None:
        for r in range(len(g)):
            c = str(g["case"][r])
            v = np.array([float(g[a][r]) for a in ("gx", "gy", "gz")])
            grav[c] = grav.get(c, np.zeros(3)) + v
    cases = {}
    for k, c in enumerate(names):
        action, source = KIND_TO_ACTION.get(kinds[k], ("NOTDEFINED", "NOTDEFINED"))
        if kinds[k] not in KIND_TO_ACTION:
            ex.warn(CARRIER, f"case {c}: kind {kinds[k]!r} has no IFC action source")
        cases[c] = new(
            "IfcStructuralLoadCase",
            GlobalId=guid("case", c),
            Name=c,
            Description=titles[k] or None,
            PredefinedType="LOAD_CASE",
            ActionType=action,
            ActionSource=source,
            SelfWeightCoefficients=grav[c].tolist() if c in grav else None,
        )
    by_case: dict[str, list] = {c: [] for c in names}

    def apply(entity: str, what: str, r: int, item, load, frame: str, **extra):
        """The action of ``load`` (named as the load) on a node or member, connected to it."""
        act = new(
            entity,
            GlobalId=guid(what, r),
            Name=load.Name,
            ObjectPlacement=placement,
            Representation=item.Representation,
            AppliedLoad=load,
            GlobalOrLocal=frame,
            DestabilizingLoad=False,
            **extra,
        )
        new(
            "IfcRelConnectsStructuralActivity",
            GlobalId=guid(f"{what} on", r),
            RelatingElement=item,
            RelatedStructuralActivity=act,
        )
        return act

    loads = model.tables.get("loads")
    if loads is not None and len(loads):
        cs = loads["case"].astype(str).tolist()
        nodes = loads["node"].tolist()
        cols = ("fx", "fy", "fz", "mx", "my", "mz")
        vals = np.column_stack([np.asarray(loads[c], float) for c in cols]).tolist()
        for r in range(len(loads)):
            if nodes[r] not in conns:
                raise InputError(f"loads row {r + 1} names unknown node {nodes[r]}")
            conn = conns[nodes[r]]
            load = new("IfcStructuralLoadSingleForce", f"{cs[r]} N{nodes[r]}", *vals[r])
            act = apply("IfcStructuralPointAction", "point load", r, conn, load, "GLOBAL_COORDS")
            by_case[cs[r]].append(act)
    ll = model.tables.get("line_loads")
    if ll is not None and len(ll):
        cs = ll["case"].astype(str).tolist()
        lines = ll["line"].tolist()
        axes = ll["axes"].astype(str).tolist()
        vals = np.column_stack([np.asarray(ll[c], float) for c in ("wx", "wy", "wz")]).tolist()
        for r in range(len(ll)):
            if lines[r] not in members:
                raise InputError(f"line_loads row {r + 1} names unknown line {lines[r]}")
            if axes[r] not in ("global", "local"):
                raise InputError(f"line_loads row {r + 1}: axes must be global or local")
            mem = members[lines[r]]
            load = new(
                "IfcStructuralLoadLinearForce", f"{cs[r]} B{lines[r]}", *vals[r], 0.0, 0.0, 0.0
            )
            frame = "GLOBAL_COORDS" if axes[r] == "global" else "LOCAL_COORDS"
            act = apply(
                "IfcStructuralCurveAction",
                "line load",
                r,
                mem,
                load,
                frame,
                ProjectedOrTrue="TRUE_LENGTH",
                PredefinedType="CONST",
            )
            by_case[cs[r]].append(act)
    for c, acts in by_case.items():
        if acts:
            new(
                "IfcRelAssignsToGroup",
                GlobalId=guid("case items", c),
                RelatedObjects=acts,
                RelatingGroup=cases[c],
            )
    groups = list(cases.values())
    for name, terms in ex.combinations(model).items():
        up = name.upper()
        purpose = "ULS" if up.startswith("ULS") else "SLS" if up.startswith("SLS") else None
        combo = new(
            "IfcStructuralLoadGroup",
            GlobalId=guid("combination", name),
            Name=name,
            PredefinedType="LOAD_COMBINATION",
            ActionType="NOTDEFINED",
            ActionSource="NOTDEFINED",
            Purpose=purpose,
        )
        for k, (c, fac) in enumerate(terms):
            new(
                "IfcRelAssignsToGroupByFactor",
                GlobalId=guid("combination term", name, k),
                RelatedObjects=[cases[c]],
                RelatingGroup=combo,
                Factor=float(fac),
            )
        groups.append(combo)
    return groups


# -- reading -------------------------------------------------------------------------------
def read_ifc(path: str) -> Model:
    """Read an IFC4 structural analysis model (the subset :func:`write_ifc` writes)."""
    ifcopenshell = _ifcopenshell()
    try:
        f = ifcopenshell.open(path)
    except Exception as e:  # ifcopenshell raises its own parse errors
        raise InputError(f"not an IFC file ({' '.join(str(e).split())[:200]})", path) from None
    if f.schema != "IFC4":
        raise InputError(f"schema {f.schema}: this reader takes IFC4", path)
    _check_units(f, path)
    sams = f.by_type("IfcStructuralAnalysisModel")
    if not sams:
        raise InputError("no IfcStructuralAnalysisModel in the file", path)

    def ent_id(e, prefix: str) -> int:
        name = e.Name or ""
        if not (name.startswith(prefix) and name[len(prefix) :].isdigit()):
            raise InputError(
                f"{e.is_a()} #{e.id()} is named {name!r}; this reader numbers items by names "
                f"like {prefix}12",
                path,
                f"#{e.id()}",
            )
        return int(name[len(prefix) :])

    def vertex_of(e):
        rep = e.Representation
        items = [i for r in (rep.Representations if rep else []) for i in r.Items]
        if not items or not items[0].is_a("IfcVertexPoint"):
            raise InputError(f"{e.is_a()} without a vertex", path, f"#{e.id()}")
        return items[0]

    conns = f.by_type("IfcStructuralPointConnection")
    ids = np.array([ent_id(c, "N") for c in conns], np.int64)
    xyz = np.array([vertex_of(c).VertexGeometry.Coordinates for c in conns], float).reshape(-1, 3)
    vid = {vertex_of(c).id(): nid for c, nid in zip(conns, ids.tolist(), strict=True)}
    tables: dict[str, Table] = {
        "nodes": Table(
            {
                "id": ids,
                "x": xyz[:, 0],
                "y": xyz[:, 1],
                "z": xyz[:, 2],
                "tags": np.array([""] * len(ids), str) if len(ids) else np.zeros(0, "<U1"),
            }
        )
    }
    sup_rows = []
    for c, nid in zip(conns, ids.tolist(), strict=True):
        cond = c.AppliedCondition
        if cond is None:
            continue
        if not cond.is_a("IfcBoundaryNodeCondition"):
            raise InputError(
                f"{cond.is_a()}: this reader knows IfcBoundaryNodeCondition", path, f"#{cond.id()}"
            )
        vals = [cond[k] for k in range(1, 7)]
        fixed = [
            "1" if (v is not None and v.is_a("IfcBoolean") and v.wrappedValue) else "0"
            for v in vals
        ]
        k6 = [
            float(v.wrappedValue) if v is not None and not v.is_a("IfcBoolean") else 0.0
            for v in vals
        ]
        sup_rows.append((nid, "".join(fixed), k6))
    if sup_rows:
        sup = Table(
            {
                "node": np.array([s[0] for s in sup_rows], np.int64),
                "dofs": np.array([s[1] for s in sup_rows], str),
            }
        )
        k6 = np.array([s[2] for s in sup_rows])
        if np.any(k6 != 0):
            for d, col in enumerate(ex.SPRING_COLUMNS):
                sup[col] = k6[:, d]
        tables["supports"] = sup

    members = f.by_type("IfcStructuralCurveMember")
    section_of = {}
    srows = {}
    for rel in f.by_type("IfcRelAssociatesMaterial"):
        u = rel.RelatingMaterial
        if not u.is_a("IfcMaterialProfileSetUsage"):
            continue
        mp = u.ForProfileSet.MaterialProfiles[0]
        p = mp.Profile
        if not p.is_a("IfcRectangleHollowProfileDef"):
            raise InputError(
                f"{p.is_a()}: this reader knows IfcRectangleHollowProfileDef", path, f"#{p.id()}"
            )
        name = p.ProfileName or mp.Name or f"RHS{p.id()}"
        srows[name] = (float(p.YDim), float(p.XDim), float(p.WallThickness), mp.Material.Name)
        for o in rel.RelatedObjects:
            section_of[o.id()] = name
    lrows = []
    for mem in members:
        lid = ent_id(mem, "B")
        edges = [i for r in mem.Representation.Representations for i in r.Items]
        if not edges or not edges[0].is_a("IfcEdge"):
            raise InputError("IfcStructuralCurveMember without an IfcEdge", path, f"#{mem.id()}")
        e = edges[0]
        i, j = vid[e.EdgeStart.id()], vid[e.EdgeEnd.id()]
        zax = np.array(mem.Axis.DirectionRatios, float) if mem.Axis else np.full(3, np.nan)
        lrows.append((lid, i, j, section_of.get(mem.id(), "-"), zax))
    lines = Table(
        {
            "id": np.array([r[0] for r in lrows], np.int64),
            "i": np.array([r[1] for r in lrows], np.int64),
            "j": np.array([r[2] for r in lrows], np.int64),
            "section": np.array([r[3] for r in lrows], str) if lrows else np.zeros(0, "<U1"),
        }
    )
    if lrows:
        rows, _ = lookup(ids, np.column_stack([lines["i"], lines["j"]]))
        x = xyz[rows[:, 1]] - xyz[rows[:, 0]]
        x /= np.linalg.norm(x, axis=1, keepdims=True)
        z = np.array([r[4] for r in lrows])
        y = np.cross(z, x)
        for k, col in enumerate(("vx", "vy", "vz")):
            lines[col] = y[:, k]
    tables["lines"] = lines
    if srows:
        names = list(srows)
        tables["sections"] = Table(
            {
                "name": np.array(names, str),
                "shape": np.array(["RHS"] * len(names), str),
                "D": np.array([srows[n][0] for n in names]),
                "B": np.array([srows[n][1] for n in names]),
                "t": np.array([srows[n][2] for n in names]),
                "material": np.array([srows[n][3] for n in names], str),
            }
        )
    mats = f.by_type("IfcMaterial")
    if mats:

        def prop(mat, pname):
            for mp in getattr(mat, "HasProperties", []) or []:
                for p in mp.Properties:
                    if p.Name == pname:
                        return float(p.NominalValue.wrappedValue)
            return np.nan

        tables["materials"] = Table(
            {
                "name": np.array([m.Name for m in mats], str),
                "E": np.array([prop(m, "YoungModulus") for m in mats]),
                "G": np.array([prop(m, "ShearModulus") for m in mats]),
                "density": np.array([prop(m, "MassDensity") for m in mats]),
                "fy": np.array([prop(m, "YieldStress") for m in mats]),
            }
        )
    rel_rows = []
    lid_of = {m.id(): ent_id(m, "B") for m in members}
    start_of = {r[0]: r[1] for r in lrows}
    for r in f.by_type("IfcRelConnectsStructuralMember"):
        cond = r.AppliedCondition
        if cond is None:
            continue
        mem = r.RelatingStructuralMember
        node = ent_id(r.RelatedStructuralConnection, "N")
        end = "i" if start_of[lid_of[mem.id()]] == node else "j"
        flags = "".join(
            "1"
            if (cond[k] is not None and cond[k].is_a("IfcBoolean") and not cond[k].wrappedValue)
            else "0"
            for k in range(1, 7)
        )
        rel_rows.append((lid_of[mem.id()], end, flags))
    if rel_rows:
        tables["releases"] = Table(
            {
                "line": np.array([r[0] for r in rel_rows], np.int64),
                "end": np.array([r[1] for r in rel_rows], str),
                "dofs": np.array([r[2] for r in rel_rows], str),
            }
        )
    _read_loads(f, tables)
    model = Model(tables)
    from ._convert import require_consistent

    return require_consistent(model, lambda table, row: (path, None))


def _check_units(f, path: str) -> None:
    want = {"LENGTHUNIT": ("METRE", None), "FORCEUNIT": ("NEWTON", "KILO")}
    for p in f.by_type("IfcProject"):
        ua = p.UnitsInContext
        for u in ua.Units if ua else []:
            if u.is_a("IfcSIUnit") and u.UnitType in want:
                name, prefix = want[u.UnitType]
                if u.Name != name or u.Prefix != prefix:
                    raise InputError(
                        f"{u.UnitType} is {u.Prefix or ''}{u.Name}; this reader takes "
                        f"{prefix or ''}{name} (kN, m)",
                        path,
                        f"#{u.id()}",
                    )
            elif u.is_a("IfcConversionBasedUnit") and u.UnitType in want:
                raise InputError(
                    f"{u.UnitType} is {u.Name}; this reader takes SI (kN, m)", path, f"#{u.id()}"
                )


def _read_loads(f, tables: dict[str, Table]) -> None:
    cases = f.by_type("IfcStructuralLoadCase")
    names = [c.Name for c in cases]
    if names:
        tables["cases"] = Table(
            {
                "name": np.array(names, str),
                "kind": np.array(
                    [SOURCE_TO_KIND.get(c.ActionSource, "undefined") for c in cases], str
                ),
                "title": np.array([c.Description or "" for c in cases], str),
            }
        )
    grows = [(c.Name, *c.SelfWeightCoefficients) for c in cases if c.SelfWeightCoefficients]
    if grows:
        tables["gravity"] = Table(
            {
                "case": np.array([g[0] for g in grows], str),
                "gx": np.array([g[1] for g in grows], float),
                "gy": np.array([g[2] for g in grows], float),
                "gz": np.array([g[3] for g in grows], float),
            }
        )
    prow, lrow = [], []
    for c in cases:
        for rel in c.IsGroupedBy or []:
            for act in rel.RelatedObjects:
                load = act.AppliedLoad
                on = [r.RelatingElement for r in act.AssignedToStructuralItem]
                if act.is_a("IfcStructuralPointAction") and on:
                    vals = [float(load[k] or 0.0) for k in range(1, 7)]
                    prow.append((c.Name, int(on[0].Name[1:]), *vals))
                elif act.is_a("IfcStructuralCurveAction") and on:
                    vals = [float(load[k] or 0.0) for k in range(1, 4)]
                    axes = "local" if act.GlobalOrLocal == "LOCAL_COORDS" else "global"
                    lrow.append((c.Name, int(on[0].Name[1:]), *vals, axes))
    if prow:
        t = Table(
            {
                "case": np.array([p[0] for p in prow], str),
                "node": np.array([p[1] for p in prow], np.int64),
            }
        )
        for k, col in enumerate(("fx", "fy", "fz", "mx", "my", "mz")):
            t[col] = np.array([p[2 + k] for p in prow])
        tables["loads"] = t
    if lrow:
        tables["line_loads"] = Table(
            {
                "case": np.array([p[0] for p in lrow], str),
                "line": np.array([p[1] for p in lrow], np.int64),
                "wx": np.array([p[2] for p in lrow]),
                "wy": np.array([p[3] for p in lrow]),
                "wz": np.array([p[4] for p in lrow]),
                "axes": np.array([p[5] for p in lrow], str),
            }
        )
    crow = []
    for g in f.by_type("IfcStructuralLoadGroup"):
        if g.is_a("IfcStructuralLoadCase") or g.PredefinedType != "LOAD_COMBINATION":
            continue
        for rel in g.IsGroupedBy or []:
            fac = float(rel.Factor) if rel.is_a("IfcRelAssignsToGroupByFactor") else 1.0
            for c in rel.RelatedObjects:
                crow.append((g.Name, c.Name, fac))
    if crow:
        tables["combinations"] = Table(
            {
                "name": np.array([c[0] for c in crow], str),
                "case": np.array([c[1] for c in crow], str),
                "factor": np.array([c[2] for c in crow]),
            }
        )
