"""Member design of thesis 7.6 and the design-case principle of 7.7.

Sizing keeps the RHS outer size (D, B) and chooses the wall thickness t from a candidate
list, lightest sufficient first (as a cross-section optimiser does): with the internal
forces of the current analysis, each line (method ``line`` / ``stress``), each band of the
wall (method ``region``) or each zone around the demanding lines (method ``zone``: a
line's need spread over ``zone_rings`` rings of its neighbours, the thesis's "uniform
regions" of 7.6.3) takes the thinnest candidate whose von Mises stress stays within the
allowable; the wall is re-analysed and the choice repeated until no line changes, an
assignment repeats (oscillation: the thicker of the cycling choices is kept), or the
iteration cap is reached. Then the buckling factor is checked; while it is below the
minimum, the thinnest remaining candidate is dropped and sizing runs again.

The design principle of 7.7 (:func:`uniform_reduction`) scales a uniform section with a
fixed D/t until the first criterion fails, and reports the last passing section.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from cellwall.formats.errors import InputError
from cellwall.formats.model import Model
from cellwall.formats.sections import SectionSpec, rhs, with_thickness

from . import analysis as A
from . import criteria as C

THESIS_THICKNESSES = (0.024, 0.018, 0.014, 0.008)  # m, thesis 7.6.3


@dataclass
class SizingSettings:
    method: str = "stress"  # stress | line | region
    candidates: tuple[float, ...] = THESIS_THICKNESSES
    allowable: float = 400.0  # MPa
    buckling_min: float = 6.0
    case: str = "ULS"
    max_iter: int = 10
    regions: int = 3
    region_axis: str = "z"
    n_modes: int = 2
    stations: int = 5
    convention: str = "thin_walled"
    criteria: list[C.Criterion] | None = None  # default: stress and buckling (thesis 7.6)

    def resolved(self) -> list[C.Criterion]:
        """The criteria sized against: ``criteria``, else von Mises <= ``allowable`` and
        buckling >= ``buckling_min`` (when > 0) under ``case``."""
        if self.criteria is not None:
            return list(self.criteria)
        keys = ("stress", "buckling") if self.buckling_min > 0 else ("stress",)
        return C.thesis_criteria(
            self.allowable,
            buckling_min=self.buckling_min,
            stress_case=self.case,
            buckling_case=self.case,
            keys=keys,
        )

    # the uniform start thickness is a candidate too (sizing never goes above it); off:
    # only the given candidates (the thesis's groups 24/18/14/8 or 22/14/8 mm, 7.6.3)
    start_candidate: bool = True
    zone_rings: int = 1  # method zone: rings of neighbouring lines a demand spreads over


@dataclass
class Iteration:
    number: int
    weight: float  # t
    max_von_mises: float  # MPa
    buckling: float
    changed: int


@dataclass
class DesignResult:
    """A sizing's outcome: the last analysis, each line's wall thickness (m), the
    iterations, whether it converged, and a note on what governed."""

    analysis: A.Analysis
    thickness: np.ndarray  # (m,) m
    iterations: list = field(default_factory=list)
    converged: bool = False
    note: str = ""


@dataclass
class SizingResult(DesignResult):
    oscillation: bool = False
    start_weight: float = float("nan")
    start_passes: bool = False


def stress_for(an: A.Analysis, t: float, case: str, settings: SizingSettings) -> np.ndarray:
    """Max von Mises (m,) in MPa of every line if it had wall thickness ``t``,
    under the current internal forces of ``case``."""
    from cellwall.fe import internal_forces, rhs
    from cellwall.fe.sections import section_arrays
    from cellwall.fe.stresses import point_stresses

    D = np.array([an.specs[k].D for k in an.section_index])
    B = np.array([an.specs[k].B for k in an.section_index])
    forces = internal_forces(an.results[case], settings.stations)
    out = np.empty(len(D))
    for (d, b), rows in _groups(D, B):
        props = section_arrays([rhs(d, t, b)], np.zeros(len(rows), np.int64))
        sig, txy, txz = point_stresses(forces[rows], props, settings.convention)
        vm = np.sqrt(sig**2 + 3 * txy**2 + 3 * txz**2) / 1000.0
        out[rows] = vm.reshape(len(rows), -1).max(axis=1)
    return out


def _groups(D, B):
    key = np.column_stack([D, B])
    uniq, inv = np.unique(key, axis=0, return_inverse=True)
    for k, (d, b) in enumerate(uniq):
        yield (float(d), float(b)), np.flatnonzero(inv.ravel() == k)


def analyse(model: Model, specs, index, settings: SizingSettings, previous=None) -> A.Analysis:
    """The model with line k of section ``specs[index[k]]``, solved for the criteria;
    ``previous``: an analysis of the same wall whose symbolic factorisation is reused."""
    from cellwall.formats.sections import assign

    m = model.copy()
    assign(m, specs, index)
    an = A.build_frame(m, specs[0])
    A.solve(
        an,
        C.buckling_cases(settings.resolved()),
        n_modes=settings.n_modes,
        stations=settings.stations,
        convention=settings.convention,
        reuse=previous,
    )
    return an


def specs_for(an: A.Analysis, t: np.ndarray) -> tuple[list[SectionSpec], np.ndarray]:
    """The distinct sections and each line's index into them, with wall thicknesses t (m)."""
    D = np.array([an.specs[k].D for k in an.section_index])
    B = np.array([an.specs[k].B for k in an.section_index])
    mats = sorted({sp.material for sp in an.specs})
    mat = np.array([mats.index(an.specs[k].material) for k in an.section_index], float)
    key = np.column_stack([D, B, t, mat])
    uniq, inv = np.unique(key, axis=0, return_inverse=True)
    many = len(mats) > 1  # the section name then also names the material
    specs = []
    for d, b, tt, k in uniq:
        sp = rhs(d, tt, b)
        name = sp.name + (f"_{mats[int(k)]}" if many else "")  # then it names the material
        specs.append(replace(sp, name=name, material=mats[int(k)]))
    return specs, inv.ravel().astype(np.int64)


def _weight(an: A.Analysis) -> float:
    return A.steel_weight(an)


def first_buckling_factor(an: A.Analysis, case: str) -> float:
    """The first buckling factor of ``case`` (inf when it was not analysed)."""
    b = an.buckling.get(case)
    return float(b.factors[0]) if b is not None and len(b.factors) else np.inf


def _global_ok(an: A.Analysis, s: SizingSettings) -> bool:
    """Whether every global criterion (buckling, deformation, ...) passes."""
    return all(c.passes(an) for c in s.resolved() if not c.line and c.applies(an))


def _failing(an: A.Analysis, s: SizingSettings) -> str:
    return ", ".join(c.key for c in s.resolved() if c.applies(an) and not c.passes(an))


def size_members(model: Model, default: SectionSpec, s: SizingSettings, log=None) -> SizingResult:
    """Choose wall thicknesses by groups (see the module docstring)."""
    if s.method not in ("stress", "line", "region", "zone"):
        raise InputError(f"--method must be stress, line, region or zone, got {s.method!r}")
    cands = sorted({float(t) for t in s.candidates})
    if not cands or min(cands) <= 0:
        raise InputError("candidate thicknesses must be > 0")
    start = A.build_frame(model, default)
    if any(sp.shape.upper() != "RHS" for sp in start.specs):
        raise InputError("member design needs RHS sections (D, B, t) on every line")
    if s.case not in set(start.frame.combinations) | set(start.frame.load_cases):
        raise InputError(f"the model has no case or combination {s.case!r} to design for")
    dmin = min(min(sp.D, sp.B) for sp in start.specs)
    if max(cands) >= dmin / 2:
        raise InputError(f"candidate thickness {max(cands)} m does not fit the RHS ({dmin} m)")
    an = analyse(model, start.specs, start.section_index, s)
    t_start = np.array([an.specs[k].t for k in an.section_index])
    start_weight = _weight(an)
    start_passes = _passes(an, s)
    # the uniform start is a candidate too: sizing never needs to go above it
    if s.start_candidate:
        cands = sorted(set(cands) | set(np.unique(t_start).tolist()))
    res = SizingResult(an, t_start, start_weight=start_weight, start_passes=start_passes)
    res.iterations.append(
        Iteration(
            0,
            start_weight,
            float(np.nanmax(an.stresses[s.case].max)),
            first_buckling_factor(an, s.case),
            0,
        )
    )
    lowest = 0
    history: list[np.ndarray] = [t_start]
    number = 0
    while True:
        t = history[-1]
        for _ in range(s.max_iter):
            number += 1
            t_new = _choose(an, cands[lowest:], s)
            changed = int(np.sum(t_new != t))
            if changed == 0:
                res.converged = True
                break
            seen = [k for k, h in enumerate(history) if np.array_equal(h, t_new)]
            if seen:
                cycle = np.array(history[seen[0] :] + [t])
                t_new = cycle.max(axis=0)
                res.oscillation = True
            specs, index = specs_for(an, t_new)
            an = analyse(model, specs, index, s, previous=an)
            history.append(t_new)
            t = t_new
            res.iterations.append(
                Iteration(
                    number,
                    _weight(an),
                    float(np.nanmax(an.stresses[s.case].max)),
                    first_buckling_factor(an, s.case),
                    changed,
                )
            )
            if log:
                log(res.iterations[-1])
            if res.oscillation:
                res.converged = _choose_is_stable(an, cands[lowest:], s, t)
                break
        if _global_ok(an, s) or lowest >= len(cands) - 1:
            break
        governs = _failing(an, s)
        lowest += 1  # a global criterion governs: drop the thinnest remaining candidate
        history = [t]
        res.note = f"{governs} governs: thinnest candidate raised to {cands[lowest] * 1000:g} mm"
    res.analysis, res.thickness = an, history[-1]
    if s.start_candidate and start_passes and _weight(an) > start_weight:
        res.note = "the uniform start passes and is lighter: kept"
        res.analysis = analyse(model, start.specs, start.section_index, s)
        res.thickness = t_start
    return res


def _choose_is_stable(an, cands, s, t) -> bool:
    return bool(np.array_equal(_choose(an, cands, s), t))


def _choose(an: A.Analysis, cands: list[float], s: SizingSettings) -> np.ndarray:
    """The lightest sufficient candidate for every line (or every region)."""
    m = len(an.section_index)
    util = np.zeros((len(cands), m))
    for c in s.resolved():
        if c.line:
            util = np.maximum(util, np.stack([c.line_utilisation(an, t, s) for t in cands]))
    ok = util <= 1.0
    if s.method == "region":
        label = region_labels(an, s.regions, s.region_axis)
        ok_region = np.ones((len(cands), s.regions), bool)
        for r in range(s.regions):
            ok_region[:, r] = ok[:, label == r].all(axis=1) if (label == r).any() else True
        ok = ok_region[:, label]
    first = np.where(ok.any(axis=0), ok.argmax(axis=0), len(cands) - 1)
    if s.method == "zone":
        first = _grow_zones(an, first, s.zone_rings)
    return np.asarray(cands)[first].reshape(m)


def _grow_zones(an: A.Analysis, index: np.ndarray, rings: int) -> np.ndarray:
    """Every line takes the largest candidate index of the lines within ``rings`` rings
    of shared nodes: the lines of each profile form regions of the wall around the
    demanding lines (a line never gets less than it needs)."""
    e = an.frame.elements
    n = len(an.frame.nodes)
    out = index.copy()
    for _ in range(rings):
        node = np.zeros(n, out.dtype)
        np.maximum.at(node, e[:, 0], out)
        np.maximum.at(node, e[:, 1], out)
        out = np.maximum(node[e[:, 0]], node[e[:, 1]])
    return out


def region_labels(an: A.Analysis, n: int, axis: str) -> np.ndarray:
    """Equal bands of the wall along ``axis`` (z: height, u: unfolded length, x, y)."""
    nodes = an.model.nodes
    e = an.frame.elements
    if axis == "u" and "u" in nodes:
        c = np.asarray(nodes["u"], float)
    else:
        c = an.frame.nodes[:, "xyz".index(axis if axis in "xyz" else "z")]
    mid = 0.5 * (c[e[:, 0]] + c[e[:, 1]])
    lo, hi = mid.min(), mid.max()
    return np.minimum(((mid - lo) / max(hi - lo, 1e-12) * n).astype(int), n - 1)


def _passes(an: A.Analysis, s: SizingSettings) -> bool:
    return all(c.passes(an) for c in s.resolved() if c.applies(an))


@dataclass
class ReductionResult:
    scale: float  # of the starting D and t
    section: SectionSpec
    governing: str
    analysis: A.Analysis
    trials: list[tuple[float, float, float, bool]]  # scale, max vM, buckling, passes


def uniform_reduction(
    model: Model, start: SectionSpec, s: SizingSettings, tol: float = 0.01, log=None
) -> ReductionResult:
    """Thesis 7.7: reduce a uniform RHS (fixed D/t) until a criterion fails.

    Bisection on the scale factor of (D, B, t) to ``tol``; returns the last passing
    section and the criterion that fails just below it.
    """
    trials: list[tuple[float, float, float, bool]] = []
    cache: dict[float, A.Analysis] = {}

    def run(scale: float) -> bool:
        sp = rhs(start.D * scale, start.t * scale, start.B * scale)
        m = model.copy()
        m.lines["section"] = np.full(len(m.lines), "-")
        m.tables.pop("sections", None)
        an = analyse(m, [sp], np.zeros(len(m.lines), np.int64), s)
        cache[scale] = an
        vm = float(np.nanmax(an.stresses[s.case].max))
        bf = first_buckling_factor(an, s.case)
        ok = _passes(an, s)
        trials.append((scale, vm, bf, ok))
        if log:
            log(trials[-1])
        return ok

    hi = 1.0
    if run(hi):
        lo = hi
        hi = 0.5
        while run(hi):
            lo, hi = hi, hi / 2
            if hi < 0.05:
                raise InputError("the section still passes at 5 % of its size: check the loads")
        good, bad = lo, hi
    else:
        bad = hi
        good = hi * 1.5
        while not run(good):
            bad, good = good, good * 1.5
            if good > 8:
                raise InputError("no uniform section up to 8 x the start passes the criteria")
    while (good - bad) / good > tol:
        mid = 0.5 * (good + bad)
        if run(mid):
            good = mid
        else:
            bad = mid
    an_bad = cache[bad]
    vm = float(np.nanmax(an_bad.stresses[s.case].max))
    bf = first_buckling_factor(an_bad, s.case)
    fails = []
    for c in s.resolved():
        if not c.applies(an_bad) or c.passes(an_bad):
            continue
        if c.key == "stress":
            fails.append(f"von Mises {vm:.0f} MPa > {c.limit:g}")
        elif c.key == "buckling":
            fails.append(f"buckling factor {bf:.2f} < {c.limit:g}")
        else:
            fails.append(f"{c.key} utilisation {c.utilisation(an_bad):.2f} > 1")
    sp = cache[good].specs[0]
    return ReductionResult(good, sp, " and ".join(fails) or "-", cache[good], trials)


def thickness_for_weight(
    model: Model, weight_t: float, D: float, B: float | None = None, density: float | None = None
) -> float:
    """Uniform RHS wall thickness (m) that gives the lines a steel mass of ``weight_t``.

    With A = 2 t (B + D) - 4 t^2 (sharp-cornered RHS) and mass = A x total length x
    density: t = ((B + D) - sqrt((B + D)^2 - 4 A)) / 4.
    """
    from cellwall.formats.sections import STEEL_DENSITY

    B = D if B is None else B
    density = STEEL_DENSITY if density is None else density
    total = float(model.line_lengths().sum())
    area = weight_t * 1000.0 / (density * total)
    disc = (B + D) ** 2 - 4 * area
    if not (weight_t > 0 and disc >= 0):
        raise InputError(
            f"no RHS {D * 1000:g} x {B * 1000:g} wall thickness gives {weight_t:.1f} t over "
            f"{total:.1f} m of lines"
        )
    return ((B + D) - np.sqrt(disc)) / 4


def uniform_start(model: Model, default: SectionSpec) -> SectionSpec:
    """The model's one section if all lines share it, else ``default``."""
    from cellwall.formats.sections import resolve

    specs, _ = resolve(model, default)
    return specs[0] if len(specs) == 1 else default


def equal_weight(model: Model, default: SectionSpec, reference: Model, s: SizingSettings):
    """Thesis 7.5 comparisons at equal self-weight: the uniform section of the model's
    D whose steel weight equals that of the solved ``reference``; returns (section,
    analysis)."""
    if "summary" not in reference.tables or len(reference.tables["summary"]) == 0:
        raise InputError("not a solved model (no summary table)")
    target = float(reference.tables["summary"]["steel_t"][0])
    start = uniform_start(model, default)
    sp = with_thickness(start, thickness_for_weight(model, target, start.D, start.B))
    m2 = model.copy()
    m2.lines["section"] = np.full(len(m2.lines), "-")
    m2.tables.pop("sections", None)
    return sp, analyse(m2, [sp], np.zeros(len(m2.lines), np.int64), s)


def group_table(an: A.Analysis, thickness: np.ndarray, case: str = "ULS"):
    """One row per wall thickness: t [mm], lines, length [m], steel [t] and the largest
    von Mises stress of the group under ``case`` (MPa)."""
    from cellwall.formats.model import Table

    length = an.model.line_lengths()
    mass = A.line_masses(an)
    vm = an.stresses[case if case in an.stresses else next(iter(an.stresses))].max
    uniq = np.unique(thickness)[::-1]
    rows = {"t_mm": [], "lines": [], "length_m": [], "steel_t": [], "max_von_mises": []}
    for t in uniq:
        sel = thickness == t
        rows["t_mm"].append(t * 1000)
        rows["lines"].append(int(sel.sum()))
        rows["length_m"].append(float(length[sel].sum()))
        rows["steel_t"].append(float(mass[sel].sum()))
        rows["max_von_mises"].append(float(np.nanmax(vm[sel])))
    t = Table({k: np.asarray(v) for k, v in rows.items()})
    t["lines"] = t["lines"].astype(np.int64)
    return t
