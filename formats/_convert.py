"""Column conversion shared by the carriers: strings -> numbers, with the bad row located.

Conversions are vectorised; only when one fails is the column walked again to find the
first bad value, so that the error can name its line (or cell, or entity).
"""

from __future__ import annotations

import gc
from collections.abc import Callable, Sequence
from contextlib import contextmanager

import numpy as np

from .errors import InputError
from .model import Model
from .validate import check, implausible, warn_implausible


def to_int(
    tokens: Sequence[str], what: str, source: str, place_of: Callable[[int], str | int]
) -> np.ndarray:
    """Integers from string tokens; a bad token raises :class:`InputError` at its place."""
    if len(tokens) == 0:
        return np.zeros(0, np.int64)
    try:
        return np.fromiter(map(int, tokens), np.int64, len(tokens))
    except (ValueError, OverflowError, TypeError):
        pass
    for k, s in enumerate(tokens):
        try:
            int(s)
        except (ValueError, OverflowError):
            raise InputError(f"{what} must be an integer, got {s!r}", source, place_of(k)) from None
    raise AssertionError("unreachable")  # pragma: no cover


def to_float(
    tokens: Sequence[str], what: str, source: str, place_of: Callable[[int], str | int]
) -> np.ndarray:
    """Finite floats from string tokens; a bad or non-finite token raises at its place."""
    if len(tokens) == 0:
        return np.zeros(0, float)
    try:
        a = np.fromiter(map(float, tokens), float, len(tokens))
    except (ValueError, OverflowError, TypeError):
        a = None
    if a is not None and np.isfinite(a).all():
        return a
    for k, s in enumerate(tokens):
        try:
            v = float(s)
        except (ValueError, OverflowError):
            raise InputError(f"{what} must be a number, got {s!r}", source, place_of(k)) from None
        if not np.isfinite(v):
            raise InputError(f"{what} must be finite, got {s!r}", source, place_of(k))
    raise AssertionError("unreachable")  # pragma: no cover


def require_consistent(
    model: Model, locate: Callable[[str, int], tuple[str, str | int | None]]
) -> Model:
    """Raise the first consistency problem of ``model`` at ``locate(table, row)``.

    ``locate`` returns ``(source, place)``: the carrier knows which file (or sheet) and
    which line (or cell, or entity) holds a table row.
    """
    problems = check(model)
    if problems:
        p = problems[0]
        source, place = locate(p.table, p.row)
        raise InputError(p.message, source, place)
    for p in implausible(model):
        source, place = locate(p.table, p.row)
        warn_implausible(model, str(InputError("", source, place)).rstrip(": "))
        break
    return model


@contextmanager
def no_gc():
    """Pause the cyclic garbage collector while a parser makes millions of small objects."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


# what a carrier that does not carry everything keeps: table -> columns (None: all)
KEPT: dict[str, dict[str, tuple[str, ...] | None]] = {
    "pair": {
        "nodes": ("id", "x", "y", "z", "tags"),
        "lines": ("id", "i", "j", "section"),
        "cells": ("id", "nodes"),
    },
    "vtu": {
        "nodes": ("id", "x", "y", "z", "tags", "nx", "ny", "nz"),
        "lines": ("id", "i", "j", "section", "vx", "vy", "vz"),
        "cells": ("id", "nodes"),
        "displacements": None,
        "reactions": None,
        "modes": None,
        "stresses": ("case", "line", "von_mises"),
    },
}
KEPT["vtk"] = KEPT["vtu"]


def dropped(model: Model, carrier: str) -> list[str]:
    """What ``carrier`` cannot carry of ``model``: meta, provenance, whole tables and
    columns, as words for a warning (empty for a carrier that carries everything)."""
    kept = KEPT.get(carrier)
    if kept is None:
        return []
    out = ["meta"] if model.meta else []
    out += ["provenance"] if model.provenance else []
    for name, t in model.tables.items():
        if not len(t) and name not in ("nodes", "lines", "cells"):
            continue
        if name not in kept:
            out.append(f"[{name}]")
            continue
        cols = kept[name]
        extra = [c for c in t.names if cols is not None and c not in cols]
        if name == "stresses":
            out.append("[stresses] but the largest von Mises stress per line and case")
        elif extra:
            out.append(f"[{name}] {' '.join(extra)}")
    return out
