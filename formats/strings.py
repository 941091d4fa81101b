"""Strings as single tokens: the escapes of the native format, exact for every character.

A token is never empty and holds no white space, no control or other unprintable
character, no ``#`` and no ``%`` of its own: the empty string is ``-``, the string ``-``
is ``%2D``, and each character that needs it is written as the ``%XX`` bytes of its
UTF-8 encoding (a no-break space is ``%C2%A0``, U+2028 ``%E2%80%A8``), which
:func:`unescape` (``urllib.parse.unquote``) decodes back. Used by the carriers whose
strings ride as tokens or names: the node/connectivity pair and the VTK array names.
"""

from __future__ import annotations

import numpy as np


def _needs(c: str) -> bool:
    return c in "%#" or c.isspace() or not c.isprintable()


def _escape_one(s: str) -> str:
    if s == "":
        return "-"
    if s == "-":
        return "%2D"
    if not any(_needs(c) for c in s):
        return s
    return "".join("".join(f"%{b:02X}" for b in c.encode("utf-8")) if _needs(c) else c for c in s)


def escape(values) -> list[str]:
    """Each string of ``values`` as a token (each distinct string escaped once)."""
    values = [str(v) for v in values]
    done = {s: _escape_one(s) for s in set(values)}
    return [done[s] for s in values]


def unescape(col) -> np.ndarray:
    """Tokens -> strings: ``-`` is empty, ``%XX`` bytes decoded as UTF-8 (the native
    reader's own unescaping, which reads these escapes exactly)."""
    from .native import unescape as native_unescape

    return native_unescape(col)
