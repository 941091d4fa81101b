"""Small text inputs (polygons, control points, laws): their data lines and numbers.

``#`` starts a comment; blank lines are skipped; lines are numbered from 1 as an editor
shows them, so every message can name its line.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

from .errors import InputError


def data_lines(path: str, what: str) -> Iterator[tuple[int, str, str]]:
    """(line number, the line without its comment and edge spaces, the raw line) for each
    line holding data; a missing or unreadable file is an :class:`InputError`."""
    try:
        with open(path, encoding="utf-8-sig") as f:
            text = f.read()
    except FileNotFoundError:
        raise InputError("no such file", path) from None
    except IsADirectoryError:
        raise InputError(f"is a folder, not a {what}", path) from None
    except UnicodeDecodeError:
        raise InputError(f"not a text file ({what})", path) from None
    except OSError as e:
        raise InputError(f"cannot read the {what}: {e.strerror or e}", path) from None
    for no, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if line:
            yield no, line, raw


def numbers(fields: list[str], path: str, no: int, line: str) -> list[float]:
    """``fields`` as finite floats; otherwise an error naming the line."""
    try:
        values = [float(f) for f in fields]
    except ValueError:
        raise InputError(f"not a number in {line.strip()[:40]!r}", path, no) from None
    if not all(math.isfinite(v) for v in values):
        raise InputError(f"non-finite number in {line.strip()[:40]!r}", path, no)
    return values
