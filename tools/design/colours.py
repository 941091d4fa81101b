"""Colour scales for the browser view without starting matplotlib.

``jet`` (the stress colours of ``cw-plot`` and ``cw-view``) is matplotlib's piecewise
linear map, evaluated as matplotlib does: a 256-entry table interpolated from the map's
break points (matplotlib's arithmetic), a value x in [0, 1] picking the entry
``int(x * 256)`` (the last one for 1). The other maps are taken from matplotlib.
tests/tools/test_view.py checks the scale against matplotlib's.
"""

from __future__ import annotations

import numpy as np

# matplotlib's jet: (x, value) break points per channel
_JET = (
    ((0.0, 0.0), (0.35, 0.0), (0.66, 1.0), (0.89, 1.0), (1.0, 0.5)),
    ((0.0, 0.0), (0.125, 0.0), (0.375, 1.0), (0.64, 1.0), (0.91, 0.0), (1.0, 0.0)),
    ((0.0, 0.5), (0.11, 1.0), (0.34, 1.0), (0.65, 0.0), (1.0, 0.0)),
)
_N = 256


def _table(points) -> np.ndarray:
    """The 256 entries of one channel, linear between the break points (as matplotlib's
    ``_create_lookup_table`` computes them, on the scaled axis 0 ... 255)."""
    x, y = (np.array(points, float) * [_N - 1, 1]).T
    xind = (_N - 1) * np.linspace(0, 1, _N)
    ind = np.searchsorted(x, xind)[1:-1]
    distance = (xind[1:-1] - x[ind - 1]) / (x[ind] - x[ind - 1])
    lut = np.concatenate([[y[0]], distance * (y[ind] - y[ind - 1]) + y[ind - 1], [y[-1]]])
    return np.clip(lut, 0.0, 1.0)


def _jet(x: np.ndarray) -> np.ndarray:
    lut = np.column_stack([_table(points) for points in _JET])
    k = np.clip((np.asarray(x, float) * _N).astype(int), 0, _N - 1)
    return lut[k]


def to_hex(rgb) -> str:
    """``#rrggbb`` of an RGB(A) colour in [0, 1] (matplotlib's rounding)."""
    return "#" + "".join(format(round(float(v) * 255), "02x") for v in list(rgb)[:3])


def colour_scale(name: str, n: int = 11) -> list[list]:
    """A plotly colour scale: ``n`` evenly spaced stops of the colour map ``name``."""
    x = [k / (n - 1) for k in range(n)]
    if name == "jet":
        rgb = _jet(np.array(x))
    else:
        import matplotlib

        rgb = matplotlib.colormaps[name](x)
    return [[xk, to_hex(c)] for xk, c in zip(x, rgb, strict=True)]
