"""The known tables of a model: their columns, kinds and units.

Column kinds: ``int``, ``float``, ``str`` (one token, no white space), ``tags`` (comma
separated names, empty allowed) and ``ragged`` (a list of node ids, last column only).
Tables not listed here are carried through with their columns' kinds inferred; extra
columns in a known table likewise.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Col:
    name: str
    kind: str  # int | float | str | tags | ragged
    unit: str = "-"
    required: bool = True


def _cols(spec: str, kind: str, unit: str, required: bool = True) -> list[Col]:
    return [Col(n, kind, unit, required) for n in spec.split()]


SIX_FORCES = _cols("fx fy fz", "float", "kN") + _cols("mx my mz", "float", "kNm")
SIX_DISPL = _cols("ux uy uz", "float", "m") + _cols("rx ry rz", "float", "rad")

TABLES: dict[str, list[Col]] = {
    "nodes": [Col("id", "int"), *_cols("x y z", "float", "m"), Col("tags", "tags")]
    + _cols("nx ny nz", "float", "-", required=False),
    "lines": [Col("id", "int"), Col("i", "int"), Col("j", "int"), Col("section", "str")]
    + _cols("vx vy vz", "float", "-", required=False),
    "cells": [Col("id", "int"), Col("nodes", "ragged")],
    "sections": [
        Col("name", "str"),
        Col("shape", "str"),
        *_cols("D B t", "float", "m"),
        Col("material", "str"),
    ]
    + [
        Col("A", "float", "m2", False),
        Col("Iy", "float", "m4", False),
        Col("Iz", "float", "m4", False),
        Col("J", "float", "m4", False),
        Col("Iw", "float", "m6", False),
    ],
    "materials": [
        Col("name", "str"),
        Col("E", "float", "kN/m2"),
        Col("G", "float", "kN/m2"),
        Col("density", "float", "kg/m3"),
        Col("fy", "float", "MPa", False),
    ],
    "releases": [Col("line", "int"), Col("end", "str"), Col("dofs", "str")],
    "supports": [Col("node", "int"), Col("dofs", "str")]
    + _cols("kx ky kz", "float", "kN/m", False)
    + _cols("krx kry krz", "float", "kNm/rad", False),
    "cases": [Col("name", "str"), Col("kind", "str"), Col("title", "str", required=False)],
    "loads": [Col("case", "str"), Col("node", "int"), *SIX_FORCES],
    "line_loads": [
        Col("case", "str"),
        Col("line", "int"),
        *_cols("wx wy wz", "float", "kN/m"),
        Col("axes", "str"),
    ],
    "gravity": [Col("case", "str"), *_cols("gx gy gz", "float", "g")],
    "combinations": [Col("name", "str"), Col("case", "str"), Col("factor", "float")],
    "displacements": [Col("case", "str"), Col("node", "int"), *SIX_DISPL],
    "reactions": [Col("case", "str"), Col("node", "int"), *SIX_FORCES],
    "forces": [
        Col("case", "str"),
        Col("line", "int"),
        Col("end", "str"),
        Col("N", "float", "kN"),
        Col("Vy", "float", "kN"),
        Col("Vz", "float", "kN"),
        Col("T", "float", "kNm"),
        Col("My", "float", "kNm"),
        Col("Mz", "float", "kNm"),
    ],
    "stresses": [
        Col("case", "str"),
        Col("line", "int"),
        Col("von_mises", "float", "MPa"),
        Col("station", "float", "-", False),
        Col("point", "int", "-", False),
    ],
    "buckling": [Col("case", "str"), Col("mode", "int"), Col("factor", "float")],
    "modes": [Col("case", "str"), Col("mode", "int"), Col("node", "int"), *SIX_DISPL],
    # written by cw-solve: one row per case/combination (columns optional for reading)
    "summary": [Col("case", "str", "-", False)]
    + _cols("applied_fx applied_fy applied_fz", "float", "kN", False)
    + _cols("reaction_fx reaction_fy reaction_fz", "float", "kN", False)
    + [Col("equilibrium_error", "float", "-", False)]
    + _cols("max_u max_uz", "float", "m", False)
    + [
        Col("max_von_mises", "float", "MPa", False),
        Col("max_vm_line", "int", "-", False),
        Col("buckling_factor", "float", "-", False),
        Col("steel_t", "float", "t", False),
    ],
}

DTYPES = {"int": np.int64, "float": np.float64, "str": str, "tags": str}


def column_spec(table: str, column: str) -> Col | None:
    for c in TABLES.get(table, []):
        if c.name == column:
            return c
    return None


def kind_of(table: str, column: str, values) -> str:
    """The kind of a column: from the schema, else inferred from the array."""
    spec = column_spec(table, column)
    if spec is not None:
        return spec.kind
    from .model import Ragged

    if isinstance(values, Ragged):
        return "ragged"
    kind = array_kind(np.asarray(values))
    return "str" if kind == "mixed" else kind


def array_kind(a: np.ndarray) -> str:
    """'int' (also for booleans), 'float', 'str' or 'mixed' (objects) by the dtype."""
    return {"i": "int", "u": "int", "b": "int", "f": "float", "U": "str", "S": "str"}.get(
        a.dtype.kind, "mixed"
    )


def unit_of(table: str, column: str) -> str:
    spec = column_spec(table, column)
    return spec.unit if spec is not None else "-"


def empty_table(name: str):
    """A table with the schema's required columns and no rows."""
    from .model import Ragged, Table

    cols = {}
    for c in TABLES.get(name, []):
        if not c.required:
            continue
        if c.kind == "ragged":
            cols[c.name] = Ragged.empty()
        elif c.kind in ("str", "tags"):
            cols[c.name] = np.zeros(0, dtype="<U1")
        else:
            cols[c.name] = np.zeros(0, dtype=DTYPES[c.kind])
    return Table(cols)


def missing_columns(name: str, present: list[str]) -> list[str]:
    return [c.name for c in TABLES.get(name, []) if c.required and c.name not in present]
