"""A check of an ASCII DXF's tag structure before ezdxf reads it, so that a damaged file
is refused with the line of the group code at fault (ezdxf's own errors name none).

Checked: every group code is an integer; every value of a floating-point group code is a
finite number (and a coordinate of an entity is below 1e15 in magnitude); sections open
and close; ``$ACADVER`` is a DXF version; the file ends with ``0 EOF`` (else it was cut
short: the message names the section and the last entity begun). Vectorised over the
distinct codes and the number columns.
"""

from __future__ import annotations

import re

import numpy as np

from .errors import InputError

VERSIONS = {
    "AC1006": "R10",
    "AC1009": "R12",
    "AC1012": "R13",
    "AC1014": "R14",
    "AC1015": "R2000",
    "AC1018": "R2004",
    "AC1021": "R2007",
    "AC1024": "R2010",
    "AC1027": "R2013",
    "AC1032": "R2018",
}
COORDINATE_LIMIT = 1e15  # drawing units; beyond it no wall is drawn


def _float_code(c: np.ndarray) -> np.ndarray:
    return (
        ((c >= 10) & (c <= 59))
        | ((c >= 110) & (c <= 149))
        | ((c >= 210) & (c <= 239))
        | ((c >= 460) & (c <= 469))
        | ((c >= 1010) & (c <= 1059))
    )


def check_structure(path: str, data: bytes) -> None:
    """Refuse ``data`` (the bytes of the ASCII DXF ``path``) with an InputError naming the
    line of the group code at fault; return quietly when the structure is sound."""
    lines = data.decode("latin-1").split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    if len(lines) < 2:
        raise InputError("not a DXF file: no group code / value pairs", path, 1)
    codes, values = lines[0::2], lines[1::2]
    table = {}
    for u in set(codes):
        try:
            table[u] = int(u)
        except ValueError:
            table[u] = None
    bad = [k for k, c in enumerate(codes) if table[c] is None]
    if bad:
        k = bad[0]
        if k == 0:
            raise InputError("not a DXF file: the first line is not a group code", path, 1)
        raise InputError(
            f"expected a group code (an integer), got {codes[k][:30]!r}", path, 2 * k + 1
        )
    code = np.fromiter((table[c] for c in codes), np.int64, len(codes))
    truncated = len(values) < len(codes)
    if truncated:
        code = code[: len(values)]
    zero = np.flatnonzero(code == 0)
    zval = [values[k].strip() for k in zero.tolist()]
    _check_sections(path, zero, zval, code, values, truncated)
    _check_numbers(path, code, values, zero, zval)


def _last_entity(values, code, zero, zval, upto: int) -> str:
    """The last entity begun before pair ``upto``: 'LINE entity #3A' (or its line)."""
    pos = int(np.searchsorted(zero, upto, side="right")) - 1
    if pos < 0:
        return ""
    s = int(zero[pos])
    handle = next(
        (values[k].strip() for k in range(s + 1, min(s + 4, len(code))) if code[k] == 5), None
    )
    return (
        f", in {zval[pos]} entity #{handle}" if handle else f", in {zval[pos]} at line {2 * s + 1}"
    )


def _check_sections(path, zero, zval, code, values, truncated) -> None:
    section = None
    for k, v in zip(zero.tolist(), zval, strict=True):
        if v == "SECTION":
            if section is not None:
                raise InputError(
                    f"SECTION inside section {section} (ENDSEC missing)", path, 2 * k + 1
                )
            name = values[k + 1].strip() if k + 1 < len(values) and code[k + 1] == 2 else None
            if name is None:
                raise InputError("SECTION without its name (group code 2)", path, 2 * k + 1)
            section = name
        elif v == "ENDSEC":
            if section is None:
                raise InputError("ENDSEC outside any section", path, 2 * k + 1)
            section = None
        elif v == "EOF":
            if section is not None:
                raise InputError(f"EOF inside section {section} (ENDSEC missing)", path, 2 * k + 1)
            return
        elif section == "HEADER" and v:
            raise InputError(f"unexpected {v[:30]!r} in the HEADER section", path, 2 * k + 1)
    last = 2 * len(values) + (1 if truncated else 0)
    where = f" inside section {section}" if section else ""
    inside = section in ("ENTITIES", "BLOCKS", "OBJECTS", "TABLES")
    ent = _last_entity(values, code, zero, zval, len(code)) if inside else ""
    raise InputError(
        f"truncated: the file ends{where}{ent} without the EOF marker", path, last or 1
    )


_VER = re.compile(r"^\s*\$ACADVER\s*$")


def _check_numbers(path, code, values, zero, zval) -> None:
    nine = np.flatnonzero(code == 9)
    for k in nine.tolist():
        if _VER.match(values[k]) and k + 1 < len(values):
            ver = values[k + 1].strip()
            if ver not in VERSIONS:
                raise InputError(
                    f"unknown DXF version {ver[:20]!r} ($ACADVER; known: AC1009 R12 .. "
                    "AC1032 R2018)",
                    path,
                    2 * k + 3,
                )
            break
    where = np.flatnonzero(_float_code(code))
    if not len(where):
        return
    texts = [values[k] for k in where.tolist()]
    try:
        nums = np.array(texts, dtype=float)
    except ValueError:
        for k, t in zip(where.tolist(), texts, strict=True):
            try:
                float(t)
            except ValueError:
                raise InputError(
                    f"group code {code[k]} needs a number, got {t.strip()[:30]!r}", path, 2 * k + 1
                ) from None
        raise
    bad = ~np.isfinite(nums)
    if bad.any():
        k = int(where[np.argmax(bad)])
        raise InputError(
            f"group code {code[k]} value {values[k].strip()!r} is not finite", path, 2 * k + 1
        )
    # entity coordinates (10-39) out of any drawing's range, in the ENTITIES section
    start = _section_pair(zero, zval, code, values, "ENTITIES")
    if start is None:
        return
    lo, hi = start
    coord = (code[where] >= 10) & (code[where] <= 39) & (where > lo) & (where < hi)
    huge = coord & (np.abs(nums) >= COORDINATE_LIMIT)
    if huge.any():
        k = int(where[np.argmax(huge)])
        raise InputError(
            f"coordinate {values[k].strip()} is out of range (|x| >= {COORDINATE_LIMIT:g})",
            path,
            2 * k + 1,
        )


def _section_pair(zero, zval, code, values, name: str):
    for pos, (k, v) in enumerate(zip(zero.tolist(), zval, strict=True)):
        if v == "SECTION" and k + 1 < len(values) and values[k + 1].strip() == name:
            end = next(
                (int(zero[q]) for q in range(pos + 1, len(zero)) if zval[q] == "ENDSEC"), len(code)
            )
            return k, end
    return None
