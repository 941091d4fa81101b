"""Errors raised for bad input: each names the source and the place in it."""

from __future__ import annotations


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
        head = self.source or ""
        if self.place not in (None, ""):
            if isinstance(self.place, int):
                head = f"{head}:{self.place}" if head else f"line {self.place}"
            else:
                head = f"{head}: {self.place}" if head else str(self.place)
        msg = " ".join(self.message.split())
        return f"{head}: {msg}" if head else msg


class ModelError(InputError):
    """The model is inconsistent (unknown ids, duplicates, non-finite values...)."""
