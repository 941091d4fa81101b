"""Demand measures of a solved wall, line by line and node by node, and the rules that
turn a demand into a size field for the adaptive pattern (docs/adaptive.md).

A measure says how much a line asks for material; the adaptive loop makes the cells
smaller where it is high. Measures (``MEASURES``), all on a solved
:class:`~.analysis.Analysis`:

* ``vm`` - the largest von Mises stress [MPa] under ``case`` (on the uniform-section wall
  this is the field of thesis 8.2.3 that ``pipelines/adaptive.sh`` uses);
* ``util`` - the utilisation after member sizing: von Mises / allowable of the designed
  wall;
* ``treq`` - the fully stressed wall thickness t u [mm] (thickness times utilisation):
  what the line would need on its own, without groups;
* ``sed`` - strain energy density [kNm/m] under ``case``: the line's strain energy per
  metre;
* ``mode`` - the first buckling mode's strain energy per metre (relative: shares of the
  mode's total per metre of line).

A node takes the largest value of its lines. :func:`ranks` turns node values into
their percentile rank in [0, 1] (0 the least demanding node, 1 the most), so a rule is
independent of the measure's unit and of the load level; :func:`rule_text` writes the
``--rule`` of ``cw-grid --from-results`` that maps the rank linearly from ``h_low``
(rank 0) to ``h_high`` (rank 1) metres. :func:`power_rule` maps the demand over a
reference level instead (:func:`reference`: the demand the thinnest section just
carries): h = h_ref (demand / reference)^(-p). With p = 1/2 and ``treq`` this is the
minimum-gauge rule: where a line needs t_req < t_min, the cells grow by sqrt(t_min /
t_req), so that the load per line (~ the cell area) grows until the thinnest section is
used; where it needs more, they shrink. The multiplicative form (``resize`` of
:func:`demand_model`, column ``h_next`` read by :func:`identity_rule`) multiplies the
current local size instead, h_next = h (demand / reference)^(-p): with ``util`` it grows
the cells wherever the designed lines are under-used in their thickness group (the
thinnest section or a group chosen for a stronger line) and shrinks them where they are
fully used, repeated until the utilisation is even. ``cw-grid`` then clamps the field to those two
distances and limits its gradient (``--grade``); ``--count`` keeps the number of interior
points, and so the mean cell size, of the start.
"""

from __future__ import annotations

import numpy as np

from cellwall.formats.errors import InputError

from . import energy as E

MEASURES = ("vm", "util", "treq", "sed", "mode")
COLUMN = "demand"  # the node column the rank is written to


def line_demand(an, measure: str, case: str = "ULS", allowable: float = 400.0) -> np.ndarray:
    """The demand (m,) of every line of the solved analysis ``an`` by ``measure``."""
    if measure not in MEASURES:
        raise InputError(f"unknown demand measure {measure!r} (known: {', '.join(MEASURES)})")
    if case not in an.stresses:
        raise InputError(f"the analysis has no case or combination {case!r}")
    vm = np.nan_to_num(an.stresses[case].max)
    length = an.model.line_lengths()
    if measure == "vm":
        return vm
    if measure == "util":
        return vm / allowable
    if measure == "treq":
        t = np.array([an.specs[k].t for k in an.section_index])
        return 1000.0 * t * vm / allowable
    if measure == "sed":
        return E.case_energies(an, case) / length
    if case not in an.buckling:
        raise InputError(f"the measure 'mode' needs the buckling of {case!r}")
    return E.shares(E.mode_energies(an, case)) / length


def node_values(an, line_values: np.ndarray) -> np.ndarray:
    """The largest value (n,) of the lines at every node (0 at a node without lines)."""
    ij = an.frame.elements
    out = np.full(an.frame.n_nodes, -np.inf)
    np.maximum.at(out, ij[:, 0], line_values)
    np.maximum.at(out, ij[:, 1], line_values)
    out[~np.isfinite(out)] = 0.0
    return out


def ranks(values: np.ndarray) -> np.ndarray:
    """Percentile ranks (n,) in [0, 1]: 0 for the smallest value, 1 for the largest, ties
    share their mean rank."""
    from scipy.stats import rankdata

    v = np.asarray(values, float)
    if len(v) < 2:
        return np.zeros(len(v))
    return (rankdata(v, method="average") - 1.0) / (len(v) - 1.0)


def rule_text(h_low: float, h_high: float, knee: float = 0.0) -> str:
    """The ``--rule`` for the node column :data:`COLUMN`: ``h_low`` metres up to rank
    ``knee``, then linear to ``h_high`` at rank 1."""
    if not (h_low > 0 and h_high > 0 and 0 <= knee < 1):
        raise InputError(
            f"a demand rule needs distances > 0 and 0 <= knee < 1, got {h_low}, {h_high}, {knee}"
        )
    pts = [(0.0, h_low)] + ([(knee, h_low)] if knee > 0 else []) + [(1.0, h_high)]
    return COLUMN + ":" + ",".join(f"{x:g}:{d:g}" for x, d in pts)


def reference(measure: str, line_values: np.ndarray, t_min: float, allowable: float) -> float:
    """The demand a line of the thinnest section just carries: ``t_min`` [mm] for
    ``treq``, the allowable for ``vm``, 1 for ``util``; the median line for the energies
    (which have no such level)."""
    if measure == "treq":
        return 1000.0 * t_min
    if measure == "vm":
        return allowable
    if measure == "util":
        return 1.0
    v = np.asarray(line_values, float)
    pos = v[v > 0]
    return float(np.median(pos)) if len(pos) else 1.0


def power_rule(h_ref: float, power: float, h_min: float, h_max: float, n: int = 16) -> str:
    """The ``--rule`` for the node column ``demand_norm`` (demand / :func:`reference`):
    h = h_ref x demand_norm^(-power), clamped to [h_min, h_max] m, sampled at ``n``
    log-spaced points (linear between them)."""
    if not (0 < h_min <= h_ref <= h_max and power > 0 and n >= 2):
        raise InputError(
            f"a power rule needs 0 < h_min <= h_ref <= h_max and power > 0, got "
            f"{h_min}, {h_ref}, {h_max}, {power}"
        )
    lo = (h_max / h_ref) ** (-1.0 / power)  # the demand at which h reaches h_max
    hi = (h_min / h_ref) ** (-1.0 / power)
    x = np.geomspace(lo, hi, n)
    h = np.clip(h_ref * x ** (-power), h_min, h_max)
    return "demand_norm:" + ",".join(f"{a:.9g}:{d:.9g}" for a, d in zip(x, h, strict=True))


def local_size(an, scale: float) -> np.ndarray:
    """The local cell size (n,) [m] at every node: the mean length of its lines times
    ``scale`` (point spacing over mean line length, about 1.8 for a CVT wall)."""
    ij = an.frame.elements
    length = an.model.line_lengths()
    n = an.frame.n_nodes
    total = np.bincount(ij.ravel(), np.repeat(length, 2), minlength=n)
    count = np.bincount(ij.ravel(), minlength=n)
    return scale * total / np.maximum(count, 1)


def identity_rule(h_min: float, h_max: float) -> str:
    """The ``--rule`` that takes the node column ``h_next`` as the distance (clamped)."""
    return f"h_next:{h_min:.9g}:{h_min:.9g},{h_max:.9g}:{h_max:.9g}"


def demand_model(
    an,
    measure: str,
    case: str = "ULS",
    allowable: float = 400.0,
    t_min: float = 0.008,
    resize: tuple[float, float, float, float] | None = None,
):
    """A copy of the analysed model with node columns :data:`COLUMN` (the percentile rank
    of the nodes' demand), ``demand_value`` (the demand) and ``demand_norm`` (the demand
    over :func:`reference`). With ``resize`` = (power p, scale, h_min, h_max) also
    ``h_next`` = the local size (:func:`local_size`) times demand_norm^(-p), clamped to
    [h_min, h_max]: the multiplicative update (the pattern's analogue of the fully
    stressed resize t u)."""
    lv = line_demand(an, measure, case, allowable)
    v = node_values(an, lv)
    m = an.model.copy()
    m.nodes[COLUMN] = ranks(v)
    m.nodes["demand_value"] = v
    norm = v / reference(measure, lv, t_min, allowable)
    m.nodes["demand_norm"] = norm
    if resize is not None:
        p, scale, h_min, h_max = resize
        h = local_size(an, scale) * np.power(np.maximum(norm, 1e-6), -p)
        m.nodes["h_next"] = np.clip(h, h_min, h_max)
    return m
