"""The design criteria of thesis 7.5, one class each: what cw-solve checks and reports and
what cw-members sizes against.

A criterion has a key, a case, a limit and a :meth:`Criterion.value` on a solved
:class:`~cellwall.tools.design.analysis.Analysis`; its utilisation is value / limit (or
limit / value where larger is better). A *line* criterion also gives, for a candidate
wall thickness, the utilisation of every line under the current internal forces
(:meth:`Criterion.line_utilisation`): member sizing picks the thinnest candidate with
every line criterion <= 1. A *global* criterion (buckling, deformation) is met by
raising the thinnest candidate until it passes.

Add a criterion: a subclass with ``key``, ``label`` and ``value`` (and
``line_utilisation`` for a line criterion), registered with :func:`register`; the
commands take it by key (``cw-members --criteria stress,buckling,KEY``).

Units: MPa, m; factors without unit.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np


@dataclass
class Criterion:
    """One pass/fail rule on a solved analysis."""

    case: str
    limit: float

    key: ClassVar[str] = ""
    label: ClassVar[str] = ""
    larger_is_better: ClassVar[bool] = False
    needs_buckling: ClassVar[bool] = False
    line: ClassVar[bool] = False  # gives per-line utilisations for sizing

    def applies(self, an) -> bool:
        """Whether the analysis has what the criterion reads (its case)."""
        return self.case in an.results.names()

    def value(self, an) -> float:
        raise NotImplementedError

    def describe(self, an) -> str:
        """The criterion's name in the criteria table."""
        return self.label

    def utilisation(self, an) -> float:
        v = self.value(an)
        if self.larger_is_better:
            return self.limit / v if v > 0 else np.inf
        return v / self.limit

    def passes(self, an) -> bool:
        return bool(self.utilisation(an) <= 1.0)

    def row(self, an) -> tuple[str, str, float, float, float]:
        """(criterion, case, value, limit, utilisation) of the criteria table."""
        return (self.describe(an), self.case, self.value(an), self.limit, self.utilisation(an))

    def line_utilisation(self, an, thickness: float, settings) -> np.ndarray:
        """Utilisation (m,) of every line if it had wall ``thickness`` (m)."""
        raise NotImplementedError(f"{self.key} is not a line criterion")


@dataclass
class VonMises(Criterion):
    """Thesis 7.5/7.6.1: the largest simplified von Mises stress <= the allowable."""

    key: ClassVar[str] = "stress"
    label: ClassVar[str] = "von Mises stress [MPa]"
    line: ClassVar[bool] = True

    def applies(self, an) -> bool:
        return self.case in an.stresses

    def describe(self, an) -> str:
        if self.case.endswith("_2nd"):
            return "von Mises stress, second order [MPa]"
        return self.label

    def value(self, an) -> float:
        return float(np.nanmax(an.stresses[self.case].max))

    def line_utilisation(self, an, thickness: float, settings) -> np.ndarray:
        from .members import stress_for

        return stress_for(an, thickness, self.case, settings) / self.limit


@dataclass
class Deformation(Criterion):
    """Thesis 7.5: the largest displacement <= span / ratio (span: the wall height)."""

    case: str = "SLS"
    limit: float = 200.0  # the ratio N of span / N
    span: float | None = None

    key: ClassVar[str] = "deflection"
    label: ClassVar[str] = "deformation [m]"

    def _span(self, an) -> float:
        z = an.frame.nodes[:, 2]
        return self.span if self.span is not None else float(z.max() - z.min())

    def bound(self, an) -> float:
        return self._span(an) / self.limit

    def describe(self, an) -> str:
        return f"deformation [m] (span {self._span(an):.2f} m / {self.limit:g})"

    def value(self, an) -> float:
        u = an.results[self.case].displacements[:, :3]
        return float(np.linalg.norm(u, axis=1).max())

    def utilisation(self, an) -> float:
        return self.value(an) / self.bound(an)

    def row(self, an):
        return (self.describe(an), self.case, self.value(an), self.bound(an), self.utilisation(an))


@dataclass
class Buckling(Criterion):
    """Thesis 7.5: the first linear buckling factor >= the minimum."""

    limit: float = 6.0

    key: ClassVar[str] = "buckling"
    label: ClassVar[str] = "buckling factor"
    larger_is_better: ClassVar[bool] = True
    needs_buckling: ClassVar[bool] = True

    def applies(self, an) -> bool:
        return self.case in an.buckling

    def value(self, an) -> float:
        f = an.buckling[self.case].factors
        return float(f[0]) if len(f) else np.inf


@dataclass
class YieldRatio(Criterion):
    """The von Mises stress over the yield strength fy of each line's material (when the
    materials table gives fy); reported at the line where the ratio is largest."""

    limit: float = 1.0

    key: ClassVar[str] = "yield"
    label: ClassVar[str] = "von Mises / fy [MPa]"

    def _fy(self, an) -> np.ndarray:
        secs = an.frame.sections
        fy = [
            np.nan
            if getattr(s, "material", None) is None or s.material.fy is None
            else s.material.fy
            for s in secs
        ]
        return np.asarray(fy, float)[an.frame.element_section]

    def applies(self, an) -> bool:
        return self.case in an.stresses and bool(np.isfinite(self._fy(an)).any())

    def _worst(self, an) -> int:
        return int(np.nanargmax(an.stresses[self.case].max / self._fy(an)))

    def value(self, an) -> float:
        return float(an.stresses[self.case].max[self._worst(an)])

    def utilisation(self, an) -> float:
        k = self._worst(an)
        return float(an.stresses[self.case].max[k] / self._fy(an)[k])

    def row(self, an):
        k = self._worst(an)
        label = f"von Mises / fy [MPa] (line {an.model.lines['id'][k]})"
        return (label, self.case, self.value(an), float(self._fy(an)[k]), self.utilisation(an))


REGISTRY: dict[str, type[Criterion]] = {}


def register(cls: type[Criterion]) -> type[Criterion]:
    """Make ``cls`` available by its key (``--criteria KEY``); usable as a decorator."""
    REGISTRY[cls.key] = cls
    return cls


for _c in (VonMises, Deformation, Buckling, YieldRatio):
    register(_c)


def thesis_criteria(
    allowable: float = 400.0,
    deflection_ratio: float = 200.0,
    span: float | None = None,
    buckling_min: float = 6.0,
    stress_case: str = "ULS",
    deflection_case: str = "SLS",
    buckling_case: str = "ULS",
    keys: tuple[str, ...] = ("stress", "yield", "deflection", "buckling"),
) -> list[Criterion]:
    """The criteria of thesis 7.5 with their limits (any subset by ``keys``); other
    registered keys take their class's default limit under ``stress_case``."""
    out: list[Criterion] = []
    for k in keys:
        if k == "stress":
            out.append(VonMises(stress_case, allowable))
        elif k == "deflection":
            out.append(Deformation(deflection_case, deflection_ratio, span))
        elif k == "buckling":
            out.append(Buckling(buckling_case, buckling_min))
        elif k == "yield":
            out.append(YieldRatio(stress_case))
        elif k in REGISTRY:
            out.append(REGISTRY[k](stress_case, getattr(REGISTRY[k], "default_limit", 1.0)))
        else:
            from cellwall.formats.errors import InputError

            raise InputError(f"unknown criterion {k!r} (known: {', '.join(REGISTRY)})")
    return out


def buckling_cases(criteria: list[Criterion]) -> list[str]:
    """The cases whose buckling the criteria read."""
    return sorted({c.case for c in criteria if c.needs_buckling})


def check(an, criteria: list[Criterion]):
    """The criteria table: criterion, case, value, limit, utilisation, pass."""
    from cellwall.formats.model import Table

    rows = [c.row(an) for c in criteria if c.applies(an)]
    stress = next((c for c in criteria if isinstance(c, VonMises)), None)
    case = stress.case if stress is not None else "ULS"
    top = an.model.has_tag("top") & an.frame.fixed.any(axis=1)
    if top.any() and case in an.results.names():
        r = an.results[case].reactions[top]
        h = float(np.linalg.norm(r[:, :2], axis=1).max())
        rows.append(("roof reaction, horizontal [kN] (report)", case, h, np.nan, np.nan))
    return Table(
        {
            "criterion": np.array([r[0] for r in rows], str),
            "case": np.array([r[1] for r in rows], str),
            "value": np.array([r[2] for r in rows], float),
            "limit": np.array([r[3] for r in rows], float),
            "utilisation": np.array([r[4] for r in rows], float),
            "pass": np.array(
                ["-" if not np.isfinite(r[4]) else ("yes" if r[4] <= 1.0 else "no") for r in rows],
                str,
            ),
        }
    )
