"""Drawing units of a DXF: the ``$INSUNITS`` codes, ``--units`` names, and the check that
a drawing's size is plausible for a wall in the unit assumed."""

from __future__ import annotations

import math
import warnings

from .errors import InputError

# $INSUNITS code -> (name, metres per drawing unit); 0 is "unitless"
INSUNITS = {
    0: ("unitless", None),
    1: ("in", 0.0254),
    2: ("ft", 0.3048),
    3: ("mi", 1609.344),
    4: ("mm", 1e-3),
    5: ("cm", 1e-2),
    6: ("m", 1.0),
    7: ("km", 1e3),
    8: ("microinch", 2.54e-8),
    9: ("mil", 2.54e-5),
    10: ("yd", 0.9144),
    11: ("angstrom", 1e-10),
    12: ("nm", 1e-9),
    13: ("um", 1e-6),
    14: ("dm", 0.1),
    15: ("dam", 10.0),
    16: ("hm", 100.0),
    17: ("Gm", 1e9),
    18: ("au", 1.495978707e11),
    19: ("ly", 9.4607304725808e15),
    20: ("pc", 3.0856775814913673e16),
    21: ("us-ft", 1200 / 3937),
}
# the names --units accepts (a wall is drawn in one of these)
UNIT_NAMES = ("mm", "cm", "dm", "m", "km", "in", "ft", "yd", "us-ft")
METRES = {name: f for name, f in INSUNITS.values() if f is not None}
CODE_OF = {name: code for code, (name, _) in INSUNITS.items()}
# a wall's bounding-box diagonal outside these (m) is implausible for the unit assumed
PLAUSIBLE_M = (0.5, 2000.0)
# beyond this (m) a coordinate is no wall at all: refused
LARGEST_M = 1e7


def metres_per_unit(insunits) -> float:
    """The length of one drawing unit in metres for a ``$INSUNITS`` code; 0 (unitless) and
    a missing code are taken as metres; an unknown code is refused."""
    try:
        code = int(insunits)
    except (TypeError, ValueError):
        code = 0
    if code not in INSUNITS:
        raise InputError(f"unknown $INSUNITS code {code} (give the unit with --units)")
    return INSUNITS[code][1] or 1.0


def drawing_scale(header_code, units: str | None, source: str) -> tuple[float, str]:
    """Metres per drawing unit and the unit's name: ``units`` (a :data:`UNIT_NAMES` name)
    when given, else the header's ``$INSUNITS``. A missing/unitless header with no
    ``units`` is taken as metres, and said (``warnings.warn``)."""
    if units is not None:
        if units not in METRES or units not in UNIT_NAMES:
            raise InputError(f"--units must be one of {', '.join(UNIT_NAMES)}, got {units!r}")
        return METRES[units], units
    try:
        code = int(header_code) if header_code is not None else 0
    except (TypeError, ValueError):
        code = 0
    if code == 0:
        warnings.warn(
            f"{source}: the drawing declares no unit ($INSUNITS missing or 0): taken as metres "
            "(give --units mm|cm|m|in|ft... to say otherwise)",
            stacklevel=2,
        )
        return 1.0, "m"
    try:
        return metres_per_unit(code), INSUNITS[code][0]
    except InputError as e:
        raise e.located(source, "header $INSUNITS") from None


def check_extent(diagonal_m: float, unit: str, source: str) -> None:
    """Warn when a wall whose bounding box has this diagonal (m) is implausible in
    ``unit``, naming the unit that would make it plausible; refuse absurd sizes."""
    if not math.isfinite(diagonal_m) or diagonal_m > LARGEST_M:
        raise InputError(
            f"the drawing spans {diagonal_m:.3g} m in {unit}: coordinates too large for a wall",
            source,
        )
    lo, hi = PLAUSIBLE_M
    if diagonal_m <= 0 or lo <= diagonal_m <= hi:
        return
    per_unit = METRES.get(unit, 1.0)
    raw = diagonal_m / per_unit
    best = min(
        (u for u in UNIT_NAMES if lo <= raw * METRES[u] <= hi),
        key=lambda u: abs(math.log10(raw * METRES[u] / 50.0)),
        default=None,
    )
    hint = (
        f"; in {best} it would be {raw * METRES[best]:.4g} m (give --units {best})" if best else ""
    )
    size = "large" if diagonal_m > hi else "small"
    warnings.warn(
        f"{source}: the drawing's extent is {diagonal_m:.4g} m with the unit taken as {unit}: "
        f"implausibly {size} for a wall{hint}",
        stacklevel=2,
    )
