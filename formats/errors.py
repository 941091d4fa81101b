"""Errors raised for bad input: each names the source and the place in it."""

from __future__ import annotations

import re

#: the longest quoted value a message shows whole (characters)
SHOWN = 60
_QUOTED = re.compile(rf"'[^'\n]{{{SHOWN + 1},}}'|\"[^\"\n]{{{SHOWN + 1},}}\"")


def shown(value: object, limit: int = SHOWN) -> str:
    """``repr`` of ``value`` for a message, cut to about ``limit`` characters: a huge
    token (a 200 MB line without a space) is not echoed whole to stderr."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        return str(value)
    if type(value).__module__ == "numpy" and getattr(value, "dtype", None) is not None:
        if value.dtype.kind in "iuf":
            return str(value)
    text = str(value)
    if len(text) <= limit:
        return repr(text)
    return f"{text[:limit]!r}... ({len(text):,} characters)"


def clip(message: str) -> str:
    """``message`` on one line with every quoted value longer than :data:`SHOWN`
    characters cut (as :func:`shown`); the one place every message passes through."""
    if len(message) <= SHOWN + 2 and "\n" not in message:
        return message
    cut = _QUOTED.sub(lambda m: shown(m.group()[1:-1]), message)
    return " ".join(cut.split())


class InputError(Exception):
    """Bad input data. ``str(err)`` is one line: ``source:place: message``.

    ``source`` is a path (or ``<stdin>``), ``place`` a line number, a ``sheet!cell``
    reference, a DXF entity, or empty when the whole input is at fault.
    """

    def __init__(self, message: str, source: str | None = None, place: str | int | None = None):
        self.message = message
        self.source = source
        self.place = place
        super().__init__(self.__str__())

    def located(self, source: str | None = None, place: str | int | None = None) -> InputError:
        """Return a copy with the source and place filled in where missing."""
        return InputError(
            self.message,
            self.source if self.source is not None else source,
            self.place if self.place is not None else place,
        )

    def __str__(self) -> str:
        head = clip(self.source or "")
        if self.place not in (None, ""):
            if isinstance(self.place, int):
                head = f"{head}:{self.place}" if head else f"line {self.place}"
            else:
                head = f"{head}: {self.place}" if head else str(self.place)
        msg = clip(self.message)
        return f"{head}: {msg}" if head else msg


class ModelError(InputError):
    """The model is inconsistent (unknown ids, duplicates, non-finite values...)."""
