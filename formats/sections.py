"""Sections of a model's lines: the ``sections`` table, RHS names, mass, the default.

The one place where a section name is parsed or formatted. A line's ``section`` names a
row of the ``sections`` table; a name of the form ``RHS600x20`` (D x t in mm, square) or
``RHS600x400x20`` (D x B x t) is understood without a table row; ``-`` takes the default
section (thesis 7.2: RHS D = 600 mm, t = 20 mm, steel: :data:`DEFAULT`). Properties (A,
I, J) come from :mod:`cellwall.fe.sections`. Lengths m, areas m2, mass t.

>>> parse_rhs_name("RHS600x400x20").t
0.02
>>> rhs_name(0.6, 0.016)
'RHS600x16'
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from .errors import InputError
from .model import Model, Table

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


STEEL_DENSITY = 7850.0  # kg/m3 (EN 1993-1-1 3.2.6)


def parse_rhs_name(name: str) -> SectionSpec | None:
    """The RHS of a name like ``RHS600x20`` or ``RHS600x400x20`` (mm), else ``None``."""
    m = RHS_NAME.match(name)
    if not m:
        return None
    a, b, c = (float(x) / 1000 if x else None for x in m.groups())
    if c is None:
        return SectionSpec(name=name, D=a, B=a, t=b)
    return SectionSpec(name=name, D=a, B=b, t=c)


DEFAULT = SectionSpec(name="RHS600x20", D=0.6, B=0.6, t=0.02)  # thesis 7.2


def rhs(D: float, t: float, B: float | None = None) -> SectionSpec:
    """The RHS section D x B x t (m) under its canonical name."""
    B = D if B is None else B
    return SectionSpec(name=rhs_name(D, t, B), D=D, B=B, t=t)


def with_thickness(spec: SectionSpec, t: float) -> SectionSpec:
    """``spec`` with wall thickness ``t`` (m), renamed."""
    return rhs(spec.D, t, spec.B)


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


def resolve(model: Model, default: SectionSpec = DEFAULT) -> tuple[list[SectionSpec], np.ndarray]:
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


def areas(specs: list[SectionSpec]) -> np.ndarray:
    """Cross-section areas (m2) of ``specs``."""
    return np.array([s.to_fe().A for s in specs], float)


def steel_mass(
    model: Model, default: SectionSpec = DEFAULT, density: float = STEEL_DENSITY
) -> float:
    """Steel mass of the model's lines in tonnes: sum of A x length x density."""
    if len(model.lines) == 0:
        return 0.0
    specs, index = resolve(model, default)
    return float(np.sum(areas(specs)[index] * model.line_lengths()) * density / 1000.0)
