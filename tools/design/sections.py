"""Sections of a model's lines: the ``sections`` table, RHS names, and the default.

A line's ``section`` names a row of the ``sections`` table; a name of the form
``RHS600x20`` (D x t in mm, square) or ``RHS600x400x20`` (D x B x t) is understood
without a table row; ``-`` (or any unknown name, with ``allow_default``) takes the
default section (thesis 7.2: RHS D = 600 mm, t = 20 mm, steel).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from cellwall.formats.errors import InputError
from cellwall.formats.model import Model, Table

RHS_NAME = re.compile(r"^RHS(\d+(?:\.\d+)?)x(\d+(?:\.\d+)?)(?:x(\d+(?:\.\d+)?))?$", re.I)


@dataclass(frozen=True)
class SectionSpec:
    """An RHS (D, B, t in m) or a generic section (A m2, Iy Iz J m4, Iw m6)."""

    name: str
    shape: str = "RHS"
    D: float = 0.6
    B: float = 0.6
    t: float = 0.02
    A: float = float("nan")
    Iy: float = float("nan")
    Iz: float = float("nan")
    J: float = float("nan")
    material: str = "steel"
    Iw: float = float("nan")

    def to_fe(self, material=None):
        """The cellwall.fe Section (with ``material``, a cellwall.fe.Material, if given)."""
        from dataclasses import replace

        from cellwall.fe import generic_section, rhs

        if self.shape.upper() == "RHS":
            sec = rhs(self.D, self.t, self.B, name=self.name)
        else:
            iw = 0.0 if np.isnan(self.Iw) else self.Iw
            sec = generic_section(self.A, self.Iy, self.Iz, self.J, name=self.name, Iw=iw)
        return sec if material is None else replace(sec, material=material)


def rhs_name(D: float, t: float, B: float | None = None) -> str:
    """``RHS600x20`` for D = 0.6 m, t = 0.02 m (B = D), else ``RHS600x400x20``."""

    def mm(v: float) -> str:
        return f"{v * 1000:.2f}".rstrip("0").rstrip(".")

    if B is None or abs(B - D) < 1e-12:
        return f"RHS{mm(D)}x{mm(t)}"
    return f"RHS{mm(D)}x{mm(B)}x{mm(t)}"


def parse_rhs_name(name: str) -> SectionSpec | None:
    m = RHS_NAME.match(name)
    if not m:
        return None
    a, b, c = (float(x) / 1000 if x else None for x in m.groups())
    if c is None:
        return SectionSpec(name=name, D=a, B=a, t=b)
    return SectionSpec(name=name, D=a, B=b, t=c)


def check_rhs(spec: SectionSpec, where: str = "") -> SectionSpec:
    if spec.shape.upper() == "RHS":
        ok = spec.D > 0 and spec.B > 0 and 0 < spec.t < min(spec.D, spec.B) / 2
        if not ok:
            raise InputError(
                f"section {spec.name}: RHS needs D, B > 0 and 0 < t < min(D, B)/2 "
                f"(got D={spec.D} B={spec.B} t={spec.t} m)",
                where or None,
            )
    return spec


def table_specs(model: Model) -> dict[str, SectionSpec]:
    """The rows of the model's ``sections`` table, by name."""
    t = model.tables.get("sections")
    out: dict[str, SectionSpec] = {}
    if t is None:
        return out

    def num(c: str, k: int) -> float:
        return float(t[c][k]) if c in t else float("nan")

    for k in range(len(t)):
        spec = SectionSpec(
            name=str(t["name"][k]),
            shape=str(t["shape"][k]),
            D=num("D", k),
            B=num("B", k),
            t=num("t", k),
            A=num("A", k),
            Iy=num("Iy", k),
            Iz=num("Iz", k),
            J=num("J", k),
            material=str(t["material"][k]),
            Iw=num("Iw", k),
        )
        out[spec.name] = check_rhs(spec, f"sections table row {k + 1}")
    return out


def resolve(model: Model, default: SectionSpec) -> tuple[list[SectionSpec], np.ndarray]:
    """The distinct sections used by the lines and each line's index into them.

    Lines whose section is ``-``/empty take ``default``; names not in the table are read
    as RHS names; any other name is an error naming the line.
    """
    specs = table_specs(model)
    names = model.lines["section"].astype(str) if len(model.lines) else np.zeros(0, str)
    uniq, inv = np.unique(names, return_inverse=True)
    out: list[SectionSpec] = []
    for u in uniq.tolist():
        if u in ("", "-"):
            out.append(check_rhs(default))
        elif u in specs:
            out.append(specs[u])
        else:
            spec = parse_rhs_name(u)
            if spec is None:
                k = int(np.flatnonzero(names == u)[0])
                raise InputError(
                    f"line {model.lines['id'][k]} uses section {u!r}, which is neither in the "
                    f"sections table nor an RHS name like RHS600x20"
                )
            out.append(check_rhs(spec))
    return out, inv.ravel().astype(np.int64)


def sections_table(specs: list[SectionSpec]) -> Table:
    """A ``sections`` table with the geometric and derived properties of ``specs``."""
    fe = [s.to_fe() for s in specs]
    return Table(
        {
            "name": np.array([s.name for s in specs], str),
            "shape": np.array([s.shape for s in specs], str),
            "D": np.array([s.D for s in specs]),
            "B": np.array([s.B for s in specs]),
            "t": np.array([s.t for s in specs]),
            "material": np.array([s.material for s in specs], str),
            "A": np.array([f.A for f in fe]),
            "Iy": np.array([f.Iy for f in fe]),
            "Iz": np.array([f.Iz for f in fe]),
            "J": np.array([f.J for f in fe]),
            **({"Iw": np.array([f.Iw for f in fe])} if any(f.Iw for f in fe) else {}),
        }
    )


def assign(model: Model, specs: list[SectionSpec], index: np.ndarray) -> None:
    """Set every line's section name and rewrite the ``sections`` table (in place)."""
    model.lines["section"] = np.array([specs[k].name for k in index.tolist()], dtype=str)
    used = sorted(set(index.tolist()))
    model.tables["sections"] = sections_table([specs[k] for k in used])
