"""Lofting: the surface from two curves by poles, with the top heights optionally imposed
by a law of plan length along the top curve (thesis 6.1)."""

from __future__ import annotations

import numpy as np

from cellwall.formats.errors import InputError
from cellwall.formats.strings import is_number
from cellwall.formats.textlines import data_lines, numbers

from .bspline import curve_by_poles, fit_poles, plan_length
from .curves import CurvePoints, check_poles, reversed_against
from .surface import Surface


def read_law(path: str, columns: tuple[str, str] = ("length", "height")) -> np.ndarray:
    """A piecewise-linear law: two numbers per line (``length value``), m; ``#`` comments."""
    rows = []
    for no, line, raw in data_lines(path, "law file"):
        fields = line.replace(",", " ").split()
        if len(fields) != 2:
            raise InputError(f"expected two numbers: {' '.join(columns)}", path, no)
        if not rows and not all(is_number(x) for x in fields):
            continue  # a header row
        rows.append((*numbers(fields, path, no, raw), no))
    if len(rows) < 2:
        raise InputError(f"a law needs at least two rows of {' '.join(columns)}", path)
    law = np.array([r[:2] for r in rows])
    bad = np.flatnonzero(np.diff(law[:, 0]) <= 0)
    if len(bad):
        raise InputError(f"{columns[0]} must increase down the file", path, rows[bad[0] + 1][2])
    return law


def impose_top_law(
    top_poles: np.ndarray, law: np.ndarray, degree: int = 3, pole_spacing: float = 1.0
) -> np.ndarray:
    """Top poles whose heights follow ``law`` of the plan length along the curve.

    The curve is refitted at its own parameter (plan from the given curve, z from the
    law) with at least one pole per ``pole_spacing`` metres of plan length, so that the
    law's corners are followed closely; the plan moves by far less than a millimetre."""
    curve = curve_by_poles(top_poles, degree)
    total = float(plan_length(curve, 16 * len(top_poles) + 1)[-1])
    n_poles = max(len(top_poles), int(np.ceil(total / pole_spacing)) + degree)
    n = 16 * n_poles + 1
    t = np.linspace(0.0, 1.0, n)
    length = plan_length(curve, n)
    plan = curve(t)[:, :2]  # same parameter: the rulings keep their bottom partners
    z = np.interp(length, law[:, 0], law[:, 1])
    out = fit_poles(t, np.column_stack([plan, z]), n_poles, degree)
    out[:, 2] = np.clip(out[:, 2], law[:, 1].min(), law[:, 1].max())  # no overshoot (hull)
    return out


def loft(
    bottom: CurvePoints,
    top: CurvePoints,
    degree: int = 3,
    top_law: np.ndarray | None = None,
    roof_span: np.ndarray | None = None,
    meta: dict[str, str] | None = None,
) -> Surface:
    """The ruled surface between the curves; InputError for unusable curves."""
    if degree < 1 or degree > 7:
        raise InputError(f"degree {degree} is not in 1..7")
    check_poles(bottom, degree, "bottom")
    check_poles(top, degree, "top")
    top_poles = top.points
    if top_law is not None:
        top_poles = impose_top_law(top_poles, top_law, degree)
    surface = Surface(bottom.points.copy(), top_poles, degree, top_law, roof_span, meta or {})
    t = np.linspace(0.0, 1.0, 4097)
    height = surface.top(t)[:, 2] - surface.bottom(t)[:, 2]
    if height.min() <= 1e-6:
        k = int(np.argmin(height))
        pole = int(round(t[k] * (len(top_poles) - 1)))
        raise InputError(
            f"top curve is not above the bottom curve here (height {height[k]:.3f} m at "
            f"t = {t[k]:.3f}); give the bottom curve first, then the top",
            top.source,
            top.place_of(pole),
        )
    if reversed_against(bottom, top):
        raise InputError(
            "top curve runs the other way round from the bottom curve (the rulings would "
            "cross): list both curves' points in the same direction",
            top.source,
        )
    return surface
