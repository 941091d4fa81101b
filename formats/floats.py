"""Shortest round-trip texts of whole float arrays at once, and numbers read back.

orjson formats float64 arrays with Ryu in C: the shortest digits that read back to the
same double, some 5 times faster than ``repr`` value by value. Its texts are those of
``repr`` but for where the exponent starts (``0.00001`` for ``1e-05``, ``1e-7`` for
``1e-07``); any reader of floats takes both. Without orjson, or for values that JSON
cannot hold (nan, inf), the callers fall back to ``repr``.

Reading, :func:`parse_numbers` hands a column's tokens to orjson's number parser as one
JSON array (correctly rounded, about 1.5 times as fast as numpy's conversion of a list of
strings); whatever it cannot be sure of (nan, a decimal comma, a word) is left to the
caller's exact path, which also names a bad token.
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


def _has_negative_zero(joined: str) -> bool:
    """A token "-0": an integer to JSON (0), -0.0 to ``float``."""
    return ",-0," in joined or joined.startswith("-0,") or joined.endswith(",-0") or joined == "-0"


def parse_numbers(tokens: list[str], kind: str) -> np.ndarray | None:
    """The tokens of a column as float64 (kind "float") or int64 (kind "int"), read as
    Python's ``float`` / ``int`` would; None where the fast path cannot be sure of
    that (the caller then converts token by token)."""
    if _orjson is None or not tokens:
        return None
    joined = ",".join(tokens)
    if "true" in joined or "false" in joined:  # JSON literals, no numbers to float()
        return None
    try:
        v = np.array(_orjson.loads("[" + joined + "]"))
    except (ValueError, TypeError, OverflowError):
        return None
    if v.shape != (len(tokens),):
        return None  # a token held a comma or brackets
    if kind == "int":
        return v if v.dtype == np.int64 else None
    if v.dtype.kind not in "if" or _has_negative_zero(joined):
        return None
    return v.astype(np.float64, copy=False)
