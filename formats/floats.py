"""Shortest round-trip texts of whole float arrays at once.

orjson formats float64 arrays with Ryu in C: the shortest digits that read back to the
same double, some 5 times faster than ``repr`` value by value. Its texts are those of
``repr`` but for where the exponent starts (``0.00001`` for ``1e-05``, ``1e-7`` for
``1e-07``); any reader of floats takes both. Without orjson, or for values that JSON
cannot hold (nan, inf), the callers fall back to ``repr``.
"""

from __future__ import annotations

import numpy as np

try:  # a wheel on every platform; a dependency of cellwall
    import orjson as _orjson
except ImportError:  # pragma: no cover - kept working, slower
    _orjson = None

_OPTION = 0 if _orjson is None else _orjson.OPT_SERIALIZE_NUMPY
_JSON_TO_ROWS = bytes.maketrans(b",]", b" \n")


def _json(a: np.ndarray) -> bytes | None:
    if _orjson is None or a.size == 0 or not np.isfinite(a).all():
        return None
    return _orjson.dumps(np.ascontiguousarray(a, dtype=np.float64), option=_OPTION)


def float_texts(a: np.ndarray) -> list[str] | None:
    """The text of every value of ``a`` (1-D), or None (empty, nan/inf, no orjson)."""
    raw = _json(np.asarray(a, dtype=float).reshape(-1))
    return None if raw is None else raw[1:-1].decode("ascii").split(",")


def float_rows(block: np.ndarray) -> list[str] | None:
    """The rows of ``block`` (n, k) as texts ``'a b c'``, or None as :func:`float_texts`."""
    raw = _json(np.asarray(block, dtype=float))
    if raw is None:
        return None
    # [[a,b],[c,d]] -> "a b\n c d\n\n" in one pass, then the rows
    return raw.translate(_JSON_TO_ROWS, b"[").decode("ascii")[:-2].split("\n ")
