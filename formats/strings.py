"""Strings as tokens and text lines: the escapes of the native format, exact for every
character, shared by every text carrier (native, the node/connectivity pair, VTK array
names, DXF XDATA and header properties).

A token is never empty and holds no white space, no control or other unprintable
character, no ``#`` and no ``%`` of its own: the empty string is ``-``, the string ``-``
is ``%2D``, and each character that needs it is written as the ``%XX`` bytes of its
UTF-8 encoding (a no-break space is ``%C2%A0``, U+2028 ``%E2%80%A8``), which
``urllib.parse.unquote`` decodes back. A leading ``[`` is escaped too (it would read as a
table header), and, where asked, the first character of a text that reads as a number.
"""

from __future__ import annotations

import re

import numpy as np

# a character a token cannot hold: white space, control characters, the escape and comment marks
TOKEN_ESC = re.compile(r"[%#\s\x00-\x1f\x7f-\x9f]")
# in a line of text (a meta value, a provenance line) single spaces between words stay
_LINE_ESC = re.compile(r"[%\x00-\x1f\x7f-\x9f]|(?! )\s|^ | \Z|(?<= ) ")


def percent(ch: str) -> str:
    """``%XX`` for every UTF-8 byte of ``ch``."""
    return "".join(f"%{b:02X}" for b in ch.encode("utf-8", "surrogatepass"))


def is_number(s: str) -> bool:
    """Whether ``float`` reads ``s``."""
    try:
        float(s)
    except ValueError:
        return False
    return True


def _needs(c: str) -> bool:
    return c in "%#" or c.isspace() or not c.isprintable()


def escape_token(s: str, number_like: bool = False) -> str:
    """One text value as a token (see the module's text); with ``number_like`` the first
    character of a text that reads as a number is escaped, so it stays text."""
    if s == "":
        return "-"
    if s == "-":
        return "%2D"
    if TOKEN_ESC.search(s) or not s.isprintable():
        s = "".join(percent(c) if _needs(c) else c for c in s)
    if s[0] == "[" or (number_like and is_number(s)):
        s = percent(s[0]) + s[1:]
    return s


def escape(values, number_like: bool = False) -> list[str]:
    """Each string of ``values`` as a token (each distinct string escaped once)."""
    values = [str(v) for v in values]
    done = {s: escape_token(s, number_like) for s in set(values)}
    return [done[s] for s in values]


def escape_line(s: str, start: bool = False) -> str:
    """A line of free text: ``%``, control characters and white space other than single
    spaces between words escaped; with ``start`` (the text begins the line) a leading
    ``[`` or ``#`` too, and ``-`` for the empty text."""
    t = _LINE_ESC.sub(lambda m: percent(m.group()), str(s))
    if not t.isprintable():
        t = "".join(c if c.isprintable() else percent(c) for c in t)
    if start:
        if t == "":
            return "-"
        if t == "-" or t[0] in "[#":
            t = percent(t[0]) + t[1:]
    return t


def unescape_line(s: str, start: bool = False) -> str:
    """The text of a line :func:`escape_line` wrote."""
    from urllib.parse import unquote

    if start and s == "-":
        return ""
    return unquote(s) if "%" in s else s


def unescape_token(s: str) -> str:
    """The text of one token."""
    from urllib.parse import unquote

    return "" if s == "-" else unquote(s) if "%" in s else s


def unescape(col) -> np.ndarray:
    """Tokens -> strings: ``-`` is empty, ``%XX`` bytes decoded as UTF-8."""
    col = list(col)
    special = {u for u in set(col) if u == "-" or "%" in u}
    if special:
        from urllib.parse import unquote

        table = {u: ("" if u == "-" else unquote(u)) for u in special}
        col = [table.get(u, u) for u in col]
    return np.array(col, dtype=str) if col else np.zeros(0, dtype="<U1")
