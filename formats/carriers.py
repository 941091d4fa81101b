"""The built-in carriers, registered on first use of :mod:`cellwall.formats.registry`.

One :func:`register` call per carrier; the functions are named as ``"module:function"``
and imported only when a file of that carrier is read or written.
"""

from __future__ import annotations

from .registry import Carrier, register

register(
    Carrier(
        "native",
        (".txt", ".cw", ".cwm"),
        "every table, meta and provenance; streams through stdin/stdout",
        loads="cellwall.formats.native:loads",
        dumps="cellwall.formats.native:dumps",
    )
)
register(
    Carrier(
        "pair",
        (".nodes", ".conn"),
        "the thesis's nodal coordinate list + connectivity list: nodes, lines, cells",
        read="cellwall.formats.pair:read_pair",
        write="cellwall.formats.pair:write_pair",
        multi_file=True,
        read_options=("conn",),
        write_options=("conn",),
    )
)
register(
    Carrier(
        "dxf",
        (".dxf",),
        "CAD: nodes, lines (a layer per section), cells, ids and tags in XDATA, meta and "
        "provenance in the header; drawings from CAD programs too",
        read="cellwall.formats.dxf:read_dxf",
        write="cellwall.formats.dxf:write_dxf",
        read_options=("tol", "units", "chord", "notes"),
    )
)
register(
    Carrier(
        "xlsx",
        (".xlsx",),
        "Excel: every table as a sheet, meta and provenance",
        read="cellwall.formats.xlsx:read_xlsx",
        write="cellwall.formats.xlsx:write_xlsx",
    )
)
register(
    Carrier(
        "vtu",
        (".vtu",),
        "ParaView (XML): nodes, lines, cells, ids, tags, normals, results as data arrays",
        read="cellwall.formats.mesh:read_mesh",
        write="cellwall.formats.mesh:write_mesh",
    )
)
register(
    Carrier(
        "vtk",
        (".vtk",),
        "legacy VTK: as vtu",
        read="cellwall.formats.mesh:read_mesh",
        write="cellwall.formats.mesh:write_mesh",
    )
)
register(
    Carrier(
        "gwa",
        (".gwa",),
        "Oasys GSA 10 text: nodes, restraints, springs, beam elements with orientation and "
        "releases, RHS sections, steel, load cases, nodal/beam/gravity loads, combinations, "
        "static and buckling tasks",
        read="cellwall.formats.gwa:read_gwa",
        write="cellwall.formats.gwa:write_gwa",
    )
)
register(
    Carrier(
        "saf",
        (".saf.xlsx",),
        "Structural Analysis Format 2.2.0 (Excel): materials, RHS sections, nodes, members "
        "with local axes, supports, load groups, cases, combinations, point and line loads",
        read="cellwall.formats.saf:read_saf",
        write="cellwall.formats.saf:write_saf",
    )
)
register(
    Carrier(
        "ifc",
        (".ifc",),
        "IFC4 structural analysis view (ifcopenshell): point connections with supports, "
        "curve members with RHS profiles and axes, releases, load cases, point and line "
        "actions, combinations",
        read="cellwall.formats.ifc:read_ifc",
        write="cellwall.formats.ifc:write_ifc",
    )
)
register(
    Carrier(
        "cwz",
        (".cwz",),
        "binary (numpy .npz of columns + JSON layout): every table, meta and provenance",
        read="cellwall.formats.binary:read_cwz",
        write="cellwall.formats.binary:write_cwz",
    )
)
