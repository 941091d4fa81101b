"""The model's meta and provenance in a DXF header, and what a DXF cannot carry.

Each meta entry is one header custom property (``$CUSTOMPROPERTYTAG`` /
``$CUSTOMPROPERTY``) named ``meta:<key>``, each provenance line one named
``provenance:<n>``; keys and values are escaped as in the native format, so spaces, line
breaks and ``%`` survive. Tables and columns beyond the geometry (supports, loads,
results, node normals, ...) have no place in a DXF: writing warns that they are dropped.
"""

from __future__ import annotations

import re
import warnings

from .errors import InputError
from .model import Model

LEGEND_MARK = "cellwall model DXF"  # first legend row of every model DXF cellwall writes
HEADER_TEXT = 2049  # characters in one DXF header string
CARRIED = {
    "nodes": ("id", "x", "y", "z", "tags"),
    "lines": ("id", "i", "j", "section"),
    "cells": ("id", "nodes"),
}
_PROP = re.compile(
    r"  9\n\$CUSTOMPROPERTYTAG\n  1\n([^\n]*)\n  9\n\$CUSTOMPROPERTY\n  1\n([^\n]*)\n"
)


def dxf_escape(values: list[str]) -> list[str]:
    """The native format's escapes, and ``%XX`` (UTF-8 bytes) for every character a DXF
    string cannot hold as it is: control characters, DXF's ``^`` and ``\\`` escapes."""
    from .strings import escape, percent

    out = []
    for s in escape(values):
        if s.isprintable() and "^" not in s and "\\" not in s:
            out.append(s)
        else:
            out.append("".join(c if c.isprintable() and c not in "^\\" else percent(c) for c in s))
    return out


def _esc(s: str) -> str:
    return dxf_escape([s])[0]


def _unesc(s: str) -> str:
    from .strings import unescape

    return str(unescape([s])[0])


def properties(model: Model) -> list[tuple[str, str]]:
    """``(tag, value)`` header custom properties of the model's meta and provenance."""
    props = [(f"meta:{_esc(str(k))}", _esc(str(v))) for k, v in model.meta.items()]
    props += [(f"provenance:{n}", _esc(line)) for n, line in enumerate(model.provenance, 1)]
    for tag, value in props:
        if max(len(tag), len(value)) > HEADER_TEXT:
            raise InputError(
                f"{tag[:40]!r}: longer than the {HEADER_TEXT} characters a DXF header string holds"
            )
    return props


def warn_dropped(model: Model) -> None:
    """Warn (``warnings.warn``) about the tables and columns a DXF does not carry."""
    dropped = []
    for name, table in model.tables.items():
        if name not in CARRIED:
            if len(table):
                dropped.append(f"table {name}")
            continue
        extra = [c for c in table.names if c not in CARRIED[name]]
        if extra:
            dropped.append(f"{name} columns {', '.join(extra)}")
    if dropped:
        warnings.warn(
            f"DXF does not carry {'; '.join(dropped)}: dropped (write native text or xlsx to "
            "keep them)",
            stacklevel=3,
        )


def from_pairs(pairs) -> tuple[dict[str, str], list[str]]:
    """Meta and provenance from ``(tag, value)`` pairs (other properties are ignored)."""
    meta, prov = {}, []
    for tag, value in pairs:
        if tag.startswith("meta:"):
            meta[_unesc(tag[5:])] = _unesc(value)
        elif tag.startswith("provenance:"):
            prov.append((int(tag[11:]) if tag[11:].isdigit() else 0, _unesc(value)))
    return meta, [line for _, line in sorted(prov, key=lambda p: p[0])]


def header_meta(doc) -> dict[str, str]:
    """The meta stored in an ezdxf document's header."""
    return from_pairs(doc.header.custom_vars)[0]


def header_pairs(text: str) -> list[tuple[str, str]]:
    """The custom properties of a DXF text's HEADER section."""
    end = text.find("ENDSEC")
    return _PROP.findall(text[: end if end > 0 else None])
