"""The native text format: one sectioned, versioned, line-oriented file.

See ``docs/formats.md`` for the specification. Reading and writing are vectorised:
a table body is split into tokens once and converted column by column (numbers through
:func:`~cellwall.formats.floats.parse_numbers`); the row-by-row path only runs to locate
an error.
"""

from __future__ import annotations

import itertools
import re

import numpy as np

from .errors import InputError
from .floats import float_rows, parse_numbers
from .model import Model, Ragged, Table
from .schema import kind_of, missing_columns, unit_of
from .strings import (
    TOKEN_ESC,
    escape,
    escape_line,
    escape_token,
    unescape,
    unescape_line,
    unescape_token,
)
from .validate import require_valid

MAGIC = "cellwall-model"
VERSION = 1
HEADER_RE = re.compile(r"^\[([A-Za-z_][A-Za-z0-9_]*)\](?:[ \t]+(\S+))?[ \t]*\r?$", re.M)
TEXT_SECTIONS = ("meta", "provenance")
_HAS_GAPS = re.compile(r"^[ \t]*(#|\r?$)", re.M)
_GAP_START = re.compile(r"\n[ \t\r\n#]")
_NAME_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


# -- writing -------------------------------------------------------------------------------
def dumps(model: Model) -> str:
    """The native text of ``model``."""
    parts = [f"{MAGIC} {VERSION}\n", "# units: m, kN, kNm, kN/m2; stresses MPa\n"]
    if model.meta:
        parts.append("[meta]\n")
        for k, v in model.meta.items():
            parts.append(f"{escape_token(str(k))} {escape_line(v)}\n")
    for name, table in model.tables.items():
        parts.append(_dump_table(name, table))
    if model.provenance:
        parts.append("[provenance]\n")
        for line in model.provenance:
            parts.append(escape_line(line, start=True) + "\n")
    parts.append("[end]\n")
    return "".join(parts)


def _check_names(name: str, names: list[str]) -> None:
    if not _NAME_RE.match(name) or name in ("end", *TEXT_SECTIONS):
        raise ValueError(f"table name {name!r} cannot be written (letters, digits, _)")
    for c in names:
        if not c or TOKEN_ESC.search(c) or c[0] == "[":
            raise ValueError(f"[{name}] column name {c!r} cannot be written (no spaces, #, %)")


def _dump_table(name: str, table: Table) -> str:
    n = len(table)
    names = table.names
    _check_names(name, names)
    units = [unit_of(name, c) for c in names]
    out = [f"[{name}] {n}\n"]
    if any(u != "-" for u in units):
        with_units = [f"{c}={u}" for c, u in zip(names, units, strict=True) if u != "-"]
        out.append("# units: " + " ".join(with_units) + "\n")
    out.append(" ".join(names) + "\n")
    if n == 0:
        return "".join(out)
    cols: list[list] = []  # one list of values, or of row texts of a numeric block, a column
    ragged = None
    block: list[np.ndarray] = []  # consecutive float columns, written together

    def close_block() -> None:
        if block:
            cols.extend(_float_texts(np.column_stack(block)))
            block.clear()

    for c in names:
        v = table[c]
        kind = kind_of(name, c, v)
        if kind == "float":
            block.append(np.asarray(v, dtype=float))
            continue
        close_block()
        if kind == "ragged":
            ragged = v
        elif kind in ("str", "tags"):
            uniq, inv = np.unique(np.asarray(v, dtype=str), return_inverse=True)
            # a column the schema does not know is read back by its values' kind
            esc = escape(uniq.tolist(), number_like=_unknown(name, c))
            cols.append([esc[k] for k in inv.ravel().tolist()])
        else:
            cols.append(np.asarray(v, dtype=np.int64).tolist())
    close_block()
    if ragged is None:
        fmt = " ".join(["%s"] * len(cols)) + "\n"
        out.append((fmt * n) % tuple(itertools.chain.from_iterable(zip(*cols, strict=True))))
    else:
        counts = ragged.counts.tolist()
        vals = ragged.tolists()
        head = list(zip(*cols, strict=True)) if cols else [()] * n
        rows = []
        for h, c, v in zip(head, counts, vals, strict=True):
            rows.append(" ".join(map(str, (*h, c, *v))))
        out.append("\n".join(rows) + "\n")
    return "".join(out)


def _float_texts(block: np.ndarray) -> list[list]:
    """Columns of ``block`` (n, k) to write: one column of row texts ``'a b c'`` at once
    (:func:`.floats.float_rows`), or the values column by column for ``repr``."""
    rows = float_rows(block)
    return [rows] if rows is not None else [col.tolist() for col in block.T]


# -- reading -------------------------------------------------------------------------------
def _headers(text: str) -> list[tuple[str, str | None, int, int, int]]:
    """(name, count, start, end, line) of every header line: a line starting with ``[``."""
    out = []
    pos, line = 0, 1
    while True:
        k = text.find("\n[", pos)
        if k < 0:
            return out
        line += text.count("\n", pos, k + 1)
        pos = k + 1
        m = HEADER_RE.match(text, pos)
        if m:
            out.append((m.group(1), m.group(2), m.start(), m.end(), line))


def loads(text: str, source: str = "<stdin>", validate: bool = True) -> Model:
    """Parse native text; raise :class:`InputError` naming ``source`` and the line."""
    if "\x00" in text[:4096]:
        raise InputError("not a cellwall model file (binary data)", source, 1)
    first = text.split("\n", 1)[0].strip()
    parts = first.split()
    if not parts or parts[0] != MAGIC:
        if not text.strip():
            raise InputError("empty file (expected a cellwall model)", source)
        raise InputError(f"not a cellwall model file (first line must be '{MAGIC} N')", source, 1)
    if len(parts) != 2 or not parts[1].isdigit():
        raise InputError(f"first line must be '{MAGIC} N' with a version number", source, 1)
    if int(parts[1]) > VERSION:
        raise InputError(
            f"format version {parts[1]} is newer than this program reads ({VERSION})", source, 1
        )
    heads = _headers(text)
    if not heads or heads[-1][0] != "end":
        nlines = text.count("\n") + (0 if text.endswith("\n") else 1)
        raise InputError("file is truncated (no closing [end] line)", source, nlines)
    # anything but comments and blanks between the magic line and the first header?
    pre = text[len(first) : heads[0][2]]
    for k, ln in enumerate(pre.split("\n")[1:], start=2):
        if ln.strip() and not ln.lstrip().startswith("#"):
            raise InputError("text outside any [section]", source, k)
    model = Model(tables={})
    tables: dict[str, Table] = {}
    row_lines: dict[str, object] = {}
    seen: set[str] = set()
    for h, nxt in zip(heads[:-1], heads[1:], strict=True):
        name, count, _, hend, hline = h
        if name in seen:
            raise InputError(f"section [{name}] appears twice", source, hline)
        seen.add(name)
        body = text[hend + 1 : nxt[2]] if hend < nxt[2] else ""
        if name == "end":
            raise InputError("[end] before the end of the file", source, hline)
        if name in TEXT_SECTIONS:
            lines = [ln for ln in body.split("\n") if ln.strip() and not ln.startswith("#")]
            if name == "meta":
                for ln in lines:
                    k, _, v = ln.strip().partition(" ")
                    model.meta[unescape_token(k)] = unescape_line(v.strip())
            else:
                model.provenance.extend(unescape_line(ln.strip(), start=True) for ln in lines)
            continue
        if count is None or not count.isdigit():
            raise InputError(f"section [{name}] needs a row count: '[{name}] N'", source, hline)
        table, row_line = _read_table(name, int(count), body, hline + 1, source)
        tables[name] = table
        row_lines[name] = row_line
    model.tables = tables
    model.__post_init__()
    if validate:
        try:
            require_valid(
                model, locate=lambda t, r: row_lines[t](r) if t in row_lines and r >= 0 else None
            )
        except InputError as e:
            raise e.located(source) from None
    return model


def _has_gaps(rest: str) -> bool:
    """Comment or blank lines (or indented rows) among a table's rows?"""
    end = len(rest) - 1 if rest.endswith("\n") else len(rest)
    if end <= 0:
        return False
    if rest[0] in " \t\r\n#" or _GAP_START.search(rest, 0, end):
        return bool(_HAS_GAPS.search(rest, 0, end))
    return False


def _read_table(name: str, count: int, body: str, start: int, source: str):
    """Parse one table body whose first line is ``start``; return it and a row -> line map."""
    pos, k = 0, 0
    names: list[str] = []
    while pos < len(body):
        nl = body.find("\n", pos)
        nl = len(body) if nl < 0 else nl
        ln = body[pos:nl]
        pos = nl + 1
        if ln.strip() and not ln.lstrip().startswith("#"):
            names = ln.split()
            break
        k += 1
    if not names:
        raise InputError(f"section [{name}] has no column header line", source, start)
    header_line = start + k
    if len(set(names)) != len(names):
        raise InputError(f"section [{name}] repeats a column name", source, header_line)
    miss = missing_columns(name, names)
    if miss:
        raise InputError(
            f"section [{name}] lacks column(s) {', '.join(miss)} (header: {' '.join(names)})",
            source,
            header_line,
        )
    rest = body[pos:]
    first_row_line = header_line + 1
    lines_no = None
    if _has_gaps(rest):
        # comments or blank lines among the rows: keep their line numbers
        raw = rest.split("\n")
        if raw and raw[-1] == "":
            raw.pop()
        idx = [i for i, r in enumerate(raw) if r.strip() and not r.lstrip().startswith("#")]
        lines_no = np.asarray(idx, dtype=np.int64) + first_row_line
        rest = "\n".join(raw[i] for i in idx) + ("\n" if idx else "")
        nrows = len(idx)
        last_line = first_row_line + len(raw) - 1
    else:
        nrows = rest.count("\n") + (1 if rest and not rest.endswith("\n") else 0)
        last_line = first_row_line + nrows - 1
    if nrows != count:
        what = "truncated" if nrows < count else "longer than declared"
        raise InputError(
            f"section [{name}] declares {count} rows but has {nrows} ({what})",
            source,
            max(last_line, header_line),
        )

    def row_line(r: int) -> int:
        return int(lines_no[r]) if lines_no is not None else first_row_line + r

    kinds = [kind_of(name, c, None) if not _unknown(name, c) else "infer" for c in names]
    if "ragged" in kinds:
        if kinds[-1] != "ragged" or kinds.count("ragged") > 1:
            raise InputError("a ragged column must be the last one", source, header_line)
        rows = rest.split("\n")[:nrows]
        table = _parse_ragged(name, names, kinds, rows, row_line, source)
    else:
        table = _parse_fixed(name, names, kinds, rest, nrows, row_line, source)
    return table, row_line


def _unknown(table: str, column: str) -> bool:
    from .schema import column_spec

    return column_spec(table, column) is None


def _infer(col: list[str]) -> np.ndarray:
    """Kind of a column the schema does not know, from its tokens: int, else float, else
    text (an escaped token is always text)."""
    for dt in (np.int64, np.float64):
        try:
            return np.array(col, dtype=dt)
        except (ValueError, OverflowError):
            continue
    return unescape(col)


def _parse_fixed(name, names, kinds, text, n, row_line, source) -> Table:
    ncol = len(names)
    tokens = text.split()
    if len(tokens) != n * ncol:
        for r, row in enumerate(text.split("\n")):
            got = len(row.split())
            if got != ncol:
                raise InputError(
                    f"[{name}] row has {got} values, expected {ncol} ({' '.join(names)})",
                    source,
                    row_line(r),
                )
    cols = {}
    for c, (cname, kind) in enumerate(zip(names, kinds, strict=True)):
        cols[cname] = _convert(tokens[c::ncol], kind, name, cname, row_line, source)
    return Table(cols)


def _convert(col: list[str], kind: str, table: str, cname: str, row_line, source):
    """Convert one column of tokens; locate the first bad token on failure."""
    if kind in ("str", "tags"):
        return unescape(col)
    if kind == "infer":
        return _infer(col)
    dt = np.int64 if kind == "int" else np.float64
    fast = parse_numbers(col, kind)
    if fast is not None:
        return fast
    try:
        return np.array(col, dtype=dt) if col else np.zeros(0, dtype=dt)
    except (ValueError, OverflowError):
        pass
    for r, s in enumerate(col):
        if not _token_ok(s, kind):
            what = "an integer" if kind == "int" else "a number"
            raise InputError(
                f"[{table}] column '{cname}' must be {what}, got {s!r}", source, row_line(r)
            ) from None
    raise AssertionError("unreachable: a column failed to convert but no token is bad")


def _token_ok(s: str, kind: str) -> bool:
    try:
        if kind == "float":
            float(s)
            return True
        return -(2**63) <= int(s) < 2**63
    except (ValueError, OverflowError):
        return False


def _parse_ragged(name, names, kinds, rows, row_line, source) -> Table:
    nfix = len(names) - 1
    heads: list[list[str]] = []
    offsets = [0]
    values: list[str] = []
    for r, row in enumerate(rows):
        t = row.split()
        if len(t) < nfix + 1 or not t[nfix].isdigit() or len(t) != nfix + 1 + int(t[nfix]):
            raise InputError(
                f"[{name}] row must be {' '.join(names[:-1])} then a count and that many node ids",
                source,
                row_line(r),
            )
        heads.append(t[:nfix])
        values.extend(t[nfix + 1 :])
        offsets.append(len(values))
    cols = {}
    for c in range(nfix):
        col = [h[c] for h in heads]
        cols[names[c]] = _convert(col, kinds[c], name, names[c], row_line, source)
    vals = np.array(values, dtype=str)
    try:
        v = vals.astype(np.int64) if len(vals) else np.zeros(0, np.int64)
    except ValueError:
        off = np.asarray(offsets)
        for k, s in enumerate(values):
            if not s.lstrip("-").isdigit():
                r = int(np.searchsorted(off, k, side="right") - 1)
                raise InputError(
                    f"[{name}] node id must be an integer, got {s!r}", source, row_line(r)
                ) from None
        raise
    cols[names[-1]] = Ragged(np.asarray(offsets, dtype=np.int64), v)
    return Table(cols)
