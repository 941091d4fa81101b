"""Fully stressed design with buckling and deflection: a continuous lower bound.

Every line gets its own RHS wall thickness t (D, B kept) anywhere in the catalogue range
[t_min, t_max] (the thinnest and thickest of cw-members' ``--thicknesses``), so the
steel mass is what the grouped designs (a few thicknesses, one per group) approach as
their number of groups grows: a lower bound for them under the same criteria.

Each iteration re-analyses the wall and resizes every line from the current state:

* **stress** (line criterion, von Mises <= allowable under the design case): with D, B
  fixed an RHS's area and second moments are close to linear in t (thin wall: A ~ 2 t (B
  + D), I ~ t), so under unchanged internal forces the stress is ~ 1 / t and the fully
  stressed thickness is t * u, u = sigma / sigma_allow. The update is t_new = t * u^(1/k)
  with exponent k = 1 by default: exact for a statically determinate structure (forces
  do not depend on the sizes, one step up to the small t^2 term of A), and the classic
  stress-ratio rule. k = 2 (square root) damps the update where forces move to the lines
  that got stiffer (indeterminate walls); it converges more slowly.
* **global criteria** (buckling factor >= minimum, deflection <= span / ratio): one
  number for the whole wall, so a per-line sensitivity is taken from strain energy. With
  stiffness ~ t, d ln(lambda) / d ln(t_i) ~ e_i, the share of the first buckling mode's
  strain energy in line i (Rayleigh quotient; the change of the geometric stiffness with
  the forces is neglected), and likewise d ln(delta) / d ln(t_i) ~ -e_i with e_i the
  share of the deflection case's strain energy (compliance). After the stress step the
  criterion's utilisation is predicted as u_g * prod (t_new / t)^(-e_i); if that is above
  1 the lines are raised by x_i = beta e_i / w_i in ln t (w_i the line's share of the
  mass), beta = ln(u_pred) / sum(e_i^2 / w_i): the least mass increase (in a quadratic
  step measure) that restores the predicted criterion, i.e. the lines carrying much of
  the mode per tonne get the most. Uniform scaling (every line by the shortfall) would
  also restore it, at a larger mass.

Thicknesses are clamped to [t_min, t_max] and rounded up to 0.01 mm (so the wall has a
bounded number of distinct sections); iteration stops when the steel mass changes by less
than ``tol`` (0.1 %) between iterations and every criterion is within ``tol`` of passing
(a fully stressed line sits at u = 1) or every line still over its limit is at t_max
(the result then says so: no design in the range passes), or after ``max_iter``. Where
the stress step and a global raise pull the same lines both ways the mass alternates; each
reversal of the mass change halves the step taken in ln t (to 1/16 at least), so the
iteration settles.
Units: m, t (tonnes), MPa.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cellwall.formats.errors import InputError
from cellwall.formats.model import Model
from cellwall.formats.sections import SectionSpec

from . import analysis as A
from . import criteria as C
from . import energy as E
from . import members as M

QUANTUM = 1e-5  # m: thicknesses are rounded up to 0.01 mm


@dataclass
class FsdIteration:
    number: int
    weight: float  # t
    max_utilisation: float  # largest line (stress) utilisation
    buckling: float
    governing: str  # the global criterion that raised lines, or "-"


@dataclass
class FsdResult(M.DesignResult):
    passes: bool = False  # every criterion met at the end

    @property
    def weight(self) -> float:
        return A.steel_weight(self.analysis)


def _line_utilisation(an: A.Analysis, crit: list[C.Criterion]) -> np.ndarray:
    """Largest utilisation (m,) of the line criteria (von Mises) at the current sizes."""
    u = np.zeros(len(an.section_index))
    for c in crit:
        if not c.line or not c.applies(an):
            continue
        if not isinstance(c, C.VonMises):
            raise InputError(f"the fully stressed design sizes against von Mises only, not {c.key}")
        u = np.maximum(u, np.nan_to_num(an.stresses[c.case].max) / c.limit)
    return u


def _global_shares(an: A.Analysis, c: C.Criterion) -> np.ndarray | None:
    """Energy shares (m,) that approximate d ln(utilisation) / d ln(t_i) (with a minus)."""
    if isinstance(c, C.Buckling):
        return E.shares(E.mode_energies(an, c.case))
    if isinstance(c, C.Deformation):
        return E.shares(E.case_energies(an, c.case))
    return None


def _raise_for(u_pred: float, e: np.ndarray, w: np.ndarray) -> np.ndarray:
    """ln-thickness increments x (m,) with sum(e x) = ln(u_pred), least sum(w x^2)."""
    denom = float(np.sum(e**2 / np.maximum(w, 1e-300)))
    if not (np.isfinite(u_pred) and u_pred > 1.0 and denom > 0):
        return np.zeros_like(e)
    beta = np.log(u_pred) / denom
    return np.minimum(beta * e / np.maximum(w, 1e-300), np.log(4.0))


def fully_stressed(
    model: Model,
    default: SectionSpec,
    s: M.SizingSettings,
    t_range: tuple[float, float],
    exponent: float = 1.0,
    max_iter: int = 40,
    tol: float = 1e-3,
    start: np.ndarray | None = None,
    log=None,
) -> FsdResult:
    """Fully stressed continuous sizing (see the module docstring); ``start`` (m,) m,
    default the model's (or ``default``'s) thickness clamped to ``t_range``."""
    t_min, t_max = (float(x) for x in t_range)
    if not (0 < t_min <= t_max):
        raise InputError(f"thickness range must be 0 < t_min <= t_max, got {t_min}, {t_max}")
    if not exponent >= 1.0:
        raise InputError(f"the resizing exponent must be >= 1, got {exponent}")
    crit = s.resolved()
    an = A.build_frame(model, default)
    if any(sp.shape.upper() != "RHS" for sp in an.specs):
        raise InputError("member design needs RHS sections (D, B, t) on every line")
    dmin = min(min(sp.D, sp.B) for sp in an.specs)
    if t_max >= dmin / 2:
        raise InputError(f"thickness {t_max} m does not fit the RHS ({dmin} m)")
    if start is None:
        t = np.array([an.specs[k].t for k in an.section_index])
    else:
        t = np.asarray(start, float).copy()
    t = _round(np.clip(t, t_min, t_max), t_max)
    res = FsdResult(an, t)
    prev, trend, gamma = np.inf, 0.0, 1.0
    for number in range(max_iter + 1):
        specs, index = M.specs_for(an, t)
        an = M.analyse(model, specs, index, s, previous=an)
        mass = A.steel_weight(an)
        u = _line_utilisation(an, crit)
        t_new = t * np.power(np.maximum(u, 1e-12), 1.0 / exponent)
        t_new = np.clip(t_new, t_min, t_max)
        raised = []
        w = E.shares(A.line_masses(an))
        for c in crit:
            if c.line or not c.applies(an):
                continue
            e = _global_shares(an, c)
            if e is None:
                continue
            step = np.log(t_new / t)
            u_pred = c.utilisation(an) * float(np.exp(-np.sum(e * step)))
            x = _raise_for(u_pred, e, w)
            if x.any():
                raised.append(c.key)
                t_new = np.minimum(t_new * np.exp(x), t_max)
        passes = all(c.passes(an) for c in crit if c.applies(an))
        res.iterations.append(
            FsdIteration(
                number,
                mass,
                float(u.max()) if len(u) else 0.0,
                M.first_buckling_factor(an, s.case),
                ",".join(raised) or "-",
            )
        )
        if log:
            log(res.iterations[-1])
        res.analysis, res.thickness, res.passes = an, t, passes
        if abs(mass - prev) < tol * mass and (
            _near_pass(an, crit, tol) or _capped(u, t, t_max, tol)
        ):
            res.converged = True  # fully stressed, or only lines at t_max still over
            break
        if np.isfinite(prev) and trend * (mass - prev) < 0:
            gamma = max(gamma / 2, 1 / 16)  # the mass went up and down: a smaller step
        trend = mass - prev if np.isfinite(prev) else 0.0
        prev = mass
        t = _round(t * (t_new / t) ** gamma, t_max)
    at_max = int(np.sum(res.thickness >= t_max))
    if at_max and not _near_pass(res.analysis, crit, tol):
        res.note = f"{at_max} lines at the thickest {t_max * 1000:g} mm and a criterion fails"
    return res


def _near_pass(an: A.Analysis, crit: list[C.Criterion], tol: float) -> bool:
    """Every criterion within ``tol`` of passing (a fully stressed line sits at u = 1)."""
    return all(c.utilisation(an) <= 1.0 + tol for c in crit if c.applies(an))


def _capped(u: np.ndarray, t: np.ndarray, t_max: float, tol: float) -> bool:
    """Whether every line over its limit is at the thickest section already."""
    over = u > 1.0 + tol
    return bool(over.any() and (t[over] >= t_max).all())


def _round(t: np.ndarray, t_max: float) -> np.ndarray:
    return np.minimum(np.ceil(t / QUANTUM - 1e-6) * QUANTUM, t_max)


def group_candidates(t_min: float, t_max: float, n: int) -> tuple[float, ...]:
    """``n`` wall thicknesses (m) evenly spaced over [t_min, t_max], rounded to whole mm
    (the ends kept): the candidates of an n-group design over the catalogue range."""
    if n < 2:
        return (t_max,)
    t = np.round(np.linspace(t_min, t_max, n) * 1000) / 1000
    t[0], t[-1] = t_min, t_max
    return tuple(sorted(set(t.tolist()), reverse=True))


def lower_bound(
    model: Model,
    default: SectionSpec,
    s: M.SizingSettings,
    t_range: tuple[float, float],
    designs: dict[str, float] | None = None,
    groups: tuple[int, ...] = (3, 4, 6),
    log=None,
):
    """The fully stressed lower bound and how far grouped designs are from it.

    Sizes the wall continuously (:func:`fully_stressed`), then by ``--method stress``
    with n thicknesses evenly spaced over ``t_range`` for every n of ``groups``; returns
    (FsdResult, table of :func:`comparison_table`), the ``designs`` given (name: steel
    mass [t], e.g. the design just made) listed first."""
    from dataclasses import replace

    res = fully_stressed(model, default, s, t_range, log=log)
    rows = dict(designs or {})
    for n in groups:
        c = group_candidates(*t_range, n)
        g = M.size_members(
            model, default, replace(s, method="stress", candidates=c, start_candidate=False)
        )
        mm = "/".join(f"{x * 1000:g}" for x in c)
        rows[f"{n} groups ({mm} mm)"] = A.steel_weight(g.analysis)
    return res, comparison_table(res.weight, rows)


def comparison_table(lower: float, designs: dict[str, float]):
    """Rows: the lower bound and each design's mass [t] and % above the lower bound."""
    from cellwall.formats.model import Table

    names = ["lower bound (fully stressed)", *designs]
    mass = np.array([lower, *designs.values()], float)
    return Table(
        {
            "design": np.array(names, str),
            "steel_t": mass,
            "above_lower_bound_pct": 100.0 * (mass - lower) / lower,
        }
    )
